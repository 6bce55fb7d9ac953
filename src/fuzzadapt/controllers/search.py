"""The search for the unknown control direction of controllers 1 and 2: the gain that multiplies
the bracket of (38)/(63), the state it keeps and how that state moves.

A :class:`DirectionSearch` is what the two controllers call, whichever the search:
:class:`NussbaumSearch`, the paper's Nussbaum gain N(zeta) (Section 2.3, eqs. (38)-(41), (63)-(65)),
and three hysteresis-switching searches that replace it: :class:`HysteresisSearch` (issue 17),
one sign d for every channel, so the candidates D = I and D = -I only; and (issue 29) the searches
of a sign per channel, :class:`ChannelHysteresisSearch` (a d_i per channel, each switched on its
own ``V_i = S_i^2 / 2``) and :class:`PatternHysteresisSearch` (switching over the 2^p sign patterns
in a fixed order, on ``V = sum_i S_i^2 / 2``). The options choose one
(:meth:`~.modifications.Modifications.direction_search`: ``modifications.direction_search``).

The unknown direction of Lemma 1 is D = diag(d_1, ..., d_p), a sign per channel; a motor or an
encoder wired the other way reverses one channel, not all. The paper's laws (38)/(63) use one zeta
and one N(zeta) for every channel, and its Assumption 3(a) (5(a) for controller 2) asks G positive-
or negative-definite, i.e. D = I or D = -I: Lemma 1 allows mixed signs, the analysis does not. A
mixed D is beyond the paper. The Nussbaum search and :class:`HysteresisSearch` stay single-gain
(one gain for every channel: they represent D = +-I only); each search says which patterns it can
represent (:meth:`DirectionSearch.patterns`, :meth:`DirectionSearch.represents`: what
``fuzzadapt check`` reads).

The state: the controller's state holds the Nussbaum argument zeta of (39)/(65), from the
controller's ``zeta0``, whichever the search, so that a run's record (``zeta``) and a saved online
state keep one layout; the Nussbaum search moves it, a switching search holds it. A search adds
the entries of :meth:`~DirectionSearch.initial_state` and moves zeta and them by its
:meth:`~DirectionSearch.update` (:class:`~.update.Update`: rates, exact values, restarts).
"""

import dataclasses
import math
from typing import Any, Protocol, runtime_checkable

from .. import _jax  # noqa: F401  (float64)
import jax.numpy as jnp
import numpy as np

from .._pytree import pytree_dataclass, static
from .._validate import require
from ..nussbaum import nussbaum, overflow_bound
from .update import Update

__all__ = ["DirectionSearch", "GainSigns", "NussbaumSearch", "HysteresisSearch", "ChannelHysteresisSearch",
           "PatternHysteresisSearch", "candidate_patterns", "DIVERGENCE_ZETA"]

#: the |zeta| beyond which a run with the Nussbaum gain has diverged (or N's float64 overflow, if smaller)
DIVERGENCE_ZETA = 25.0


@dataclasses.dataclass(frozen=True)
class GainSigns:
    """Whether a search's gain can take both signs, for ``fuzzadapt check`` (``nussbaum-range``):
    ``both``, a sentence saying why it does whatever the state (a switching search), or else the
    Nussbaum function ``function`` and the argument's ``intervals``, pairs ``((lo, hi), why)``
    reachable from a state, on each of which the direction search needs both signs of N."""

    both: str | None = None
    function: str | None = None
    intervals: tuple = ()


