"""The tuning stage of a comparison: each controller named in ``[tune.params]`` tuned by CMA-ES with
the same budget, on the same training conditions, by the same objective, before the judgement.

Each tuning is :mod:`fuzzadapt.tune` as ``fuzzadapt tune`` runs it (a tuning spec from
:func:`~.spec.tuning_data`; :func:`fuzzadapt.tune.cma.run_cmaes` over candidates judged by
:func:`fuzzadapt.tune.evaluate.judge_candidates` on the campaign engine; the trials in
:class:`fuzzadapt.tune.store.TrialStore`), one study per controller in ``OUT/tune.db``, all on one
engine. With ``tune.weightings`` each tuned controller is tuned once per weighting (same budget, seed
and training conditions, the weighting as the cost), one study per controller and weighting
(``pid-w1-cmaes``, ...). A resumed comparison replays each study (same seed, same asks), so it continues exactly as
an uninterrupted one; a finished study is read, not recomputed. There is no validation step here:
the comparison's held-out judgement is it.
"""

import dataclasses
import time

__all__ = ["Tuning", "tuning_specs", "check_tunings", "tune_controllers", "prune_studies", "tuned_scenario_text"]


@dataclasses.dataclass(frozen=True)
class Tuning:
    """What the tuning of one controller found: the best values (None when no trial succeeded; the
    controller is then judged with its own values), its training cost, and the facts (trials,
    failures by cause, wall time, training runs and horizon)."""

    name: str
    spec: object  # TuneSpec
    start: dict  # {path: value} where CMA-ES started (the scenario's values, clipped into the ranges)
    best: dict | None
    best_value: float | None
    facts: dict


def tuning_specs(spec):
    """``{point: TuneSpec}`` of the tunings of ``spec`` (a :class:`~.spec.CompareSpec`): one per tuned
    controller, or, with ``tune.weightings``, one per tuned controller and weighting (the points
    ``pid-w1``, ...; :meth:`~.spec.CompareSpec.tunings`)."""
    from ..tune.spec import parse_tune_spec
    from .spec import tuning_data

    return {point: parse_tune_spec(tuning_data(spec, point),
                                   f"{spec.source}: tune.params.{name}" + (f" ({point})" if point != name else ""))
            for point, name, _ in spec.tunings()}


def _conditions(tspec, quick):
    """The training conditions of one tuning (:class:`fuzzadapt.tune.evaluate.Conditions`)."""
    from ..config import scenario_data
    from ..tune.evaluate import make_conditions
    from ..tune.spec import conditions, with_fixed_values

    base, label = scenario_data(tspec.base)
    campaign, horizon, window = conditions(tspec, "train", quick)
    return make_conditions(with_fixed_values(base, tspec.fixed, label), label, campaign, horizon, tspec.dt, window)


def check_tunings(specs, quick=False):
    """Check every training run of every tuning at its start values (a ConfigError names the
    controller, the run and the key), before anything is computed or written."""
    from ..campaign.runs import prepare
    from ..errors import ConfigError
    from ..simulation.driver import check_run
    from ..tune.spec import unit_box_start

    for tspec in specs.values():
        try:
            conds = _conditions(tspec, quick)
        except ConfigError as exc:
            raise ConfigError(f"{tspec.source}: training conditions: {exc}") from None
        start = tuple((p.path, p.from_unit(u)) for p, u in zip(tspec.params, unit_box_start(tspec, conds.settings.base)))
        for i, values in enumerate(conds.values):
            try:
                loop, _, run, _, _ = prepare(conds.settings, values + start)
                check_run(loop, run["t_final"], run["dt"], record_dt=run["record_dt"])
            except ConfigError as exc:
                raise ConfigError(f"{tspec.source}: training run {i}: {exc}") from None


def prune_studies(url, specs, quick=False):
    """Delete the studies of ``url`` that are no tuning of ``specs`` (what a forced comparison of
    another spec left there); the studies of ``specs`` stay, to be replayed or replaced by
    :class:`~fuzzadapt.tune.store.TrialStore`."""
    import optuna

    from ..tune.store import open_storage

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    method = "cmaes" + ("-quick" if quick else "")
    keep = {f"{t.name}-{method}" for t in specs.values()}
    storage = open_storage(url)  # a damaged file kept aside, what it holds copied (one note)
    for summary in optuna.get_all_study_summaries(storage, include_best_trial=False):
        if summary.study_name not in keep:
            optuna.delete_study(study_name=summary.study_name, storage=storage)


