"""Figures in the layout of the paper's Figs. 1-4 (only this module and report/cli import matplotlib).

(a) e1 dotted and e1' solid; (b) e2 and e2'; (c) v1 dotted and v2 solid over [0, 10];
(d) the same over [0.5, 10]. The controls are drawn as the record shows them at every sample: the
mean over each record interval as the line, the min-max over the interval's samples as a band
(a control that switches from sample to sample shows as a wide band, not as the value one sample
caught). :func:`run_figure` is the figure an engineer reads for any scenario.

Text that comes from a file (a scenario's title, varied paths and values) is drawn as plain text,
never parsed as mathtext (``$x^$`` would be an error after the CSV was written), and a title is cut
at :data:`TITLE_CHARS` characters.
"""

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402

from .io import atomic_write  # noqa: E402

__all__ = ["paper_figure", "run_figure", "outcome_map", "save_figure", "sweep_map", "sweep_scatter", "sweep_histogram",
           "tune_history", "TITLE_CHARS"]

#: The longest title drawn (characters); a longer one is cut with "...".
TITLE_CHARS = 300

#: Text properties of text that comes from a file: plain text, no mathtext, no TeX.
PLAIN = {"parse_math": False, "usetex": False}


def _plain(text, most=TITLE_CHARS):
    """``text`` for a figure: printable characters only, at most ``most`` of them."""
    text = "".join(c if c.isprintable() else " " for c in str(text)[: most + 1])
    return text if len(text) <= most else text[: most - 3] + "..."


def _label(text):
    """A legend label from a file: ``$`` escaped (legend entries take no text properties)."""
    return _plain(text).replace("$", r"\$")


def paper_figure(result, title="", zoom_from=0.5):
    """A 2x2 figure of ``result`` as the paper lays out its figures; returns the Figure."""
    fig, axes = plt.subplots(2, 2, figsize=(10, 7), constrained_layout=True)
    t = result.t
    for i, ax in enumerate(axes[0][: min(2, result.p)]):
        ax.plot(t, result.e[:, i], ":", color="C0", label=f"$e_{i + 1}$")
        if result.relative_degrees[i] > 1:
            ax.plot(t, result.error_derivative(i, 1), "-", color="C3", lw=1.0, label=rf"$\dot e_{i + 1}$")
        ax.set_title(f"({'ab'[i]}) tracking errors, output {i + 1}")
        ax.set_xlabel("t [s]")
        ax.legend(loc="upper right")
        ax.grid(alpha=0.3)
    styles = [":", "-", "--", "-."]
    for ax, start, tag in ((axes[1][0], t[0] if t.size else 0.0, "c"), (axes[1][1], zoom_from, "d")):
        mask = result.window(start)
        for i in range(result.p):
            _band(ax, t[mask], result, "v", i, mask, styles[i % 4], f"$v_{i + 1}$", f"C{i}")
        span = f"t in [{start:g}, {t[-1]:g}]" if t.size else ""
        ax.set_title(f"({tag}) control inputs, {span}")
        ax.set_xlabel("t [s]")
        ax.legend(loc="upper right")
        ax.grid(alpha=0.3)
    status = "" if result.success else f"  [{result.message}]"
    fig.suptitle(_plain(title) + _plain(status), **PLAIN)
    return fig


def _band(ax, t, result, name, i, mask, style, label, color):
    """The mean of signal ``name`` (v or u) over each record interval as a line, and its min-max
    over every sample of the interval as a band; the record's own value where there are no bands."""
    sig = result.signals
    if f"{name}_mean" not in sig:
        ax.plot(t, getattr(result, name)[mask, i], style, lw=1.0, color=color, label=label)
        return
    # not antialiased: a band that changes from one interval to the next would draw as faint stripes
    ax.fill_between(t, sig[f"{name}_min"][mask, i], sig[f"{name}_max"][mask, i], color=color, alpha=0.3, lw=0,
                    step="post", antialiased=False, label=f"{label}: min-max of every sample")
    ax.plot(t, sig[f"{name}_mean"][mask, i], style, lw=1.0, color=color, label=f"{label}: mean per interval")