@runtime_checkable
class DirectionSearch(Protocol):
    """A search for the control direction (module docstring). ``state`` is the controller's state:
    zeta, the search's own entries and the law's (which a search does not touch but to restart
    them)."""

    def initial_state(self) -> dict:
        """Its own entries of the state at t0 (``{}`` where zeta is all it needs)."""

    def gain_of(self, state) -> Any:
        """The gain that replaces the unknown direction in (38)/(63): ``v = -gain * b``, a scalar
        (one gain for every channel) or one per channel (p,); recorded as ``N``."""

    def update(self, state, S, b, active, parameters) -> Update:
        """The update of zeta and of its own entries at a sample with filtered error ``S`` (p,),
        bracket ``b`` (p,) (the ``b_i`` of (39), the gain's factor in ``v = -gain * b``) and
        ``active`` (p,) (1 where channel i's adaptation is on: the dead-zones); ``parameters``
        are the keys of the law's adaptive parameters (theta, k0, W, k2), which a switch may
        restart."""

    def project(self, state) -> dict:
        """``state`` with its projections applied after a step (zeta's ``zeta_limit``)."""

    def health_bounds(self) -> dict:
        """``{recorded signal: bound}`` beyond which a run has diverged (as
        :meth:`~fuzzadapt.protocols.Controller.health_bounds`)."""

    def signs(self, state) -> GainSigns:
        """Whether the gain can take both signs from ``state`` (the controller's initial state)."""

    def patterns(self, p) -> int:
        """How many of the 2^p sign patterns of D (Lemma 1) the gain can represent for p channels:
        2 (D = I, D = -I) for one gain for every channel, 2^p for a sign per channel."""

    def represents(self, d) -> bool:
        """Whether the gain can represent D = diag(``d``), ``d`` a sequence of p signs +-1."""


def _single_gain(d):
    """Whether one gain for every channel represents D = diag(d): D = I or D = -I."""
    return len(set(float(v) for v in np.ravel(d))) == 1


@pytree_dataclass
class NussbaumSearch:
    """The paper's direction search: the Nussbaum gain N(zeta) of (38)/(63), ``v = N(zeta) [...]``,
    with zeta's law (39)/(65) and the options that change it (all off by default: the paper's law).

    - ``function`` (static): the Nussbaum function's name (``controller.nussbaum``, N3 by default).
    - ``zeta_gain`` (), > 0: an adaptation gain gamma_zeta, ``zeta' = gamma_zeta * (39)`` (as in
      Ge & Wang, IEEE TNN 15 (2004), and most Nussbaum designs since Nussbaum, Systems & Control
      Letters 3 (1983)). It leaves the proof intact: (47) becomes
      ``V <= c0 + (1/gamma_zeta) int (g N + 1) zeta'``, still of the form of Lemma 3. 1 is the paper's.
    - ``leak_zeta`` (), >= 0: sigma-modification (Ioannou & Kokotovic 1983; Ioannou & Sun, *Robust
      Adaptive Control*, 1996, Sec. 8.5.2) of the argument, which (39) lets only grow:
      ``zeta' = ... - leak_zeta zeta``.
    - ``zeta_deadzone`` (), >= 0: channel i adds to zeta' only while ``|S_i| > zeta_deadzone``
      (beside the adaptation dead-zone, which freezes every law of the channel). The search for
      the direction is a transient's business; in steady operation the sampled loop leaves a
      residual S whose product with the bracket is positive on average, and this stops the slow
      drift of zeta it would cause.
    - ``zeta_limit`` (scalar, > 0, or ``None``: off, the structure; the value a leaf): projection of zeta onto
      ``|zeta| <= zeta_limit`` after each step: a bounded search. It caps the gain |N(zeta)| (N3's
      exp(zeta^2) otherwise outgrows any sample rate) at the price of the Nussbaum property beyond
      the limit: the search then only covers the gains the interval holds, so the limit must
      leave a lobe of each sign (for N3, > 1; :meth:`signs`, ``fuzzadapt check``).

    Built from the controller's ``nussbaum`` and its modifications
    (:meth:`~.modifications.Modifications.direction_search`), which hold these values for the
    configuration; it adds no entry to the state but moves zeta, and a run has diverged once
    |zeta| passes 25 or the point where N would overflow in float64, whichever is smaller.
    """

    function: str = static()
    zeta_gain: jnp.ndarray
    leak_zeta: jnp.ndarray
    zeta_deadzone: jnp.ndarray
    zeta_limit: jnp.ndarray | None = None

    def initial_state(self):
        """No entry of its own: the controller's zeta is its argument."""
        return {}

    def gain_of(self, state):
        """N(zeta)."""
        return nussbaum(self.function)(state["zeta"])

    def rate(self, active, b, S, zeta):
        """zeta' of (39)/(65) with the options: ``gamma_zeta * sum_i a_i b_i S_i - leak_zeta * zeta``
        where ``a_i`` is ``active_i`` and also requires ``|S_i| > zeta_deadzone``."""
        searching = active * (jnp.abs(S) > self.zeta_deadzone).astype(active.dtype)
        return self.zeta_gain * jnp.sum(searching * b * S) - self.leak_zeta * zeta

    def update(self, state, S, b, active, parameters):
        """zeta's rate (:meth:`rate`); the parameters are the law's."""
        return Update(rates={"zeta": self.rate(active, b, S, state["zeta"])})

    def limit(self, zeta):
        """Projection onto ``|zeta| <= zeta_limit`` (the identity when it is off)."""
        if self.zeta_limit is None:
            return zeta
        return jnp.clip(zeta, -self.zeta_limit, self.zeta_limit)

    def project(self, state):
        """zeta projected (:meth:`limit`)."""
        return state | {"zeta": self.limit(state["zeta"])}

    def health_bounds(self):
        return {"zeta": min(DIVERGENCE_ZETA, overflow_bound(self.function))}

    def signs(self, state):
        """N on the zeta intervals ``[-L, L]`` (all zeta may take) and ``[zeta(0), L]`` (where it
        goes while the robust terms dominate (39), (64): ``k0_i |S_i| + k1_i S_i^2 >= 0``, so zeta
        only rises), ``L`` the smaller of ``zeta_limit`` and the divergence bound."""
        cap = min(math.inf if self.zeta_limit is None else float(self.zeta_limit), float(self.health_bounds()["zeta"]))
        zeta0 = float(np.asarray(state["zeta"]))
        return GainSigns(function=self.function, intervals=(((-cap, cap), "allowed"),
                                                            ((min(zeta0, cap), cap),
                                                             "reached while the robust terms dominate")))

    def patterns(self, p):
        """2: one zeta and one N(zeta) for every channel, as the paper's (38)/(63), whose
        Assumption 3(a) asks D = I or D = -I (module docstring)."""
        return min(2, 2**p)

    def represents(self, d):
        """D = I or D = -I only."""
        return _single_gain(d)


