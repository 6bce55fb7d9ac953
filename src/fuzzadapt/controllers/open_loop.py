"""An open-loop input: a fixed control vector, for plant identification and open-loop tests."""

import jax.numpy as jnp

from .._pytree import pytree_dataclass, static
from .._validate import as_vector

__all__ = ["OpenLoop"]


@pytree_dataclass
class OpenLoop:
    """``v(t) = value`` (constant); no controller state."""

    value: jnp.ndarray
    relative_degrees: tuple = static()

    def __post_init__(self):
        object.__setattr__(self, "relative_degrees", tuple(int(r) for r in self.relative_degrees))
        object.__setattr__(self, "value", as_vector("value", self.value, len(self.relative_degrees)))

    def initial_state(self):
        return {}

    def __call__(self, x, xd, state):
        return self.value, {}

    def advance(self, state, dstate, dt):
        return state

    def observe(self, x, xd, state):
        return {"S": jnp.zeros(len(self.relative_degrees))}
