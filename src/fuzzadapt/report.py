"""Reports: ``metrics.json`` and ``report.md`` of the reproduction, ``study.md``, and their sections.

Everything here formats results it is given; the runs are made elsewhere (:mod:`.reproduce`,
:mod:`.sensitivity`, :mod:`.study`).
"""

import math

from .claims import CLAIMS, holds
from .io import write_json, write_text
from .metrics import CHATTER_RATIO, paper_metrics

__all__ = ["reproduction_metrics", "write_metrics", "write_report", "study_markdown", "direction_section",
           "sensitivity_section", "study_paper_table", "study_count_table", "long_runs_table", "cost_table",
           "fill_regions", "sweep_markdown"]

def reproduction_metrics(runs):
    """``{name: metrics}`` for ``runs = {name: (scenario, result)}``, with the run settings."""
    out = {}
    for name, (scenario, result) in runs.items():
        m = paper_metrics(result)
        m["dt"] = result.dt
        m["figure"] = scenario.figure
        m["timing"] = {k: round(v, 4) if isinstance(v, float) else v for k, v in result.timing.items()}
        out[name] = m
    return out


def write_metrics(metrics, path):
    write_json(path, metrics, indent=2)


def _fmt(values):
    return ", ".join(f"{v:.3g}" for v in values)


def write_report(metrics, path, extra_sections=()):
    """A table of the measured metrics beside the paper's claims."""
    lines = [
        "# Reproduction of the paper's simulations",
        "",
        "Each row is one scenario run as shipped (the paper's parameters, dt and horizon from the file).",
        "Errors are e_i = y_di - y_i; windows: errors over [5, 10] s, control over [0.5, 10] s (panel (d)).",
        "Every figure but abs(e_i(0)) and max abs(e_i') comes from every sample (dt), not from the 1 kHz record.",
        "",
        "| scenario | figure | paper's claim | success | abs(e_i(0)) | max abs(e_i), 5-10 s | max abs(e_i'), 5-10 s | max abs(v_i), 0.5-10 s | within thresholds |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for name, m in metrics.items():
        claim = CLAIMS.get(name)
        if m["success"] and claim is not None:
            verdict = ("yes" if holds(m, claim) else "no") + (
                f" (e0 = {claim.e0}, e <= {claim.max_e:g}, e' <= {claim.max_edot:g}, v <= {claim.max_v:g})")
        else:
            verdict = "no: " + m["message"] if not m["success"] else "-"
        text = f"Fig. {claim.figure}: {claim.text}" if claim is not None else ""
        lines.append(
            f"| {name} | {m.get('figure') or '-'} | {text} | {m['success']} | {_fmt(m['e0'])} | {_fmt(m['max_e'])} | "
            f"{_fmt(m['max_edot'])} | {_fmt(m['max_v'])} | {verdict} |"
        )
    lines += ["", "Run settings and adaptive states:", "",
              "| scenario | dt [s] | final zeta | final k0 | compile [s] | run [s] |", "|---|---|---|---|---|---|"]
    for name, m in metrics.items():
        lines.append(
            f"| {name} | {m['dt']:g} | {m.get('zeta_final', float('nan')):.4g} | {_fmt(m.get('k0_final', []))} | "
            f"{m['timing'].get('compile_s', 0):.2f} | {m['timing'].get('run_s', 0):.2f} |"
        )
    chatter = [(name, c) for name, m in metrics.items() for c in m.get("chattering", [])]
    lines += ["", "Chattering (total variation of v_i per second over the error window beyond "
              f"{CHATTER_RATIO:g} times its peak abs(v_i), at every sample):", ""]
    if chatter:
        lines += ["| scenario | output | travel per second | times the peak | mean spread within 1 ms |", "|---|---|---|---|---|"]
        lines += [f"| {name} | v{c['output']} | {c['rate']:.3g} | {c['ratio']:.3g} | {c['band']:.3g} |" for name, c in chatter]
    else:
        lines.append("none.")
    for section in extra_sections:
        lines += [""] + list(section)
    write_text(path, "\n".join(lines) + "\n")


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
                  f"| scenario | direction | N | dt [s] | outcome | max abs(e), last {last:g} s | max abs(v), t > 1 s | final zeta | chattering [1/s] |",
                  "|---|---|---|---|---|---|---|---|---|"]
        for r in sub:
            outcome = "bounded" if r["bounded"] else f"diverged at {r['t_end']:.2f} s"
            lines.append(
                f"| {r['scenario']} | {'+' if r['direction'] > 0 else '-'} | {r['nussbaum']} | {r['dt']:g} | {outcome} | "
                f"{_num(r['max_e_last'])} | {_num(r['max_v'], '.3g')} | {_num(r['zeta_final'], '.3g')} | "
                f"{_num(r['chattering'], '.3g')} |"
            )
        lines.append("")
    return "\n".join(lines)