def _checked(gain, ratio, growth, dwell, floor, reset):
    """The values the three switching searches share, checked (errors name the ``switch_*`` option)."""
    require(float(gain) > 0, f"`switch_gain` must be > 0, got {gain}")
    require(float(ratio) > 1, f"`switch_ratio` must be > 1, got {ratio}")
    require(float(growth) >= 1, f"`switch_growth` must be >= 1, got {growth}")
    require(float(dwell) >= 0, f"`switch_dwell` must be >= 0, got {dwell}")
    require(float(floor) > 0, f"`switch_floor` must be > 0, got {floor}")
    return tuple(jnp.asarray(float(v)) for v in (gain, ratio, growth, dwell, floor, bool(reset)))


def _signs_of(initial, p):
    """``switch_initial`` as p signs (a scalar broadcast), checked."""
    signs = np.asarray(initial, dtype=float)
    if signs.ndim == 0:
        signs = np.full(p, float(signs))
    require(signs.shape == (p,), f"`switch_initial` must be 1, -1 or a list of {p} of them, got {initial}")
    require(np.isin(signs, (1.0, -1.0)), f"`switch_initial` must be 1, -1 or a list of {p} of them, got {initial}")
    return signs


def _channel_restarts(keep, state, parameters):
    """``keep`` (p,), a factor per channel, as the restarts of the adaptive ``parameters``: each entry
    holds one part per channel, a (p,) vector (k0, k2) restarted entrywise or a tuple of p rule
    vectors (theta, W) restarted vector by vector (a restart is a prefix of its entry: :mod:`.update`)."""
    return {key: tuple(keep[i] for i in range(len(state[key]))) if isinstance(state[key], tuple) else keep
            for key in parameters}


