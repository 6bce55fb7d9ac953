"""A fuzzy approximator ``theta_i^T psi_i(z_i)`` (eq. 34) and the choice of its inputs z_i.

Inputs are named ``"x<k>"`` (k-th entry of the overall state, 1-based), ``"S<j>"`` (filtered
error) and ``"v<j>"`` (a control computed earlier in the order v_p, ..., v_1, so ``j > i``:
eq. 32). The paper's Example 1 uses ``z_1 = [x1, x2, x3, x4, v2]`` and ``z_2 = [x1, x2, x3, x4]``.

Inside the loop the controllers hold the parameters theta_i of a system as a
:class:`~fuzzadapt.fuzzy.RuleVector` (:meth:`FuzzyApproximator.parameters`) and evaluate psi in the
same form (:meth:`FuzzyApproximator.evaluate`): in chunks along the rule grid (controllers 1 and
the known-direction law: XLA's CPU backend runs small kernels faster, :data:`~fuzzadapt.fuzzy.RULE_CHUNK`),
or, for a vector held whole (controller 2), from the 2^k firing rules only: ``theta^T psi`` summed
over them and the law stepped over them (:class:`RuleRate`), no dense psi formed.
"""

import re

from .. import _jax  # noqa: F401  (float64)
import jax.numpy as jnp
import numpy as np

from .._pytree import pytree_dataclass, static
from ..errors import ConfigError
from ..fuzzy import RULE_CHUNK, GridBasis, RuleVector
from .update import SteppedRate

__all__ = ["FuzzyApproximator", "BasisValue", "RuleRate"]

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

    Where the vector is held whole, ``theta^T psi`` is summed over the firing rules and the law is a
    :class:`RuleRate` over them; chunk by chunk otherwise, with the dense pieces. (Measured: on
    delay-deadzone, whose vectors are whole, the firing-rule law takes the C engine from 4.0 to
    1.9 µs a sample; on controller 1 in C, whole vectors and the firing-rule law gave no gain
    over the chunks, 0.75 against 0.75 µs on robot-deadzone, because the decay term
    ``-sigma gamma |S| theta`` of (40) still moves every entry each sample: see docs/export.md.)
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
        """``active * (decay * theta + gain * psi)``: the form of (40), (50), (65) and (66) with the
        scalars ``decay`` (e.g. ``-sigma_i gamma_1i |S_i|``) and ``gain``. Chunk by chunk (a
        RuleVector); for a vector held whole, a :class:`RuleRate` over the firing rules."""
        if self.firing is not None:
            indices, weights = self.firing
            return RuleRate(theta.chunks[0], decay, gain, active, indices, weights)
        return RuleVector(tuple(active * (decay * chunk + gain * piece)
                                for chunk, piece in zip(theta.chunks, self.pieces)))


@pytree_dataclass
class RuleRate(SteppedRate):
    """The rate ``active (decay theta + gain psi)`` of a parameter vector held whole (:meth:`BasisValue.law`),
    held as its scalars and psi's firing rules (``indices``, ``weights``: :meth:`GridBasis.firing`):
    every other rule's psi is exactly 0.

    Its Euler step (:meth:`step`) costs one scaling of the vector and 2^k entries, not a dense psi:
    every entry takes ``start + length (active (decay theta))``, and the firing ones are then
    recomputed as ``start_j + length (active (decay theta_j + gain w_j))``. That is the dense step's
    expression entry by entry (a non-firing entry's ``gain * 0`` adds an exact zero): evaluated
    op by op the two steps are equal bit for bit (up to the sign of a zero); compiled, XLA may fuse
    them differently (measured on delay-deadzone over 1 s: states within 1e-15 of the dense law's)."""

    theta: jnp.ndarray
    decay: jnp.ndarray
    gain: jnp.ndarray
    active: jnp.ndarray
    indices: jnp.ndarray
    weights: jnp.ndarray

    def vector(self):
        """The rate as the dense vector it stands for, ``active (decay theta + gain psi)`` (a JAX
        array; traceable). A RuleRate reads as it, as a RuleVector reads as its vector:
        ``np.asarray(rate)``, ``shape``."""
        psi = jnp.zeros_like(self.theta).at[self.indices].set(self.weights)
        return self.active * (self.decay * self.theta + self.gain * psi)

    def __array__(self, dtype=None, copy=None):
        out = np.asarray(self.vector())
        return out if dtype is None else out.astype(dtype)

    @property
    def shape(self):
        return np.shape(self.theta)

    def step(self, start, length):
        """``start + length * rate`` (a RuleVector of one chunk, as ``start``)."""
        s = start.chunks[0] if isinstance(start, RuleVector) else start
        j, th = self.indices, self.theta
        get = dict(unique_indices=True, indices_are_sorted=True, mode="promise_in_bounds")
        firing = s.at[j].get(**get) + length * (self.active * (self.decay * th.at[j].get(**get) + self.gain * self.weights))
        moved = s + length * (self.active * (self.decay * th))
        return RuleVector((moved.at[j].set(firing, **get),))
