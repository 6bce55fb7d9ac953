"""What a comparison reports, from its table of held-out runs (one row per controller and run):
per controller and group the distribution of the late error and the cost of the control, and
paired per-draw comparisons against the reference controllers.

A *group* is one grid point of the held-out conditions (the shipped comparisons' grid is the
control direction, so a group is a direction); its runs are the draws. The metrics are the
campaign's in-loop columns (:mod:`fuzzadapt.simulation.summary`, every sample):

- *late max |e|* is ``max_e``: the largest |e_i| over the outputs and the judging window;
- *chattering* is ``tv``: the total variation of v per second in the window, summed over the inputs;
- *energy* is ``energy``: ``sum u^2 dt`` over the run, summed over the inputs;
- *max |v|* is ``max_v``: the largest |v_i| after 1 s;
- *zeta at the end* is ``zeta_final`` (Nussbaum controllers only): where the search ended, which
  sets the gain |N(zeta)| that multiplies the sensor noise.

The quantiles of the late error count a diverged run as worse than every bounded one (an infinite
error), so a controller that diverges in more than 10 % of a group's draws has a diverged 90 %
quantile and a diverged worst case; chattering, energy and max |v| are over the kept runs.

A run is *kept* when it stayed bounded and, with the spec's ``lost_above``, its late max |e| is
at most that: a bounded run can still have lost the reference (a controller that assumes the wrong
control direction drives the joint round and round with the torque at its limit: bounded, and
10^4 rad away).

The paired comparisons are :func:`fuzzadapt.outputs.paired.paired` on ``max_e``, ``tv`` and ``energy`` of
the draws that both controllers kept (median ratio, lower/higher counts, the Wilcoxon signed-rank
p-value on the log ratios; a lost run's chattering and energy say nothing: the command of a
controller that lost the reference can sit at its limit, with no variation at all) and
:func:`fuzzadapt.outputs.paired.bounded_pairs` on the kept runs (the draws one kept and the other did not,
with the exact McNemar p-value).
"""

import math

import numpy as np

from ..outputs.directions import direction_json, direction_key

__all__ = ["with_directions", "groups", "kept", "controller_rows", "paired_rows", "shared_draws", "paired_metrics",
           "quantile", "DIVERGED", "PAIRED_METRICS"]

DIVERGED = math.inf  # the late error of a diverged run in the quantiles


def quantile(values, q):
    """The ``q`` quantile (linear interpolation) of ``values`` where ``inf`` marks a diverged run:
    ``inf`` when the interpolation reaches one; NaN for no values."""
    x = np.asarray(values, dtype=float)
    if x.size == 0:
        return math.nan
    sentinel = 1e300
    value = float(np.quantile(np.where(np.isinf(x), sentinel, x), q))
    return math.inf if value >= 1e299 else value


def with_directions(frame, settings):
    """``frame`` with a ``direction`` column: ``plant.direction`` of each run's scenario (varied,
    or its case's value, the schema's default 1 when the scenario leaves it out), as
    :func:`~fuzzadapt.outputs.directions.direction_key` gives it (an int, or a tuple of signs)."""
    from ..config.paths import get_path
    from ..errors import ConfigError

    frame = frame.copy()
    if "plant.direction" in frame.columns:
        frame["direction"] = [direction_key(v) for v in frame["plant.direction"]]
        return frame
    fixed = {}
    for case, s in settings.items():
        try:
            fixed[case] = direction_key(get_path(s.base, "plant.direction"))
        except ConfigError:
            fixed[case] = 1
    frame["direction"] = [fixed[c] for c in frame["case"]]
    return frame


def groups(frame, grid):
    """``[(grid_index, text), ...]``: the groups of the table in order, each named by its grid
    values (``direction = -1``), or ``"all draws"`` without a grid."""
    out = []
    for g, sub in frame.groupby("grid_index", sort=True):
        first = sub.iloc[0]
        text = ", ".join(f"{_short_path(p)} = {_text(first[p])}" for p, _ in grid) or "all draws"
        out.append((int(g), text))
    return out


def _short_path(path):
    return "direction" if path == "plant.direction" else path


def _text(v):
    if isinstance(v, float):
        return f"{v:.4g}"
    if isinstance(v, (list, tuple, np.ndarray)):
        return "[" + ", ".join(_text(x) for x in v) + "]"
    if hasattr(v, "item"):
        return _text(v.item())
    return str(v)


def _median(x):
    return float(np.median(x)) if len(x) else math.nan


def kept(sub, lost_above=None):
    """Whether each run of ``sub`` is kept: bounded and, with ``lost_above``, its late max |e| at
    most that (a boolean array)."""
    ok = sub["success"].to_numpy(dtype=bool)
    if lost_above is None:
        return ok
    with np.errstate(invalid="ignore"):
        return ok & (sub["max_e"].to_numpy(dtype=float) <= lost_above)