@pytree_dataclass
class HysteresisRule:
    """The hysteresis rule of the switching searches, on a Lyapunov function V of the filtered
    errors (a scalar, or one per channel, elementwise): the candidate is dropped once
    ``V > beta_k V(t_k) + floor`` after the dwell ``tau_k`` since the k-th switch at t_k, with
    ``beta_k = ratio growth^k`` and ``tau_k = dwell growth^k`` (the sources:
    :class:`HysteresisSearch`). Its leaves ``gain``, ``ratio``, ``growth``, ``dwell``, ``floor``
    come first in every search's; a search adds its own leaves, the class attribute ``KIND`` (its
    ``direction_search`` name) and the entries ``switches``, ``since``, ``vref`` (V(t_k); -1 until
    the first sample sets V(0))."""

    gain: jnp.ndarray
    ratio: jnp.ndarray
    growth: jnp.ndarray
    dwell: jnp.ndarray
    floor: jnp.ndarray

    def level(self, switches):
        """``(beta_k, tau_k)`` after ``switches`` = k switches."""
        scale = self.growth ** switches
        return self.ratio * scale, self.dwell * scale

    def rule(self, V, state):
        """``{"flip": 1.0 or 0.0, "vref": V(t_k)}`` at a sample where the Lyapunov function is ``V``
        (V(0) at the first sample), flip = ``V > beta_k V(t_k) + floor`` and ``since >= tau_k``."""
        vref = jnp.where(state["vref"] < 0, V, state["vref"])
        beta, tau = self.level(state["switches"])
        flip = (V > beta * vref + self.floor) & (state["since"] >= tau)
        return {"flip": flip.astype(V.dtype), "vref": jnp.where(flip, V, vref)}

    def project(self, state):
        """None: the signs are +-1 and zeta is held."""
        return state

    def health_bounds(self):
        """None: its gain is bounded by construction (zeta is held)."""
        return {}

    def signs(self, state):
        return GainSigns(both=f"the {self.KIND} switching search (modifications.direction_search) replaces N(zeta): "
                              f"its gain is +-{float(np.max(np.asarray(self.gain))):g}, both signs by construction")


