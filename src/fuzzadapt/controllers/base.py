"""Fields and behaviour shared by the three controllers."""

import jax
import jax.numpy as jnp

from .._pytree import field
from .._validate import default, int_tuple, scalar, vector
from ..fuzzy import RULE_CHUNK, RuleVector
from ..nussbaum import nussbaum, overflow_bound
from ..tracking import Structure, filtered_error
from .laws import check_approximators

__all__ = ["ControllerMixin", "NussbaumGain", "gain", "vector_norm", "relative_degrees_field", "modifications_field",
           "nussbaum_field", "zeta0_field"]


def gain(check="positive"):
    """A per-channel gain field: a vector of length p (a scalar is broadcast), ``check``ed."""
    return field(converter=vector(lambda owner: owner.p, check))


def relative_degrees_field():
    return field(static=True, converter=int_tuple(1))


def modifications_field():
    """The optional robust modifications; ``None`` is the paper's laws as written."""
    from .modifications import Modifications

    return field(default=None, converter=default(lambda owner: Modifications.none(owner.p)))


def _nussbaum_name(value, *, name, owner):
    nussbaum(value)  # a ConfigError for an unknown name
    return value


def nussbaum_field():
    return field(static=True, default="N3", converter=_nussbaum_name)


def zeta0_field():
    """zeta(0): a float64 scalar."""
    return field(default=0.0, converter=scalar())


class ControllerMixin(Structure):
    """Requires fields ``lam``, ``k1``, ``gamma1``, ``gamma0``, ``sigma``, ``approximators``,
    ``relative_degrees``, ``robust``, ``modifications``; a controller class sets ``family``
    (:class:`~fuzzadapt.protocols.Controller`).

    The parameter vectors theta_i (and W_i) are held in the state as
    :class:`~fuzzadapt.fuzzy.RuleVector`, in chunks of at most ``rule_chunk`` entries (``None``:
    whole); ``np.asarray(state["theta"][i])`` is the vector. A state whose vectors are plain
    arrays is accepted everywhere and converted (:meth:`held`).
    """

    #: chunk size of theta_i and W_i in the state (:data:`fuzzadapt.fuzzy.RULE_CHUNK`)
    rule_chunk = RULE_CHUNK
    #: no Nussbaum gain unless :class:`NussbaumGain` is mixed in
    has_nussbaum = False

    def _rule_systems(self):
        """``{state key: (key in [controller], the fuzzy systems of its vectors)}``: theta_i of
        (40); a controller with more parameter vectors extends it (W_i of (66))."""
        return {"theta": ("fuzzy", self.approximators)}

    def fuzzy_systems(self):
        """``{"fuzzy[i]": theta_(i+1)'s system, ...}`` (:meth:`~fuzzadapt.protocols.Controller.fuzzy_systems`)."""
        return {f"{name}[{i}]": a for name, systems in self._rule_systems().values() for i, a in enumerate(systems)}

    def known_direction(self):
        """``None``: the law assumes no direction (:class:`~.known_direction.KnownDirectionController` does)."""
        return None

    def nonsmooth_terms(self):
        """The robust term's Sign and the adaptation dead-zones, where they are on."""
        return self.robust.nonsmooth_terms() + self.modifications.nonsmooth_terms()

    def held(self, state):
        """``state`` with its parameter vectors (theta, W) as RuleVectors in this controller's
        chunks; a no-op for a state from :meth:`initial_state` or :meth:`advance`."""
        state = dict(state)
        for key, (_, systems) in self._rule_systems().items():
            if key in state:
                state[key] = tuple(a.parameters(th, self.rule_chunk) for a, th in zip(systems, state[key]))
        return state

    def __check_init__(self):
        check_approximators(self.approximators, self.n_states, self.p)

    def health_bounds(self):
        """Bounds on the recorded signals beyond which a run has diverged (none by default)."""
        return {}

    def fuzzy_outside(self, x, xd, v):
        """Whether some input of one of :meth:`fuzzy_systems` lies outside its interval at state
        ``x``, desired state ``xd`` and control ``v``."""
        S = self.filtered_error(x, xd)
        return jnp.any(jnp.stack([a.outside(x, S, v) for a in self.fuzzy_systems().values()]))

    def filtered_error(self, x, xd):
        """S of eq. (10) from the state and the desired state."""
        return filtered_error(xd - x, self.lam, self.relative_degrees)

    def advance(self, state, dstate, dt):
        """Forward-Euler update of the controller state, then the optional projection; the entries
        of a hysteresis-switching search (``modifications.search``) jump by its own update."""
        state, dstate = self.held(state), self.held(dstate)
        search = self.modifications.search if self.has_nussbaum else None
        if search is not None:
            kept = {key: state[key] for key in search.KEYS}
            state = {key: value for key, value in state.items() if key not in search.KEYS}
            dstate = dict(dstate)
            decision = dstate.pop("search")
        new = jax.tree_util.tree_map(lambda a, d: a + dt * d, state, dstate)
        for key in self._rule_systems():
            new[key] = tuple(self.modifications.project(th) for th in new[key])
        for key in ("k0", "k2"):
            if key in new:
                new[key] = self.modifications.bound_gain(new[key])
        if self.has_nussbaum:
            new["zeta"] = self.modifications.limit_zeta(new["zeta"])
        if search is not None:
            new.update(search.update(kept, decision, dt))
            keep = 1.0 - decision["flip"] * search.reset  # a switch with `reset` restarts the parameters
            for key in self._rule_systems():
                new[key] = tuple(jax.tree_util.tree_map(lambda a: keep * a, th) for th in new[key])
            for key in ("k0", "k2"):
                if key in new:
                    new[key] = keep * new[key]
        return new

    def _theta_laws(self, theta, psi, S, active):
        """``active_i (-sigma_i gamma1_i |S_i| theta_i + gamma1_i S_i psi_i)`` (40), (50), (65);
        ``psi`` the basis values of :func:`~.laws.sequential_control`."""
        return tuple(
            psi[i].law(theta[i], -self.sigma[i] * self.gamma1[i] * jnp.abs(S[i]), self.gamma1[i] * S[i], active[i])
            for i in range(self.p)
        )

    def observe(self, x, xd, state):
        """Signals to record at a sample: S, k0 and the norms of theta_i (a controller with more
        state extends it).

        Computed from the state once per recorded sample, not inside every step.
        """
        return {
            "S": self.filtered_error(x, xd),
            "k0": state["k0"],
            "theta_norm": jnp.stack([vector_norm(th) for th in state["theta"]]),
        }


