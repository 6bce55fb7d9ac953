"""``metrics.json`` and ``report.md`` for the reproduction of the paper's figures."""

import json
from pathlib import Path

from .metrics import paper_metrics
from .simulation.result import atomic_write

__all__ = ["CLAIMS", "reproduction_metrics", "write_metrics", "write_report", "study_markdown"]

# What the paper's figures show, and the project's measurable reading of it (issue thresholds).
CLAIMS = {
    "robot-deadzone": ("Fig. 1: errors bounded and converging to zero; v bounded",
                       {"e0": 0.5, "max_e": 3e-3, "max_edot": 3e-2, "max_v": 30.0}),
    "robot-backlash": ("Fig. 2: errors bounded and converging to zero; v bounded",
                       {"e0": 0.5, "max_e": 3e-3, "max_edot": 3e-2, "max_v": 30.0}),
    "delay-deadzone": ("Fig. 3: errors bounded and converging to zero; v bounded",
                       {"e0": 0.5, "max_e": 6e-3, "max_edot": 8e-2, "max_v": 80.0}),
    "delay-backlash": ("Fig. 4: errors bounded and converging to zero; v bounded",
                       {"e0": 0.5, "max_e": 6e-3, "max_edot": 8e-2, "max_v": 80.0}),
}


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
    atomic_write(path, lambda tmp: Path(tmp).write_text(json.dumps(metrics, indent=2) + "\n"))


def _fmt(values):
    return ", ".join(f"{v:.3g}" for v in values)


def _verdict(value, bound, exact=False):
    if exact:
        return "yes" if all(abs(v - bound) < 1e-9 for v in value) else "no"
    return "yes" if all(v <= bound for v in value) else "no"


def write_report(metrics, path, extra_sections=()):
    """A table of the measured metrics beside the paper's claims."""
    lines = [
        "# Reproduction of the paper's simulations",
        "",
        "Each row is one scenario run as shipped (the paper's parameters, dt and horizon from the file).",
        "Errors are e_i = y_di - y_i; windows: errors over [5, 10] s, control over [0.5, 10] s (panel (d)).",
        "",
        "| scenario | figure | paper's claim | success | abs(e_i(0)) | max abs(e_i), 5-10 s | max abs(e_i'), 5-10 s | max abs(v_i), 0.5-10 s | within thresholds |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for name, m in metrics.items():
        claim, thr = CLAIMS.get(name, ("", {}))
        if m["success"] and thr:
            ok = all([
                _verdict(m["e0"], thr["e0"], exact=True), _verdict(m["max_e"], thr["max_e"]),
                _verdict(m["max_edot"], thr["max_edot"]), _verdict(m["max_v"], thr["max_v"]),
            ])
            verdict = ("yes" if ok else "no") + f" (e0 = {thr['e0']}, e <= {thr['max_e']:g}, e' <= {thr['max_edot']:g}, v <= {thr['max_v']:g})"
        else:
            verdict = "no: " + m["message"] if not m["success"] else "-"
        lines.append(
            f"| {name} | {m.get('figure') or '-'} | {claim} | {m['success']} | {_fmt(m['e0'])} | {_fmt(m['max_e'])} | "
            f"{_fmt(m['max_edot'])} | {_fmt(m['max_v'])} | {verdict} |"
        )
    lines += ["", "Run settings and adaptive states:", "",
              "| scenario | dt [s] | final zeta | final k0 | compile [s] | run [s] |", "|---|---|---|---|---|---|"]
    for name, m in metrics.items():
        lines.append(
            f"| {name} | {m['dt']:g} | {m.get('zeta_final', float('nan')):.4g} | {_fmt(m.get('k0_final', []))} | "
            f"{m['timing'].get('compile_s', 0):.2f} | {m['timing'].get('run_s', 0):.2f} |"
        )
    for section in extra_sections:
        lines += [""] + list(section)
    text = "\n".join(lines) + "\n"
    atomic_write(path, lambda tmp: Path(tmp).write_text(text))


def _num(x, fmt=".2e"):
    return "-" if x is None else format(x, fmt)


def study_markdown(rows, horizon):
    """``study.md``: one table per robust option, a row per scenario x direction x Nussbaum x dt."""
    from .study import last_window

    last = last_window(horizon)
    lines = [
        "# Study: the design beyond the paper's 10 seconds",
        "",
        f"Horizon {horizon:g} s. For each run: bounded or diverged (with the time), max |e_i| over the last "
        f"{last:g} s, max |v_i| after the first second, the final zeta, and chattering (total variation of v per "
        f"second over the last {last:g} s, on the 1 kHz record). Regenerate with `fuzzadapt study`.",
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


def direction_section(names, samples=1000, seed=0):
    """Markdown lines: the control direction D of each scenario's plant (Lemma 1), by
    :func:`~fuzzadapt.decomposition.control_direction`, at x(0) and over random states."""
    import jax
    import numpy as np

    from .config import build, load_scenario
    from .decomposition import control_direction

    lines = ["## Control direction D (Lemma 1) of each shipped plant", "",
             f"D = diag(sign(Delta_1), sign(Delta_2 / Delta_1), ...) from the leading principal minors of G(x), at x(0) "
             f"and at {samples} random states in [-2, 2]^n (the fuzzy systems' domain).", "",
             "| scenario | D at x(0) | D over the sampled states |", "|---|---|---|"]
    rng = np.random.default_rng(seed)
    direction = jax.jit(lambda plant, x: control_direction(plant.G(x)))
    for name in names:
        loop, x0 = build(load_scenario(name))
        d0 = np.asarray(control_direction(loop.plant.G(np.asarray(x0, dtype=float))))
        xs = rng.uniform(-2.0, 2.0, size=(samples, loop.plant.n_states))
        ds = np.asarray(jax.vmap(lambda x: direction(loop.plant, x))(xs))
        same = np.all(ds == d0[None, :])
        lines.append(f"| {name} | {d0.astype(int).tolist()} | {'the same at all sampled states' if same else 'varies: ' + str(np.unique(ds, axis=0).astype(int).tolist())} |")
    return lines
