"""Robust modifications of the adaptive laws, all off by default (the paper's laws exactly).

- ``deadzone``: adaptation dead-zone (Peterson & Narendra 1982; Ioannou & Sun, *Robust Adaptive
  Control*, 1996, Sec. 8.5.4): every law of channel i (theta_i, k0_i, W_i, k2_i and channel i's
  share of zeta') is frozen while ``|S_i| <= deadzone_i``. With 0 nothing changes, since every law
  vanishes at ``S_i = 0``.
- ``zeta_deadzone``: a wider dead-zone for the Nussbaum argument alone: channel i adds to zeta'
  only while ``|S_i| > zeta_deadzone``. The search for the direction is a transient's business;
  in steady operation the sampled loop leaves a residual S whose product with the bracket is
  positive on average, and this stops the slow drift of zeta it would cause.
- ``leak_k0``, ``leak_k2``, ``leak_zeta``: sigma-modification (Ioannou & Kokotovic 1983; Ioannou &
  Sun Sec. 8.5.2) on the gains that the paper's laws (41), (67), (68) and (39) let only grow:
  ``k0' = ... - leak_k0 k0`` and so on.
- ``zeta_gain``: an adaptation gain gamma_zeta on the Nussbaum argument, ``zeta' = gamma_zeta *
  (39)`` (as in Ge & Wang, IEEE TNN 2004, and most Nussbaum designs since Nussbaum 1983). It
  leaves the proof intact: (47) becomes ``V <= c0 + (1/gamma_zeta) int (g N + 1) zeta'``, still of
  the form of Lemma 3. 1 is the paper's law.
- ``zeta_limit``: projection of the Nussbaum argument onto ``|zeta| <= zeta_limit``: a bounded
  search. It caps the gain |N(zeta)| (N3's exp(zeta^2) otherwise outgrows any sample rate) at the
  price of the Nussbaum property beyond the limit: the search then only covers the gains the
  interval holds, so the limit must leave a lobe of each sign (for N3, > 1). ``inf`` disables it.
- ``theta_bound``: parameter projection of each theta_i and W_i onto the ball of that radius
  (Ioannou & Sun Sec. 8.5.5, the smooth-free "radial" projection applied after each update by the
  simulator's Euler step); ``inf`` disables it.
- ``limit`` (issue 18): limit-aware adaptation. The law knows the actuator's limit ``limit_i``; it
  clips its command, ``v_i = clip(v_raw_i, -limit_i, limit_i)`` (the clipped v_j is what the fuzzy
  inputs z_i of the lower channels read, eq. 32), and freezes channel i's adaptive laws (theta_i,
  k0_i, W_i, k2_i) while ``|v_raw_i| > limit_i``. The Nussbaum argument zeta is not frozen: while
  the command sits at the limit with the wrong sign, only zeta's growth can turn it (freezing it
  too held the robot at v = [-16, 16] with zeta at 0.003 while it spun away: measured on
  robot-deadzone-tuned-1khz with limit = 16, docs/measurement.md); zeta_limit bounds it. This is
  conditional integration (Astrom & Rundqwist, "Integrator windup and how to avoid it", ACC 1989):
  an integrator, here an adaptive law, stops while the actuator cannot deliver what it asks, so
  that the parameters do not wind up on an error the saturation, not the plant, keeps open (the
  failure Karason & Annaswamy, "Adaptive control in the presence of input constraints", IEEE TAC
  39 (1994) 2325-2330, analyse for adaptive laws driven by an error the constrained input cannot
  close). Why not the auxiliary system of Chen, Ge & Ren (Automatica 47 (2011) 452-465): its
  compensator ``e' = -c e + g(x) Delta u`` feeds the saturation's excess ``Delta u`` through the
  input gain, so it needs the sign (and a bound) of G, which the Nussbaum laws (38), (63) search
  for and do not know; freezing needs nothing of G, and keeps the paper's laws exactly while the
  command is inside the limit. ``None`` disables it (the paper's laws).
- ``k0_bound`` (issue 17): projection of the robust gains k0_i of (41) (and k2_i of (67)/(68)) onto
  ``[0, k0_bound]`` after each Euler step (Ioannou & Sun Sec. 8.5.5, as ``theta_bound``). (41) lets
  k0 only grow, and in the sampled loop ``k0 |N| / width`` is a feedback gain per sample (the
  linearised multiplier of docs/robustness.md): a transient that drives |S| up (a wrong first
  direction) leaves k0 high, the robust term then chatters, the chattering keeps |S| above the
  adaptation dead-zone and k0 grows on (measured: k0 from 0 to 42 in 8 s on the robot at 1 kHz,
  issue 17). The bound keeps that gain below what the sample rate tolerates. ``inf`` disables it.
- ``search`` (issue 17): the direction search. ``None`` (default) is the paper's: the gain is the
  Nussbaum function N(zeta) of (38)/(63). A :class:`HysteresisSearch` replaces it by a
  hysteresis-switching search over the two candidate directions D = I and D = -I: the gain is
  ``d * switch_gain`` with ``d`` in {+1, -1}, and d flips once the Lyapunov function of the filtered
  errors, ``V = sum_i S_i^2 / 2`` (the V of (42)/(47) without the parameter terms), exceeds
  ``beta_k V(t_k) + floor`` after a dwell ``tau_k`` since the k-th switch at t_k, with beta_k and
  tau_k growing geometrically with k. This is the hysteresis switching of Middleton, Goodwin, Hill
  & Mayne ("Design issues in adaptive control", IEEE TAC 33 (1988) 50-58) and Morse, Mayne &
  Goodwin ("Applications of hysteresis switching in parameter adaptive control", IEEE TAC 37
  (1992) 1343-1354), with the growing thresholds of Fu & Barmish ("Adaptive stabilization of
  linear systems via switching control", IEEE TAC 31 (1986) 1097-1103) and the dwell of
  Hespanha, Liberzon & Morse ("Hysteresis-based switching algorithms for supervisory control of
  uncertain systems", Automatica 39 (2003) 263-272): a candidate under which V never exceeds
  ``K V(t_k) + floor`` is kept for good once beta_k > K, so the search ends after finitely many
  switches (the search that docs/robustness.md, after Mudgett & Morse 1985, listed as not
  implemented). Why: with N3 and ``zeta_limit`` the bounded search offers only the gains
  N3([0, zeta_limit]) (in [-6.7, 1] for 1.5), a wrong lobe can trap zeta at the limit (the
  reversed 3 kg run of issue 17), and the paper's direction runs at |N| = 6.7, which multiplies
  every feedback gain (chattering at 1 kHz); the switching search gives both directions the same
  |gain| and can always leave a wrong direction. The price: the gain is bounded, so it is not a
  Nussbaum function, Lemma 3 does not apply, and the finite-switching argument needs a candidate
  under which V stays within a multiple of its value at the switch, which holds for the right
  direction with enough ``switch_gain`` (measured, not proved, for the shipped plants:
  docs/robustness.md). zeta (39)/(65) is then not used by the law; it is held at zeta0.
"""

