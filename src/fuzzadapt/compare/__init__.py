"""Comparisons: controllers judged on the same held-out conditions, each first tuned with the same
budget if asked (issue 20; ``fuzzadapt compare SPEC``).

A comparison is a campaign whose cases are controllers (docs/compare.md):

- :mod:`.spec`: the comparison spec (controllers, common ``[set]``, held-out ``[grid]`` and
  ``[random]``, the references, ``[tune]``), and the campaign and tuning specs it stands for;
- :mod:`.tuning`: each tuned controller through :mod:`fuzzadapt.tune` (CMA-ES, the trials in
  ``OUT/tune.db``, one study per controller) on one campaign engine;
- :mod:`.summary`: the per-controller and per-group statistics and the paired comparisons
  (:mod:`fuzzadapt.outputs.paired`);
- :mod:`.report`: ``compare.md`` and the generated tables of ``--docs``;
- :mod:`.front`: with weightings or variants, each controller's front per group and which front
  dominates which;
- :mod:`.figure`: the distributions of the late error per controller, and the fronts.

:func:`run` is the Python API; it writes ``OUT/compare.json`` first (what the folder holds), then
the tuning trials, then the held-out runs as ``fuzzadapt sweep`` writes a campaign
(``sweep.parquet``, ``sweep.json``: :func:`fuzzadapt.campaign.run`, any engine), so an interrupted
comparison started again computes only what is missing. :func:`write_outputs` writes
``compare.md``, ``compare.png``, ``compare.json``, ``tuned/<name>.toml`` and, for a spec with
weightings or variants, ``compare-fronts.png``.
"""

import dataclasses
import json
import time
from pathlib import Path

from ..errors import ConfigError
from .spec import CompareSpec, compare_spec_names, held_out_data, load_compare_spec

__all__ = ["run", "write_outputs", "CompareResult", "load_compare_spec", "compare_spec_names", "held_out_campaign"]


@dataclasses.dataclass(frozen=True)
class CompareResult:
    """A finished comparison: the spec, the held-out campaign and its table (one row per controller
    and draw, with ``direction``), the summary and paired rows (:mod:`.summary`), the tunings
    (``{point: Tuning}``), the judging window and the facts of the run; with weightings or variants
    the points per group with their fronts and the dominance between fronts (:mod:`.front`)."""

    spec: CompareSpec
    campaign: object  # CampaignSpec
    frame: object  # pandas DataFrame
    summary: list
    paired: list
    tunings: dict
    window: tuple
    facts: dict
    fronts: list = dataclasses.field(default_factory=list)  # :func:`.front.point_rows` (weightings, variants)
    dominance: list = dataclasses.field(default_factory=list)  # :func:`.front.dominance_rows`


def held_out_campaign(spec, tuned=None, quick=False):
    """The held-out judgement as a :class:`~fuzzadapt.campaign.spec.CampaignSpec` (with the tuned
    values ``{name: ((path, value), ...)}``); ``quick``: at most 2 values per grid axis, 3 draws,
    a 2 s horizon."""
    from ..campaign import quick_spec
    from ..campaign.spec import parse_spec

    campaign = parse_spec(held_out_data(spec, tuned), f"{spec.source} (held-out conditions)")
    return quick_spec(campaign) if quick else campaign


class _Folder:
    """``OUT/compare.json``: which comparison the folder holds (the spec's digest and ``quick``);
    another one is refused unless ``force``."""

    def __init__(self, out, spec, quick, force):
        self.out, self.spec, self.quick, self.force = Path(out), spec, quick, force
        self.meta = self.out / "compare.json"

    def check(self):
        if self.meta.is_file():
            try:
                stored = json.loads(self.meta.read_text())
            except (OSError, ValueError):
                stored = {}
            same = stored.get("digest") == self.spec.digest() and stored.get("quick") == self.quick
            if not same and not self.force:
                raise ConfigError(f"{self.out} holds another comparison (spec {stored.get('source', '?')}"
                                  f"{', --quick' if stored.get('quick') else ''}); use another --out, or --force to "
                                  "replace it")
        elif (self.out / "sweep.json").is_file() and not self.force:
            raise ConfigError(f"{self.out} holds a campaign that is not a comparison; use another --out, or --force "
                              "to replace it")

    def open(self):
        from ..io import write_json

        self.out.mkdir(parents=True, exist_ok=True)
        if self.force:
            for old in (self.out / "tuned").glob("*.toml"):
                old.unlink()
        write_json(self.meta, self.head())

    def head(self):
        return {"digest": self.spec.digest(), "source": self.spec.source, "quick": self.quick, "spec": self.spec.data}


