"""``compare.md`` and the generated tables of ``docs/compare.md``: what ran, the tuning, the
results per controller and group, the paired comparisons against each reference, where a
reference loses, the diverged runs and, for a spec with weightings or variants, the fronts and
which front dominates which (:mod:`.front`). Every number comes from the comparison's table
(:mod:`.summary`); nothing here is written by hand."""

import math

from .spec import DEFAULT_TV_UNITS

__all__ = ["compare_markdown", "doc_regions", "results_table", "paired_table", "tuning_table", "losses_lines",
           "region_names", "fronts_table", "dominance_lines"]


def _g(x, digits=3):
    """A number for a table: ``diverged`` for inf, ``-`` for NaN or None."""
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "-"
    if isinstance(x, float) and math.isinf(x):
        return "diverged"
    return f"{x:.{digits}g}"


def _p(p):
    if p is None or (isinstance(p, float) and math.isnan(p)):
        return "-"
    return f"{p:.2g}" if p >= 1e-3 else f"{p:.1e}"


def _md(text):
    """Text from a spec file in a table cell: one line, ``|`` escaped."""
    return " ".join(str(text).split()).replace("|", "\\|")


def results_table(rows, tv_units=DEFAULT_TV_UNITS):
    """The per-controller and group table (lines); ``tv_units``: the chattering's units
    (:attr:`~.spec.CompareSpec.tv_units`)."""
    lines = ["| controller | group | tuned | bounded | kept | late max\\|e\\|: median | 90 % | worst | chattering "
             f"[{tv_units}]: median | energy: median | max \\|v\\|: largest | zeta at the end: median |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {_md(r['label'])} | {_md(r['group'])} | {'yes' if r['tuned'] else 'no'} | "
                     f"{r['bounded']} of {r['runs']} | {r['kept']} | {_g(r['max_e_median'])} | {_g(r['max_e_q90'])} | "
                     f"{_g(r['max_e_worst'])} | {_g(r['tv_median'])} | {_g(r['energy_median'])} | "
                     f"{_g(r['max_v_worst'])} | {_g(r.get('zeta_final_median'))} |")
    return lines


_METRIC_WORDS = {"max_e": "late max|e|", "tv": "chattering", "energy": "energy"}


def _ratio(m):
    """A metric's paired cells: the median ratio with its lower / higher counts, and the p-value."""
    return f"{_g(m['median_ratio'])} ({m['lower']} / {m['higher']}) | {_p(m['p_value'])}"


