"""Controller 1, eqs. (38)-(41): fuzzy adaptive control with a Nussbaum gain (unknown direction).

    v        = N(zeta) [ -theta^T psi(z) - K0 Sign(S) - K1 S ]                       (38)
    zeta'    = sum_i [ theta_i^T psi_i(z_i) + k0_i Sign(S_i) + k1_i S_i ] S_i            (39)
    theta_i' = -sigma_i gamma1_i |S_i| theta_i + gamma1_i S_i psi_i(z_i)                 (40)
    k0_i'    = gamma0_i |S_i|                                                           (41)

with ``N(zeta) = cos(pi zeta / 2) exp(zeta^2)`` by default. The v_i are computed in the order
v_p, ..., v_1 (eq. 32: :meth:`~.base.ControllerMixin.sequential`). ``robust`` chooses Sign or a
smooth form (Remark 3); ``modifications`` holds the optional robust changes to the laws (all off by
default), among them the direction search: the Nussbaum gain of (38)-(39) or (issue 17) the
hysteresis switching that replaces N(zeta) by a switched gain +-switch_gain (:mod:`.search`).
"""

from .. import _jax  # noqa: F401  (float64)
import jax.numpy as jnp

from .._pytree import pytree_dataclass
from .base import (ControllerMixin, SearchedDirection, gain, modifications_field, nussbaum_field,
                   relative_degrees_field, zeta0_field)
from .modifications import Modifications
from .robust import RobustTerm

__all__ = ["NussbaumController"]


@pytree_dataclass
class NussbaumController(SearchedDirection, ControllerMixin):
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
        """theta_i(0) = 0, k0(0) = 0, zeta(0) = zeta0 (Section 4.1), the search's entries, and the
        command filter's vf(0) = 0 where ``modifications.command_tau`` is on."""
        return {
            "theta": tuple(a.zeros(self.rule_chunk) for a in self.approximators),
            "k0": jnp.zeros(self.p),
            **self.search_state(),
            **self.command_state(),
        }

    def __call__(self, x, xd, state):
        """``(v, update)`` at state ``x`` and desired state ``xd``: (38), the rates of (40), (41),
        and the search's update (zeta's rate (39) for the Nussbaum gain)."""
        state = self.held(state)
        S = self.filtered_error(x, xd)
        law, update = self.searched(x, S, state, state["k0"], self.k1)
        return law.v, update
