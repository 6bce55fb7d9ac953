"""``fuzzadapt design``: check, ranges, preset, tuning, validation, each an existing layer.

:func:`design` is the Python API behind the command; it returns a :class:`Design` (what was chosen
and the evidence) and writes nothing (:mod:`.outputs` does).
"""

import dataclasses
import math
import time

import numpy as np

from ..errors import ConfigError
from .inputs import (DEFAULT_BUDGET_S, DEFAULT_DT, check_dt, design_directions, parse_budget, parse_directions,
                     preset_for, read_plant_file)
from ..config.presets import PRESET_RULES
from .plan import VALIDATION_MARGIN, Plan, refusal
from .search import (POPULATION, TUNED, check_budget, cost_of, draw_conditions, run_search, summarise_rows,
                     tuned_params)

__all__ = ["design", "Design", "DesignRejected", "NoCandidatePasses", "Settings", "structure_facts", "RULES_WARNING"]

#: rules in all past which design.md warns (every sample evaluates every rule): the size past which
#: a preset reduces the paper's structure (:data:`~fuzzadapt.config.presets.PRESET_RULES`)
RULES_WARNING = PRESET_RULES


class DesignRejected(ValueError):
    """The plant fails a check of the paper's assumptions (Lemma 1, ...): ``results`` holds the verdicts."""

    def __init__(self, message, results):
        super().__init__(message)
        self.results = results


class NoCandidatePasses(RuntimeError):
    """No candidate passed validation; ``design`` holds what was measured."""

    def __init__(self, message, design):
        super().__init__(message)
        self.design = design