@pytree_dataclass
class HysteresisSearch(HysteresisRule):
    """The hysteresis-switching direction search (issue 17): it replaces N(zeta) of (38)/(63) by a
    switching over the two candidate directions D = I and D = -I (one d for every channel, as the
    paper's one N(zeta); a sign per channel: :class:`ChannelHysteresisSearch`,
    :class:`PatternHysteresisSearch`). The gain is ``d * gain`` with ``d`` in {+1, -1}, and d flips once the Lyapunov function of the filtered errors,
    ``V = sum_i S_i^2 / 2`` (the V of (42)/(47) without the parameter terms), exceeds
    ``beta_k V(t_k) + floor`` after a dwell ``tau_k`` since the k-th switch at t_k, with beta_k and
    tau_k growing geometrically with k.

    This is the hysteresis switching of Middleton, Goodwin, Hill & Mayne ("Design issues in
    adaptive control", IEEE TAC 33 (1988) 50-58) and Morse, Mayne & Goodwin ("Applications of
    hysteresis switching in parameter adaptive control", IEEE TAC 37 (1992) 1343-1354), with the
    growing thresholds of Fu & Barmish ("Adaptive stabilization of linear systems via switching
    control", IEEE TAC 31 (1986) 1097-1103) and the dwell of Hespanha, Liberzon & Morse
    ("Hysteresis-based switching algorithms for supervisory control of uncertain systems",
    Automatica 39 (2003) 263-272): a candidate under which V never exceeds ``K V(t_k) + floor`` is
    kept for good once beta_k > K, so the search ends after finitely many switches (the search
    that docs/robustness.md, after Mudgett & Morse 1985, listed as not implemented).

    Why: with N3 and ``zeta_limit`` the bounded search offers only the gains N3([0, zeta_limit])
    (in [-6.7, 1] for 1.5), a wrong lobe can trap zeta at the limit (the reversed 3 kg run of
    issue 17), and the paper's direction runs at |N| = 6.7, which multiplies every feedback gain
    (chattering at 1 kHz); the switching search gives both directions the same |gain| and can
    always leave a wrong direction. The price: the gain is bounded, so it is not a Nussbaum
    function, Lemma 3 does not apply, and the finite-switching argument needs a candidate under
    which V stays within a multiple of its value at the switch, which holds for the right
    direction with enough ``gain`` (measured, not proved, for the shipped plants:
    docs/robustness.md). zeta (39)/(65) is then not used by the law; it is held at zeta0.

    Every value a leaf, so a sweep re-uses the compiled loop (``modifications.switch_*``):

    - ``gain`` (), > 0: the magnitude of the gain ``d * gain`` that replaces N(zeta) in (38)/(63).
    - ``ratio`` (), > 1: beta_0; the candidate d is dropped once
      ``V(t) > beta_k V(t_k) + floor`` with ``V = sum_i S_i^2 / 2`` and t_k the time of the k-th switch.
    - ``growth`` (), >= 1: ``beta_k = beta_0 growth^k`` and ``tau_k = tau_0 growth^k`` (hysteresis that grows).
    - ``dwell`` (), >= 0: tau_0, the least time a candidate is kept.
    - ``floor`` (), > 0: the level of V below which no candidate is dropped (noise, the residual).
    - ``initial`` (), +1 or -1: d(0) (+1 gives the gain N3(0) = 1 of the paper's zeta0 = 0).
    - ``reset`` (), 0 or 1: with 1, a switch also restarts the adaptive parameters (theta_i, k0_i,
      W_i, k2_i) from their initial values 0, as a switching controller starts each candidate
      from its own initial state (Morse, Mayne & Goodwin 1992): what they integrated under the
      wrong direction (k0 of (41) only grows) is dropped. 0 keeps them.

    Its entries of the state: ``direction`` (d), ``switches`` (k, counted as a float), ``since``
    (the time since the last switch) and ``vref`` (V(t_k); -1 until the first sample sets V(0)).
    """

    KIND = "hysteresis"

    initial: jnp.ndarray
    reset: jnp.ndarray

    @classmethod
    def build(cls, gain=1.0, ratio=2.0, growth=2.0, dwell=0.002, floor=0.5, initial=1.0, reset=False):
        """Checked values (errors name the ``switch_*`` option); ``initial`` one sign."""
        require(np.ndim(initial) == 0 and float(initial) in (1.0, -1.0),
                f"`switch_initial` must be 1 or -1 for direction_search = \"hysteresis\" (one sign for every "
                f"channel), got {initial}")
        gain, ratio, growth, dwell, floor, reset = _checked(gain, ratio, growth, dwell, floor, reset)
        return cls(gain, ratio, growth, dwell, floor, jnp.asarray(float(initial)), reset)

    def initial_state(self):
        """d(0) = ``initial``, no switch yet, no time since it, V(t_0) not yet known (-1)."""
        return {"direction": self.initial, "switches": jnp.zeros(()), "since": jnp.zeros(()),
                "vref": -jnp.ones(())}

    def gain_of(self, state):
        """``d * gain``: what replaces N(zeta) in (38)/(63)."""
        return state["direction"] * self.gain

    def decide(self, state, S):
        """What the sample at filtered error ``S`` decides (:meth:`~HysteresisRule.rule` on
        ``V = sum_i S_i^2 / 2``)."""
        return self.rule(0.5 * jnp.sum(S**2), state)

    def update(self, state, S, b, active, parameters):
        """The sample's decision (:meth:`decide`) as an update: d flips and k grows by one where it
        switches (exact values), ``vref`` takes its new value, ``since`` runs at rate 1 and restarts
        from 0 at a switch, zeta is held; with ``reset``, a switch restarts the ``parameters`` too."""
        decision = self.decide(state, S)
        flip = decision["flip"]
        keep = 1.0 - flip * self.reset
        exact = {"zeta": state["zeta"], "vref": decision["vref"], "switches": state["switches"] + flip,
                 "direction": jnp.where(flip > 0, -state["direction"], state["direction"])}
        return Update(exact=exact, rates={"since": jnp.ones_like(state["since"])},
                      restarts={"since": 1.0 - flip} | {key: keep for key in parameters})

    def patterns(self, p):
        """2: one d for every channel (D = I or D = -I)."""
        return min(2, 2**p)

    def represents(self, d):
        """D = I or D = -I only."""
        return _single_gain(d)


