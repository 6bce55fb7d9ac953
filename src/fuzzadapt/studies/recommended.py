"""``fuzzadapt recommended``: the 1 kHz recommendations of issue 17 against its targets, and what
each of their changes bought (docs/robustness.md, "At 1 kHz: accurate and robust").

- :func:`recommended_rows`: the shipped ``recommended-*-1khz[-outside]`` campaign specs (64 draws x
  every sign pattern of D, 120 s, noise 1e-3) on the batched engine, one row per spec and direction with
  the target's verdict (:func:`target_row`), and :func:`recommended_table` its Markdown;
- :func:`ablation_rows`: the ``recommended-*-1khz-ablation`` screenings (each case one more change),
  and :func:`ablation_table`.

Each spec's campaign folder keeps its finished runs, so a second call computes nothing new.
"""

from ..outputs.directions import direction_json, direction_key, direction_words
from ..outputs.metrics import finite_or_none

__all__ = ["RECOMMENDED_SPECS", "TARGET_MAX_E", "TARGET_OUTSIDE_BOUNDED", "recommended_rows", "target_row",
           "recommended_table", "patterns_table", "ABLATION_SPECS", "ablation_rows", "ablation_table"]



#: the shipped campaign specs of issue 17's targets, with the target each is judged by
RECOMMENDED_SPECS = (
    ("recommended-robot-1khz", "inside"),
    ("recommended-robot-1khz-outside", "outside"),
    ("recommended-pendulums-1khz", "inside"),
    ("recommended-pendulums-1khz-outside", "outside"),
)
#: issue 17's targets: inside, every run bounded with late max |e| <= 5e-3; outside, >= 90 % bounded
TARGET_MAX_E = 5.0e-3
TARGET_OUTSIDE_BOUNDED = 0.9


def recommended_rows(out, specs=RECOMMENDED_SPECS, batch=64, horizon=None, progress=True):
    """Run (or resume: each spec's folder under ``out`` keeps its finished runs; a folder of another
    version of the spec is replaced) the shipped specs of
    issue 17 on the batched engine, and one row per spec and control direction: runs, bounded, the
    late max |e| (largest, median, how many within :data:`TARGET_MAX_E`), the median chattering and
    the target's verdict. ``horizon`` overrides the specs' 120 s (a screening; the table says so)."""
    import dataclasses
    from pathlib import Path

    from ..campaign import load_spec, run

    rows = []
    for name, kind in specs:
        spec = load_spec(name)
        if horizon is not None:
            w0, w1 = spec.window
            spec = dataclasses.replace(spec, horizon=float(horizon),
                                       window=(float(horizon) - (w1 - w0), float(horizon)))
        folder = Path(out) / (name if horizon is None else f"{name}-{float(horizon):g}s")
        frame = run(spec, folder, batch=batch, progress=progress, force=True)  # a changed spec: rerun
        for direction, part in frame.groupby(frame["plant.direction"].map(direction_key), sort=False):
            rows.append(target_row(name, kind, spec, direction, part))
    return rows


def target_row(name, kind, spec, direction, part):
    """One row of :func:`recommended_rows` from the runs ``part`` (a campaign table's rows) of one
    direction: ``kind`` "inside" is met when every run is bounded with late max |e| <=
    :data:`TARGET_MAX_E`, "outside" when at least :data:`TARGET_OUTSIDE_BOUNDED` of them are bounded."""
    ok = part[part["success"].astype(bool)]
    n, bounded = len(part), len(ok)
    max_e = ok["max_e"].astype(float)
    within = int((max_e <= TARGET_MAX_E).sum())
    met = (bounded == n and within == n) if kind == "inside" else bounded >= TARGET_OUTSIDE_BOUNDED * n
    return {
        "spec": name, "kind": kind, "base": spec.base, "direction": direction_json(direction), "runs": n,
        "bounded": bounded, "within": within, "horizon": spec.horizon, "window": list(spec.window),
        "max_e_max": finite_or_none(float(max_e.max())) if bounded else None,
        "max_e_median": finite_or_none(float(max_e.median())) if bounded else None,
        "tv_median": finite_or_none(float(ok["tv"].astype(float).median())) if bounded else None,
        "fuzzy_outside_max": finite_or_none(float(part["fuzzy_outside"].astype(float).max())),
        "peak_e_max": finite_or_none(float(ok["peak_e"].astype(float).max())) if bounded else None,
        "t_diverged_min": finite_or_none(float(part["t_diverged"].astype(float).min())) if bounded < n else None,
        "target_met": bool(met),
    }