import jax.numpy as jnp
import numpy as np

from .._pytree import pytree_dataclass, static
from .._validate import as_vector, require
from ..errors import ConfigError
from ..fuzzy import RuleVector

__all__ = ["Modifications", "HysteresisSearch", "SEARCH_KINDS"]

SEARCH_KINDS = ("nussbaum", "hysteresis")


@pytree_dataclass
class HysteresisSearch:
    """The hysteresis-switching direction search (module docstring, ``search``); every value a leaf,
    so a sweep re-uses the compiled loop.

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

    The controller state gains ``direction`` (d), ``switches`` (k, counted as a float), ``since``
    (the time since the last switch) and ``vref`` (V(t_k); -1 until the first sample sets V(0)).
    :meth:`decide` is called by the law at each sample, :meth:`update` by the controller's
    ``advance`` instead of the Euler step on these entries (a switch is a jump, not a rate).
    """

    gain: jnp.ndarray
    ratio: jnp.ndarray
    growth: jnp.ndarray
    dwell: jnp.ndarray
    floor: jnp.ndarray
    initial: jnp.ndarray
    reset: jnp.ndarray

    KEYS = ("direction", "switches", "since", "vref")

    @classmethod
    def build(cls, gain=1.0, ratio=2.0, growth=2.0, dwell=0.002, floor=0.5, initial=1.0, reset=False):
        """Checked values."""
        require(float(gain) > 0, f"`switch_gain` must be > 0, got {gain}")
        require(float(ratio) > 1, f"`switch_ratio` must be > 1, got {ratio}")
        require(float(growth) >= 1, f"`switch_growth` must be >= 1, got {growth}")
        require(float(dwell) >= 0, f"`switch_dwell` must be >= 0, got {dwell}")
        require(float(floor) > 0, f"`switch_floor` must be > 0, got {floor}")
        require(float(initial) in (1.0, -1.0), f"`switch_initial` must be 1 or -1, got {initial}")
        return cls(*(jnp.asarray(float(v)) for v in (gain, ratio, growth, dwell, floor, initial, bool(reset))))

    def initial_state(self):
        """d(0) = ``initial``, no switch yet, no time since it, V(t_0) not yet known (-1)."""
        return {"direction": self.initial, "switches": jnp.zeros(()), "since": jnp.zeros(()),
                "vref": -jnp.ones(())}

    def gain_of(self, state):
        """``d * gain``: what replaces N(zeta) in (38)/(63)."""
        return state["direction"] * self.gain

    def level(self, switches):
        """``(beta_k, tau_k)`` after ``switches`` = k switches."""
        scale = self.growth ** switches
        return self.ratio * scale, self.dwell * scale

    def decide(self, state, S):
        """What the sample at filtered error ``S`` decides: ``{"flip": 1.0 or 0.0, "vref": V(t_k)}``
        (V(0) at the first sample), where flip = ``V > beta_k V(t_k) + floor`` and ``since >= tau_k``."""
        V = 0.5 * jnp.sum(S**2)
        vref = jnp.where(state["vref"] < 0, V, state["vref"])
        beta, tau = self.level(state["switches"])
        flip = (V > beta * vref + self.floor) & (state["since"] >= tau)
        return {"flip": flip.astype(V.dtype), "vref": jnp.where(flip, V, vref)}

    def update(self, state, decision, dt):
        """The search's entries of the state after a sample of length ``dt``: d flips, k grows by
        one and ``since`` restarts where ``decision["flip"]``; ``since`` grows by dt otherwise."""
        flip = decision["flip"] > 0
        return {
            "direction": jnp.where(flip, -state["direction"], state["direction"]),
            "switches": state["switches"] + decision["flip"],
            "since": jnp.where(flip, 0.0, state["since"] + dt),
            "vref": decision["vref"],
        }

