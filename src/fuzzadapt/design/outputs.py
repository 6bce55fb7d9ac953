"""What ``fuzzadapt design`` writes: ``designed.toml`` (a scenario ``fuzzadapt run`` takes as it
is), ``design.md`` (what was chosen and why, validated against the preset and the paper's laws)
and, with ``--docs``, the generated region ``design-<name>`` of a Markdown file. The two files are
written together (:func:`write_design`): a write that fails (a full disk) leaves both as they
were, never a new ``designed.toml`` beside the ``design.md`` of an earlier design."""

import math
import os

from ..errors import ConfigError

__all__ = ["designed_toml", "design_markdown", "write_design", "docs_region", "region_name", "load_text"]


def _g(x, digits=3):
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "-"
    return f"{x:.{digits}g}" if isinstance(x, float) else str(x)


def load_text():
    """``uptime``'s load averages (1, 5, 15 min) of this machine, as text, or ``"-"``."""
    try:
        one, five, fifteen = os.getloadavg()
    except OSError:
        return "-"
    return f"{one:.2f}, {five:.2f}, {fifteen:.2f} ({os.cpu_count()} cores)"


def _name(result):
    base = str(result.start.get("name", "plant"))
    return f"{base}-designed"


def region_name(result):
    """The ``--docs`` region a design fills: ``design-<name>`` (the plant file's name)."""
    return f"design-{result.start.get('name', 'plant')}"


def _controller_lines(tables, keys=("lambda", "k1", "gamma1", "gamma0", "sigma", "robust", "robust_width")):
    c = tables["controller"]
    out = []
    for key in keys:
        value = c.get(key)
        out.append((key, value))
    mods = c.get("modifications", {})
    for key in ("deadzone", "zeta_gain", "zeta_limit", "zeta_deadzone"):
        if key in mods:
            out.append((f"modifications.{key}", mods[key]))
    return out


def _short(value):
    if isinstance(value, list):
        if value and all(v == value[0] for v in value):
            return f"{_g(float(value[0]), 4)} (each)" if isinstance(value[0], (int, float)) else str(value[0])
        return "[" + ", ".join(_g(float(v), 4) for v in value) + "]"
    if isinstance(value, float):
        return _g(value, 4)
    return "-" if value is None else str(value)


def designed_toml(result):
    """The text of ``designed.toml``: the chosen configuration's tables, whole (no ``base``: it runs
    as it is wherever it is copied), with a header saying how it was chosen."""
    import tomli_w

    from .core import chosen_tables

    tables = dict(chosen_tables(result))
    tables["name"] = _name(result)
    tables["title"] = f"{result.start.get('name', result.label)}: controller 1 by fuzzadapt design ({result.chosen})"
    for key in ("paper", "figure"):
        tables.pop(key, None)
    v = result.validation[result.chosen]
    s = result.settings
    head = [f"# Designed by `fuzzadapt design {result.label} --dt {s.dt:g} --budget {s.budget_s:g}s"
            f"{_directions_option(result)}`: {result.chosen}, from the preset `{result.preset}` "
            "(fuzzadapt.config.presets).",
            f"# {directions_line(result)}",
            f"# Validation: {v['bounded']} of {v['runs']} held-out runs bounded over {s.validate_horizon:g} s "
            f"(directions {result.facts['directions']}), late max |e| median {_g(v['median_max_e'])}, worst "
            f"{_g(v['worst_max_e'])} (last {s.late:g} s). See design.md.",
            "# Every controller value is written out: the file does not depend on the preset's rules."]
    if result.tuned_values and result.chosen.startswith("designed"):
        for prm in result.params:
            head.append(f"#   {prm.path} tuned in [{_short(prm.value(prm.low))}, {_short(prm.value(prm.high))}] "
                        f"(the preset's {_short(prm.start)} x [1/8, 4], log) -> {_short(result.tuned_values[prm.path])}")
    order = ["name", "title"] + [k for k in tables if k not in ("name", "title")]
    try:
        body = tomli_w.dumps({k: tables[k] for k in order})
    except (TypeError, ValueError) as exc:
        raise ConfigError(f"designed.toml: the tables cannot be written as TOML ({exc})") from None
    return "\n".join(head) + "\n\n" + body