def _unit(units, key, i=None):
    """`` [unit]`` for an axis label, from the scenario's ``[units]`` (empty where none is given)."""
    if units is None:
        return ""
    value = getattr(units, key)
    if i is not None:
        value = None if value is None or i >= len(value) else value[i]
    return f" [{_plain(value, 20)}]" if value else ""


def run_figure(result, scenario):
    """The figure an engineer reads: per output (a row), y and y_d; |e| on a log axis (the
    largest over each record interval); v commanded and u delivered (after the actuator) as the
    mean line with the min-max band over every sample; and, for a controller with a Nussbaum gain,
    zeta and N(zeta) in a last row. Units from the scenario's ``[units]``; legends outside the data."""
    import numpy as np

    from .tracking import offsets

    p, t = result.p, result.t
    units = getattr(scenario, "units", None)
    time = f"t{_unit(units, 'time') or ' [s]'}"
    nussbaum = result.zeta is not None
    rows = p + (1 if nussbaum else 0)
    fig, axes = plt.subplots(rows, 3, figsize=(15, 2.8 * rows + 0.8), squeeze=False, constrained_layout=True)
    every = np.ones(t.size, dtype=bool)
    for i, state in enumerate(offsets(result.relative_degrees)):
        ax = axes[i][0]
        ax.plot(t, result.y[:, i], color="C0", lw=1.2, label=f"y{i + 1}")
        ax.plot(t, result.yd[:, i], "--", color="k", lw=1.0, label=f"y{i + 1}, desired")
        ax.set_ylabel(f"output {i + 1}{_unit(units, 'states', state)}")
        ax = axes[i][1]
        sig = result.signals
        worst = (np.maximum(np.abs(sig["e_min"][:, i]), np.abs(sig["e_max"][:, i])) if "e_min" in sig
                 else np.abs(result.e[:, i]))
        ax.semilogy(t, np.where(worst > 0, worst, np.nan), color="C3", lw=1.0, label=f"|e{i + 1}| (max per interval)")
        ax.set_ylabel(f"|e{i + 1}|{_unit(units, 'states', state)}")
        ax = axes[i][2]
        _band(ax, t, result, "u", i, every, "-", f"u{i + 1} delivered", "C2")
        _band(ax, t, result, "v", i, every, "-", f"v{i + 1} commanded", "C0")
        ax.set_ylabel(f"input {i + 1}{_unit(units, 'inputs', i)}")
    if nussbaum:
        ax = axes[p][0]
        ax.plot(t, result.zeta, color="C4", lw=1.2, label="zeta")
        ax.set_ylabel("zeta")
        ax = axes[p][1]
        ax.plot(t, result.N, color="C5", lw=1.2, label="N(zeta)")
        ax.set_ylabel("N(zeta)")
        axes[p][2].axis("off")
    for row in axes:
        for ax in row:
            if not ax.axison:
                continue
            ax.set_xlabel(time)
            ax.grid(alpha=0.3)
            ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, borderaxespad=0)
    status = "" if result.success else f"  [{result.message}]"
    fig.suptitle(_plain(scenario.title or scenario.name) + _plain(status), **PLAIN)
    return fig


