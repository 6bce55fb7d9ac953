"""Fields and behaviour shared by the three controllers of the paper: controller 1 (38)-(41), its
known-direction form (49)-(51) and controller 2 (63)-(68).

:meth:`ControllerMixin.sequential` is their common law, written once: the sequential control of
eq. (32), ``v_i = gain_i b_i`` with ``b_i = theta_i^T psi_i(z_i) + robust_i rho(S_i) + feedback_i S_i``,
and the laws of theta_i (40)/(50)/(65) and k0_i (41)/(51)/(67); each controller gives its gain
(the known D of (49), or the direction search's of (38)/(63): :class:`SearchedDirection`) and its
robust and feedback gains, and adds its own laws (W_i, k2_i of (66)-(68)).
"""

from typing import NamedTuple

from .. import _jax  # noqa: F401  (float64)
import jax.numpy as jnp

from .._pytree import field
from .._validate import default, int_tuple, scalar, vector
from ..fuzzy import RULE_CHUNK, RuleVector
from ..nussbaum import nussbaum
from ..tracking import Structure, filtered_error
from .laws import check_approximators, sequential_control
from .update import SampledLaw, SteppedRate, Update

__all__ = ["ControllerMixin", "SearchedDirection", "Law", "gain", "vector_norm", "relative_degrees_field",
           "modifications_field", "nussbaum_field", "zeta0_field"]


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


class Law(NamedTuple):
    """What :meth:`ControllerMixin.sequential` computes at a sample: the control ``v`` (p,) the
    actuator receives, the brackets ``b`` (p,) (``v = gain * b`` before any clip or filter),
    ``active`` (p,) (1 where channel i's laws adapt), the ``rates`` of theta and k0 (and of the
    command filter's ``vf``), the ``lags`` of the update (``vf``'s time constants) and the law's
    ``command`` v_c (``v`` itself without a command filter)."""

    v: jnp.ndarray
    b: jnp.ndarray
    active: jnp.ndarray
    rates: dict
    lags: dict
    command: jnp.ndarray

    def update(self):
        """The :class:`~.update.Update` of the entries the law moves (theta, k0, vf)."""
        return Update(rates=self.rates, lags=self.lags)


class ControllerMixin(SampledLaw, Structure):
    """Requires fields ``lam``, ``k1``, ``gamma1``, ``gamma0``, ``sigma``, ``approximators``,
    ``relative_degrees``, ``robust``, ``modifications``; a controller class sets ``family``
    (:class:`~fuzzadapt.protocols.Controller`). Its ``advance`` is :class:`~.update.SampledLaw`'s,
    with the projections of :meth:`project`.

    The parameter vectors theta_i (and W_i) are held in the state as
    :class:`~fuzzadapt.fuzzy.RuleVector`, in chunks of at most ``rule_chunk`` entries (``None``:
    whole); ``np.asarray(state["theta"][i])`` is the vector. A state whose vectors are plain
    arrays is accepted everywhere and converted (:meth:`held`).
    """

    #: chunk size of theta_i and W_i in the state (:data:`fuzzadapt.fuzzy.RULE_CHUNK`)
    rule_chunk = RULE_CHUNK
    #: no direction search unless :class:`SearchedDirection` is mixed in
    has_nussbaum = False
    #: the robust gains of the state, projected onto ``[0, k0_bound]``: k0_i of (41)
    robust_gains = ("k0",)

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

    def direction_search(self):
        """``None``: no search (:class:`SearchedDirection` has one)."""
        return None

    def nonsmooth_terms(self):
        """The robust term's Sign and the adaptation dead-zones, where they are on."""
        return self.robust.nonsmooth_terms() + self.modifications.nonsmooth_terms()

    def held(self, state):
        """``state`` (or the rates of an update) with its parameter vectors (theta, W) as
        RuleVectors in this controller's chunks; a no-op for a state from :meth:`initial_state` or
        :meth:`advance`."""
        state = dict(state)
        for key, (_, systems) in self._rule_systems().items():
            if key in state:
                state[key] = tuple(th if isinstance(th, SteppedRate) else a.parameters(th, self.rule_chunk)
                                   for a, th in zip(systems, state[key]))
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

    def project(self, state):
        """The projections of the laws after a step: each theta_i and W_i onto the ball of
        ``theta_bound``, the robust gains onto ``[0, k0_bound]`` (:class:`~.modifications.Modifications`)."""
        new = dict(state)
        for key in self._rule_systems():
            new[key] = tuple(self.modifications.project(th) for th in new[key])
        for key in self.robust_gains:
            new[key] = self.modifications.bound_gain(new[key])
        return new

    def command_state(self):
        """The command filter's state at t0, ``{"vf": 0}`` (p,) with ``modifications.command_tau``
        (the actuator at rest), else ``{}`` (:class:`~.modifications.Modifications`)."""
        return {} if self.modifications.command_tau is None else {"vf": jnp.zeros(self.p)}

    def parameter_keys(self):
        """The keys of the adaptive parameters: the rule vectors (theta, W) and the robust gains."""
        return tuple(self._rule_systems()) + self.robust_gains

    def sequential(self, x, S, state, gain, robust_gain, feedback_gain):
        """The law the three controllers share, at state ``x`` with filtered error ``S``: ``v`` of
        eq. (32) in the order v_p, ..., v_1 (:func:`~.laws.sequential_control`; clipped to the
        limit of limit-aware adaptation), ``v_i = gain_i b_i`` with ``b_i = theta_i^T psi_i(z_i) +
        robust_gain_i rho(S_i) + feedback_gain_i S_i``, and the rates of theta_i (40)/(50)/(65)
        and k0_i (41)/(51)/(67), frozen where channel i is not ``active`` (the adaptation
        dead-zone, or its unclipped command beyond the limit, or its command filter's rate
        clipped). With ``command_tau`` the command v_c drives the filter ``vf`` of the state and
        the law delivers ``v = vf`` (the z_i read it); with ``k0_layer`` k0's law is Plestan et
        al.'s (:class:`~.modifications.Modifications`). Returns a :class:`Law`."""
        mods = self.modifications
        filtered = mods.command_tau is not None
        delivered = state["vf"] if filtered else None
        v, b, psi, _ = sequential_control(self.approximators, state["theta"], x, S, gain, robust_gain, feedback_gain,
                                          self.robust, self.rule_chunk, command_limit=mods.limit, delivered=delivered)
        active = mods.active(S, gain * b)  # frozen beyond the limit (limit-aware adaptation)
        command, lags, extra = v, {}, {}
        if filtered:
            rate, clipped = mods.filter_rate(command, state["vf"])
            if clipped is not None:
                active = active * (1.0 - clipped)  # frozen while the filter's rate is clipped
            v, lags, extra = state["vf"], {"vf": mods.command_tau}, {"vf": rate}
        rates = {"theta": self._theta_laws(state["theta"], psi, S, active),
                 "k0": active * self.gamma0 * mods.layered(S, jnp.abs(S)) - mods.leak_k0 * state["k0"], **extra}
        return Law(v, b, active, rates, lags, command)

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