@dataclasses.dataclass(frozen=True)
class Settings:
    """The design's settings: sample period, tuning budget (s), training and validation sizes (the
    runs in all, whatever the number of directions: :meth:`per_direction`)."""

    dt: float = DEFAULT_DT
    budget_s: float = DEFAULT_BUDGET_S
    train_runs: int = 16            # the training set, split evenly over the directions (8 each for D = +-I)
    train_horizon: float = 20.0
    validate_runs: int = 64         # the held-out runs, split as well (32 each for D = +-I, 8 each of 8 patterns)
    validate_horizon: float = 120.0
    late: float = 20.0              # late max |e|: over the last 20 s
    min_bounded: float = 0.95       # the share of held-out runs a candidate must keep bounded
    max_limit_share: float = 0.2    # the share of the late window a run may spend at the actuator's limit
    max_error_ratio: float = 2.0    # the tuned candidate's late max |e| median at most this times the preset's
    x0_spread: float = 0.5          # x0 drawn in x_d(0) +- 0.5 h (and the file's x0)
    range_seconds: float = 10.0     # the ranges run of the preset
    seed: int = 0
    max_generations: int | None = None
    search: bool = True             # False (--no-search): the preset validated as it is, no training runs

    def per_direction(self, runs, directions):
        """The draws per direction of ``runs`` runs over ``directions`` (at least one each)."""
        return max(1, int(runs) // len(directions))


@dataclasses.dataclass
class Design:
    """What a design found: the label, the preset and the scales, the check's verdicts, the ranges,
    the training set, the search, the validation rows per configuration and the chosen one."""

    label: str
    settings: Settings
    preset: str
    scales: dict
    check: list
    ranges: dict
    start: dict            # the start's tables (the preset resolved, the domains set)
    paper: dict            # the paper's laws on this plant (the `paper` preset)
    tuned_tables: dict | None
    tuned_values: dict | None
    params: tuple
    train: dict            # n_runs, horizon, boxes, cost, max_v bound, start's training summary
    search: object         # Budgeted
    validation: dict       # config name -> summary of its held-out rows
    chosen: str | None
    reason: str
    facts: dict
    compared: list = dataclasses.field(default_factory=list)  # (name, tables) of each --compare


def _with_sim(data, dt, t_final):
    sim = dict(data.get("simulation", {}))
    sim |= {"dt": dt, "t_final": t_final}
    if sim.get("record_dt") is None or sim["record_dt"] < dt:
        sim["record_dt"] = dt
    return data | {"simulation": sim}


def _resolved(pf, preset, dt, t_final, scales=None):
    """The plant's tables with the controller of ``preset`` resolved (the file's own keys kept)."""
    from ..config.presets import expand

    data = _with_sim(pf.tables, dt, t_final)
    data = data | {"controller": {"kind": "nussbaum", "preset": preset} | pf.explicit_controller}
    return expand(data, pf.label, scales=scales)


def _check(start, label, dt, t_final):
    """The check's verdicts on the start (Lemma 1, ...); the coverage is the ranges step's."""
    from ..check import check_loop, failures, format_text
    from ..config import build, parse_scenario

    loop, x0 = build(parse_scenario(start, label))
    results = check_loop(loop, x0, t_final, dt, run_seconds=0.0)
    if failures(results):
        raise DesignRejected(format_text(results, title=f"fuzzadapt design {label}: the plant fails the check"),
                             results)
    return results


def _ranges(start, label, directions, dt, seconds, halves, clock=time.perf_counter, compute="jax", measured=None):
    """Run the start (the preset) for ``seconds`` from the file's x0 in each direction and widen each
    fuzzy interval to hold what the runs that track visited after 1 s (10 % margin): bounded, with
    the error of each state after 1 s within its domain's half-width, twice ``halves`` (the plant's
    half-ranges, :func:`~fuzzadapt.config.presets.plant_scales`). Returns ``(tables,
    facts)``; the facts hold the measured ``per_sample_s`` (the first run again, compiled) and
    ``compile_s`` (its first run's wall less that) that :class:`~.plan.Plan` plans the budget with,
    on the engine the design runs on (``compute``: ``"jax"`` or ``"c"``, the C engine's
    :func:`~fuzzadapt.export.engine.simulate_c`, its build counted as the compilation).
    ``measured(per_sample_s, compile_s)`` is called as soon as the first direction's two runs give
    them, before the other directions run (where a budget too short is refused: issue 34)."""
    from ..config import build, parse_scenario
    from ..config.paths import set_path
    from ..config.scenario import schema_allows
    from ..controllers.approximator import parse_input
    from ..simulation import simulate

    if compute == "c":
        from ..export.engine import simulate_c as simulate

    xs, vs, runs, costs = [], [], [], None
    for d in directions:
        data = set_path(start, "plant.direction", d, create=schema_allows(start))
        loop, x0 = build(parse_scenario(data, label))
        began = clock()
        res = simulate(loop, x0, t_final=seconds, dt=dt, progress=False)
        if costs is None:  # the first run once more, compiled: the cost of a sample and of a compilation
            wall = clock() - began
            began = clock()
            again = simulate(loop, x0, t_final=seconds, dt=dt, progress=False)
            compiled = clock() - began
            reached = float(again.t[-1]) if len(again.t) else (float(res.t[-1]) if len(res.t) else 0.0)
            costs = {"per_sample_s": compiled / (max(reached, dt) / dt), "compile_s": max(wall - compiled, 0.0)}
            if measured is not None:
                measured(**costs)
        run = {"direction": d, "success": bool(res.success), "message": res.message}
        if res.success:
            t = np.asarray(res.t)
            late = t >= min(1.0, seconds / 2)
            # a run that tracks: its error after 1 s within each state's domain half-width (2 h); an
            # excursion (a first wrong lobe of the direction search, peak |e| 4 rad on a quadrotor)
            # would widen the domains to hold a transient the design does not want to approximate
            excursion = np.max(np.abs(np.asarray(res.x)[late] - np.asarray(res.xd)[late]), axis=0)
            run["excursion"] = [float(a) for a in excursion]
            run["tracks"] = bool(np.all(excursion <= 2.0 * np.asarray(halves)))
            if run["tracks"]:
                xs.append(np.asarray(res.x)[late])
                vs.append(np.asarray(res.v)[late])
        runs.append(run)
    facts = {"runs": runs, "seconds": seconds, "widened": []} | costs
    if not xs:
        return start, facts
    X, V = np.vstack(xs), np.vstack(vs)
    fuzzy = []
    for i, table in enumerate(start["controller"]["fuzzy"]):
        intervals = []
        for name, (lo, hi) in zip(table["inputs"], table["intervals"]):
            kind, j = parse_input(name)
            seen = X[:, j] if kind == "x" else V[:, j]
            a, b = float(seen.min()), float(seen.max())
            margin = 0.1 * (b - a)
            if kind == "v":
                half = max(abs(a), abs(b)) * 1.1
                new = [min(lo, -half), max(hi, half)]
            else:
                new = [min(lo, a - margin), max(hi, b + margin)]
            new = [float(f"{new[0]:.4g}"), float(f"{new[1]:.4g}")]
            if new != [lo, hi]:
                facts["widened"].append({"fuzzy": i, "input": name, "from": [lo, hi], "to": new,
                                         "seen": [a, b]})
            intervals.append(new)
        fuzzy.append(dict(table) | {"intervals": intervals})
    facts["seen_x"] = [[float(X[:, k].min()), float(X[:, k].max())] for k in range(X.shape[1])]
    facts["seen_v"] = [[float(V[:, k].min()), float(V[:, k].max())] for k in range(V.shape[1])]
    controller = dict(start["controller"]) | {"fuzzy": fuzzy}
    return start | {"controller": controller}, facts


def _less_accurate(tuned, preset, ratio):
    """Where the tuned candidate's late max |e| median exceeds ``ratio`` times the preset's, in any
    sign pattern of D or pooled: the text that says so (the search trades the error against the
    actuator's terms; a design must not give up the preset's accuracy beyond ``ratio``), else ""."""
    groups = [("all", tuned, preset)] + [(d, g, preset["by_direction"].get(d)) for d, g in tuned["by_direction"].items()]
    for name, a, b in groups:
        if b is None or a["median_max_e"] is None or b["median_max_e"] is None:
            continue
        if a["median_max_e"] > ratio * b["median_max_e"]:
            where = "pooled" if name == "all" else name
            return f"late max abs(e) median {a['median_max_e']:.3g} against {b['median_max_e']:.3g}, {where}"
    return ""


def structure_facts(tables, label):
    """The size of a configuration's controller: the rules of each fuzzy system, the adaptive
    state's entries and bytes (float64). ``tables`` a configuration of controller 1 (a design's)."""
    from .. import _jax  # noqa: F401  (float64)
    import jax

    from ..config import build, parse_scenario

    loop, _ = build(parse_scenario(tables, label))
    controller = loop.controller
    rules = [int(a.basis.size) for a in controller.approximators]
    entries = sum(int(np.size(leaf)) for leaf in jax.tree_util.tree_leaves(controller.initial_state()))
    return {"rules": rules, "state_entries": entries, "state_bytes": 8 * entries}


def _x0_boxes(start, scales, spread):
    """``{plant.x0[k]: (low, high)}``: around x_d(0) by ``spread`` half-ranges, holding the file's x0."""
    from .. import _jax  # noqa: F401  (float64)
    import jax.numpy as jnp

    from ..config import build, parse_scenario
    from ..reference import desired_at

    loop, x0 = build(parse_scenario(start, "start"))
    xd0 = np.asarray(desired_at(loop.reference, tuple(loop.plant.relative_degrees), jnp.asarray(0.0)))
    boxes = {}
    for k, (c, h) in enumerate(zip(xd0, scales.halves)):
        lo, hi = min(c - spread * h, x0[k]), max(c + spread * h, x0[k])
        boxes[f"plant.x0[{k}]"] = (float(lo), float(hi))
    return boxes


def _conditions(tables, label, values, horizon, dt, late):
    from ..campaign.runs import Settings as RunSettings
    from ..tune.evaluate import Conditions

    window = (max(horizon - late, 0.0), horizon)
    return Conditions(RunSettings(base=tables, label=label, horizon=horizon, dt=dt, window=window), values, horizon)


def _rows(engine, conds, objective, values=()):
    from ..tune.evaluate import judge_candidates

    for _, verdict, rows in judge_candidates(engine, conds, objective, {0: tuple(values)}):
        return verdict, rows
    raise ConfigError("no runs")  # pragma: no cover - judge_candidates yields once per candidate


def design(source, *, dt=DEFAULT_DT, budget="3m", settings=None, workers=2, batch=None, compare=(), directions=(),
           progress=None, compute="jax",
           clock=time.perf_counter):
    """Design controller 1 for the plant file ``source`` (see :mod:`fuzzadapt.design`).

    ``dt``: the sample period; ``budget``: the tuning budget (``"3m"``, ``"90s"``, seconds);
    ``settings``: a :class:`Settings` for the rest; ``workers``/``batch``: the campaign engine;
    ``compare``: shipped names or files of hand-tuned configurations to validate alongside;
    ``directions``: the ``--directions`` texts (:func:`~.inputs.parse_directions`), none for every
    sign pattern of D the controller represents (:func:`~.inputs.design_directions`; the file's own
    ``[plant] direction`` does not restrict it); ``compute``: ``"jax"`` or ``"c"`` (every run on the
    compiled C engine, ``--engine c``; the plan measured on it).
    Raises :class:`ConfigError` on bad input (before anything runs), :class:`DesignRejected` when
    the plant fails the check, :class:`NoCandidatePasses` when no candidate passes validation.
    ``progress(text)`` is told each phase as it starts or ends, with the time spent and an estimate
    of the time left (the command writes it to stderr).
    """
    from ..campaign.engines import check_compute, make_engine
    from ..config import scenario_data
    from ..config.presets import PRESETS, plant_scales
    from ..outputs.directions import direction_words
    from ..tune.objective import Objective

    from .outputs import load_text

    began, load = clock(), load_text()
    check_compute(compute)
    dt = check_dt(dt)
    budget_s = parse_budget(budget)
    s = dataclasses.replace(settings or Settings(), dt=dt, budget_s=budget_s)
    pf = read_plant_file(source)
    if pf.preset is not None and pf.preset not in PRESETS:
        raise ConfigError(f"{pf.label}: controller.preset: unknown preset `{pf.preset}` (one of {', '.join(PRESETS)})")
    compared = []
    for name in compare:
        data, clabel = scenario_data(name)
        compared.append((str(name), _with_sim(data, dt, s.validate_horizon), clabel))
    preset = pf.preset or preset_for(dt, pf.tables)
    scales = plant_scales(_with_sim(pf.tables, dt, s.validate_horizon), pf.label, dt=dt)
    start = _resolved(pf, preset, dt, s.validate_horizon, scales)
    given = parse_directions(directions, scales.p)
    directions, covered = ((given, "given by --directions") if given is not None
                           else design_directions(start, pf.label, scales.p))
    train_samples, validate_samples = (s.per_direction(s.train_runs, directions),
                                       s.per_direction(s.validate_runs, directions))
    n_train = len(directions) * train_samples if s.search else 0
    if s.search:
        check_budget(budget_s, n_train, s.train_horizon, dt)
    check = _check(start, pf.label, dt, s.validate_horizon)
    # the budget is the whole command's: planned from the first measured run, before anything else runs
    parallel = 1 if batch is not None and compute != "c" else max(int(workers or 1), 1)  # C batches: threads
    # the tuned candidate (with a search), the preset, the paper's laws, each --compare
    configs_n = (3 if s.search else 2) + len(compared)
    n_held_out = len(directions) * validate_samples

    def plan_for(per_sample_s, compile_s, ranges_left=0):
        plan = Plan(per_sample_s, compile_s, parallel, dt, len(directions), across_horizons=compute == "c")
        planned = {"start_s": plan.start_s(n_train, s.train_horizon) if s.search else 0.0,
                   "generation_s": (plan.generation_s(n_train, s.train_horizon, len(directions), s.validate_horizon)
                                    if s.search else 0.0),
                   "validation_s": plan.validation_s(configs_n, n_held_out, s.validate_horizon)}
        # spent so far, and the ranges runs of the patterns still to come (a compilation and a run each)
        planned["spent_s"] = clock() - began + ranges_left * (compile_s + s.range_seconds / dt * per_sample_s)
        return plan, planned

    def refuse(plan, planned):  # with the held-out draws that would fit, where fewer would
        room = budget_s - planned["spent_s"] - planned["start_s"] - planned["generation_s"]
        fit = plan.held_out_that_fit(room / VALIDATION_MARGIN, configs_n, s.validate_horizon)
        alone = (planned["spent_s"] + plan.validation_s(configs_n - 1, n_held_out, s.validate_horizon)
                 if s.search else None)  # the preset validated without the search
        why = refusal(budget_s, **planned, engine=compute, held_out=(fit, n_held_out), preset_alone=alone)
        if why is not None:
            raise ConfigError(why)

    def measured(per_sample_s, compile_s):  # a budget too short is refused within seconds (issue 34)
        refuse(*plan_for(per_sample_s, compile_s, len(directions) - 1))

    start, ranges = _ranges(start, pf.label, directions, dt, s.range_seconds, scales.halves, clock=clock,
                            compute=compute, measured=measured)
    paper = _resolved(pf, "paper", dt, s.validate_horizon, scales)
    if "estimator" in start and "estimator" not in paper:  # a rig: the paper's laws read the preset's estimate
        paper = paper | {"estimator": start["estimator"], "measurement": start["measurement"]}
    params = tuned_params(start, pf.explicit_controller)
    boxes = _x0_boxes(start, scales, s.x0_spread) | pf.ranges
    train_values = draw_conditions(directions, boxes, train_samples, s.seed)
    held_out = draw_conditions(directions, boxes, validate_samples, s.seed + 1000)
    p = scales.p
    plan, planned = plan_for(ranges["per_sample_s"], ranges["compile_s"])
    screen_values = train_values[::train_samples]  # the long-run screen: one draw per sign pattern
    refuse(plan, planned)

    def say(text):
        if progress is not None:
            progress(f"design [{clock() - began:5.0f} s of {budget_s:g}]: {text}")

    say((f"planned: the preset's training runs ~{planned['start_s']:.0f} s, a generation "
         f"~{planned['generation_s']:.0f} s, " if s.search else "planned: no search, ")
        + f"the validation ~{planned['validation_s']:.0f} s; about {budget_s - (clock() - began):.0f} s left")
    engine = make_engine(workers, batch, compute=compute)
    try:
        t_clock = clock()
        screen = _conditions(start, pf.label, train_values, s.train_horizon, dt, s.late / 2)
        start_verdict, start_rows = (_rows(engine, screen, Objective("ise", "mean", False, (), p)) if s.search
                                     else (None, []))
        start_s = clock() - t_clock
        cost, max_v = cost_of(start_rows)
        # the actuator is judged too: no run may sit at its limit (u_max, rate_max) for more than
        # max_limit_share of the late window (sat_time: 0 without a limit)
        limits = ((("max_v", max_v),) if max_v is not None else ()) + (("sat_time", s.max_limit_share),)
        objective = Objective(cost, "mean", True, limits, p)
        # a compiled training run: the fastest of the preset's (each may have compiled: a structure
        # per sign pattern of D, each new to its worker), or the plan's, whichever is less
        per_run = min([float(r["wall_s"]) for r in start_rows] + [plan.per_sample_s * s.train_horizon / dt])
        plan = dataclasses.replace(plan, per_sample_s=per_run * dt / s.train_horizon)
        generation = plan.generation_s(n_train, s.train_horizon, len(screen_values), s.validate_horizon)
        validation_s = plan.validation_s(configs_n, len(held_out), s.validate_horizon)
        deadline = began + budget_s - VALIDATION_MARGIN * validation_s  # the validation's share kept for it
        room = deadline - clock()
        planned |= {"measured_generation_s": generation if s.search else 0.0, "measured_validation_s": validation_s}
        if s.search and room < generation:
            raise ConfigError(f"--budget: {budget_s:g} s is too short for one generation of the search: a training "
                              f"run takes {per_run:.2f} s here, compiled (the start's {len(train_values)} took "
                              f"{start_s:.1f} s with compilation), a generation of {POPULATION} candidates about "
                              f"{generation:.0f} s, the validation about {validation_s:.0f} s, and "
                              f"{max(room, 0):.0f} s of the budget are left for the search; give --budget "
                              f"{(clock() - began + generation + validation_s) * 1.1:.0f}s or more")
        if s.search:
            say(f"the preset's {len(train_values)} training runs took {start_s:.0f} s; the search runs until "
                f"{deadline - began:.0f} s (a generation ~{generation:.0f} s), the validation ~{validation_s:.0f} s "
                "after it")

        def generation_done(k, best, seconds):
            say(f"generation {k} in {seconds:.0f} s, best cost {'-' if best is None else f'{best:.4g}'}; about "
                f"{max(deadline - clock(), 0) + validation_s:.0f} s left")

        long_runs = _conditions(start, pf.label, screen_values, s.validate_horizon, dt, s.late)
        search = run_search(engine, screen, objective, params, deadline, seed=s.seed, clock=clock,
                            max_generations=s.max_generations, screen=long_runs,
                            progress=generation_done) if s.search and len(params) >= 2 else None
        tune_s = clock() - t_clock - start_s
        tuned_tables = tuned_values = None
        if search is not None and search.best is not None:
            from ..campaign.runs import Settings as RunSettings, scenario_for

            tuned_tables, effective = scenario_for(RunSettings(base=start, label=pf.label), tuple(search.best.items()))
            tuned_values = dict(effective)
        configs = []
        if tuned_tables is not None:
            configs.append(("designed (tuned)", tuned_tables, pf.label))
        configs.append((f"preset ({preset})", start, pf.label))
        configs.append(("paper's laws (preset paper)", paper, pf.label))
        configs += compared
        validation = {}
        v_clock = clock()
        say(f"validating {len(configs)} configurations on {len(held_out)} held-out runs of {s.validate_horizon:g} s "
            f"(~{validation_s:.0f} s)")
        for name, tables, label in configs:
            conds = _conditions(tables, label, held_out, s.validate_horizon, dt, s.late)
            _, rows = _rows(engine, conds, Objective("ise", "mean", False, (), p))
            groups = {}  # {words of the direction: its rows}: results per sign pattern, not only pooled
            for values, row in zip(held_out, rows):
                groups.setdefault(direction_words(dict(values)["plant.direction"]), []).append(row)
            by = {d: summarise_rows(group) for d, group in groups.items()}
            validation[name] = summarise_rows(rows) | {"rows": rows, "by_direction": by}
        v_s = clock() - v_clock
    finally:
        engine.close()
    chosen, reason = None, ""

    def at_limit(v):  # the median share of the late window at the actuator's limit, over the bounded runs
        return v["median_sat"] is not None and v["median_sat"] > s.max_limit_share

    candidates = configs[:2] if tuned_tables is not None else configs[:1]  # the tuned one and the preset, or the preset
    for name in [c[0] for c in candidates]:  # the search's own cost on the held-out runs, median over the bounded
        costs = [float(objective.run_cost(r)) for r in validation[name]["rows"] if r["success"]]
        costs = [c for c in costs if math.isfinite(c)]
        validation[name]["median_cost"] = float(np.median(costs)) if costs else None
    passing = [c[0] for c in candidates if validation[c[0]]["share"] >= s.min_bounded and not at_limit(validation[c[0]])]
    if len(passing) == 2 and tuned_tables is not None:  # the tuned candidate may not give up the preset's accuracy
        worse = _less_accurate(validation[configs[0][0]], validation[configs[1][0]], s.max_error_ratio)
        if worse:
            passing = passing[1:]
            validation[configs[0][0]]["less_accurate"] = worse
    if passing:  # of the tuned candidate and the preset, the one that passes with the lower held-out cost
        chosen = min(passing, key=lambda n: (validation[n]["median_cost"] is None,
                                             validation[n]["median_cost"] or 0.0, passing.index(n)))
    if chosen is None:
        worst = validation[configs[0][0]]
        others = "".join(f", {n} {validation[n]['bounded']} of {validation[n]['runs']}" for n, _, _ in candidates[1:])
        limit = "".join(f"; {n} sits at the actuator's limit {validation[n]['median_sat']:.0%} of the late window "
                        f"(median; at most {s.max_limit_share:.0%})" for n, _, _ in candidates if at_limit(validation[n]))
        reason = (f"no candidate passes validation: {configs[0][0]} kept {worst['bounded']} of {worst['runs']} "
                  f"held-out runs bounded over {s.validate_horizon:g} s{others} (needs {s.min_bounded:.0%}){limit}"
                  + (f"; first failure: {worst['first_failure']}" if worst["first_failure"] else ""))
    else:
        names = [c[0] for c in candidates]
        held = ", ".join(f"{n} {validation[n]['median_cost']:.4g}" for n in names
                         if validation[n]["median_cost"] is not None)
        worse = validation[names[0]].get("less_accurate")
        if len(passing) == 2:
            reason = (f"both passed validation; the lower median of the search's cost on the held-out runs ({held})")
        elif worse:
            reason = (f"the tuned candidate kept its runs bounded but tracks more than {s.max_error_ratio:g}x worse than "
                      f"the preset ({worse}); the preset passed")
        elif chosen.startswith("preset"):
            reason = ("the tuned candidate failed validation; the preset passed" if tuned_tables is not None
                      else "no tuned candidate succeeded in training; the preset passed" if s.search
                      else "the preset passed (no search: --no-search)")
        else:
            reason = "the tuned candidate passed validation; the preset did not"
    train = {"n_runs": len(train_values) if s.search else 0, "horizon": s.train_horizon, "boxes": boxes, "cost": cost,
             "max_v": max_v, "start": summarise_rows(start_rows), "start_s": start_s,
             "start_cost": start_verdict.value if start_verdict is not None and start_verdict.ok else None}
    facts = {"wall_s": clock() - began, "tune_s": tune_s, "validation_s": v_s, "engine": engine.name, "plan": planned,
             "per_sample_s": plan.per_sample_s, "compile_s": plan.compile_s,
             "workers": workers, "held_out": len(held_out), "directions": list(directions), "covered": covered,
             "directions_given": given is not None, "file_direction": pf.file_direction, "load": load,
             "load_end": load_text()}
    result = Design(label=pf.label, settings=s, preset=preset, scales=scales.as_dict(), check=check, ranges=ranges,
                    start=start, paper=paper, tuned_tables=tuned_tables, tuned_values=tuned_values, params=params,
                    train=train, search=search, validation=validation, chosen=chosen, reason=reason, facts=facts,
                    compared=[(name, tables) for name, tables, _ in compared])
    if chosen is None:
        raise NoCandidatePasses(reason, result)
    result.facts["structure"] = structure_facts(chosen_tables(result), pf.label)
    return result


def chosen_tables(result):
    """The tables of the chosen configuration."""
    return result.tuned_tables if result.chosen and result.chosen.startswith("designed") else result.start


__all__ += ["chosen_tables", "TUNED"]