@pytree_dataclass
class ChannelHysteresisSearch(HysteresisRule):
    """The hysteresis switching of :class:`HysteresisSearch` run per channel (issue 29): a sign d_i
    in {+1, -1} for each channel, the gain ``(d_1 gain, ..., d_p gain)`` in place of N(zeta) in
    (38)/(63) (``v_i = -d_i gain b_i``), and for each channel its own Lyapunov function
    ``V_i = S_i^2 / 2``, switch count k_i, dwell clock and ``V_i(t_k)``: d_i flips once
    ``V_i > beta_k V_i(t_k) + floor`` after ``tau_k``, with ``beta_k``, ``tau_k`` of channel i's own
    k. It can represent every one of the 2^p patterns of Lemma 1's D = diag(d_i).

    Its sources are those of :class:`HysteresisSearch` (Middleton et al. 1988; Morse, Mayne &
    Goodwin 1992; Fu & Barmish 1986; Hespanha, Liberzon & Morse 2003), whose rule it applies to
    each channel's V_i: a decentralised switching logic, with a supervisor per channel. Their
    finite-switching argument holds per channel only while the channels do not interact: with a
    coupled G (the robot's inertia), a wrong sign in channel j drives S_i too, and channel i may
    switch away from its right sign (then its growing hysteresis takes it back). Measured, not
    proved (docs/robustness.md).

    The leaves are :class:`HysteresisSearch`'s (``modifications.switch_*``; ``floor`` applies to
    each V_i), with ``initial`` (p,): d(0), from ``switch_initial`` (a scalar is every channel's);
    with ``reset``, a switch of channel i restarts channel i's adaptive parameters only (theta_i,
    k0_i, W_i, k2_i). Its entries of the state, each of shape (p,): ``direction``, ``switches``,
    ``since``, ``vref``.
    """

    KIND = "hysteresis-channels"

    initial: jnp.ndarray
    reset: jnp.ndarray

    @classmethod
    def build(cls, p, gain=1.0, ratio=2.0, growth=2.0, dwell=0.002, floor=0.5, initial=1.0, reset=False):
        """Checked values for p channels (errors name the ``switch_*`` option)."""
        gain, ratio, growth, dwell, floor, reset = _checked(gain, ratio, growth, dwell, floor, reset)
        return cls(gain, ratio, growth, dwell, floor, jnp.asarray(_signs_of(initial, p)), reset)

    def initial_state(self):
        """d(0) = ``initial``; for each channel no switch yet, no time since it, V_i(t_0) unknown (-1)."""
        zeros = jnp.zeros_like(self.initial)
        return {"direction": self.initial, "switches": zeros, "since": zeros, "vref": -jnp.ones_like(self.initial)}

    def gain_of(self, state):
        """``d_i * gain`` per channel (p,)."""
        return state["direction"] * self.gain

    def decide(self, state, S):
        """Each channel's decision (:meth:`~HysteresisRule.rule` on ``V_i = S_i^2 / 2``): flip and
        vref, each (p,)."""
        return self.rule(0.5 * S**2, state)

    def update(self, state, S, b, active, parameters):
        """As :meth:`HysteresisSearch.update`, channel by channel: d_i flips and k_i grows where
        channel i switches, its ``since`` restarts, and with ``reset`` its parameters."""
        decision = self.decide(state, S)
        flip = decision["flip"]
        exact = {"zeta": state["zeta"], "vref": decision["vref"], "switches": state["switches"] + flip,
                 "direction": jnp.where(flip > 0, -state["direction"], state["direction"])}
        restarts = {"since": 1.0 - flip} | _channel_restarts(1.0 - flip * self.reset, state, parameters)
        return Update(exact=exact, rates={"since": jnp.ones_like(state["since"])}, restarts=restarts)

    def patterns(self, p):
        """2^p: a sign per channel."""
        return 2**p

    def represents(self, d):
        """Every pattern of its p channels."""
        return np.size(d) == np.size(self.initial)


def candidate_patterns(initial):
    """The 2^p candidate sign patterns of :class:`PatternHysteresisSearch`, in the order it tries
    them: an array (2^p, p). Each pattern is followed by its opposite, the pairs in the reflected
    Gray code's order over the first p - 1 channels (pair m flips the channels of the set bits of
    ``m XOR (m >> 1)``, bit j channel j), from ``initial`` (p signs): for p = 2 from (1, 1),
    (1, 1), (-1, -1), (-1, 1), (1, -1). The first two candidates are :class:`HysteresisSearch`'s,
    d(0) and -d(0), so where D = I or D = -I the search is that one's until a third candidate.

    Why this order (measured, issue 29: 8 draws x the 4 patterns of p = 2, 30 s, the screening of
    docs/robustness.md): the plain Gray cycle over all p channels, (1, 1), (-1, 1), (-1, -1),
    (1, -1), puts D = -I third, so the paper's direction of the robot (d = (-1, -1) right, d(0) =
    (1, 1)) passed through a mixed candidate first: a median peak |v| of 1.37e3 against 585, and
    for the pattern needing three switches one run of 8 diverged (pairs: 8 of 8).
    """
    initial = np.asarray(initial, dtype=float)
    p = initial.size

    def flipped(m):
        code = m ^ (m >> 1)
        return initial * np.array([-1.0 if (code >> j) & 1 else 1.0 for j in range(p)])

    return np.stack([s for m in range(2 ** (p - 1)) for s in (flipped(m), -flipped(m))])


