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

    @classmethod
    def none(cls, p):
        """The paper's laws as written."""
        return cls.build(p)

    @classmethod
    def build(cls, p, deadzone=0.0, leak_k0=0.0, leak_k2=0.0, leak_zeta=0.0, zeta_gain=1.0, theta_bound=math.inf,
              k0_bound=math.inf, zeta_limit=math.inf, zeta_deadzone=0.0, limit_aware=False, limit=None,
              direction_search="nussbaum",
              switch_gain=1.0, switch_ratio=2.0, switch_growth=2.0, switch_dwell=0.002, switch_floor=0.5,
              switch_initial=1.0, switch_reset=False):
        """Checked values, scalars broadcast to the p channels. ``limit_aware = True`` needs the
        ``limit`` (the scenario's builder gives ``[conditions] u_max`` where the table gives none);
        a ``limit`` without ``limit_aware`` is refused (a limit the law would not use).
        ``direction_search = "hysteresis"`` (or ``"hysteresis-channels"``, ``"hysteresis-patterns"``)
        builds that switching search of the ``switch_*`` values; with the
        default ``"nussbaum"``, a ``switch_*`` value other than its default is refused (a setting
        the law would not use). A bound of inf is off (``None``)."""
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
                   **arrays)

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
        """Projection of a robust gain (k0 or k2) onto ``[0, k0_bound]`` (the identity when it is off)."""
        if self.k0_bound is None:
            return k
        return jnp.clip(k, 0.0, self.k0_bound)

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
