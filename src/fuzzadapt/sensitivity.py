"""How Example 2's reproduction depends on the values the paper leaves out (delays, x(0)).

A grid over the delay level (mean tau with +-50 % sinusoidal variation) and two initial states;
each cell is the max |e_i| over [5, 10] s and whether the run stayed bounded.
"""

import math

from .config import parse_scenario, scenario_data
from .metrics import max_abs
from .runner import run_scenario

__all__ = ["DELAY_LEVELS", "INITIAL_STATES", "delay_sensitivity", "sensitivity_section"]

# (mean, amplitude, omega): +-50 % around the mean; omega keeps tau' <= 0.5 < 1 (Assumption 8)
DELAY_LEVELS = ((0.1, 0.05, 1.0), (1.0, 0.5, 1.0), (2.0, 1.0, 0.5))
INITIAL_STATES = ((0.5, 0.0, 0.5, 0.0), (1.0, 0.0, -1.0, 0.0))


def _variant(name, level, x0):
    data, label = scenario_data(name)
    mean, amp, omega = level
    data["delay"] = data["delay"] | {"mean": [mean] * 2, "amplitude": [amp] * 2, "omega": [omega] * 2}
    data["plant"] = data["plant"] | {"x0": list(x0)}
    return parse_scenario(data, label)


def delay_sensitivity(names, levels=DELAY_LEVELS, initial_states=INITIAL_STATES, progress=None):
    """Rows ``{scenario, tau, x0, bounded, max_e, message}`` for each combination."""
    rows = []
    for name in names:
        for level in levels:
            for x0 in initial_states:
                r = run_scenario(_variant(name, level, x0), progress=progress)
                rows.append({
                    "scenario": name,
                    "tau": level,
                    "x0": list(x0),
                    "bounded": r.success,
                    "max_e": [float(v) for v in max_abs(r, r.e, 5.0, 10.0)],
                    "message": r.message,
                })
    return rows


def sensitivity_section(rows):
    """Markdown lines for report.md."""
    lines = [
        "## Example 2: sensitivity to the values the paper leaves out",
        "",
        "The paper gives neither the delays nor x(0) of Example 2. Each cell: max |e_1|, |e_2| over [5, 10] s "
        "and whether the run stayed bounded (paper's gains, dt = 1e-4 s). "
        "Delays tau_1 = m + a sin(w t), tau_2 = m + a cos(w t), a = m/2 (+-50 %).",
        "",
    ]
    x0s = sorted({tuple(r["x0"]) for r in rows})
    header = "| scenario | tau: mean, +-amplitude, omega | " + " | ".join(f"x(0) = {list(x)}" for x in x0s) + " |"
    lines += [header, "|" + "---|" * (2 + len(x0s))]
    keys = []
    for r in rows:
        key = (r["scenario"], tuple(r["tau"]))
        if key not in keys:
            keys.append(key)
    for scenario, tau in keys:
        cells = []
        for x in x0s:
            row = next(r for r in rows if r["scenario"] == scenario and tuple(r["tau"]) == tau and tuple(r["x0"]) == x)
            if row["bounded"] and not any(math.isnan(v) for v in row["max_e"]):
                cells.append(f"{row['max_e'][0]:.2e}, {row['max_e'][1]:.2e} (bounded)")
            else:
                cells.append(f"unbounded: {row['message']}")
        lines.append(f"| {scenario} | {tau[0]:g} s, +-{tau[1]:g} s, {tau[2]:g} rad/s | " + " | ".join(cells) + " |")
    return lines