def outcome_map(rows, title="Outcome map"):
    """One cell per run: rows are scenario x direction, columns option x Nussbaum x dt.

    Green: bounded over the horizon (annotated with max |e| over the last 20 s); red: diverged
    (annotated with the time).
    """
    import numpy as np

    row_keys = sorted({(r["scenario"], r["direction"]) for r in rows}, key=lambda k: (k[0], -k[1]))
    col_keys = sorted({(r["option"], r["nussbaum"], r["dt"]) for r in rows}, key=lambda k: (k[0], k[1], k[2]))
    index = {(r["scenario"], r["direction"], r["option"], r["nussbaum"], r["dt"]): r for r in rows}
    fig, ax = plt.subplots(figsize=(max(6, 0.55 * len(col_keys) + 3), 0.5 * len(row_keys) + 2.5),
                           constrained_layout=True)
    image = np.full((len(row_keys), len(col_keys)), np.nan)
    for i, (sc, d) in enumerate(row_keys):
        for j, (opt, n, dt) in enumerate(col_keys):
            r = index.get((sc, d, opt, n, dt))
            if r is None:
                continue
            good = r["bounded"] and r["max_e_last"] is not None and r["max_e_last"] <= 1e-2
            image[i, j] = 2 if good else (1 if r["bounded"] else 0)
            text = f"{r['max_e_last']:.0e}" if r["bounded"] and r["max_e_last"] is not None else f"{r['t_end']:.0f}s"
            ax.text(j, i, text, ha="center", va="center", fontsize=6)
    cmap = matplotlib.colors.ListedColormap(["#e8a0a0", "#f2e3a0", "#a8d8a0"])
    ax.imshow(image, cmap=cmap, vmin=0, vmax=2, aspect="auto")
    ax.set_yticks(range(len(row_keys)), [f"{sc} {'+' if d > 0 else '-'}" for sc, d in row_keys], fontsize=7)
    ax.set_xticks(range(len(col_keys)), [f"{o}\n{n} {dt:g}" for o, n, dt in col_keys], fontsize=6, rotation=90)
    ax.set_title(f"{title}\ngreen: bounded, max|e| <= 1e-2 over the closing window (value shown); "
                 "yellow: bounded, larger errors; red: diverged (time shown)", fontsize=8)
    return fig


def _axis_values(frame, column):
    """``(numbers, labels)``: a varied column as positions on an axis. A list value counts by its
    first entry (gains given per channel are usually equal); text values (``"N1"``, ``"tanh"``) are
    categories at 0, 1, ... in order of appearance, with their ``labels`` (None for numbers)."""
    import numpy as np

    values = [v[0] if isinstance(v, (list, tuple)) or hasattr(v, "__len__") and not isinstance(v, str) else v
              for v in frame[column].tolist()]
    if any(isinstance(v, str) for v in values):
        labels = list(dict.fromkeys(str(v) for v in values))
        return np.array([labels.index(str(v)) for v in values], dtype=float), labels
    return np.array(values, dtype=float), None


def sweep_map(frame, x, y, title=""):
    """Bounded (green) or diverged (red) for each run, over two varied values."""
    import numpy as np

    fig, ax = plt.subplots(figsize=(6, 4.5), constrained_layout=True)
    ok = frame["success"].to_numpy(dtype=bool)
    (xs, x_labels), (ys, y_labels) = _axis_values(frame, x), _axis_values(frame, y)
    rng = np.random.default_rng(0)  # a small jitter so that repeated grid values stay visible
    jx = 0.01 * (np.ptp(xs) or 1.0) * rng.standard_normal(xs.size)
    jy = 0.01 * (np.ptp(ys) or 1.0) * rng.standard_normal(ys.size)
    ax.scatter(xs[ok] + jx[ok], ys[ok] + jy[ok], c="#2e8b57", s=18, label=f"bounded ({ok.sum()})")
    ax.scatter(xs[~ok] + jx[~ok], ys[~ok] + jy[~ok], c="#c0392b", marker="x", s=22, label=f"diverged ({(~ok).sum()})")
    if x_labels is not None:
        ax.set_xticks(range(len(x_labels)), [_plain(v) for v in x_labels], **PLAIN)
    if y_labels is not None:
        ax.set_yticks(range(len(y_labels)), [_plain(v) for v in y_labels], **PLAIN)
    ax.set_xlabel(_plain(x), **PLAIN)
    ax.set_ylabel(_plain(y), **PLAIN)
    ax.legend(loc="best", fontsize=8)
    ax.grid(alpha=0.3)
    ax.set_title(_plain(title or f"bounded / diverged over {x} and {y}"), fontsize=9, **PLAIN)
    return fig