def run(spec, out=None, *, workers=None, batch=None, dask=None, force=False, quick=False, progress=True,
        compute="jax"):
    """Run (or resume) the comparison ``spec`` (a file, a shipped name or a dict); returns a
    :class:`CompareResult`.

    Every controller's runs and tunings are checked before anything is computed or written. With
    ``out``: the trials in ``OUT/tune.db``, the held-out runs in ``OUT/sweep.parquet``; a folder
    holding another comparison (or another campaign) is refused unless ``force``. ``workers``,
    ``batch``, ``dask`` choose the engine as for :func:`fuzzadapt.campaign.run`; the tunings share
    one engine, the held-out campaign runs on another of the same kind. ``compute``: ``"jax"``
    (default) or ``"c"``, every run, tuning and held-out, on the compiled C engine
    (``fuzzadapt compare --engine c``).
    """
    from ..campaign import case_settings, plan, run as run_campaign
    from ..campaign.engines import make_engine
    from ..simulation.summary import judging_window
    from .summary import controller_rows, paired_rows, with_directions
    from .tuning import check_tunings, prune_studies, tune_controllers, tuning_specs

    spec = spec if isinstance(spec, CompareSpec) else load_compare_spec(spec)
    tspecs = tuning_specs(spec)  # --quick: each the quick tuning of `fuzzadapt tune` (2 s, 2 draws, 8 trials)
    plan(held_out_campaign(spec, quick=quick))  # every run checked (with the controllers' own values)
    check_tunings(tspecs, quick)
    folder = _Folder(out, spec, quick, force) if out is not None else None
    if folder is not None:
        from ..outputs.lock import hold

        hold(out)  # one writer of the folder, before compare.json or tune.db are touched
        folder.check()
    engine = make_engine(workers, batch, dask, compute)
    clock = time.perf_counter()
    try:
        if folder is not None:
            folder.open()
        url = None if out is None else f"sqlite:///{(Path(out) / 'tune.db').resolve()}"
        if force and url is not None and (Path(out) / "tune.db").is_file():
            prune_studies(url, tspecs, quick)
        tunings = tune_controllers(tspecs, engine, url, quick=quick, force=force, progress=progress)
    finally:
        engine.close()
    tuning_wall = time.perf_counter() - clock
    tuned = {name: tuple(t.best.items()) for name, t in tunings.items() if t.best is not None}
    campaign = held_out_campaign(spec, tuned, quick)
    frame = run_campaign(campaign, out, workers=workers, batch=batch, dask=dask, force=True, progress=progress,
                         compute=compute)
    settings = case_settings(campaign)
    frame, twins = _share_twins(frame, campaign, settings)
    frame = with_directions(frame, settings)
    _, _, first = _first_run(campaign, settings)
    window = tuple(judging_window(first["t_final"], campaign.window)[:2])
    summary = controller_rows(frame, spec.points, campaign.grid, spec.lost_above)
    paired = paired_rows(frame, spec.points, spec.reference, campaign.grid, spec.lost_above)
    fronts, dominance = [], []
    if spec.fronts:
        from .front import dominance_rows, point_rows

        fronts = point_rows(frame, spec.points, campaign.grid, spec.lost_above)
        dominance = dominance_rows(frame, fronts, [c.name for c in spec.controllers], spec.lost_above)
    facts = {"runs": len(frame), "computed": frame.attrs["computed"], "engine": frame.attrs["engine"],
             "held_out_wall_s": frame.attrs["wall_s"], "tuning_wall_s": tuning_wall,
             "tuning_computed": sum(t.facts["computed"] for t in tunings.values()), "quick": quick}
    if twins:
        facts["twins"] = twins
    return CompareResult(spec=spec, campaign=campaign, frame=frame, summary=summary, paired=paired, tunings=tunings,
                         window=window, facts=facts, fronts=fronts, dominance=dominance)