def tune_controllers(specs, engine, url, *, quick=False, force=False, progress=True):
    """Tune each controller of ``specs`` (:func:`tuning_specs`) on ``engine``, its trials in the
    Optuna storage ``url`` (None: in memory); ``{name: Tuning}``."""
    from tqdm.auto import tqdm

    from ..tune import failed_by_cause, quick_trials
    from ..tune.cma import run_cmaes
    from ..tune.evaluate import judge_candidates
    from ..tune.objective import Objective
    from ..tune.spec import unit_box_start
    from ..tune.store import TrialStore

    method = "cmaes" + ("-quick" if quick else "")
    out = {}
    for name, tspec in specs.items():
        conds = _conditions(tspec, quick)
        objective = Objective.of(tspec)
        n_trials = quick_trials("cmaes", tspec.trials) if quick else tspec.trials
        u0 = unit_box_start(tspec, conds.settings.base)
        store = TrialStore(url, tspec, method, force)
        already = len(store.records())
        bar = tqdm(total=n_trials, initial=min(already, n_trials), unit="trial", desc=f"tune {name}",
                   disable=None if progress else True)

        def judge(candidates, conds=conds, objective=objective):
            keyed = {k: tuple(v.items()) for k, v in candidates.items()}
            for key, verdict, _ in judge_candidates(engine, conds, objective, keyed):
                yield key, verdict

        clock = time.perf_counter()
        try:
            run_cmaes(tspec, u0, n_trials, judge, store, lambda n, bar=bar: bar.update(max(0, min(n, n_trials) - bar.n)))
        finally:
            bar.close()
        records = store.records()
        best = store.best()
        out[name] = Tuning(
            name=name, spec=tspec, start={p.path: p.from_unit(u) for p, u in zip(tspec.params, u0)},
            best=None if best is None else {p.path: float(best.params[p.path]) for p in tspec.params},
            best_value=None if best is None else float(best.value),
            facts={"method": "cmaes", "engine": engine.name, "trials": len(records), "computed": len(records) - already,
                   "failed": sum(t.value is None for t in records), "failed_by_cause": failed_by_cause(records),
                   "wall_s": time.perf_counter() - clock, "total_wall_s": store.wall_s(), "training_runs": conds.n,
                   "training_horizon": conds.horizon, "quick": quick})
    return out


def tuned_scenario_text(tuning, source, name):
    """The text of ``tuned/<controller>.toml``: the controller's scenario with the comparison's
    common values, its own and its tuned values and the spec's sample period, fully resolved (every
    table written out, as ``run`` writes a resolved scenario), named ``name``; ``fuzzadapt run``
    accepts it as it is. None when no trial succeeded."""
    import tomli_w

    from ..campaign.runs import Settings, scenario_for
    from ..config import scenario_data

    if tuning.best is None:
        return None
    tspec, f = tuning.spec, tuning.facts
    base, label = scenario_data(tspec.base)
    data, _ = scenario_for(Settings(base=base, label=label, dt=tspec.dt), tspec.fixed + tuple(tuning.best.items()))
    data = {k: v for k, v in data.items() if k != "base"} | {"name": name}
    head = [f"# The controller `{tuning.name}` of the comparison {source}: {tspec.base} with the comparison's values",
            f"# and its tuned values, fully resolved. Tuned by CMA-ES ({f['trials']} trials, {f['failed']} failed; "
            f"{f['engine']}; {f['total_wall_s']:.0f} s), mean over {f['training_runs']} training runs of "
            f"{f['training_horizon']:g} s of cost = {tspec.cost}; best training cost {tuning.best_value:.6g}:"]
    head += [f"#   {p}: {tuning.start[p]:.6g} -> {v:.6g} (in [{prm.low:g}, {prm.high:g}]{', log' if prm.log else ''})"
             for prm, (p, v) in zip(tspec.params, tuning.best.items())]
    head.append("# `fuzzadapt run` accepts this file as it is.")
    return "\n".join(head) + "\n\n" + tomli_w.dumps(data)
