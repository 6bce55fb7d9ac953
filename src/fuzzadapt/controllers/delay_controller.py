"""Controller 2, eqs. (63)-(68): for plants with time-varying state delays.

    v        = N(zeta) [ -theta^T psi(z) - (K0 + W^T phi(x)) Sign(S) - (K1 + K2) S ]          (63)
    zeta'    = sum_i [ theta_i^T psi_i + (k0_i + W_i^T phi_i) Sign(S_i) + (k1_i + k2_i) S_i ] S_i (64)
    theta_i' = -sigma_i gamma1_i |S_i| theta_i + gamma1_i S_i psi_i(z_i)                      (65)
    W_i'     = -delta_i gamma3_i |S_i| W_i + gamma3_i |S_i| phi_i(x)                          (66)
    k0_i'    = gamma0_i |S_i|                                                                (67)
    k2_i'    = gamma2_i S_i^2                                                                (68)

(68) is printed ``v2 S_i^2`` in the paper; it is read as ``gamma_2i`` (docs/paper-notes.md, "Law 68"). W_i^T phi_i(x)
estimates rho_i(x) of Assumption 7. No equal-slope assumption on B is needed (Lemma 2).

It is controller 1's law (:meth:`~.base.ControllerMixin.sequential`, the direction search of
:class:`~.base.SearchedDirection`) with the robust gain ``k0_i + W_i^T phi_i(x)`` and the feedback
gain ``k1_i + k2_i``, and the laws (66)-(68) of W_i and k2_i besides.
"""

from .. import _jax  # noqa: F401  (float64)
import jax.numpy as jnp

from .._pytree import pytree_dataclass
from ..errors import ConfigError
from .base import (ControllerMixin, SearchedDirection, gain, modifications_field, nussbaum_field,
                   relative_degrees_field, vector_norm, zeta0_field)
from .laws import check_approximators
from .modifications import Modifications
from .robust import RobustTerm
from .update import Update

__all__ = ["DelayController"]


@pytree_dataclass
class DelayController(SearchedDirection, ControllerMixin):
    """Controller 2 (63)-(68), for the delayed plants of Section 3.2 (Assumptions 5-8).

    Parameters (p outputs, n = sum r_i states)
    ----------
    lam, k1, gamma1, gamma0, sigma : array_like, shape (p,)
        lambda_i of (5), k_1i of (63), gamma_1i of (64), gamma_0i of (67), sigma_i of (64).
    gamma2 : array_like, shape (p,)
        The adaptation gain of k2_i, (68).
    gamma3, delta : array_like, shape (p,)
        The adaptation gain and the leakage of W_i, (66).
    approximators : tuple of p FuzzyApproximator
        theta_i^T psi_i(z_i) of (63), z_i = (x, S_i, ...) as each approximator's ``inputs`` say.
    rho_approximators : tuple of p FuzzyApproximator
        W_i^T phi_i(x) of (63)/(66), the bound of the delayed terms (Assumption 7); inputs of x only.
    relative_degrees, nussbaum, robust, zeta0, modifications
        As for :class:`~.nussbaum_controller.NussbaumController`.

    State (:meth:`initial_state`): ``theta`` and ``W``, tuples of p rule vectors (one weight per
    rule of each fuzzy system); ``k0`` (p,), ``k2`` (p,); ``zeta`` (); the search's entries.
    :meth:`__call__` returns ``v`` of shape (p,) and the :class:`~.update.Update` of the state.
    """

    # theta_i and W_i held whole (theta^T psi over the firing rules): a delayed plant's history
    # buffer already keeps XLA from running the loop body sequentially (fuzzy.RULE_CHUNK), so
    # chunks would only add kernels (measured on delay-deadzone: +13% per sample)
    rule_chunk = None
    family = 2
    robust_gains = ("k0", "k2")  # projected onto [0, k0_bound]: (67), (68)

    lam: jnp.ndarray = gain()
    k1: jnp.ndarray = gain()
    gamma1: jnp.ndarray = gain()
    gamma0: jnp.ndarray = gain()
    sigma: jnp.ndarray = gain("nonnegative")
    gamma2: jnp.ndarray = gain()
    gamma3: jnp.ndarray = gain()
    delta: jnp.ndarray = gain("nonnegative")
    approximators: tuple
    rho_approximators: tuple
    relative_degrees: tuple = relative_degrees_field()
    nussbaum: str = nussbaum_field()
    robust: RobustTerm = RobustTerm()
    zeta0: jnp.ndarray = zeta0_field()
    modifications: Modifications = modifications_field()

    def __check_init__(self):
        check_approximators(self.rho_approximators, self.n_states, self.p, label="rho_fuzzy")
        for a in self.rho_approximators:
            if any(kind == "v" for kind, _ in a.inputs):
                raise ConfigError("`rho_fuzzy` systems W_i^T phi_i take the state (and S) only, not v")

    def _rule_systems(self):
        """theta_i of (65) and W_i of (66)."""
        return super()._rule_systems() | {"W": ("rho_fuzzy", self.rho_approximators)}

    def observe(self, x, xd, state):
        """:meth:`SearchedDirection.observe` (S, k0, the norms of theta_i, zeta, N) with k2 and the norms of W_i."""
        info = super().observe(x, xd, state)
        info["k2"] = state["k2"]
        info["W_norm"] = jnp.stack([vector_norm(w) for w in state["W"]])
        return info

    def initial_state(self):
        """theta, W, k0, k2 zero and zeta = zeta0 (the project's choices for Example 2:
        docs/paper-notes.md, "Example 2: adaptive initial states")."""
        return {
            "theta": tuple(a.zeros(self.rule_chunk) for a in self.approximators),
            "W": tuple(a.zeros(self.rule_chunk) for a in self.rho_approximators),
            "k0": jnp.zeros(self.p),
            "k2": jnp.zeros(self.p),
            **self.search_state(),
            **self.command_state(),
        }

    def __call__(self, x, xd, state):
        """``(v, update)``: (63), the rates of (64)-(68) and the search's update."""
        state = self.held(state)
        S = self.filtered_error(x, xd)
        phi = [a.evaluate(x, S, None, self.rule_chunk) for a in self.rho_approximators]
        rho_hat = jnp.stack([f.dot(w) for w, f in zip(state["W"], phi)])
        law, update = self.searched(x, S, state, state["k0"] + rho_hat, self.k1 + state["k2"])
        active, absS, mods = law.active, jnp.abs(S), self.modifications
        rates = {
            "W": tuple(
                phi[i].law(state["W"][i], -self.delta[i] * self.gamma3[i] * absS[i], self.gamma3[i] * absS[i],
                           active[i])
                for i in range(self.p)
            ),
            "k2": active * self.gamma2 * mods.layered(S, S**2) - mods.leak_k2 * state["k2"],
        }
        return law.v, update.join(Update(rates=rates))
