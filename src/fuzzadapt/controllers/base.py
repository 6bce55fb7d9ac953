"""Fields and behaviour shared by the three controllers."""

import jax
import jax.numpy as jnp

from .._validate import as_vector, require
from ..nussbaum import nussbaum
from ..tracking import Structure, filtered_error
from .laws import check_approximators

__all__ = ["ControllerMixin"]


class ControllerMixin(Structure):
    """Requires fields ``lam``, ``k1``, ``gamma1``, ``gamma0``, ``sigma``, ``approximators``,
    ``relative_degrees``, ``robust``, ``modifications``."""

    _positive = ("lam", "k1", "gamma1", "gamma0")
    _nonnegative = ("sigma",)

    def _validate_common(self):
        """Validate gains and approximators; fill the defaults every controller shares."""
        p = len(self.relative_degrees)
        object.__setattr__(self, "relative_degrees", tuple(int(r) for r in self.relative_degrees))
        if hasattr(self, "nussbaum"):
            nussbaum(self.nussbaum)  # validates the name
            object.__setattr__(self, "zeta0", jnp.asarray(float(self.zeta0)))
        if self.modifications is None:
            from .modifications import Modifications

            object.__setattr__(self, "modifications", Modifications.none(p))
        for name in self._positive + self._nonnegative:
            value = as_vector(name, getattr(self, name), p)
            if name in self._positive:
                require(value > 0, f"`{name}` must be > 0, got {value.tolist()}")
            else:
                require(value >= 0, f"`{name}` must be >= 0, got {value.tolist()}")
            object.__setattr__(self, name, value)
        check_approximators(self.approximators, self.n_states, p)

    def filtered_error(self, x, xd):
        """S of eq. (10) from the state and the desired state."""
        return filtered_error(xd - x, self.lam, self.relative_degrees)

    def advance(self, state, dstate, dt):
        """Forward-Euler update of the controller state, then the optional projection."""
        new = jax.tree_util.tree_map(lambda a, d: a + dt * d, state, dstate)
        if "theta" in new:
            new["theta"] = tuple(self.modifications.project(th) for th in new["theta"])
        if "W" in new:
            new["W"] = tuple(self.modifications.project(w) for w in new["W"])
        if "zeta" in new:
            new["zeta"] = self.modifications.limit_zeta(new["zeta"])
        return new

    def _theta_laws(self, theta, psi, S, active):
        return tuple(
            active[i] * (-self.sigma[i] * self.gamma1[i] * jnp.abs(S[i]) * theta[i] + self.gamma1[i] * S[i] * psi[i])
            for i in range(self.p)
        )

    def observe(self, x, xd, state):
        """Signals to record at a sample: S, the adaptive gains and the parameter norms.

        Computed from the state once per recorded sample, not inside every step.
        """
        info = {
            "S": self.filtered_error(x, xd),
            "k0": state["k0"],
            "theta_norm": jnp.stack([jnp.linalg.norm(th) for th in state["theta"]]),
        }
        if "zeta" in state:
            info["zeta"] = state["zeta"]
            info["N"] = nussbaum(self.nussbaum)(state["zeta"])
        if "k2" in state:
            info["k2"] = state["k2"]
            info["W_norm"] = jnp.stack([jnp.linalg.norm(w) for w in state["W"]])
        return info
