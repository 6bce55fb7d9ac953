"""Controller 1, eqs. (38)-(41): fuzzy adaptive control with a Nussbaum gain (unknown direction).

    v        = N(zeta) [ -theta^T psi(z) - K0 Sign(S) - K1 S ]                       (38)
    zeta'    = sum_i [ theta_i^T psi_i(z_i) + k0_i Sign(S_i) + k1_i S_i ] S_i            (39)
    theta_i' = -sigma_i gamma1_i |S_i| theta_i + gamma1_i S_i psi_i(z_i)                 (40)
    k0_i'    = gamma0_i |S_i|                                                           (41)

with ``N(zeta) = cos(pi zeta / 2) exp(zeta^2)`` by default. The v_i are computed in the order
v_p, ..., v_1 (eq. 32). ``robust`` chooses Sign or a smooth form (Remark 3); ``modifications``
holds the optional robust changes to the laws (all off by default), among them (issue 17) the
hysteresis-switching direction search that replaces N(zeta) by a switched gain +-switch_gain
(``modifications.search``, :class:`~.modifications.HysteresisSearch`) and the bound on k0.
"""

import jax.numpy as jnp

from .._pytree import pytree_dataclass
from .base import ControllerMixin, NussbaumGain, gain, modifications_field, nussbaum_field, relative_degrees_field, zeta0_field
from .laws import sequential_control
from .modifications import Modifications
from .robust import RobustTerm

__all__ = ["NussbaumController"]


@pytree_dataclass
class NussbaumController(NussbaumGain, ControllerMixin):
    """Controller 1 (38)-(41).

    Parameters
    ----------
    lam, k1, gamma1, gamma0, sigma : array_like, shape (p,)
        lambda_i of (5), k_1i of (38), gamma_1i of (40), gamma_0i of (41), sigma_i of (40).
    approximators : tuple of FuzzyApproximator
        theta_i^T psi_i(z_i), one per channel.
    relative_degrees : tuple of int
    nussbaum : str
        Name of the Nussbaum function (``"N3"``, the paper's, by default).
    robust : RobustTerm
    zeta0 : float
        zeta(0) (the paper gives none; 0 is this project's choice, so N(0) = 1).
    modifications : Modifications, optional
    """

    family = 1

    lam: jnp.ndarray = gain()
    k1: jnp.ndarray = gain()
    gamma1: jnp.ndarray = gain()
    gamma0: jnp.ndarray = gain()
    sigma: jnp.ndarray = gain("nonnegative")
    approximators: tuple
    relative_degrees: tuple = relative_degrees_field()
    nussbaum: str = nussbaum_field()
    robust: RobustTerm = RobustTerm()
    zeta0: jnp.ndarray = zeta0_field()
    modifications: Modifications = modifications_field()

    def initial_state(self):
        """theta_i(0) = 0, k0(0) = 0, zeta(0) = zeta0 (Section 4.1)."""
        return {
            "theta": tuple(a.zeros(self.rule_chunk) for a in self.approximators),
            "k0": jnp.zeros(self.p),
            "zeta": self.zeta0,
            **self.search_state(),
        }

    def __call__(self, x, xd, state):
        """Return ``(v, dstate)`` at state ``x`` and desired state ``xd``."""
        state = self.held(state)
        S = self.filtered_error(x, xd)
        N = self.gain_of(state)  # N(zeta), or the switched gain (modifications.search)
        gain = -N * jnp.ones(self.p)
        mods = self.modifications
        v, b, psi, rho = sequential_control(
            self.approximators, state["theta"], x, S, gain, state["k0"], self.k1, self.robust, self.rule_chunk,
            command_limit=mods.limit,
        )
        active = mods.active(S, gain * b)  # frozen beyond the limit (limit-aware adaptation)
        searching = mods.active(S)  # the Nussbaum search goes on at the limit (modifications.py)
        dstate = {
            "theta": self._theta_laws(state["theta"], psi, S, active),
            "k0": active * self.gamma0 * jnp.abs(S) - mods.leak_k0 * state["k0"],
            **self.search_step(state, S, mods.zeta_rate(searching, b, S, state["zeta"])),
        }
        return v, dstate