def _signs(pattern):
    return f"{pattern:+d}" if isinstance(pattern, int) else ",".join(f"{d:+d}" for d in pattern)


def _directions_option(result):
    """`` --directions ...`` as the command was given it (nothing for the default)."""
    if not result.facts.get("directions_given"):
        return ""
    return "".join(f" --directions {_signs(d)}" for d in result.facts["directions"])


def directions_line(result):
    """The sentence that says which sign patterns of D the design covers, and why."""
    from ..outputs.directions import direction_words

    f = result.facts
    words = ", ".join(_pattern(direction_words(d)) for d in f["directions"])
    line = f"Sign patterns of D designed and validated for: {words} ({f['covered']})"
    if f.get("directions_given"):
        line += "; a pattern not listed is not designed for"
    elif f.get("file_direction") is not None:
        line += (f"; the file's `[plant] direction = {f['file_direction']}` is the simulated plant's, not knowledge "
                 "the controller has: use --directions to restrict the design")
    return line + "."


def screen_line(result):
    """What the long-run screen of each generation's best found (:func:`~.search.run_search`)."""
    search = result.search
    if search is None or not search.screens:
        return ""
    runs = search.screens[0][1]
    failed = [sc for sc in search.screens if sc[0] < sc[1]]
    text = (f"Long-run screen: each generation's best also ran {runs} draw{'s' if runs > 1 else ''} (one per sign "
            f"pattern) over {result.settings.validate_horizon:g} s; ")
    if not failed:
        return text + f"all {len(search.screens)} stayed bounded."
    return text + (f"{len(failed)} of {len(search.screens)} diverged there and were failed before the search went on "
                   f"(first: {failed[0][2]}).")


def budget_line(result):
    """How the budget was planned (:mod:`.plan`) and kept: the measured costs, the planned phases,
    the command's wall time against the budget."""
    f, s = result.facts, result.settings
    plan = f.get("plan")
    if not plan:
        return ""
    return (f"Budget {s.budget_s:g} s, the whole command's: planned from the preset's ranges runs "
            f"({f['per_sample_s'] * 1e6:.2f} us a compiled sample, {f['compile_s']:.1f} s a compilation): "
            f"training runs {plan['start_s']:.0f} s, a generation {plan['measured_generation_s']:.0f} s, "
            f"the validation {plan['measured_validation_s']:.0f} s (measured on the training runs); "
            f"the command took {f['wall_s']:.0f} s ({f['wall_s'] / s.budget_s:.2f}x the budget: search "
            f"{f['tune_s']:.0f} s, validation {f['validation_s']:.0f} s).")


def _pattern(words):
    """A direction's words as D (``"paper"`` is D = I, ``"reversed"`` D = -I)."""
    return {"paper": "D = I", "reversed": "D = -I"}.get(words, words)


def structure_line(result):
    """The chosen controller's size: its rules, its state, and a warning past
    :data:`~.core.RULES_WARNING` rules."""
    from .core import RULES_WARNING

    st = result.facts.get("structure")
    if not st:
        return ""
    line = (f"The chosen controller: {' + '.join(str(r) for r in st['rules'])} rules, an adaptive state of "
            f"{st['state_entries']} entries ({st['state_bytes'] / 1024:.1f} KiB in float64); its C memory and stack: "
            "`fuzzadapt export designed.toml --report`.")
    if sum(st["rules"]) > RULES_WARNING:
        line += (f" **{sum(st['rules'])} rules**: every sample evaluates each of them and the exported step's stack "
                 "grows with them; fewer inputs per fuzzy system (`[[controller.fuzzy]] inputs`) or fewer sets "
                 "make a smaller controller.")
    return line


def _share(x):
    return "-" if x is None else f"{x:.0%}"


def _range_run(run):
    if not run["success"]:
        return run["message"]
    if run.get("tracks", True):
        return "bounded, tracking"
    return (f"bounded, an excursion (max abs(e) after 1 s {[_g(a) for a in run['excursion']]}, beyond the domains' "
            "half-widths): not used to widen them")