@pytree_dataclass
class Modifications:
    """The robust modifications of the adaptive laws of one controller; every field at its default
    gives the paper's laws (38)-(41) (controller 1) or (63)-(68) (controller 2) exactly.

    Leaves (traced: a sweep re-uses the compiled loop):

    - ``deadzone`` (p,), >= 0: the adaptation dead-zone of channel i: every law of that channel
      (theta_i (40)/(64), k0_i (41), W_i (66), k2_i (67)/(68), and channel i's share of zeta' (39)
      /(65)) is frozen while ``|S_i| <= deadzone_i``. Peterson & Narendra, IEEE TAC 27 (1982);
      Ioannou & Sun, *Robust Adaptive Control* (1996), Sec. 8.5.4.
    - ``leak_k0`` (p,), ``leak_k2`` (p,), >= 0: sigma-modification of the gains (41) and (67)/(68),
      ``k0' = ... - leak_k0 k0``. Ioannou & Kokotovic (1983); Ioannou & Sun Sec. 8.5.2.
    - ``leak_zeta`` (), >= 0: sigma-modification of the Nussbaum argument (39)/(65).
    - ``zeta_gain`` (), > 0: gamma_zeta in ``zeta' = gamma_zeta * (39)``; 1 is the paper's law (Ge &
      Wang, IEEE TNN 15 (2004); Nussbaum, Systems & Control Letters 3 (1983)).
    - ``zeta_deadzone`` (), >= 0: channel i adds to zeta' only while ``|S_i| > zeta_deadzone``.

    - ``limit`` (p,), > 0, optional: limit-aware adaptation (module docstring): the command is
      clipped to ``+-limit`` and channel i's laws (not zeta's) freeze while ``|v_raw_i| > limit_i``.
      ``None``: off (on or off is the structure, the values a leaf).
    - ``search`` (:class:`HysteresisSearch`, optional): the hysteresis-switching direction search
      instead of N(zeta) (module docstring). ``None``: the paper's Nussbaum gain.

    Static (the structure):

    - ``theta_bound`` (float, > 0, inf = off): radial projection of each theta_i and W_i onto the
      ball of that radius after each Euler step (Ioannou & Sun Sec. 8.5.5).
    - ``k0_bound`` (float, > 0, inf = off): projection of k0_i (and k2_i) onto ``[0, k0_bound]``
      after each Euler step (module docstring; Ioannou & Sun Sec. 8.5.5).
    - ``zeta_limit`` (float, > 0, inf = off): projection of zeta onto ``|zeta| <= zeta_limit``: a
      bounded search, which must leave N(zeta) both signs on the interval (``fuzzadapt check``
      warns when it does not: :mod:`fuzzadapt.check.nussbaum_range`).

    Build it with :meth:`build` (scalars broadcast to the p channels, each value checked) or
    :meth:`none`; the module docstring gives the reasoning behind each.
    """

    deadzone: jnp.ndarray
    leak_k0: jnp.ndarray
    leak_k2: jnp.ndarray
    leak_zeta: jnp.ndarray
    zeta_gain: jnp.ndarray
    zeta_deadzone: jnp.ndarray
    theta_bound: float = static(default=float("inf"))
    k0_bound: float = static(default=float("inf"))
    zeta_limit: float = static(default=float("inf"))
    limit: jnp.ndarray | None = None
    search: HysteresisSearch | None = None

    @classmethod
    def none(cls, p):
        """The paper's laws as written."""
        return cls.build(p)

    @classmethod
    def build(cls, p, deadzone=0.0, leak_k0=0.0, leak_k2=0.0, leak_zeta=0.0, zeta_gain=1.0, theta_bound=np.inf,
              k0_bound=np.inf, zeta_limit=np.inf, zeta_deadzone=0.0, limit_aware=False, limit=None,
              direction_search="nussbaum",
              switch_gain=1.0, switch_ratio=2.0, switch_growth=2.0, switch_dwell=0.002, switch_floor=0.5,
              switch_initial=1.0, switch_reset=False):
        """Checked values, scalars broadcast to the p channels. ``limit_aware = True`` needs the
        ``limit`` (the scenario's builder gives ``[conditions] u_max`` where the table gives none);
        a ``limit`` without ``limit_aware`` is refused (a limit the law would not use).
        ``direction_search = "hysteresis"`` builds the :class:`HysteresisSearch` of the ``switch_*``
        values; with the default ``"nussbaum"``, a ``switch_*`` value other than its default is
        refused (a setting the law would not use)."""
        switches = dict(gain=switch_gain, ratio=switch_ratio, growth=switch_growth, dwell=switch_dwell,
                        floor=switch_floor, initial=switch_initial, reset=switch_reset)
        if direction_search not in SEARCH_KINDS:
            raise ConfigError(f"unknown `direction_search` `{direction_search}`; expected one of {list(SEARCH_KINDS)}")
        search = None
        if direction_search == "hysteresis":
            search = HysteresisSearch.build(**switches)
        else:
            defaults = dict(gain=1.0, ratio=2.0, growth=2.0, dwell=0.002, floor=0.5, initial=1.0, reset=False)
            given = [f"switch_{k}" for k, v in switches.items() if float(v) != defaults[k]]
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
                   theta_bound=float(theta_bound), k0_bound=float(k0_bound), zeta_limit=float(zeta_limit),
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
            terms.append('modifications.direction_search = "hysteresis" (the gain jumps between +-switch_gain: set '
                         'it to "nussbaum")')
        if self.limit is not None:
            terms.append("modifications.limit_aware = true (the command clipped and the adaptation frozen at the "
                         "limit: set it to false)")
        return tuple(terms)

    def limit_command(self, v):
        """``clip(v, -limit, limit)`` (``v`` itself without a limit)."""
        return v if self.limit is None else jnp.clip(v, -self.limit, self.limit)


    def zeta_rate(self, active, b, S, zeta):
        """The Nussbaum argument's rate: ``gamma_zeta * sum_i a_i b_i S_i - leak_zeta * zeta`` where
        ``a_i`` is ``active_i`` and also requires ``|S_i| > zeta_deadzone``."""
        searching = active * (jnp.abs(S) > self.zeta_deadzone).astype(active.dtype)
        return self.zeta_gain * jnp.sum(searching * b * S) - self.leak_zeta * zeta

    def bound_gain(self, k):
        """Projection of a robust gain (k0 or k2) onto ``[0, k0_bound]`` (the identity when the bound is inf)."""
        if self.k0_bound == float("inf"):
            return k
        return jnp.clip(k, 0.0, self.k0_bound)

    def limit_zeta(self, zeta):
        """Projection onto ``|zeta| <= zeta_limit`` (the identity when the limit is inf)."""
        if self.zeta_limit == float("inf"):
            return zeta
        return jnp.clip(zeta, -self.zeta_limit, self.zeta_limit)

    def active(self, S, v_raw=None):
        """1 where channel i adapts (``|S_i| > deadzone_i`` and, with a ``limit`` and ``v_raw``
        given, its unclipped command inside it: ``|v_raw_i| <= limit_i``), else 0. The laws of
        theta, k0, W, k2 pass ``v_raw``; zeta's (:meth:`zeta_rate`) does not."""
        on = (jnp.abs(S) > self.deadzone).astype(float)
        if self.limit is None or v_raw is None:
            return on
        return on * (jnp.abs(v_raw) <= self.limit).astype(on.dtype)

    def project(self, theta):
        """Radial projection onto ``||theta|| <= theta_bound`` (the identity when the bound is inf).
        ``theta`` a vector or a :class:`~fuzzadapt.fuzzy.RuleVector` (projected as the vector it holds)."""
        if self.theta_bound == float("inf"):
            return theta
        if isinstance(theta, RuleVector):
            factor = jnp.minimum(1.0, self.theta_bound / jnp.maximum(theta.norm(), 1e-300))
            return RuleVector(tuple(c * factor for c in theta.chunks))
        norm = jnp.linalg.norm(theta)
        return theta * jnp.minimum(1.0, self.theta_bound / jnp.maximum(norm, 1e-300))