def vector_norm(theta):
    """The Euclidean norm of a parameter vector (a RuleVector's without concatenating it)."""
    return theta.norm() if isinstance(theta, RuleVector) else jnp.linalg.norm(theta)


class NussbaumGain:
    """For the controllers with a Nussbaum gain N(zeta) ((38), (63)), mixed in before
    :class:`ControllerMixin`: it records zeta and N(zeta), and a run has diverged once |zeta|
    passes 25 or the point where N would overflow in float64, whichever is smaller."""

    has_nussbaum = True

    def gain_of(self, state):
        """The gain of (38)/(63): N(zeta), or with the hysteresis-switching search of
        :mod:`.modifications` (``modifications.search``) the switched gain ``d * switch_gain``."""
        search = self.modifications.search
        if search is not None:
            return search.gain_of(state)
        return nussbaum(self.nussbaum)(state["zeta"])

    def search_state(self):
        """The search's own initial state (``{}`` for the paper's Nussbaum gain)."""
        search = self.modifications.search
        return {} if search is None else search.initial_state()

    def search_step(self, state, S, zeta_rate):
        """The entries of ``dstate`` for zeta and the search: ``{"zeta": zeta_rate}`` for the paper's
        Nussbaum gain; with the hysteresis-switching search zeta is held (rate 0) and ``"search"``
        carries its decision at this sample (:meth:`~.modifications.HysteresisSearch.decide`), which
        :meth:`ControllerMixin.advance` applies."""
        search = self.modifications.search
        if search is None:
            return {"zeta": zeta_rate}
        return {"zeta": jnp.zeros_like(zeta_rate), "search": search.decide(state, S)}

    def observe(self, x, xd, state):
        """:meth:`ControllerMixin.observe` with ``zeta`` and ``N`` = the gain (:meth:`gain_of`)."""
        info = super().observe(x, xd, state)
        info["zeta"] = state["zeta"]
        info["N"] = self.gain_of(state)
        return info

    def health_bounds(self):
        return {"zeta": min(25.0, overflow_bound(self.nussbaum))}