def _validation_rows(result):
    """The validation table: a row per configuration (pooled), then a row per sign pattern of D
    under it (a pooled median can hide a pattern the configuration loses)."""
    rows = ["| configuration | sign pattern | bounded (of held-out) | late max abs(e), median | worst | worst max abs(v) "
            "| at the limit, median / worst | first failure |", "|---|---|---|---|---|---|---|---|"]

    def line(name, pattern, v):
        fail = (v["first_failure"] or "-").replace("|", "/")
        return (f"| {name} | {pattern} | {v['bounded']} of {v['runs']} ({v['share']:.0%}) | {_g(v['median_max_e'])} | "
                f"{_g(v['worst_max_e'])} | {_g(v['worst_max_v'])} | {_share(v.get('median_sat'))} / "
                f"{_share(v.get('worst_sat'))} | {fail[:90]} |")

    for name, v in result.validation.items():
        mark = " **(chosen)**" if name == result.chosen else ""
        by = v.get("by_direction", {})
        rows.append(line(f"{name}{mark}", _pattern(next(iter(by))) if len(by) == 1 else "all", v))
        if len(by) > 1:
            rows += [line("", _pattern(d), group) for d, group in by.items()]
    return rows


def _values_rows(result):
    columns = [("preset `" + result.preset + "`", result.start)]
    if result.tuned_tables is not None:
        columns.append(("tuned", result.tuned_tables))
    columns += [("paper's laws (preset `paper`)", result.paper)] + [(f"`{n}`", t) for n, t in result.compared]
    values = [dict(_controller_lines(t)) for _, t in columns]
    rows = ["| value | " + " | ".join(name for name, _ in columns) + " |", "|---" * (len(columns) + 1) + "|"]
    for key in values[0]:
        rows.append(f"| `{key}` | " + " | ".join(_short(v.get(key)) for v in values) + " |")
    domains = [_domains(t) for _, t in columns]
    rows.append("| fuzzy domains | " + " | ".join(domains) + " |")
    return rows


def _domains(tables):
    """The fuzzy intervals of a controller, short: each distinct interval once, in order."""
    seen = []
    for table in tables["controller"].get("fuzzy", []):
        for name, (lo, hi) in zip(table["inputs"], table["intervals"]):
            text = f"{name} [{_g(float(lo))}, {_g(float(hi))}]"
            if text not in seen:
                seen.append(text)
    return ", ".join(seen)


def summary_lines(result):
    """The lines of the ``--docs`` region (and the start of ``design.md``): the sign patterns of D
    designed for, the plant, the settings, the timing and load, the values and the validation table."""
    s, f, t = result.settings, result.facts, result.train
    search = result.search
    gens = len(search.generations) if search is not None else 0
    trials = len(search.trials) if search is not None else 0
    failed = sum(tr.value is None for tr in search.trials) if search is not None else 0
    lines = [directions_line(result), "",
             f"Plant `{result.label}`; dt = {s.dt:g} s; preset `{result.preset}`; budget {s.budget_s:g} s; "
             f"{f['engine']}; load average {f['load']} at the start.",
             "",
             (f"Search: {gens} generations of 8 ({trials} candidates, {failed} failed) on {t['n_runs']} training runs "
              f"of {t['horizon']:g} s in {f['tune_s']:.0f} s (stopped: {search.stopped if search else '-'}); "
              if s.search else "No search (`--no-search`); ")
             + f"validation of {len(result.validation)} configurations on {f['held_out']} held-out runs of {s.validate_horizon:g} s in "
             f"{f['validation_s']:.0f} s; {f['wall_s']:.0f} s in all. "
             + (f"Chosen: {result.chosen} ({result.reason})." if result.chosen else f"**Nothing chosen**: {result.reason}."),
             ""]
    return lines + _values_rows(result) + [""] + _validation_rows(result)