def direction_section(rows, samples=1000):
    """Markdown lines: the control direction D of each scenario's plant (Lemma 1), from the rows of
    :func:`~fuzzadapt.reproduce.control_directions`."""
    lines = ["## Control direction D (Lemma 1) of each shipped plant", "",
             f"D = diag(sign(Delta_1), sign(Delta_2 / Delta_1), ...) from the leading principal minors of G(x), at x(0) "
             f"and at {samples} random states in [-2, 2]^n (the fuzzy systems' domain).", "",
             "| scenario | D at x(0) | D over the sampled states |", "|---|---|---|"]
    for row in rows:
        same = row["over_samples"] == [row["at_x0"]]
        found = "the same at all sampled states" if same else "varies: " + str(row["over_samples"])
        lines.append(f"| {row['scenario']} | {row['at_x0']} | {found} |")
    return lines


def sensitivity_section(rows):
    """Markdown lines for report.md: Example 2's sensitivity to the delays and x(0)
    (rows of :func:`~fuzzadapt.sensitivity.delay_sensitivity`)."""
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


# --- the generated tables of docs/robustness.md --------------------------------------------------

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
        if (r["scenario"], r["direction"]) not in keys:
            keys.append((r["scenario"], r["direction"]))
    for scenario, direction in keys:
        label = "paper (D = I)" if direction > 0 else "reversed (D = -I)"
        cells = [_cell(next((r for r in sub if r["scenario"] == scenario and r["direction"] == direction
                             and r["nussbaum"] == n and r["dt"] == dt), None)) for n, dt in cols]
        lines.append(f"| {scenario} | {label} | " + " | ".join(cells) + " |")
    return lines


def study_count_table(rows, max_e=1e-2):
    """Per option and Nussbaum function x dt: runs bounded with max |e_i| <= ``max_e`` over the
    closing window (and, in brackets, runs bounded at all)."""
    cols = [(n, dt) for dt in sorted({r["dt"] for r in rows}) for n in sorted({r["nussbaum"] for r in rows})]
    options = []
    for r in rows:
        if r["option"] not in options:
            options.append(r["option"])
    lines = ["| option | " + " | ".join(f"{n}, {dt:.0e}".replace("e-0", "e-") for n, dt in cols) + " |",
             "|---|" + "---|" * len(cols)]
    for option in options:
        cells = []
        for n, dt in cols:
            sub = [r for r in rows if r["option"] == option and r["nussbaum"] == n and r["dt"] == dt]
            good = sum(1 for r in sub if r["bounded"] and r["max_e_last"] is not None and r["max_e_last"] <= max_e)
            cells.append(f"{good} ({sum(r['bounded'] for r in sub)} bounded)")
        lines.append(f"| `{option}` | " + " | ".join(cells) + " |")
    return lines


def long_runs_table(rows):
    """The recommended configurations over their horizon (rows of
    :func:`~fuzzadapt.long_runs.long_run_rows`)."""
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
    """Paper vs ``-robust`` on the paper's 10 s (rows of :func:`~fuzzadapt.long_runs.cost_rows`)."""
    lines = ["| scenario | paper: max abs(e), 5-10 s | -robust: max abs(e), 5-10 s | paper: chattering of v, 5-10 s [1/s] "
             "| -robust: chattering [1/s] |", "|---|---|---|---|---|"]
    for base in dict.fromkeys(r["scenario"] for r in rows):
        paper = next(r for r in rows if r["name"] == base)
        robust = next(r for r in rows if r["name"] == f"{base}-robust")
        lines.append(f"| {base} | {_num(paper['max_e'])} | {_num(robust['max_e'])} | {_num(paper['chattering'])} | "
                     f"{_num(robust['chattering'], '.3g')} |")
    return lines


def check_regions(docs, regions):
    """A ``--docs`` file must be a file holding every generated region named in ``regions``
    (checked before anything runs); ``docs`` None passes."""
    from pathlib import Path

    from .errors import ConfigError

    if docs is None:
        return
    path = Path(docs)
    if not path.is_file():
        raise ConfigError(f"--docs: `{docs}` is not a file")
    text = path.read_text()
    for name in regions:
        if not _region_pattern(name).search(text):
            raise ConfigError(f"--docs: `{docs}` has no generated region `{name}` (<!-- generated: {name} --> ... "
                              f"<!-- end: {name} -->)")


def _region_pattern(name):
    """The generated region ``name``: its opening marker (the name followed by a space or the
    marker's end, so that ``a`` is not ``a-b``), its body and its closing marker."""
    import re

    return re.compile(rf"(<!-- generated: {re.escape(name)}(?=\s|-->)[^>]*-->\n)(.*?)(<!-- end: {re.escape(name)} -->)",
                      re.S)