def recommended_table(rows):
    """The Markdown lines of the ``targets-1khz`` region of docs/robustness.md."""
    def num(x, fmt=".2e"):
        return "-" if x is None else format(x, fmt)

    lines = ["| spec | direction | horizon [s] | bounded | late max abs(e): largest | median | within 5e-3 | "
             "median chattering [units of v / s] | peak abs(e), transient | fuzzy inputs outside (largest share) | "
             "first divergence [s] | target | met |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        target = ("all bounded, every late max abs(e) <= 5e-3" if r["kind"] == "inside"
                  else ">= 90 % bounded")
        lines.append(f"| `{r['spec']}` | {direction_words(r['direction'])} | {r['horizon']:g} | "
                     f"{r['bounded']} of {r['runs']} | {num(r['max_e_max'])} | {num(r['max_e_median'])} | "
                     f"{r['within']} of {r['runs']} | {num(r['tv_median'], '.3g')} | "
                     f"{num(r['peak_e_max'], '.3g')} | {num(r['fuzzy_outside_max'], '.2g')} | "
                     f"{num(r['t_diverged_min'], '.3g')} | {target} | "
                     f"{'yes' if r['target_met'] else '**no**'} |")
    return lines


def patterns_table(rows):
    """The Markdown lines of the ``patterns-1khz`` region of docs/robustness.md: one row per spec,
    one column per sign pattern of D (bounded runs and the largest late max |e| of each)."""
    def num(x):
        return "-" if x is None else format(x, ".2e")

    keys = list(dict.fromkeys(direction_key(r["direction"]) for r in rows))
    specs = list(dict.fromkeys(r["spec"] for r in rows))
    cell = {(r["spec"], direction_key(r["direction"])): r for r in rows}
    lines = ["| spec | " + " | ".join(direction_words(k) for k in keys) + " |", "|---" * (len(keys) + 1) + "|"]
    for spec in specs:
        cells = [(lambda r: "-" if r is None else f"{r['bounded']} of {r['runs']}, {num(r['max_e_max'])}")(
            cell.get((spec, k))) for k in keys]
        lines.append(f"| `{spec}` | " + " | ".join(cells) + " |")
    return lines


#: the shipped 20 s screenings of what each change of the recommendations buys (issue 17)
ABLATION_SPECS = ("recommended-robot-1khz-ablation", "recommended-pendulums-1khz-ablation")


def ablation_rows(out, specs=ABLATION_SPECS, batch=64, progress=True):
    """Run (or resume) the ablation specs; one row per spec, case and direction: bounded, late max
    |e| (largest and median), median chattering, with the case's ``change`` label."""
    from pathlib import Path

    from ..campaign import load_spec, run

    rows = []
    for name in specs:
        spec = load_spec(name)
        frame = run(spec, Path(out) / name, batch=batch, progress=progress, force=True)  # a changed spec: rerun
        for (case, direction), part in frame.groupby([frame["case"], frame["plant.direction"].map(direction_key)],
                                                     sort=False):
            ok = part[part["success"].astype(bool)]
            max_e = ok["max_e"].astype(float)
            rows.append({
                "spec": name, "case": case, "change": str(part["change"].iloc[0]) if "change" in part else case,
                "direction": direction_json(direction), "runs": len(part), "bounded": len(ok), "horizon": spec.horizon,
                "within": int((max_e <= TARGET_MAX_E).sum()),
                "max_e_max": finite_or_none(float(max_e.max())) if len(ok) else None,
                "max_e_median": finite_or_none(float(max_e.median())) if len(ok) else None,
                "tv_median": finite_or_none(float(ok["tv"].astype(float).median())) if len(ok) else None,
                "peak_e_max": finite_or_none(float(ok["peak_e"].astype(float).max())) if len(ok) else None,
                "peak_v_median": finite_or_none(float(ok["peak_v"].astype(float).median())) if len(ok) else None,
            })
    return rows


def ablation_table(rows):
    """The Markdown lines of the ``ablation-1khz`` region of docs/robustness.md."""
    def num(x, fmt=".2e"):
        return "-" if x is None else format(x, fmt)

    lines = ["| spec | case | change | direction | bounded | late max abs(e): largest | median | within 5e-3 | "
             "median chattering [units of v / s] | peak abs(e): largest | peak abs(v): median |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| `{r['spec']}` | `{r['case']}` | {r['change']} | "
                     f"{direction_words(r['direction'])} | {r['bounded']} of {r['runs']} | "
                     f"{num(r['max_e_max'])} | {num(r['max_e_median'])} | {r['within']} of {r['runs']} | "
                     f"{num(r['tv_median'], '.3g')} | {num(r['peak_e_max'], '.3g')} | "
                     f"{num(r['peak_v_median'], '.3g')} |")
    return lines