def design_markdown(result):
    """The text of ``design.md``."""
    s, sc = result.settings, result.scales
    lines = [f"# fuzzadapt design: {result.label}", ""]
    lines += summary_lines(result)
    lines += ["", "## The plant's scales (what the preset is a function of)", "",
              f"- outputs p = {sc['p']}, relative degrees {list(sc['relative_degrees'])}; reference sampled over "
              f"[0, {sc['horizon']:g}] s",
              f"- state centres {[_g(x) for x in sc['centers']]}, half-ranges {[_g(x) for x in sc['halves']]} "
              f"(domains: centre +- 2 half-ranges)",
              f"- bandwidth omega {[_g(x) for x in sc['omega']]} rad/s; S scale {[_g(x) for x in sc['s_scale']]}; "
              f"v scale {[_g(x) for x in sc['v_scale']]}",
              f"- input gain: singular values of G(x) in [{_g(sc['sigma_min'])}, {_g(sc['sigma_max'])}] over the "
              f"domain, actuator slopes b = {[_g(x) for x in sc['b']]}, kappa = b sqrt(sigma_min sigma_max) = "
              f"{_g(sc['kappa'])}",
              f"- noise on the state {[_g(x) for x in sc['noise_std']]}; dt = {sc['dt']:g} s",
              "", "## Check", ""]
    lines += [f"- {r.verdict} {r.check} ({r.assumption}): {r.message}" for r in result.check]
    rg = result.ranges
    lines += ["", "## Ranges", "",
              f"The preset run for {rg['seconds']:g} s from the file's x0 in each direction: "
              + "; ".join(f"direction {r['direction']}: {_range_run(r)}" for r in rg["runs"]) + "."]
    if rg.get("seen_x"):
        lines.append(f"States seen after 1 s: {[[_g(a), _g(b)] for a, b in rg['seen_x']]}; v seen: "
                     f"{[[_g(a), _g(b)] for a, b in rg['seen_v']]}.")
    if rg.get("widened"):
        for w in rg["widened"]:
            lines.append(f"- fuzzy[{w['fuzzy']}] input {w['input']}: {w['from']} widened to {w['to']}")
    else:
        lines.append("No fuzzy interval needed widening: the preset's domains hold what the runs visited.")
    if not s.search:
        lines += ["", "## Training", "", "No search (`--no-search`): the preset was validated as it is, without "
                  "training runs.", "", budget_line(result)]
    else:
        lines += _training_lines(result)
    lines += ["", "## Validation", "", structure_line(result), "",
              f"{result.facts['held_out']} held-out runs of {s.validate_horizon:g} s (other draws of the same boxes, "
              f"seed {s.seed + 1000}); late max abs(e) over the last {s.late:g} s of the bounded runs; a candidate "
              f"passes with at least {s.min_bounded:.0%} of the runs bounded and its runs at the actuator's limit "
              f"for at most {s.max_limit_share:.0%} of the late window (median; the search's bound on every run).", ""]
    lines += _validation_rows(result)
    return "\n".join(lines) + "\n"


def _training_lines(result):
    """design.md's training section: the training set, the cost, the preset on it, the screen, the
    budget and the tuned values."""
    t = result.train
    lines = ["", "## Training", "",
              f"{t['n_runs']} runs of {t['horizon']:g} s: directions {result.facts['directions']} "
              f"({result.facts.get('covered', '')}) x "
              f"{t['n_runs'] // len(result.facts['directions'])} Latin-hypercube draws of "
              + ", ".join(f"`{p}` in [{_g(a, 4)}, {_g(b, 4)}]" for p, (a, b) in sorted(t["boxes"].items())) + ".",
              f"Cost per run: `{t['cost']}` (each term over the preset's own mean, so the plant's units drop out); "
              f"mean over the runs; every run bounded" + (f", max abs(v) <= {_g(t['max_v'], 4)} (4x the preset's)"
                                                          if t["max_v"] else "") + ".",
              f"The preset on the training set: {t['start']['bounded']} of {t['start']['runs']} bounded "
              f"({t['start_s']:.1f} s, compilation included).",
              "", screen_line(result), "", budget_line(result),
              "", "Tuned values (a factor in [1/8, 4] on the preset's value, log; a list scaled as a whole):", ""]
    for prm in result.params:
        got = result.tuned_values.get(prm.path) if result.tuned_values else None
        lines.append(f"- `{prm.path}`: the preset's {_short(prm.start)} -> {_short(got)}")
    return lines


def write_design(out, result):
    """``out/designed.toml`` and ``out/design.md`` of ``result``, together (:func:`fuzzadapt.io.write_texts`);
    returns their paths."""
    from ..io import write_texts

    files = {out / "designed.toml": designed_toml(result), out / "design.md": design_markdown(result)}
    write_texts(files)
    return list(files)


def docs_region(result):
    """``{region name: lines}`` for :func:`fuzzadapt.outputs.regions.fill_regions`."""
    return {region_name(result): summary_lines(result)}