@pytree_dataclass
class PatternHysteresisSearch(HysteresisRule):
    """Hysteresis switching over the 2^p candidate directions D = diag(d), d in {+1, -1}^p (issue
    29): Morse's switching among a finite set of candidate controllers, in the hysteresis-based
    form of Hespanha, Liberzon & Morse 2003, with the rule and growing thresholds of
    :class:`HysteresisSearch` (Middleton et al. 1988; Morse, Mayne & Goodwin 1992; Fu & Barmish
    1986). One Lyapunov function ``V = sum_i S_i^2 / 2`` as
    :class:`HysteresisSearch`'s, one switch count k, and at each switch the next candidate of a
    fixed cycle (:func:`candidate_patterns`, from ``switch_initial``). The gain is
    ``(d_1 gain, ..., d_p gain)`` of the current candidate d. A candidate under which V never
    exceeds ``K V(t_k) + floor`` is kept for good once beta_k > K, as for the two candidates of
    :class:`HysteresisSearch`; the cycle holds every pattern, so the right one is among those
    tried, after at most 2^p - 1 switches on the first pass.

    The leaves are :class:`HysteresisSearch`'s but ``initial``, with ``candidates`` (2^p, p): the
    cycle. With ``reset``, a switch restarts the adaptive parameters of the channels whose sign
    it changes (all of them from d to -d, as :class:`HysteresisSearch`'s switch). Its entries of
    the state: ``switches``, ``since``, ``vref`` (scalars); the current candidate is
    ``candidates[switches mod 2^p]`` (:meth:`direction`).
    """

    KIND = "hysteresis-patterns"

    candidates: jnp.ndarray
    reset: jnp.ndarray

    @classmethod
    def build(cls, p, gain=1.0, ratio=2.0, growth=2.0, dwell=0.002, floor=0.5, initial=1.0, reset=False):
        """Checked values for p channels (errors name the ``switch_*`` option)."""
        gain, ratio, growth, dwell, floor, reset = _checked(gain, ratio, growth, dwell, floor, reset)
        candidates = jnp.asarray(candidate_patterns(_signs_of(initial, p)))
        return cls(gain, ratio, growth, dwell, floor, candidates, reset)

    def initial_state(self):
        """No switch yet (the first candidate, ``switch_initial``), no time since it, V(t_0) unknown (-1)."""
        return {"switches": jnp.zeros(()), "since": jnp.zeros(()), "vref": -jnp.ones(())}

    def direction(self, state):
        """The current candidate d (p,): ``candidates[switches mod 2^p]``."""
        count = self.candidates.shape[0]
        return self.candidates[jnp.mod(state["switches"], count).astype(jnp.int32)]

    def gain_of(self, state):
        """``d_i * gain`` per channel (p,) of the current candidate."""
        return self.direction(state) * self.gain

    def decide(self, state, S):
        """What the sample at filtered error ``S`` decides (:meth:`~HysteresisRule.rule` on
        ``V = sum_i S_i^2 / 2``)."""
        return self.rule(0.5 * jnp.sum(S**2), state)

    def update(self, state, S, b, active, parameters):
        """The decision as an update: k grows by one at a switch (the next candidate), ``vref``
        takes its new value, ``since`` restarts, zeta is held; with ``reset``, the parameters of the
        channels whose sign changes restart."""
        decision = self.decide(state, S)
        flip = decision["flip"]
        switches = state["switches"] + flip
        changed = (self.direction({"switches": switches}) != self.direction(state)).astype(flip.dtype)
        exact = {"zeta": state["zeta"], "vref": decision["vref"], "switches": switches}
        restarts = {"since": 1.0 - flip} | _channel_restarts(1.0 - changed * self.reset, state, parameters)
        return Update(exact=exact, rates={"since": jnp.ones_like(state["since"])}, restarts=restarts)

    def patterns(self, p):
        """2^p: every pattern is a candidate."""
        return 2**p

    def represents(self, d):
        """Every pattern of its p channels."""
        return np.size(d) == self.candidates.shape[1]
