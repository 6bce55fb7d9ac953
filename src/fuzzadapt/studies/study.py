"""``fuzzadapt study``: the design beyond the paper's 10 seconds, as a campaign.

The grid is the shipped spec ``specs/study.toml``: scenario x robust option x sample period (its
``[[cases]]``) x control direction (every sign pattern of Lemma 1's D for the p = 2 plants: I, -I,
diag(1, -1), diag(-1, 1); a scalar is one sign for every channel) x Nussbaum function (its
``[grid]``), 120 s per run, run on the
campaign engine (:mod:`fuzzadapt.campaign`: processes, resumable ``sweep.parquet``). Its metrics are
the campaign's, accumulated in the loop at every sample, and this module turns each table row into
the study's row (``max_e_last``, ``max_v``, ``zeta_final``, ``chattering``, ``diverged_at``).

Robust options: ``paper`` is the laws as written; ``smooth``, ``deadzone``, ``leakage`` change one
thing each, and ``recommended`` is the shipped ``<scenario>-robust`` configuration
(``-robust-1khz`` at dt = 1e-3 where one exists).
"""

import dataclasses

from ..outputs.directions import direction_json, direction_key
from ..outputs.metrics import finite_or_none

__all__ = ["OPTIONS", "NUSSBAUM", "SPEC", "study_spec", "grid", "key", "last_window", "run_study", "study_row"]

SPEC = "study"
BASES = ("robot-deadzone", "robot-backlash", "delay-deadzone", "delay-backlash")
DIRECTIONS = (1, -1, (1, -1), (-1, 1))  # as direction_key gives them, in the tables' order
QUICK_DIRECTIONS = (1, -1)
NUSSBAUM = ("N1", "N2", "N3")
OPTIONS = ("paper", "smooth", "deadzone", "leakage", "recommended")
QUICK_HORIZON = 20.0


def study_spec(quick=False, horizon=None):
    """The study's campaign spec. ``quick``: robot-deadzone, D = I and D = -I, N3, ``paper`` and
    ``recommended``, both steps, 20 s. ``horizon`` overrides the seconds per run."""
    from ..campaign import load_spec

    spec = load_spec(SPEC)
    if quick:
        cases = tuple(c for c in spec.cases if dict(c.labels)["scenario"] == "robot-deadzone"
                      and dict(c.labels)["option"] in ("paper", "recommended"))
        quick = {"controller.nussbaum": lambda values: ("N3",),
                 "plant.direction": lambda values: tuple(d for d in values if _direction(d) in QUICK_DIRECTIONS)}
        grid = tuple((p, quick.get(p, tuple)(v)) for p, v in spec.grid)
        spec = dataclasses.replace(spec, cases=cases, grid=grid, horizon=QUICK_HORIZON,
                                   data=spec.data | {"quick": True})
    if horizon is not None:
        spec = dataclasses.replace(spec, horizon=float(horizon), data=spec.data | {"horizon": float(horizon)})
    return spec


def grid(quick=False):
    """The runs of a study: tuples ``(scenario, direction, nussbaum, option, dt)``, in the order of
    the study's tables."""
    from ..campaign import expand

    spec = study_spec(quick)
    runs = [_point(spec, r) for r in expand(spec)]
    return tuple(sorted(runs, key=_order))


def _point(spec, run):
    labels = dict(next(c for c in spec.cases if c.name == run.case).labels)
    values = dict(run.values)
    return (labels["scenario"], _direction(values["plant.direction"]), values["controller.nussbaum"],
            labels["option"], labels["dt"])


def _direction(value):
    """A run's direction as the study names it: 1 or -1 where every channel has that sign (D = I,
    D = -I: the spec's lists of equal signs included), else the tuple of signs."""
    signs = direction_key(value)
    if isinstance(signs, tuple) and len(set(signs)) == 1:
        return signs[0]
    return signs


def _order(point):
    scenario, direction, nussbaum, option, dt = point
    return (BASES.index(scenario), DIRECTIONS.index(_direction(direction)), NUSSBAUM.index(nussbaum),
            OPTIONS.index(option), dt)


def key(run):
    """The run's name, e.g. ``robot-deadzone_neg_N3_paper_dt0.0001`` (``pos``/``neg``: one sign for
    every channel; ``pn``, ``np``: a sign per channel, D = diag(1, -1), diag(-1, 1))."""
    scenario, direction, nuss, option, dt = run
    signs = _direction(direction)
    sign = ("pos" if signs > 0 else "neg") if isinstance(signs, int) else "".join("p" if s > 0 else "n" for s in signs)
    return f"{scenario}_{sign}_{nuss}_{option}_dt{dt:g}"


def last_window(horizon):
    """The closing window the study judges errors over: 20 s, or the second half of a short run
    (the campaign's default judging window)."""
    return min(20.0, 0.5 * horizon)



def study_row(row, point, horizon):
    """The study's row (JSON-ready) of one campaign table row.

    ``max_e_last``: max |e_i| over the closing window; ``max_v``: max |v_i| after 1 s;
    ``chattering``: the largest over the outputs of the total variation of v per second in the
    window; ``zeta_final``; ``diverged_at`` (None when bounded) and ``t_end`` (the horizon, or the
    divergence time). All at every sample of the loop, not on a record.
    """
    bounded = bool(row["success"])
    p = sum(1 for k in row if k.startswith("tv_"))
    t_end = horizon if bounded else float(row["t_diverged"])
    return {
        "key": key(point), "scenario": point[0], "direction": direction_json(point[1]), "nussbaum": point[2], "option": point[3],
        "dt": point[4], "horizon": horizon, "window": [horizon - last_window(horizon), horizon], "bounded": bounded,
        "message": row["message"], "t_end": t_end, "diverged_at": None if bounded else t_end,
        "max_e_last": finite_or_none(row["max_e"]) if bounded else None,
        "max_v": finite_or_none(row["max_v"]) if t_end > 1.0 else None,
        "zeta_final": finite_or_none(row["zeta_final"]),
        "chattering": finite_or_none(max(row[f"tv_{i + 1}"] for i in range(p))) if bounded else None,
        "run_s": row["wall_s"],
    }


def run_study(out, quick=False, horizon=None, workers=None, progress=True, force=False):
    """Run (or resume) the study into ``out`` (the campaign's ``sweep.parquet`` and ``sweep.json``);
    returns ``(rows, facts)``: the study's rows in the order of its tables, and the campaign's
    facts (engine, wall time, runs computed in this call).

    ``horizon`` (seconds per run, default 120, 20 when ``quick``) and ``workers`` (processes,
    default the number of cores) are checked before anything is written. A folder holding another
    campaign (another horizon, or the quick study) is refused unless ``force``.
    """
    from ..campaign import expand, run as run_campaign
    from ..campaign.spec_model import check_horizon_workers

    check_horizon_workers(horizon, workers)
    spec = study_spec(quick, horizon)
    points = {r.index: _point(spec, r) for r in expand(spec)}
    frame = run_campaign(spec, out, workers=workers, force=force, progress=progress)
    rows = [study_row(row, points[row["index"]], spec.horizon) for row in frame.to_dict("records")]
    rows.sort(key=lambda r: _order((r["scenario"], r["direction"], r["nussbaum"], r["option"], r["dt"])))
    return rows, frame.attrs
