"""The robust term ``k0_i Sign(S_i)`` of (38) and its smooth forms (Remark 3)."""

import jax.numpy as jnp

from .._pytree import pytree_dataclass, static
from .._validate import require
from ..errors import ConfigError

__all__ = ["RobustTerm", "ROBUST_KINDS"]

ROBUST_KINDS = ("sign", "tanh", "arctan")


@pytree_dataclass
class RobustTerm:
    """``Sign(S)`` (the paper's, default), ``tanh(S / width)`` or ``(2/pi) arctan(S / width)``.

    The smooth forms remove chattering; the errors then converge to a neighbourhood of zero whose
    size grows with ``width`` (Remark 3).
    """

    kind: str = static(default="sign")
    width: float = 0.01

    def __post_init__(self):
        if self.kind not in ROBUST_KINDS:
            raise ConfigError(f"unknown robust term `{self.kind}`; expected one of {list(ROBUST_KINDS)}")
        require(float(self.width) > 0, f"`width` of the robust term must be > 0, got {self.width}")
        object.__setattr__(self, "width", jnp.asarray(float(self.width)))

    def __call__(self, S):
        if self.kind == "sign":
            return jnp.sign(S)
        if self.kind == "tanh":
            return jnp.tanh(S / self.width)
        return (2.0 / jnp.pi) * jnp.arctan(S / self.width)
