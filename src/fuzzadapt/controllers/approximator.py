"""A fuzzy approximator ``theta_i^T psi_i(z_i)`` (eq. 34) and the choice of its inputs z_i.

Inputs are named ``"x<k>"`` (k-th entry of the overall state, 1-based), ``"S<j>"`` (filtered
error) and ``"v<j>"`` (a control computed earlier in the order v_p, ..., v_1, so ``j > i``:
eq. 32). The paper's Example 1 uses ``z_1 = [x1, x2, x3, x4, v2]`` and ``z_2 = [x1, x2, x3, x4]``.
"""

import re

import jax.numpy as jnp

from .._pytree import pytree_dataclass, static
from ..errors import ConfigError
from ..fuzzy import GridBasis

__all__ = ["FuzzyApproximator", "parse_input"]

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
    inputs: tuple = static()

    def __post_init__(self):
        inputs = tuple(parse_input(n) if isinstance(n, str) else tuple(n) for n in self.inputs)
        if len(inputs) != self.basis.n_inputs:
            raise ConfigError(f"a fuzzy system has {len(inputs)} inputs but its basis has {self.basis.n_inputs} intervals")
        object.__setattr__(self, "inputs", inputs)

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

    def __call__(self, x, S, v):
        """``psi(z)`` where ``v`` is a list whose entries j > i are already computed."""
        sources = {"x": x, "S": S}
        z = jnp.stack([v[j] if kind == "v" else sources[kind][j] for kind, j in self.inputs])
        return self.basis(z)