def fill_regions(path, regions):
    """Replace the generated regions of a Markdown file, each between
    ``<!-- generated: NAME ... -->`` and ``<!-- end: NAME -->``, by ``regions[NAME]`` (lines).

    A region named here but missing from the file is a :class:`ConfigError`; the file is
    rewritten atomically.
    """
    from pathlib import Path

    from .errors import ConfigError

    text = Path(path).read_text()
    for name, lines in regions.items():
        pattern = _region_pattern(name)
        if not pattern.search(text):
            raise ConfigError(f"{path}: no generated region `{name}` (<!-- generated: {name} --> ... <!-- end: {name} -->)")
        body = "\n".join(lines) + "\n"
        text = pattern.sub(lambda m: m.group(1) + body + m.group(3), text, count=1)
    write_text(path, text)


# --- campaigns -----------------------------------------------------------------------------------

def _value_text(v):
    if isinstance(v, float):
        return f"{v:.4g}"
    if hasattr(v, "tolist"):
        v = v.tolist()
    return str(v)


def _band_text(frame):
    bands = sorted(set(frame["band"].tolist())) if "band" in frame.columns else []
    return ", ".join(f"{b:g}" for b in bands) or "?"


def sweep_markdown(spec, frame, info, figures):
    """``sweep.md``: what ran (spec, counts, wall time, engine), the figures, a table by grid point."""
    import numpy as np

    n, ok = len(frame), int(frame["success"].sum())
    window = spec.window or "the default (the last 20 s, or the second half of a shorter run)"
    lines = [
        f"# Campaign: {spec.source}", "",
        f"Base scenario `{spec.base}`; horizon {spec.horizon or 'as in the scenario'} s; dt "
        f"{spec.dt or 'as in the scenario'}; judging window {list(window) if spec.window else window}.",
        f"Grid: {'; '.join(f'`{p}` in ' + ', '.join(map(_value_text, v)) for p, v in spec.grid) or 'none'}.",
        (f"Monte-Carlo: {spec.samples} draws ({spec.method}, seed {spec.seed}) per grid point of "
         + ", ".join(f"`{p}` ~ {name}{list(args)}" for p, name, args in spec.random) + ".") if spec.random else
        "No Monte-Carlo draws.",
        "",
        f"**{n} runs: {ok} bounded, {n - ok} diverged.** Engine: {info['engine']}; wall time "
        f"{info['wall_s']:.1f} s for the {info['computed']} runs computed in this call "
        f"({n - info['computed']} read from the stored table).", "",
        "Metrics per run (columns of `sweep.parquet`, each per output `max_e_1`, ... and combined over the outputs; "
        "formulas, samples and units: `fuzzadapt metrics` (docs/metrics.md of fuzzadapt) and the Parquet schema): "
        "`max_e`, `rms_e`, `tv` in the judging window; `max_v` after 1 s (NaN for a run that ended before); `iae`, "
        "`ise`, `itae`, `energy` over the run; the transient `peak_e`, `peak_v`, `overshoot`, `enter_time` and "
        f"`settle_time` (band +-{_band_text(frame)}) from the start; `success`, `t_diverged`, `message`, `dt`, "
        "`record_dt`, `zeta_final`, `fuzzy_outside`.", "",
    ]
    for title, name in figures:
        lines += [f"![{title}]({name})", ""]
    keys = (["case"] if "case" in frame.columns else []) + ["grid_index"]
    head = "| case " if "case" in frame.columns else ""
    lines += ["## By case and grid point" if head else "## By grid point", "",
              f"{head}| grid point | runs | bounded | max_e: median | max_e: worst | peak_e: median | max_v: worst "
              "| ise: median |", "|---" * (9 if head else 8) + "|"]
    for key, sub in frame.groupby(keys, sort=False):
        values = ", ".join(f"{p} = {_value_text(sub.iloc[0][p])}" for p, _ in spec.grid) or "-"
        good = sub[sub["success"]]

        def stat(fn, column):
            data = good[column].to_numpy(dtype=float)
            data = data[np.isfinite(data)]
            return f"{fn(data):.3e}" if data.size else "-"

        case = f"| {sub.iloc[0]['case']} " if head else ""
        lines.append(f"{case}| {values} | {len(sub)} | {int(sub['success'].sum())} | {stat(np.median, 'max_e')} | "
                     f"{stat(np.max, 'max_e')} | {stat(np.median, 'peak_e')} | {stat(np.max, 'max_v')} | "
                     f"{stat(np.median, 'ise')} |")
    diverged = frame[~frame["success"]]
    if len(diverged):
        lines += ["", "## Diverged runs", "", "| run | values | message |", "|---|---|---|"]
        for _, r in diverged.head(50).iterrows():
            values = ", ".join(([f"case {r['case']}"] if head else []) + [f"{p} = {_value_text(r[p])}" for p in spec.varied])
            lines.append(f"| {r['index']} | {values} | {r['message']} |")
        if len(diverged) > 50:
            lines.append(f"| ... | {len(diverged) - 50} more in sweep.parquet | |")
    return "\n".join(lines) + "\n"