def paired_table(rows, reference):
    """The paired comparisons against ``reference`` (lines)."""
    lines = ["| controller | group | both kept | late max\\|e\\|: median ratio (lower / higher) | p | chattering: "
             "median ratio | p | energy: median ratio | p | kept only by it / only by the reference (McNemar p) |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        if r["reference"] != reference:
            continue
        m = r["metrics"]
        lines.append(f"| {_md(r['label'])} | {_md(r['group'])} | {r['pairs']} of {r['runs']} | {_ratio(m['max_e'])} | "
                     f"{_ratio(m['tv'])} | {_ratio(m['energy'])} | {r['only_controller']} / {r['only_reference']} "
                     f"({_p(r['bounded_p'])}) |")
    return lines


def tuning_table(tunings, spec):
    """The tuning of each tuned controller: trials, failures, best training cost, start and result
    (lines); an empty list without ``[tune]``."""
    if not tunings:
        return []
    lines = ["| controller | trials | failed | best training cost | tuned values (start -> tuned) |",
             "|---|---|---|---|---|"]
    for name, t in tunings.items():
        label = spec.point(name).label
        f = t.facts
        causes = ", ".join(f"{n} {cause}" for cause, n in f["failed_by_cause"].items())
        if t.best is None:
            values = "no trial succeeded: judged with its own values"
        else:
            values = "; ".join(f"`{p}` {_g(t.start[p], 4)} -> {_g(v, 4)}" for p, v in t.best.items())
        lines.append(f"| {_md(label)} | {f['trials']} | {f['failed']}{f' ({causes})' if causes else ''} | "
                     f"{_g(t.best_value, 4)} | {values} |")
    return lines


def losses_lines(paired_rows, references, alpha=0.05):
    """Where each reference loses (lines): the groups in which another controller has a lower late
    error, chattering or energy on the draws both kept (bounded and tracking,
    :func:`~.summary.kept`; Wilcoxon p < ``alpha``), or keeps draws the reference does not (McNemar
    p < ``alpha``)."""
    lines = []
    for ref in references:
        found = []
        for r in paired_rows:
            if r["reference"] != ref:
                continue
            reasons = []
            for metric, m in r["metrics"].items():
                if m["verdict"] == "lower":
                    reasons.append(f"lower {_METRIC_WORDS[metric]} on {m['lower']} of {m['pairs']} draws both kept "
                                   f"(median ratio {_g(m['median_ratio'])}, Wilcoxon p = {_p(m['p_value'])})")
            significant = not math.isnan(r["bounded_p"]) and r["bounded_p"] < alpha
            if r["only_controller"] > r["only_reference"] and significant:
                reasons.append(f"keeps {r['only_controller']} draws the reference loses, the reverse on "
                               f"{r['only_reference']} (McNemar p = {_p(r['bounded_p'])})")
            if reasons:
                found.append(f"- {_md(r['group'])}: **{_md(r['label'])}**: " + "; ".join(reasons) + ".")
        head = f"Against **{_md(ref)}**:"
        lines += [head] + (found or ["- no controller is significantly better in any group."]) + [""]
    return lines[:-1] if lines else lines


def _diverged_lines(rows):
    failed = [r for r in rows if r["bounded"] < r["runs"]]
    if not failed:
        return ["Every run stayed bounded."]
    lines = ["| controller | group | diverged | median time of divergence [s] | earliest divergence |",
             "|---|---|---|---|---|"]
    for r in failed:
        lines.append(f"| {_md(r['label'])} | {_md(r['group'])} | {r['runs'] - r['bounded']} of {r['runs']} | "
                     f"{_g(r['t_diverged_median'])} | {_md(r['first_failure'])} |")
    return lines


def _value(v):
    if isinstance(v, float):
        return f"{v:.4g}"
    if isinstance(v, dict):
        return "{...}"
    return repr(v)


def _conditions_text(spec, campaign):
    grid = "; ".join(f"`{p}` in " + ", ".join(map(_value, v)) for p, v in campaign.grid) or "none"
    draws = (f"{campaign.samples} draws ({campaign.method}, seed {campaign.seed}) of "
             + ", ".join(f"`{p}` ~ {name}{list(args)}" for p, name, args in campaign.random)) if campaign.random else "none"
    return grid, draws


def _costs(spec, tspec):
    """The cost per run: the spec's one cost, or each weighting."""
    if not spec.tune.weightings:
        return f"`{tspec.cost}`"
    return "each weighting in turn (" + "; ".join(f"w{k} `{_md(w)}`" for k, w in enumerate(spec.tune.weightings, 1)) + ")"


def _kept_text(spec):
    if spec.lost_above is None:
        return "Kept: the bounded runs (the spec sets no `lost_above`)."
    return (f"Kept: bounded and tracking, the late max |e| at most {spec.lost_above:g} (`lost_above`); a bounded run "
            "above it has lost the reference.")


def region_names(spec):
    """The generated regions of ``--docs``: ``<name>-results``, ``-paired``, ``-losses``, ``-tuning``,
    and for a spec with weightings or variants ``-fronts`` and ``-dominance``."""
    parts = ("results", "paired", "losses", "tuning") + (("fronts", "dominance") if spec.fronts else ())
    return tuple(f"{spec.name}-{part}" for part in parts)


def doc_regions(spec, summary, paired, tunings, fronts=None, dominance=None):
    """``{region: lines}`` for :func:`fuzzadapt.outputs.regions.fill_regions` (``fronts``,
    ``dominance``: the rows of :mod:`.front`, for a spec with weightings or variants)."""
    results, pairs, losses, tuning = region_names(spec)[:4]
    paired_lines = []
    for ref in spec.reference:
        paired_lines += [f"Against **{_md(spec.point(ref).label)}** (`{ref}`):", ""] + paired_table(paired, ref) + [""]
    out = {results: results_table(summary, spec.tv_units), pairs: paired_lines[:-1], losses: _losses(spec, paired),
           tuning: tuning_table(tunings, spec) or ["No controller was tuned."]}
    if spec.fronts:
        out[f"{spec.name}-fronts"] = fronts_table(fronts or [], spec, tunings)
        out[f"{spec.name}-dominance"] = dominance_lines(dominance or [], spec)
    return out


def _losses(spec, paired):
    lines = []
    for ref in spec.reference:
        block = losses_lines([r for r in paired if r["reference"] == ref], [ref])
        lines += [block[0].replace(f"**{ref}**", f"**{_md(spec.point(ref).label)}** (`{ref}`)")] + block[1:] + [""]
    return lines[:-1]


def _point_text(spec, name, tunings):
    """What a point is: the weighting it was tuned at, its variant's values, or its own values."""
    p = spec.point(name)
    if p.kind == "variant":
        j, values = p.variant
        return f"v{j}: " + (", ".join(f"`{path} = {_value(v)}`" for path, v in values) or "its own values")
    tuning = tunings.get(name)
    failed = " (no trial succeeded: its own values)" if tuning is not None and tuning.best is None else ""
    if p.kind == "weighting":
        return f"w{p.weighting[0]}: `{_md(p.weighting[1])}`{failed}"
    if tuning is not None:
        return f"tuned at `{_md(tuning.spec.cost)}`{failed}"
    return "shipped: its own values" if p.kind == "shipped" else "its own values"


def fronts_table(rows, spec, tunings):
    """The points of every controller per group, and which are on its front (lines): a point that
    lost a draw is marked (never on a front); the shipped point of a tuned controller is marked
    (shipped)."""
    lines = ["| controller | group | point | tuned at / variant | kept | late max\\|e\\|: median | chattering "
             f"[{spec.tv_units}]: median | energy: median | max \\|v\\|: largest | on the front |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        mark = " (shipped)" if r["kind"] == "shipped" else ""
        front = "yes" if r.get("on_front") else ("no" if r["eligible"] else f"no: lost {r['runs'] - r['kept']} draws")
        lines.append(f"| {_md(spec.controller(r['controller']).label)} | {_md(r['group'])} | `{r['point']}`{mark} | "
                     f"{_point_text(spec, r['point'], tunings)} | {r['kept']} of {r['runs']} | {_g(r['max_e'])} | "
                     f"{_g(r['tv'])} | {_g(r['energy'])} | {_g(r['max_v'])} | {front} |")
    return lines


def _pair_text(pair):
    """One dominating pair's paired statistics (a sub-item)."""
    parts = []
    for metric, m in pair["metrics"].items():
        parts.append(f"{_METRIC_WORDS[metric]} {_g(m['median_ratio'])} ({m['lower']} lower / {m['higher']} higher, "
                     f"p = {_p(m['p_value'])})")
    n = next(iter(pair["metrics"].values()))["pairs"]
    return f"  - `{pair['better']}` over `{pair['worse']}` on {n} shared draws, median ratios: " + "; ".join(parts) + "."


def _points(n):
    return "point" if n == 1 else "points"


def _each(n):
    return "the one point" if n == 1 else "both points" if n == 2 else f"all {n} points"


def dominance_lines(rows, spec):
    """Per group and pair of controllers, which front dominates which (lines), each dominating pair
    of points with its paired statistics on the shared draws."""
    if not rows:
        return ["Fewer than two controllers have points in a group: no fronts to compare."]
    lines = []
    for r in rows:
        a, b = (f"**{_md(spec.controller(n).label)}**" for n in (r["a"], r["b"]))
        ab, ba = r["a_over_b"], r["b_over_a"]
        head = f"- {_md(r['group'])}: "
        if r["verdict"] == "empty":
            if not r["a_front"] and not r["b_front"]:
                head += f"neither {a} nor {b} has a point on a front (none kept every draw): not compared."
            else:
                empty, other = (a, b) if not r["a_front"] else (b, a)
                head += f"{empty} has no point on a front (none kept every draw): not compared with {other}."
        elif r["verdict"] in ("a", "b"):
            win, lose, over, under = (a, b, ab, ba) if r["verdict"] == "a" else (b, a, ba, ab)
            head += (f"{win}'s front dominates {lose}'s: {_each(over['of'])} of {lose}'s front "
                     f"{'is' if over['of'] == 1 else 'are'} dominated by a point of {win}'s ({under['of']} "
                     f"{_points(under['of'])}; {lose} dominates {under['count']} of them).")
        else:
            head += (f"neither front dominates: {a} dominates {ab['count']} of the {ab['of']} {_points(ab['of'])} of "
                     f"{b}'s front, {b} {ba['count']} of the {ba['of']} of {a}'s.")
        lines.append(head)
        lines += [_pair_text(p) for p in r["pairs"]]
    return lines


def compare_markdown(spec, campaign, summary, paired, tunings, facts, figure, window, fronts=None, dominance=None,
                     fronts_figure=None):
    """The text of ``compare.md`` (with ``fronts``, ``dominance`` and ``fronts_figure`` for a spec
    with weightings or variants)."""
    grid, draws = _conditions_text(spec, campaign)
    common = ", ".join(f"`{p} = {_value(v)}`" for p, v in spec.fixed) or "none"
    lines = [f"# Comparison: {_md(spec.title or spec.source)}", "",
             f"Spec `{spec.source}`{' (--quick)' if facts['quick'] else ''}. Held-out conditions: grid {grid}; "
             f"Monte-Carlo {draws}; the same draws for every controller. Horizon {campaign.horizon or 'as each scenario'} "
             f"s, dt {campaign.dt or 'as each scenario'} s, late metrics judged over [{window[0]:g}, {window[1]:g}] s. "
             f"Set in every controller's scenario: {common}.", "",
             "| controller | name | scenario | its own values | tuned here |", "|---|---|---|---|---|"]
    for c in spec.controllers:
        own = ", ".join(f"`{p} = {_value(v)}`" for p, v in c.fixed) or "-"
        here = "yes" if c.name in tunings else "no"
        if spec.fronts:
            points = [p for p in spec.points if p.controller == c.name]
            tuned_points = [p.name for p in points if p.name in tunings]
            here = (f"{len(tuned_points)} weightings" if tuned_points and points[0].kind == "weighting" else here)
            here += "; points " + ", ".join(f"`{p.name}`" for p in points)
        lines.append(f"| {_md(c.label)} | `{c.name}` | `{c.base or spec.base}` | {own} | {here} |")
    lines.append("")
    if spec.tune is not None and tunings:
        t = spec.tune
        first = next(iter(tunings.values()))
        tspec = first.spec
        lines += ["## Tuning", "",
                  f"Each tuned controller had the same budget: CMA-ES, {first.facts['trials']} trials (population "
                  f"{t.population or 'default'}, sigma {t.sigma:g}, seed {t.seed}), on the same {first.facts['training_runs']} "
                  f"training runs of {first.facts['training_horizon']:g} s, cost per run {_costs(spec, tspec)} aggregated by "
                  f"{tspec.aggregate}; constraints: "
                  + ", ".join((["every run bounded"] if tspec.bounded else []) + [f"{m} <= {b:g}" for m, b in tspec.limits])
                  + ". The training draws are not the held-out draws. Trials are in `tune.db` (one Optuna study per "
                  f"{'controller and weighting' if spec.tune.weightings else 'controller'}), each tuned scenario in "
                  "`tuned/<name>.toml`.", ""] + tuning_table(tunings, spec) + [""]
    lines += ["## Results per controller and group", "",
              "Late max |e|: the largest |e_i| over the outputs in the judging window, every sample (`max_e`); its "
              "quantiles count a diverged run as worse than any bounded one (`diverged`). Chattering: total variation "
              "of v per second in the window, summed over the inputs (`tv`); energy: sum of u^2 dt over the run "
              "(`energy`); max |v|: after 1 s (`max_v`); zeta at the end: the Nussbaum argument (`zeta_final`, "
              "Nussbaum laws only); these four over the kept runs. " + _kept_text(spec), ""]
    lines += results_table(summary, spec.tv_units) + ["", f"![late max |e| per controller]({figure})", ""]
    if spec.fronts:
        lines += ["## Fronts", "",
                  "Each controller is a family of points (its tunings at each weighting, with its own values as the "
                  "shipped point, or its variants); per group each point is the median over the draws of the late "
                  "max |e|, the chattering and the energy. A point is on its controller's front when it kept every "
                  "draw of the group and no such point of the same controller is as low in all three and lower in "
                  "one.", ""] + fronts_table(fronts or [], spec, tunings) + [""]
        if facts.get("twins"):
            lines += ["Points with the same scenario (and so the same runs): " + ", ".join(
                f"`{a}` = `{b}`" for a, b in facts["twins"].items()) + ".", ""]
        if fronts_figure:
            lines += [f"![the fronts per group]({fronts_figure})", ""]
        lines += ["## Which front dominates", "",
                  "A front dominates another when each point of the other is dominated by one of its points; each "
                  "dominated point is paired with the nearest point that dominates it, per draw on the draws both "
                  "kept (median ratio of the better to the worse, draws lower / higher, Wilcoxon p).", ""]
        lines += dominance_lines(dominance or [], spec) + [""]
    for ref in spec.reference:
        lines += [f"## Paired against {_md(spec.point(ref).label)} (`{ref}`)", "",
                  "Per draw (the same conditions), over the draws both kept: the ratio of the controller's "
                  "late max |e|, chattering and energy to the reference's, its median, on how many draws it is lower "
                  "/ higher, and the two-sided Wilcoxon signed-rank p-value on the log ratios (fuzzadapt.outputs.paired; "
                  "below 1: the controller is lower). Then the draws only one of the two kept (bounded and "
                  "tracking), with the exact McNemar p-value.", ""]
        lines += paired_table(paired, ref) + [""]
    lines += ["## Where the references lose", ""] + _losses(spec, paired) + [""]
    lines += ["## Diverged runs", ""] + _diverged_lines(summary) + [""]
    lines += ["## How it ran", "",
              f"{facts['runs']} held-out runs ({facts['computed']} computed in this call, the rest read from "
              f"`sweep.parquet`) on {facts['engine']} in {facts['held_out_wall_s']:.1f} s; tuning "
              f"{facts['tuning_wall_s']:.1f} s in this call ({facts['tuning_computed']} trials computed). Table: "
              "`sweep.parquet` (one row per controller and draw: the case is the controller); `compare.json`: the "
              "rows of these tables.", ""]
    return "\n".join(lines)
