"""A fuzzy approximator ``theta_i^T psi_i(z_i)`` (eq. 34) and the choice of its inputs z_i.

Inputs are named ``"x<k>"`` (k-th entry of the overall state, 1-based), ``"S<j>"`` (filtered
error) and ``"v<j>"`` (a control computed earlier in the order v_p, ..., v_1, so ``j > i``:
eq. 32). The paper's Example 1 uses ``z_1 = [x1, x2, x3, x4, v2]`` and ``z_2 = [x1, x2, x3, x4]``.

Inside the loop the controllers hold the parameters theta_i of a system as a
:class:`~fuzzadapt.fuzzy.RuleVector` (:meth:`FuzzyApproximator.parameters`) and evaluate psi in the
same form (:meth:`FuzzyApproximator.evaluate`): in chunks along the rule grid, or, for a vector
held whole, with ``theta^T psi`` summed over the 2^k firing rules only.
"""

import re

from .. import _jax  # noqa: F401  (float64)
import jax.numpy as jnp

from .._pytree import pytree_dataclass, static
from ..errors import ConfigError
from ..fuzzy import RULE_CHUNK, GridBasis, RuleVector

__all__ = ["FuzzyApproximator", "BasisValue"]

_NAME = re.compile(r"^(x|S|v)([1-9][0-9]*)$")


def parse_input(name):
    """``"x3" -> ("x", 2)``; raises :class:`ConfigError` for anything else."""
    m = _NAME.match(str(name))
    if not m:
        raise ConfigError(f"fuzzy input `{name}` is not one of x<k>, S<j>, v<j> (1-based indices)")
    return m.group(1), int(m.group(2)) - 1


@pytree_dataclass
class FuzzyApproximator:
    """``psi(z)`` of a grid basis over the named inputs."""

    basis: GridBasis
    inputs: tuple = static(converter=lambda value, *, name, owner: tuple(
        parse_input(n) if isinstance(n, str) else tuple(n) for n in value))

    def __check_init__(self):
        if len(self.inputs) != self.basis.n_inputs:
            raise ConfigError(f"a fuzzy system has {len(self.inputs)} inputs but its basis has {self.basis.n_inputs} intervals")

    @property
    def size(self):
        return self.basis.size

    def check(self, i, n_states, p):
        """Check the inputs of the approximator of channel ``i`` (0-based) against the plant size."""
        for kind, j in self.inputs:
            label = f"{kind}{j + 1}"
            if kind == "x" and j >= n_states:
                raise ConfigError(f"fuzzy input `{label}` of channel {i + 1}: the state has only {n_states} entries")
            if kind in ("S", "v") and j >= p:
                raise ConfigError(f"fuzzy input `{label}` of channel {i + 1}: there are only {p} outputs")
            if kind == "v" and j <= i:
                raise ConfigError(
                    f"fuzzy input `{label}` of channel {i + 1}: v_{i + 1} may only use v_j with j > {i + 1} "
                    "(the order v_p, ..., v_1 of eq. 32; anything else is an algebraic loop)"
                )

    def _inputs(self, x, S, v):
        sources = {"x": x, "S": S}
        return jnp.stack([v[j] if kind == "v" else sources[kind][j] for kind, j in self.inputs])

    def outside(self, x, S, v):
        """Whether some input lies outside its interval ``[lo, hi]`` (where the shoulders saturate)."""
        z = self._inputs(x, S, v)
        return jnp.any((z < self.basis.lo) | (z > self.basis.hi))

    def __call__(self, x, S, v):
        """``psi(z)`` where ``v`` is a list whose entries j > i are already computed."""
        return self.basis(self._inputs(x, S, v))

    def zeros(self, limit=RULE_CHUNK):
        """A zero parameter vector, held in the chunks of ``basis.chunking(limit)``."""
        _, count, length = self.basis.chunking(limit)
        return RuleVector(tuple(jnp.zeros(length) for _ in range(count)))

    def parameters(self, theta, limit=RULE_CHUNK):
        """``theta`` (a vector of ``size`` entries or a RuleVector) in the chunks of ``limit``."""
        return self.basis.split(theta, limit)

    def evaluate(self, x, S, v, limit=RULE_CHUNK):
        """``psi(z)`` in the form that parameters held with ``limit`` use (:class:`BasisValue`), in the
        rule system's one jit call (:meth:`~fuzzadapt.fuzzy.GridBasis.evaluate`)."""
        pieces, firing = self.basis.evaluate(self._inputs(x, S, v), limit)
        return BasisValue(self.basis, pieces, firing=firing)


class BasisValue:
    """``psi(z)`` of one fuzzy system at one sample, as the controllers use it (a trace-time helper,
    not a pytree): ``pieces``, psi in the chunks of the parameters, and for a parameter vector held
    whole also ``firing``, the 2^k rules that fire (:meth:`GridBasis.firing`).

    ``theta^T psi`` is summed over the firing rules only where the vector is held whole, chunk by
    chunk otherwise; the laws use the pieces. (Measured on XLA's CPU backend: what a compiled
    loop costs is its number of kernels more than their arithmetic; the sparse sum is one kernel
    like the dense one, while writing a sparse psi into a dense vector for the laws would add two,
    so the laws take the dense psi, which XLA fuses into their update.)
    """

    def __init__(self, basis, pieces, firing=None):
        self.basis, self.pieces, self.firing = basis, tuple(pieces), firing

    def dot(self, theta):
        """``theta^T psi`` for a :class:`RuleVector` ``theta`` held in the same chunks."""
        if self.firing is not None:
            return self.basis.dot(theta.chunks[0], self.firing)
        acc = theta.chunks[0] * self.pieces[0]
        for chunk, piece in zip(theta.chunks[1:], self.pieces[1:]):
            acc = acc + chunk * piece  # the chunks elementwise, then one sum: one kernel
        return jnp.sum(acc)

    def law(self, theta, decay, gain, active):
        """``active * (decay * theta + gain * psi)`` chunk by chunk: the form of (40), (50), (65) and
        (66) with the scalars ``decay`` (e.g. ``-sigma_i gamma_1i |S_i|``) and ``gain``."""
        return RuleVector(tuple(active * (decay * chunk + gain * piece)
                                for chunk, piece in zip(theta.chunks, self.pieces)))