def controller_rows(frame, controllers, grid, lost_above=None):
    """One row per controller and group, in the spec's order: ``controller``, ``label``, ``tuned``,
    ``group`` (its text), ``grid_index``, ``direction``, ``runs``, ``bounded``, ``kept``
    (:func:`kept`), ``max_e_median``,
    ``max_e_q90``, ``max_e_worst`` (inf: diverged), ``tv_median``, ``energy_median``, ``max_v_worst``,
    ``zeta_final_median`` (the Nussbaum argument at the end; over the kept runs, NaN when none or
    for a controller without one), ``t_diverged_median`` and ``first_failure`` (the message
    of the earliest divergence)."""
    rows = []
    for g, text in groups(frame, grid):
        for c in controllers:
            sub = frame[(frame["case"] == c.name) & (frame["grid_index"] == g)]
            if not len(sub):
                continue
            ok = sub["success"].to_numpy(dtype=bool)
            late = np.where(ok, sub["max_e"].to_numpy(dtype=float), DIVERGED)
            good = sub[kept(sub, lost_above)]
            bad = sub[~ok].sort_values("t_diverged")
            rows.append({
                "controller": c.name, "label": c.label, "tuned": bool(sub["tuned"].iloc[0]), "group": text,
                "grid_index": g, "direction": direction_json(sub["direction"].iloc[0]), "runs": int(len(sub)),
                "bounded": int(ok.sum()), "kept": int(kept(sub, lost_above).sum()),
                "max_e_median": quantile(late, 0.5), "max_e_q90": quantile(late, 0.9),
                "max_e_worst": float(np.max(late)), "tv_median": _median(good["tv"]),
                "energy_median": _median(good["energy"]),
                "max_v_worst": float(np.max(good["max_v"])) if len(good) else math.nan,
                "zeta_final_median": _median(good["zeta_final"].dropna()) if "zeta_final" in good else math.nan,
                "t_diverged_median": _median(bad["t_diverged"].to_numpy(dtype=float)),
                "first_failure": str(bad["message"].iloc[0]) if len(bad) else "",
            })
    return rows


#: the metrics compared per draw, each lower-is-better: the late error, the chattering, the energy
PAIRED_METRICS = ("max_e", "tv", "energy")


def shared_draws(frame, a, b, g):
    """``(x, y)``: the rows of the points (cases) ``a`` and ``b`` in group ``g``, indexed by draw
    (``sample``), on the draws both have."""
    x = frame[(frame["case"] == a) & (frame["grid_index"] == g)].set_index("sample")
    y = frame[(frame["case"] == b) & (frame["grid_index"] == g)].set_index("sample")
    common = x.index.intersection(y.index)
    return x.loc[common], y.loc[common]


def paired_metrics(x, y, lost_above=None):
    """``{metric: Paired fields and verdict}`` of ``x`` against ``y`` (:func:`shared_draws`) for each
    of :data:`PAIRED_METRICS`, on the draws both kept (:func:`fuzzadapt.outputs.paired.paired`)."""
    from ..outputs.paired import paired

    ok = kept(x, lost_above) & kept(y, lost_above)
    out = {}
    for m in PAIRED_METRICS:
        result = paired(x[m].to_numpy(dtype=float), y[m].to_numpy(dtype=float), ok)
        out[m] = result.as_row() | {"verdict": result.verdict()}
    return out


def paired_rows(frame, controllers, references, grid, lost_above=None):
    """One row per reference, other controller and group: ``runs`` (the draws both have),
    ``pairs`` (the draws both kept), ``metrics`` (``{metric: Paired fields and verdict}`` for each of
    :data:`PAIRED_METRICS` on those draws, :func:`fuzzadapt.outputs.paired.paired`) and the draws by whether each was
    kept (:func:`kept`: ``both``, ``only_controller``, ``only_reference``, ``neither``,
    ``bounded_p``, the exact McNemar p-value)."""
    from ..outputs.paired import bounded_pairs

    rows = []
    for ref in references:
        for g, text in groups(frame, grid):
            for c in controllers:
                if c.name == ref:
                    continue
                x, y = shared_draws(frame, c.name, ref, g)
                if not len(x):
                    continue
                metrics = paired_metrics(x, y, lost_above)
                counts = bounded_pairs(kept(x, lost_above), kept(y, lost_above))
                ok = kept(x, lost_above) & kept(y, lost_above)
                rows.append({"reference": ref, "controller": c.name, "label": c.label, "group": text,
                             "grid_index": g, "direction": direction_json(x["direction"].iloc[0]), "runs": int(len(x)),
                             "pairs": int(ok.sum()), "metrics": metrics, "both": counts["both"],
                             "only_controller": counts["a_only"], "only_reference": counts["b_only"],
                             "neither": counts["neither"], "bounded_p": counts["p_value"]})
    return rows
