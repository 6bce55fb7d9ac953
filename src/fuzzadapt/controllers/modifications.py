"""The robust modifications of the adaptive laws of controllers 1 and 2, all off by default (the
paper's laws exactly): the options of :class:`Modifications`, each documented with its field.

The options of the direction search are here too, where a scenario sets them
(``modifications.zeta_*``, ``direction_search``, ``switch_*``); the searches themselves, and the
reasoning behind those options, are :mod:`.search`'s.
"""

import math

from .. import _jax  # noqa: F401  (float64)
import jax.numpy as jnp
import numpy as np

from .._pytree import pytree_dataclass
from .._validate import as_vector, optional_bound, require
from ..errors import ConfigError
from ..fuzzy import RuleVector
from .search import ChannelHysteresisSearch, HysteresisSearch, NussbaumSearch, PatternHysteresisSearch

__all__ = ["Modifications", "SEARCH_KINDS"]

#: ``direction_search``: the Nussbaum gain, or one of the switching searches of :mod:`.search`
SEARCH_KINDS = ("nussbaum", "hysteresis", "hysteresis-channels", "hysteresis-patterns")


@pytree_dataclass
class Modifications:
    """The robust modifications of the adaptive laws of one controller; every field at its default
    gives the paper's laws (38)-(41) (controller 1), (49)-(51) (Remark 4) or (63)-(68) (controller 2)
    exactly.

    Leaves (traced: a sweep re-uses the compiled loop):

    - ``deadzone`` (p,), >= 0: the adaptation dead-zone (Peterson & Narendra, IEEE TAC 27 (1982);
      Ioannou & Sun, *Robust Adaptive Control* (1996), Sec. 8.5.4): every law of channel i
      (theta_i (40)/(64), k0_i (41), W_i (66), k2_i (67)/(68), and channel i's share of zeta' (39)
      /(65)) is frozen while ``|S_i| <= deadzone_i``. With 0 nothing changes, since every law
      vanishes at ``S_i = 0``.
    - ``leak_k0`` (p,), ``leak_k2`` (p,), >= 0: sigma-modification (Ioannou & Kokotovic 1983;
      Ioannou & Sun Sec. 8.5.2) of the gains that the paper's laws (41), (67), (68) let only grow:
      ``k0' = ... - leak_k0 k0``.
    - ``leak_zeta`` (), ``zeta_gain`` (), ``zeta_deadzone`` (): the options of zeta's law (39)/(65),
      for the Nussbaum search (:class:`~.search.NussbaumSearch`, which documents them).
    - ``limit`` (p,), > 0, optional (issue 18): limit-aware adaptation. The law knows the
      actuator's limit ``limit_i``; it clips its command, ``v_i = clip(v_raw_i, -limit_i, limit_i)``
      (the clipped v_j is what the fuzzy inputs z_i of the lower channels read, eq. 32), and
      freezes channel i's adaptive laws (theta_i, k0_i, W_i, k2_i) while ``|v_raw_i| > limit_i``.
      The Nussbaum argument zeta is not frozen: while the command sits at the limit with the wrong
      sign, only zeta's growth can turn it (freezing it too held the robot at v = [-16, 16] with
      zeta at 0.003 while it spun away: measured on robot-deadzone-tuned-1khz with limit = 16,
      docs/measurement.md); zeta_limit bounds it. This is conditional integration (Astrom &
      Rundqwist, "Integrator windup and how to avoid it", ACC 1989): an integrator, here an
      adaptive law, stops while the actuator cannot deliver what it asks, so that the parameters
      do not wind up on an error the saturation, not the plant, keeps open (the failure Karason &
      Annaswamy, "Adaptive control in the presence of input constraints", IEEE TAC 39 (1994)
      2325-2330, analyse for adaptive laws driven by an error the constrained input cannot close).
      Why not the auxiliary system of Chen, Ge & Ren (Automatica 47 (2011) 452-465): its
      compensator ``e' = -c e + g(x) Delta u`` feeds the saturation's excess ``Delta u`` through the
      input gain, so it needs the sign (and a bound) of G, which the Nussbaum laws (38), (63)
      search for and do not know; freezing needs nothing of G, and keeps the paper's laws exactly
      while the command is inside the limit. ``None``: off (on or off is the structure, the
      values a leaf).
    - ``search`` (optional): a hysteresis-switching direction search instead of N(zeta): one sign
      for every channel (:class:`~.search.HysteresisSearch`, issue 17), or a sign per channel
      (issue 29: :class:`~.search.ChannelHysteresisSearch`, each channel switched on its own
      ``V_i``; :class:`~.search.PatternHysteresisSearch`, switching over the 2^p patterns).
      ``None``: the paper's Nussbaum gain (:meth:`direction_search`).

    A law gentle on the actuator (issue 30; each ``None`` where off, the default, so every scenario
    of before runs bit for bit as it did; on or off is the structure, the values leaves):

    - ``command_tau`` (p,), > 0, optional: a command filter the law knows (command-filtered
      backstepping: Farrell, Polycarpou, Sharma & Dong, "Command filtered backstepping", IEEE TAC 54
      (2009) 1391-1395). The law's command v_c (eq. 32, clipped to ``limit`` first where
      limit-aware adaptation is on) drives a first-order filter whose state ``vf`` (p,), held in
      the controller's state, is what the actuator receives: ``tau_i vf_i' = v_c_i - vf_i``. The
      law outputs ``v = vf`` at the sample and then advances ``vf`` by the lag's exact step with
      v_c held over the period (:class:`~.update.Update`'s ``lags``: ``vf + (1 - exp(-dt/tau))
      (v_c - vf)``, stable for every dt), so the filter is strictly proper: the command computed at
      sample k reaches the actuator from sample k+1 on, by the share ``1 - exp(-dt/tau)``. The
      fuzzy inputs z_i of the lower channels that read v_j (eq. 32) read the delivered ``vf_j``.
      ``vf(t0) = 0``: the actuator starts at rest, where the unfiltered law's first command is
      ``gain_i k1_i S_i(t0)`` (theta and k0 are zero at t0; for controller 2 ``(k1_i + k2_i)``,
      k2 zero too), which is not 0 where x(t0) differs from the reference (the robot scenarios
      start off it): the filter lets it in over a few tau instead of at once.
    - ``command_rate`` (p,), > 0, optional, only with ``command_tau``: the filter's rate clipped,
      ``vf_i' = clip((v_c_i - vf_i) / tau_i, -command_rate_i, command_rate_i)``, stepped as the
      lag with that rate held, so ``|v_k - v_(k-1)| <= command_rate_i tau_i (1 - exp(-dt/tau_i))
      < command_rate_i dt``: a ``[conditions] rate_max`` at or above it is respected by the law
      itself and never clips. While the clip is active for channel i its adaptive laws (theta_i,
      k0_i, W_i, k2_i) are frozen (conditional integration, as ``limit`` does: Astrom & Rundqwist
      1989), the direction search (zeta, or the switching search) not.
    - ``k0_layer`` (p,), > 0, optional: an adaptive robust gain that decreases inside a layer
      (Plestan, Shtessel, Bregeault & Poznyak, "New methodologies for adaptive sliding mode
      control", Int. J. Control 83 (2010) 1907-1919): ``k0_i' = gamma0_i |S_i| sign(|S_i| -
      k0_layer_i)`` in place of (41)/(51)/(67), and for controller 2 ``k2_i' = gamma2_i S_i^2
      sign(|S_i| - k0_layer_i)`` in place of (68): the gain grows while |S_i| is outside the layer
      and shrinks inside it, instead of only growing; with it on, k0 (and k2) are projected onto
      ``[0, k0_bound]`` (``[0, inf)`` without a bound) after every step. The dead-zone still
      freezes the laws, so each layer must exceed its ``deadzone`` (else k0 could never decrease).

    The bounds (each ``None`` where off, the default; on or off is the structure, the value a leaf,
    so an exported law reads it from its parameters, issue 31):

    - ``theta_bound`` (scalar, > 0): parameter projection of each theta_i and W_i onto the ball of
      that radius (Ioannou & Sun Sec. 8.5.5, the "radial" projection) after each step.
    - ``k0_bound`` (scalar, > 0; issue 17): projection of the robust gains k0_i of (41)
      (and k2_i of (67)/(68)) onto ``[0, k0_bound]`` after each step (Ioannou & Sun Sec. 8.5.5, as
      ``theta_bound``). (41) lets k0 only grow, and in the sampled loop ``k0 |N| / width`` is a
      feedback gain per sample (the linearised multiplier of docs/robustness.md): a transient that
      drives |S| up (a wrong first direction) leaves k0 high, the robust term then chatters, the
      chattering keeps |S| above the adaptation dead-zone and k0 grows on (measured: k0 from 0 to
      42 in 8 s on the robot at 1 kHz, issue 17). The bound keeps that gain below what the sample
      rate tolerates.
    - ``zeta_limit`` (scalar, > 0): the projection of zeta, for the Nussbaum search
      (:class:`~.search.NussbaumSearch`; ``fuzzadapt check`` warns where it leaves N(zeta) one
      sign: :mod:`fuzzadapt.check.nussbaum_range`).

    Build it with :meth:`build` (scalars broadcast to the p channels, each value checked) or
    :meth:`none`.
    """

    deadzone: jnp.ndarray
    leak_k0: jnp.ndarray
    leak_k2: jnp.ndarray
    leak_zeta: jnp.ndarray
    zeta_gain: jnp.ndarray
    zeta_deadzone: jnp.ndarray
    theta_bound: jnp.ndarray | None = None
    k0_bound: jnp.ndarray | None = None
    zeta_limit: jnp.ndarray | None = None
    limit: jnp.ndarray | None = None
    search: HysteresisSearch | ChannelHysteresisSearch | PatternHysteresisSearch | None = None
    command_tau: jnp.ndarray | None = None
    command_rate: jnp.ndarray | None = None
    k0_layer: jnp.ndarray | None = None

    @classmethod
    def none(cls, p):
        """The paper's laws as written."""
        return cls.build(p)

    @classmethod
    def build(cls, p, deadzone=0.0, leak_k0=0.0, leak_k2=0.0, leak_zeta=0.0, zeta_gain=1.0, theta_bound=math.inf,
              k0_bound=math.inf, zeta_limit=math.inf, zeta_deadzone=0.0, limit_aware=False, limit=None,
              direction_search="nussbaum",
              switch_gain=1.0, switch_ratio=2.0, switch_growth=2.0, switch_dwell=0.002, switch_floor=0.5,
              switch_initial=1.0, switch_reset=False, command_tau=None, command_rate=None, k0_layer=None):
        """Checked values, scalars broadcast to the p channels. ``limit_aware = True`` needs the
        ``limit`` (the scenario's builder gives ``[conditions] u_max`` where the table gives none);
        a ``limit`` without ``limit_aware`` is refused (a limit the law would not use).
        ``direction_search = "hysteresis"`` (or ``"hysteresis-channels"``, ``"hysteresis-patterns"``)
        builds that switching search of the ``switch_*`` values; with the
        default ``"nussbaum"``, a ``switch_*`` value other than its default is refused (a setting
        the law would not use). A bound of inf is off (``None``). ``command_tau``, ``command_rate``
        and ``k0_layer`` are off with ``None``; a ``command_rate`` without ``command_tau`` is refused
        (no filter to clip), and so is a ``k0_layer`` not above the ``deadzone`` (k0 never decreases)."""
        switches = dict(gain=switch_gain, ratio=switch_ratio, growth=switch_growth, dwell=switch_dwell,
                        floor=switch_floor, initial=switch_initial, reset=switch_reset)
        if direction_search not in SEARCH_KINDS:
            raise ConfigError(f"unknown `direction_search` `{direction_search}`; expected one of {list(SEARCH_KINDS)}")
        search = None
        if direction_search == "hysteresis":
            search = HysteresisSearch.build(**switches)
        elif direction_search == "hysteresis-patterns":
            search = PatternHysteresisSearch.build(p, **switches)
        elif direction_search == "hysteresis-channels":
            search = ChannelHysteresisSearch.build(p, **switches)
        else:
            defaults = dict(gain=1.0, ratio=2.0, growth=2.0, dwell=0.002, floor=0.5, initial=1.0, reset=False)
            given = [f"switch_{k}" for k, v in switches.items() if np.any(np.asarray(v, dtype=float) != defaults[k])]
            if given:
                raise ConfigError(f"`modifications.{given[0]}` is given but the law does not use it: set "
                                  "`modifications.direction_search = \"hysteresis\"`")
        if limit_aware and limit is None:
            raise ConfigError("`modifications.limit_aware = true` needs the actuator's limit: give "
                              "`modifications.limit` or `[conditions] u_max`")
        if limit is not None and not limit_aware:
            raise ConfigError("`modifications.limit` is given but the law does not use it: set "
                              "`modifications.limit_aware = true`")
        if limit is not None:
            limit = as_vector("modifications.limit", limit, p)
            require(limit > 0, f"`modifications.limit` must be > 0, got {np.asarray(limit).tolist()}")
        values = dict(deadzone=deadzone, leak_k0=leak_k0, leak_k2=leak_k2)
        arrays = {}
        for name, value in values.items():
            arrays[name] = as_vector(name, value, p)
            require(arrays[name] >= 0, f"`{name}` must be >= 0, got {np.asarray(arrays[name]).tolist()}")
        if command_rate is not None and command_tau is None:
            raise ConfigError("`modifications.command_rate` is given but the law does not use it: it clips the "
                              "command filter's rate; set `modifications.command_tau` too")
        gentle = {}
        for name, value in dict(command_tau=command_tau, command_rate=command_rate, k0_layer=k0_layer).items():
            if value is None:
                gentle[name] = None
                continue
            gentle[name] = as_vector(f"modifications.{name}", value, p)
            require(gentle[name] > 0, f"`modifications.{name}` must be > 0, got {np.asarray(gentle[name]).tolist()}")
        if k0_layer is not None:
            require(gentle["k0_layer"] > arrays["deadzone"],
                    f"`modifications.k0_layer` {np.asarray(gentle['k0_layer']).tolist()} must exceed the adaptation "
                    f"`deadzone` {np.asarray(arrays['deadzone']).tolist()}: inside the dead-zone the law is frozen, "
                    "so k0 would never decrease")
        require(float(leak_zeta) >= 0, f"`leak_zeta` must be >= 0, got {leak_zeta}")
        require(float(zeta_gain) > 0, f"`zeta_gain` must be > 0, got {zeta_gain}")
        require(float(theta_bound) > 0, f"`theta_bound` must be > 0, got {theta_bound}")
        require(float(k0_bound) > 0, f"`k0_bound` must be > 0, got {k0_bound}")
        require(float(zeta_limit) > 0, f"`zeta_limit` must be > 0, got {zeta_limit}")
        require(float(zeta_deadzone) >= 0, f"`zeta_deadzone` must be >= 0, got {zeta_deadzone}")
        return cls(leak_zeta=jnp.asarray(float(leak_zeta)), zeta_gain=jnp.asarray(float(zeta_gain)),
                   zeta_deadzone=jnp.asarray(float(zeta_deadzone)),
                   theta_bound=optional_bound(theta_bound), k0_bound=optional_bound(k0_bound),
                   zeta_limit=optional_bound(zeta_limit),
                   limit=limit, search=search,
                   **arrays, **gentle)

    def nonsmooth_terms(self):
        """The dead-zones that are on (``deadzone``, ``zeta_deadzone`` > 0), as texts for
        :meth:`~fuzzadapt.protocols.Controller.nonsmooth_terms`: the laws switch on and off where
        ``|S_i|`` crosses them, so a cost's local derivative says nothing of its trend there."""
        terms = []
        for name in ("deadzone", "zeta_deadzone"):
            value = np.asarray(getattr(self, name))
            if np.any(value > 0):
                terms.append(f"modifications.{name} = {value.tolist()} (adaptation switched on and off at a "
                             f"threshold: set it to 0)")
        if self.search is not None:
            terms.append(f'modifications.direction_search = "{self.search.KIND}" (the gain jumps between '
                         '+-switch_gain: set it to "nussbaum")')
        if self.limit is not None:
            terms.append("modifications.limit_aware = true (the command clipped and the adaptation frozen at the "
                         "limit: set it to false)")
        if self.command_rate is not None:
            terms.append("modifications.command_rate (the command filter's rate clipped and the adaptation frozen "
                         "while it is: leave it out)")
        if self.k0_layer is not None:
            terms.append("modifications.k0_layer (k0' switches sign where |S| crosses the layer: leave it out)")
        return tuple(terms)

    def direction_search(self, function):
        """The direction search these options choose (:class:`~.search.DirectionSearch`) for a law
        whose Nussbaum function is ``function``: ``search`` where one is set, else the paper's
        Nussbaum gain with the zeta options (:class:`~.search.NussbaumSearch`)."""
        if self.search is not None:
            return self.search
        return NussbaumSearch(function=function, zeta_gain=self.zeta_gain, leak_zeta=self.leak_zeta,
                              zeta_deadzone=self.zeta_deadzone, zeta_limit=self.zeta_limit)

    def bound_gain(self, k):
        """Projection of a robust gain (k0 or k2) onto ``[0, k0_bound]`` (the identity when it is off;
        onto ``[0, inf)`` with ``k0_layer`` and no bound: a gain that decreases stays >= 0)."""
        if self.k0_bound is None:
            return k if self.k0_layer is None else jnp.maximum(k, 0.0)
        return jnp.clip(k, 0.0, self.k0_bound)

    def layered(self, S, drive):
        """The drive of a robust gain's law (``|S|`` of (41), ``S^2`` of (68)), times
        ``sign(|S_i| - k0_layer_i)`` with ``k0_layer`` (Plestan et al. 2010), else unchanged."""
        if self.k0_layer is None:
            return drive
        return drive * jnp.sign(jnp.abs(S) - self.k0_layer)

    def filter_rate(self, command, vf):
        """The command filter's rate ``(command - vf) / command_tau`` (``command_tau`` on), clipped to
        ``+-command_rate`` where that is given, and 1 where channel i's rate is clipped (else 0;
        ``None`` without ``command_rate``)."""
        rate = (command - vf) / self.command_tau
        if self.command_rate is None:
            return rate, None
        clipped = (jnp.abs(rate) > self.command_rate).astype(rate.dtype)
        return jnp.clip(rate, -self.command_rate, self.command_rate), clipped

    def active(self, S, v_raw=None):
        """1 where channel i adapts (``|S_i| > deadzone_i`` and, with a ``limit`` and ``v_raw``
        given, its unclipped command inside it: ``|v_raw_i| <= limit_i``), else 0. The laws of
        theta, k0, W, k2 pass ``v_raw``; zeta's (:meth:`~.search.NussbaumSearch.rate`) does not."""
        on = (jnp.abs(S) > self.deadzone).astype(float)
        if self.limit is None or v_raw is None:
            return on
        return on * (jnp.abs(v_raw) <= self.limit).astype(on.dtype)

    def project(self, theta):
        """Radial projection onto ``||theta|| <= theta_bound`` (the identity when it is off).
        ``theta`` a vector or a :class:`~fuzzadapt.fuzzy.RuleVector` (projected as the vector it holds)."""
        if self.theta_bound is None:
            return theta
        if isinstance(theta, RuleVector):
            factor = jnp.minimum(1.0, self.theta_bound / jnp.maximum(theta.norm(), 1e-300))
            return RuleVector(tuple(c * factor for c in theta.chunks))
        norm = jnp.linalg.norm(theta)
        return theta * jnp.minimum(1.0, self.theta_bound / jnp.maximum(norm, 1e-300))