def sweep_scatter(frame, parameters, metrics=("max_e", "rms_e", "tv")):
    """Each windowed metric (rows) against each varied parameter (columns), bounded runs only."""
    import numpy as np

    ok = frame["success"].to_numpy(dtype=bool)
    fig, axes = plt.subplots(len(metrics), len(parameters), squeeze=False,
                             figsize=(3.2 * len(parameters) + 1, 2.6 * len(metrics)), constrained_layout=True)
    for i, metric in enumerate(metrics):
        values = frame[metric].to_numpy(dtype=float)
        for j, param in enumerate(parameters):
            ax = axes[i][j]
            positions, labels = _axis_values(frame, param)
            ax.scatter(positions[ok], values[ok], s=10, alpha=0.7)
            if labels is not None:
                ax.set_xticks(range(len(labels)), [_plain(v) for v in labels], **PLAIN)
            if np.all(values[ok] > 0):
                ax.set_yscale("log")
            ax.set_xlabel(_plain(param), fontsize=8, **PLAIN)
            ax.set_ylabel(metric, fontsize=8)
            ax.grid(alpha=0.3)
    fig.suptitle("windowed metrics of the bounded runs against the varied values", fontsize=9)
    return fig


def sweep_histogram(frame, metric="max_e", by=None):
    """The distribution of ``metric`` over the bounded runs (one histogram per value of ``by``)."""
    import numpy as np

    fig, ax = plt.subplots(figsize=(6, 4), constrained_layout=True)
    ok = frame["success"].to_numpy(dtype=bool)
    groups = [(None, ok)] if by is None else [(v, ok & (frame[by] == v).to_numpy()) for v in sorted(frame[by].unique())]
    values = frame[metric].to_numpy(dtype=float)
    finite = values[ok & np.isfinite(values) & (values > 0)]
    bins = np.geomspace(finite.min(), finite.max(), 30) if finite.size > 1 and finite.max() > finite.min() else 30
    for v, mask in groups:
        data = values[mask & np.isfinite(values)]
        if data.size:
            ax.hist(data, bins=bins, alpha=0.6, label=_label(f"{by} = {v}") if by else None)
    if not np.isscalar(bins):
        ax.set_xscale("log")
    ax.set_xlabel(metric)
    ax.set_ylabel("runs")
    if by:
        ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    ax.set_title(f"distribution of {metric} over the bounded runs", fontsize=9)
    return fig


def tune_history(trials):
    """A tuning's history: each trial's cost (failed trials marked at the bottom) and the best so far."""
    import numpy as np

    fig, ax = plt.subplots(figsize=(6, 3.5), constrained_layout=True)
    number = trials["number"].to_numpy()
    value = trials["value"].to_numpy(dtype=float)
    ok = np.isfinite(value)
    ax.plot(number[ok], value[ok], ".", color="0.6", label="trial")
    best = np.fmin.accumulate(np.where(ok, value, np.inf))
    shown = np.isfinite(best)
    ax.step(number[shown], best[shown], where="post", color="C0", label="best so far")
    if (~ok).any():  # along the bottom edge, below every cost
        ax.plot(number[~ok], np.full((~ok).sum(), 0.03), "x", color="C3", label="failed",
                transform=ax.get_xaxis_transform())
    if ok.any() and value[ok].min() > 0:
        ax.set_yscale("log")
    ax.set_xlabel("trial")
    ax.set_ylabel("training cost")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    return fig


def save_figure(fig, path, dpi=110):
    """Write a figure as PNG without leaving a half-written file."""
    atomic_write(path, lambda tmp: fig.savefig(tmp, dpi=dpi, format="png"))
    plt.close(fig)