class SearchedDirection:
    """For the controllers whose control direction is searched ((38), (63)), mixed in before
    :class:`ControllerMixin`: the gain is the direction search's
    (:class:`~.search.DirectionSearch`, chosen by ``modifications``: the Nussbaum gain N(zeta)
    or a hysteresis switching), whose update, projection and health bounds join the law's. The
    gain is one for every channel (N(zeta), ``d * switch_gain``) or one per channel (p,) (the
    per-channel searches of issue 29: ``d_i * switch_gain``); channel i's command is
    ``v_i = -gain_i b_i`` either way. The state holds zeta (from the field ``zeta0``) and the
    search's own entries; the record, zeta and ``N`` = the gain (a scalar or (p,)).

    Requires the fields ``nussbaum`` and ``zeta0`` beside :class:`ControllerMixin`'s.
    """

    has_nussbaum = True

    def direction_search(self):
        """The search (:meth:`~.modifications.Modifications.direction_search`)."""
        return self.modifications.direction_search(self.nussbaum)

    def search_state(self):
        """zeta(0) = ``zeta0`` and the search's own entries at t0."""
        return {"zeta": self.zeta0, **self.direction_search().initial_state()}

    def searched(self, x, S, state, robust_gain, feedback_gain):
        """:meth:`~ControllerMixin.sequential` with the search's gain, ``v = -gain * b`` (38)/(63),
        and the update: the law's rates and the search's update. Returns ``(law, update)``."""
        search = self.direction_search()
        gain = -search.gain_of(state) * jnp.ones(self.p)  # one gain for every channel, or one per channel
        law = self.sequential(x, S, state, gain, robust_gain, feedback_gain)
        # the search goes on at the limit (limit-aware adaptation): its channels are those of the dead-zone only
        found = search.update(state, S, law.b, self.modifications.active(S), self.parameter_keys())
        return law, found.join(law.update())

    def project(self, state):
        """:meth:`ControllerMixin.project` and the search's (zeta onto ``zeta_limit``)."""
        return self.direction_search().project(super().project(state))

    def observe(self, x, xd, state):
        """:meth:`ControllerMixin.observe` with ``zeta`` and ``N``, the search's gain."""
        info = super().observe(x, xd, state)
        info["zeta"] = state["zeta"]
        info["N"] = self.direction_search().gain_of(state)
        return info

    def health_bounds(self):
        """The search's (zeta's bound for the Nussbaum gain)."""
        return self.direction_search().health_bounds()
