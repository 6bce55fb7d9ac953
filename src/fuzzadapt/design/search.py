"""The conditions, the cost and the budgeted CMA-ES of ``fuzzadapt design``, on the campaign engine.

A candidate is a set of controller values judged on the training conditions as one campaign
(:func:`fuzzadapt.tune.evaluate.judge_candidates`); CMA-ES is :func:`fuzzadapt.tune.cma.run_cmaes`
with the trials held in memory, stopped at the last generation the budget has room for (each
generation's time measured, the next one started only if it fits).
"""

import dataclasses
import math
import time

import numpy as np

from ..errors import ConfigError

__all__ = ["draw_conditions", "Budgeted", "TUNED", "tuned_params", "values_of", "cost_of", "run_search",
           "check_budget", "FLOOR_S_PER_SAMPLE", "POPULATION", "summarise_rows"]

#: the controller keys a design tunes (those the file does not fix): the robot's tuned set (docs/tune.md)
TUNED = ("controller.gamma1", "controller.k1", "controller.lambda", "controller.robust_width", "controller.gamma0")
RANGE_DOWN, RANGE_UP = 8.0, 4.0  # each tuned value searched in [v / 8, 4 v] (log) around the preset's v
POPULATION = 8
#: a floor on the cost of one sample of one run on the campaign engine (measured 2.6-3.2 us on 2
#: cores, docs/tune.md): a budget below population x runs x samples x this cannot hold a generation
FLOOR_S_PER_SAMPLE = 1.0e-6


def draw_conditions(directions, boxes, samples, seed):
    """Each direction (a sign, or a list of signs: a pattern of D) x ``samples`` Latin-hypercube
    draws of the ``boxes`` (``{path: (low, high)}``), seeded: a tuple of value tuples, the
    direction first."""
    from scipy.stats import qmc

    paths = sorted(boxes)
    U = qmc.LatinHypercube(d=len(paths), seed=seed).random(samples) if paths else np.zeros((samples, 0))
    out = []
    for d in directions:
        for u in U:
            draw = tuple((path, float(boxes[path][0] + x * (boxes[path][1] - boxes[path][0])))
                         for path, x in zip(paths, u))
            out.append((("plant.direction", [int(x) for x in d] if isinstance(d, (list, tuple)) else int(d)),)
                       + draw)
    return tuple(out)


@dataclasses.dataclass(frozen=True)
class _Param:
    """A tuned key: the factor on the start's value (a list: every channel by the same factor, so
    the preset's ratios between channels stay) searched in ``[low, high]`` in log scale."""

    path: str
    low: float
    high: float
    start: object = 1.0  # the start's value (a number or a list)
    log: bool = True

    def value(self, factor):
        """The key's value at ``factor``."""
        if isinstance(self.start, list):
            return [float(factor) * float(v) for v in self.start]
        return float(factor) * float(self.start)

    def to_unit(self, value):
        return (math.log(value) - math.log(self.low)) / (math.log(self.high) - math.log(self.low))

    def from_unit(self, u):
        u = min(max(float(u), 0.0), 1.0)
        return math.exp(math.log(self.low) + u * (math.log(self.high) - math.log(self.low)))


@dataclasses.dataclass(frozen=True)
class _SearchSpec:
    """What :func:`~fuzzadapt.tune.cma.run_cmaes` reads of a spec."""

    params: tuple
    sigma: float
    seed: int
    population: int


def tuned_params(start, explicit):
    """The :class:`_Param` of each key of :data:`TUNED` the file does not fix: a factor in [1/8, 4]
    on the start's value."""
    from ..config.paths import get_path

    out = []
    for path in TUNED:
        key = path.split(".", 1)[1]
        if key in explicit:
            continue
        value = get_path(start, path)
        out.append(_Param(path, 1.0 / RANGE_DOWN, RANGE_UP, list(value) if isinstance(value, list) else float(value)))
    return tuple(out)


def values_of(params, factors):
    """``((path, value), ...)`` of the factors ``{path: factor}``."""
    return tuple((p.path, p.value(factors[p.path])) for p in params)


def summarise_rows(rows):
    """Bounded count and share, late max |e| (median and worst over the bounded runs), the worst
    max |v| and the share of the late window the actuator sat at its limit (``sat_time``: median
    and worst; None where the plant has no ``u_max``) of a configuration's held-out rows."""
    bounded = [r for r in rows if r["success"]]

    def finite(name):
        return [float(r[name]) for r in bounded if name in r and math.isfinite(float(r[name]))]

    e, v, sat = finite("max_e"), finite("max_v"), finite("sat_time")
    first = next((r for r in rows if not r["success"]), None)
    return {"runs": len(rows), "bounded": len(bounded), "share": len(bounded) / len(rows) if rows else 0.0,
            "median_max_e": float(np.median(e)) if e else None, "worst_max_e": max(e) if e else None,
            "worst_max_v": max(v) if v else None,
            "median_sat": float(np.median(sat)) if sat else None, "worst_sat": max(sat) if sat else None,
            "first_failure": None if first is None else f"{first['message']}",
            "fuzzy_outside": float(np.mean([r["fuzzy_outside"] for r in bounded])) if bounded else None}


