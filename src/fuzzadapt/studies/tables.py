"""The studies' tables: ``study.md``, the per-case tables of docs/data/study/study.md, the long runs' and the
robust configurations' cost tables."""

from ..outputs.directions import direction_key, direction_signs, direction_words

__all__ = ["study_markdown", "study_paper_table", "study_count_table", "long_runs_table", "cost_table"]


def _direction_label(direction):
    """The paper-table's words: ``paper (D = I)``, ``reversed (D = -I)``, ``D = diag(+1, -1)``."""
    key = direction_key(direction)
    if isinstance(key, int):
        return "paper (D = I)" if key > 0 else "reversed (D = -I)"
    return direction_words(key)


def _num(x, fmt=".2e"):
    return "-" if x is None else format(x, fmt)


def study_markdown(rows, horizon):
    """``study.md``: one table per robust option, a row per scenario x direction x Nussbaum x dt."""
    last = rows[0]["window"][1] - rows[0]["window"][0] if rows else 0.5 * horizon
    lines = [
        "# Study: the design beyond the paper's 10 seconds",
        "",
        f"Horizon {horizon:g} s. For each run: bounded or diverged (with the time), max |e_i| over the last "
        f"{last:g} s, max |v_i| after the first second, the final zeta, and chattering (total variation of v per "
        f"second over the last {last:g} s), each at every sample of the loop (the campaign's in-loop metrics). "
        "Regenerate with `fuzzadapt study`.",
        "",
    ]
    options = []
    for r in rows:
        if r["option"] not in options:
            options.append(r["option"])
    for option in options:
        sub = [r for r in rows if r["option"] == option]
        ok = sum(1 for r in sub if r["bounded"])
        lines += [f"## option `{option}`: {ok} of {len(sub)} runs bounded", "",
                  f"| scenario | direction | N | dt [s] | outcome | max abs(e), last {last:g} s | max abs(v), t > 1 s | final zeta | chattering [units of v / s] |",
                  "|---|---|---|---|---|---|---|---|---|"]
        for r in sub:
            outcome = "bounded" if r["bounded"] else f"diverged at {r['t_end']:.2f} s"
            lines.append(
                f"| {r['scenario']} | {direction_signs(r['direction'])} | {r['nussbaum']} | {r['dt']:g} | {outcome} | "
                f"{_num(r['max_e_last'])} | {_num(r['max_v'], '.3g')} | {_num(r['zeta_final'], '.3g')} | "
                f"{_num(r['chattering'], '.3g')} |"
            )
        lines.append("")
    return "\n".join(lines)


def _cell(row):
    if row is None:
        return "-"
    if not row["bounded"]:
        return f"**diverged {row['t_end']:.1f} s**"
    return f"bounded, {row['max_e_last']:.1e}"


def study_paper_table(rows):
    """The laws as written (option ``paper``): a row per scenario x direction, a column per
    Nussbaum function x dt; each cell bounded with max |e_i| over the closing window, or the time
    of divergence."""
    sub = [r for r in rows if r["option"] == "paper"]
    cols = [(n, dt) for dt in sorted({r["dt"] for r in sub}) for n in sorted({r["nussbaum"] for r in sub})]
    lines = ["| scenario | direction | " + " | ".join(f"{n}, dt {dt:.0e}".replace("e-0", "e-") for n, dt in cols) + " |",
             "|---|---|" + "---|" * len(cols)]
    keys = []
    for r in sub:
        if (r["scenario"], direction_key(r["direction"])) not in keys:
            keys.append((r["scenario"], direction_key(r["direction"])))
    for scenario, direction in keys:
        label = _direction_label(direction)
        cells = [_cell(next((r for r in sub if r["scenario"] == scenario and direction_key(r["direction"]) == direction
                             and r["nussbaum"] == n and r["dt"] == dt), None)) for n, dt in cols]
        lines.append(f"| {scenario} | {label} | " + " | ".join(cells) + " |")
    return lines


def study_count_table(rows, max_e=1e-2):
    """Per option, for D = +-I (one sign for every channel, the paper's Assumption 3(a)) and for the
    mixed patterns apart, and per Nussbaum function x dt: runs bounded with max |e_i| <= ``max_e``
    over the closing window (and, in brackets, runs bounded at all), of how many."""
    cols = [(n, dt) for dt in sorted({r["dt"] for r in rows}) for n in sorted({r["nussbaum"] for r in rows})]
    options = []
    for r in rows:
        if r["option"] not in options:
            options.append(r["option"])

    def uniform(r):
        return isinstance(direction_key(r["direction"]), int)

    kinds = [(label, test) for label, test in (("D = +-I", uniform), ("mixed D", lambda r: not uniform(r)))
             if any(test(r) for r in rows)]
    lines = ["| option | directions | " + " | ".join(f"{n}, {dt:.0e}".replace("e-0", "e-") for n, dt in cols) + " |",
             "|---|---|" + "---|" * len(cols)]
    for option in options:
        for label, test in kinds:
            cells = []
            for n, dt in cols:
                sub = [r for r in rows if r["option"] == option and r["nussbaum"] == n and r["dt"] == dt and test(r)]
                good = sum(1 for r in sub if r["bounded"] and r["max_e_last"] is not None and r["max_e_last"] <= max_e)
                cells.append(f"{good} of {len(sub)} ({sum(r['bounded'] for r in sub)} bounded)")
            lines.append(f"| `{option}` | {label} | " + " | ".join(cells) + " |")
    return lines


def long_runs_table(rows):
    """The recommended configurations over their horizon (rows of
    :func:`~fuzzadapt.studies.long_runs.long_run_rows`)."""
    last = rows[0]["window"][1] - rows[0]["window"][0] if rows else 60.0
    lines = [f"| scenario | direction | dt [s] | file | bounded {rows[0]['horizon']:g} s | max abs(e), last {last:g} s "
             "| max abs(v), t > 1 s | final zeta |" if rows else "| (no runs) |",
             "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        outcome = "yes" if r["bounded"] else f"no: {r['message']}"
        lines.append(f"| {r['scenario']} | {'paper' if r['direction'] > 0 else 'reversed'} | {r['dt']:g} | `{r['name']}` | "
                     f"{outcome} | {_num(r['max_e_last'])} | {_num(r['max_v'], '.3g')} | {_num(r['zeta_final'], '.3g')} |")
    return lines


def cost_table(rows):
    """Paper vs ``-robust`` on the paper's 10 s (rows of :func:`~fuzzadapt.studies.long_runs.cost_rows`)."""
    lines = ["| scenario | paper: max abs(e), 5-10 s | -robust: max abs(e), 5-10 s | paper: chattering of v, 5-10 s [units of v / s] "
             "| -robust: chattering [units of v / s] |", "|---|---|---|---|---|"]
    for base in dict.fromkeys(r["scenario"] for r in rows):
        paper = next(r for r in rows if r["name"] == base)
        robust = next(r for r in rows if r["name"] == f"{base}-robust")
        lines.append(f"| {base} | {_num(paper['max_e'])} | {_num(robust['max_e'])} | {_num(paper['chattering'])} | "
                     f"{_num(robust['chattering'], '.3g')} |")
    return lines