def _share_twins(frame, campaign, settings):
    """``(frame, {case: twin})``: the campaign's table keeps one row per scenario (its key), so two
    cases whose scenarios are the same (two weightings that tuned to the same values, a variant
    equal to another controller) leave one row per draw; each such run gets its twin's row under its
    own case and labels. A table without such cases is returned as it is."""
    import pandas as pd

    from ..campaign.spec import expand

    have = set(frame["index"])
    missing = [r for r in expand(campaign) if r.index not in have]
    if not missing:
        return frame, {}
    labels = {c.name: dict(c.labels) for c in campaign.cases}
    at = {(row.case, row.grid_index, row.sample): i for i, row in enumerate(frame.itertuples(index=False))}
    rows, twins = [], {}
    for r in missing:
        sample = -1 if r.sample is None else r.sample
        twin = next((c.name for c in campaign.cases if c.name != r.case and (c.name, r.grid_index, sample) in at
                     and settings[c.name].base == settings[r.case].base), None)
        if twin is None:
            continue
        twins.setdefault(r.case, twin)
        row = frame.iloc[at[(twin, r.grid_index, sample)]].to_dict() | {"index": r.index, "case": r.case}
        rows.append(row | labels[r.case])
    attrs = dict(frame.attrs)
    frame = pd.concat([frame, pd.DataFrame(rows)], ignore_index=True).sort_values("index", kind="stable")
    frame = frame.reset_index(drop=True)
    frame.attrs = attrs
    return frame, twins


def _first_run(campaign, settings):
    """``(loop, x0, run settings)`` of the campaign's first run (its horizon and dt)."""
    from ..campaign.runs import prepare
    from ..campaign.spec import expand

    first = expand(campaign)[0]
    loop, x0, run_settings, _, _ = prepare(settings[first.case], first.values)
    return loop, x0, run_settings


def write_outputs(result, out):
    """Write ``compare.md``, ``compare.png``, ``compare.json`` (the spec's digest and every table's
    rows), ``tuned/<name>.toml`` (each tuned point as a scenario) and, with weightings or variants,
    ``compare-fronts.png`` into ``out``; returns the files written."""
    from ..io import write_json, write_text
    from ..outputs.plotting import save_figure
    from .figure import distributions, fronts_figure
    from .report import compare_markdown
    from .summary import groups
    from .tuning import tuned_scenario_text

    out = Path(out)
    spec = result.spec
    files = []
    for name, t in result.tunings.items():
        text = tuned_scenario_text(t, spec.source, f"{spec.name}-{name}")
        if text is not None:
            write_text(out / "tuned" / f"{name}.toml", text)
            files.append(out / "tuned" / f"{name}.toml")
    group_list = groups(result.frame, result.campaign.grid)
    fig = distributions(result.frame, spec.points, group_list, result.window, spec.title or spec.name,
                        spec.lost_above)
    save_figure(fig, out / "compare.png")
    fronts_png = None
    if spec.fronts:
        fronts_png = out / "compare-fronts.png"
        save_figure(fronts_figure(result.fronts, spec.controllers, group_list, spec.tv_units, result.window,
                                  spec.title or spec.name), fronts_png)
        files.append(fronts_png)
    write_text(out / "compare.md", compare_markdown(spec, result.campaign, result.summary, result.paired,
                                                    result.tunings, result.facts, "compare.png", result.window,
                                                    result.fronts, result.dominance,
                                                    fronts_png.name if fronts_png else None))
    tunings = {name: {"start": t.start, "best": t.best, "best_value": t.best_value, "facts": t.facts}
               for name, t in result.tunings.items()}
    write_json(out / "compare.json", _Folder(out, spec, result.facts["quick"], False).head()
               | {"window": list(result.window), "summary": _json_ready(result.summary),
                  "paired": _json_ready(result.paired), "tunings": _json_ready(tunings), "facts": result.facts}
               | ({"fronts": _json_ready(result.fronts), "dominance": _json_ready(result.dominance)} if spec.fronts
                  else {}))
    return files + [out / "compare.md", out / "compare.png", out / "compare.json", out / "sweep.parquet",
                    out / "sweep.json"]


def _json_ready(value):
    """``value`` with non-finite floats as strings (``"inf"``, ``"nan"``): strict JSON."""
    import math

    if isinstance(value, float) and not math.isfinite(value):
        return str(value)
    if isinstance(value, dict):
        return {k: _json_ready(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_json_ready(v) for v in value]
    return value