def cost_of(rows):
    """The design's cost text, each term divided by the start's mean over its bounded training
    runs (so that the plant's units drop out): ``ise/ise0 + 0.1 energy/energy0 + 0.1 tv/tv0``;
    and the bound on max |v| (4 times the start's worst), or ``(cost, None)`` with no bounded run."""
    bounded = [r for r in rows if r["success"]]
    if not bounded:
        return "ise", None
    terms = []
    for name, weight in (("ise", 1.0), ("energy", 0.1), ("tv", 0.1)):
        scale = float(np.mean([float(r[name]) for r in bounded]))
        if math.isfinite(scale) and scale > 0:
            terms.append(f"{weight!r} * {name} / {scale!r}")
    v = [float(r["max_v"]) for r in bounded if math.isfinite(float(r["max_v"]))]
    return " + ".join(terms) or "ise", (4.0 * max(v) if v and max(v) > 0 else None)


class _Memory:
    """The trials of one search in memory (what :func:`run_cmaes` needs of a store)."""

    def __init__(self):
        self.trials = []

    def records(self):
        return list(self.trials)

    def add(self, values, verdict, attrs):
        self.trials.append(_Trial(dict(values), None if not verdict.ok else float(verdict.value),
                                  dict(attrs) | {"penalty": float(verdict.score), "reason": verdict.reason}))


@dataclasses.dataclass
class _Trial:
    params: dict
    value: float | None
    user_attrs: dict


class _OutOfTime(Exception):
    pass


@dataclasses.dataclass(frozen=True)
class Budgeted:
    """What a search found: the trials (their ``params`` the factors), the best values (None if
    every trial failed), the generations run and the seconds each took."""

    trials: list
    best: dict | None
    best_value: float | None
    generations: tuple  # seconds per generation
    stopped: str
    screens: tuple = ()  # per generation with a screen: (bounded, runs, the first failure or "")


def run_search(engine, conditions, objective, params, deadline, *, seed=0, clock=time.perf_counter,
               max_generations=None, screen=None, progress=None):
    """CMA-ES from the start (every factor 1) until the next generation would end after
    ``deadline`` (a ``clock()`` time) or ``max_generations`` ran. Returns :class:`Budgeted`, its
    ``best`` the values (``{path: value}``) of the best candidate.

    ``screen`` (conditions of long runs, e.g. one draw per sign pattern over the validation's
    horizon): each generation's best candidate is also run there, and where one of those runs
    diverges its verdict becomes a failure before CMA-ES and the choice of the best see it (issue
    34: a relative-degree-4 loop that diverges only after 85 s passes every 20 s training run).
    ``progress(generation, best_value, seconds)`` is called after each generation (its number from
    1, the best cost so far or None, the generation's wall time)."""
    from ..tune.cma import run_cmaes
    from ..tune.evaluate import judge_candidates
    from ..tune.objective import Objective

    spec = _SearchSpec(params=params, sigma=0.2, seed=seed, population=POPULATION)
    u0 = np.array([p.to_unit(1.0) for p in params])
    store = _Memory()
    times, screens = [], []
    bounded_only = Objective("ise", "mean", True, (), objective.p)

    def screened(keyed, verdicts):
        ok = [(k, v) for k, v in verdicts.items() if v.ok]
        if screen is None or not ok:
            return verdicts
        key = min(ok, key=lambda kv: kv[1].value)[0]
        _, verdict, rows = next(judge_candidates(engine, screen, bounded_only, {key: keyed[key]}))
        failed = [r for r in rows if not r["success"]]
        screens.append((len(rows) - len(failed), len(rows), failed[0]["message"] if failed else ""))
        if not failed:
            return verdicts
        old = verdicts[key]
        verdicts[key] = dataclasses.replace(
            old, value=math.nan, ok=False, penalty=1e9 * (1.0 + len(failed) / len(rows)), cause="diverged late",
            reason=f"{len(failed)} of {len(rows)} long runs ({screen.horizon:g} s) diverged (first: {failed[0]['message']})")
        return verdicts

    def judge(candidates):
        if times:
            expected = max(times[-2:])
            if clock() + expected > deadline:
                raise _OutOfTime("the budget has no room for another generation")
            if max_generations is not None and len(times) >= max_generations:
                raise _OutOfTime(f"{max_generations} generations")
        began = clock()
        keyed = {k: values_of(params, v) for k, v in candidates.items()}
        verdicts = {key: verdict for key, verdict, _ in judge_candidates(engine, conditions, objective, keyed)}
        yield from screened(keyed, verdicts).items()
        times.append(clock() - began)
        if progress is not None:
            ok = [t.value for t in store.trials if t.value is not None]
            progress(len(times), min(ok) if ok else None, times[-1])

    stopped = "the trial limit"
    try:
        run_cmaes(spec, u0, 10**6, judge, store)
    except _OutOfTime as exc:
        stopped = str(exc)
    ok = [t for t in store.trials if t.value is not None]
    best = min(ok, key=lambda t: t.value) if ok else None
    return Budgeted(trials=store.trials, best=None if best is None else dict(values_of(params, best.params)),
                    best_value=None if best is None else best.value, generations=tuple(times), stopped=stopped,
                    screens=tuple(screens))


def check_budget(budget_s, n_runs, horizon, dt):
    """A budget too short for one generation (population x runs x samples at the floor cost per
    sample) is a ConfigError naming ``--budget``."""
    need = POPULATION * n_runs * (horizon / dt) * FLOOR_S_PER_SAMPLE
    if budget_s < need:
        raise ConfigError(f"--budget: {budget_s:g} s is too short for one generation of the search ({POPULATION} "
                          f"candidates x {n_runs} training runs x {horizon / dt:.0f} samples need at least "
                          f"{need:.1f} s at {FLOOR_S_PER_SAMPLE * 1e6:g} us per sample)")
    return need
