"""The figures of a comparison: the distribution of the late max |e| per controller, one panel per
group (per control direction in the shipped comparisons), log scale (:func:`distributions`); and,
for a spec with weightings or variants, the fronts (:func:`fronts_figure`).

Each bounded draw is a point (jittered sideways), with a box over the bounded draws (median,
quartiles, whiskers at 1.5 IQR); a diverged draw is not dropped: it is a red cross in the band
marked "diverged" above the axis (shaded, without ticks), with the count of diverged draws beside
it. The spec's ``lost_above`` is a dotted line (a bounded draw above it has lost the reference).
Labels come from the spec file and are drawn as plain text (:data:`fuzzadapt.outputs.plotting.PLAIN`).
"""

import numpy as np

__all__ = ["distributions", "fronts_figure"]


def _plain(text, most):
    """``text`` for a figure: printable characters only, at most ``most`` of them."""
    text = "".join(c if c.isprintable() else " " for c in str(text)[: most + 1])
    return text if len(text) <= most else text[: most - 3] + "..."


def distributions(frame, controllers, group_list, window=None, title="", lost_above=None):
    """The figure (a matplotlib Figure): ``frame`` the held-out table (``case``, ``grid_index``,
    ``success``, ``max_e``), ``controllers`` in the spec's order, ``group_list`` the
    ``[(grid_index, text), ...]`` of :func:`~.summary.groups`, ``window`` the judging window for
    the axis label, ``lost_above`` the spec's bound of a tracking run (a dotted line)."""
    from matplotlib.ticker import FixedLocator

    from ..outputs.plotting import PLAIN, plt

    n = len(group_list)
    fig, axes = plt.subplots(1, n, figsize=(max(4.5, 1.0 + 0.9 * len(controllers)) * n, 4.6), squeeze=False,
                             sharey=True, constrained_layout=True)
    ok_all = frame["success"].to_numpy(dtype=bool)
    late = frame["max_e"].to_numpy(dtype=float)
    finite = late[ok_all & np.isfinite(late) & (late > 0)]
    lo = 10 ** np.floor(np.log10(finite.min())) if finite.size else 1e-3
    hi = 10 ** np.ceil(np.log10(finite.max())) if finite.size else 1.0
    if lost_above is not None:
        hi = max(hi, 10 ** np.ceil(np.log10(lost_above) + 1e-9))
    hi = max(hi, lo * 10)
    band = hi * 10 ** 0.6  # the "diverged" row, above the bounded values
    rng = np.random.default_rng(0)  # the jitter only: the same figure for the same table
    for ax, (g, text) in zip(axes[0], group_list):
        for i, c in enumerate(controllers):
            sub = frame[(frame["case"] == c.name) & (frame["grid_index"] == g)]
            ok = sub["success"].to_numpy(dtype=bool)
            values = sub["max_e"].to_numpy(dtype=float)[ok]
            values = values[np.isfinite(values) & (values > 0)]
            if values.size:
                ax.boxplot([values], positions=[i], widths=0.5, showfliers=False, manage_ticks=False,
                           medianprops={"color": "C1"}, boxprops={"color": "0.3"}, whiskerprops={"color": "0.3"},
                           capprops={"color": "0.3"})
                ax.plot(i + rng.uniform(-0.18, 0.18, values.size), values, ".", color="C0", alpha=0.6, markersize=4)
            diverged = int((~ok).sum())
            if diverged:
                ax.plot(i + rng.uniform(-0.18, 0.18, diverged), np.full(diverged, band), "x", color="C3",
                        markersize=5)
                ax.text(i + 0.25, band, str(diverged), fontsize=7, color="C3", va="center", **PLAIN)
        ax.set_yscale("log")
        ax.axhspan(hi * 10 ** 0.3, hi * 10 ** 0.9, color="0.93", zorder=0)
        ax.axhline(hi * 10 ** 0.3, color="0.5", linewidth=0.8, linestyle="--")
        ax.set_ylim(lo / 2, hi * 10 ** 0.9)
        if lost_above is not None and lo / 2 < lost_above < hi:
            ax.axhline(lost_above, color="C3", linewidth=0.8, linestyle=":")
            ax.text(0.99, lost_above, "lost above", transform=ax.get_yaxis_transform(), fontsize=7, color="C3",
                    ha="right", va="bottom", **PLAIN)
        decades = 10.0 ** np.arange(np.log10(lo), np.log10(hi) + 0.5)  # no ticks in the diverged band
        ax.yaxis.set_major_locator(FixedLocator(decades))
        ax.yaxis.set_minor_locator(FixedLocator([d * k for d in decades[:-1] for k in range(2, 10)]))
        ax.set_xlim(-0.6, len(controllers) - 0.4)
        ax.set_xticks(range(len(controllers)))
        ax.set_xticklabels([_plain(c.name, 40) for c in controllers], rotation=30, ha="right", fontsize=8, **PLAIN)
        ax.set_title(_plain(text, 80), fontsize=9, **PLAIN)
        ax.grid(alpha=0.3, axis="y", which="both")
        ax.text(0.01, band, "diverged", transform=ax.get_yaxis_transform(), fontsize=7, color="C3", va="bottom",
                **PLAIN)
    where = f" over [{window[0]:g}, {window[1]:g}] s" if window is not None else ""
    axes[0][0].set_ylabel(f"late max |e|{where}", **PLAIN)
    if title:
        fig.suptitle(_plain(title, 120), fontsize=10, **PLAIN)
    return fig


def fronts_figure(rows, controllers, group_list, tv_units, window=None, title=""):
    """The fronts (a matplotlib Figure; :mod:`.front`): one row per group of ``group_list``, two
    log-log panels, (late max |e|, chattering) and (late max |e|, energy). Each controller of
    ``controllers`` (in the spec's order, one colour each) is its front as a line with markers
    (ordered by late max |e|), its other points faint (hollow where the point lost a draw), its
    shipped point a star; ``rows`` are :func:`.front.point_rows`. The legend sits outside the data,
    to the right."""
    from matplotlib.lines import Line2D

    from ..outputs.plotting import PLAIN, plt

    n = max(1, len(group_list))
    fig, axes = plt.subplots(n, 2, figsize=(10.5, 3.6 * n + 0.6), squeeze=False, constrained_layout=True)
    colours = {c.name: f"C{i % 10}" for i, c in enumerate(controllers)}
    shapes = {c.name: _SHAPES[i % len(_SHAPES)] for i, c in enumerate(controllers)}  # coinciding points stay seen
    where = f" over [{window[0]:g}, {window[1]:g}] s" if window is not None else ""
    for r, (g, text) in enumerate(group_list):
        here = [row for row in rows if row["grid_index"] == g]
        for col, (metric, name) in enumerate((("tv", f"chattering [{tv_units}]"), ("energy", "energy"))):
            ax = axes[r][col]
            if not any(_positive(row, metric) for row in here):
                ax.text(0.5, 0.5, "no point to draw: every point lost\nevery draw of this group", ha="center",
                        va="center", transform=ax.transAxes, fontsize=9, color="0.4", **PLAIN)
                ax.set_xticks([])
                ax.set_yticks([])
                ax.set_title(_plain(text, 80), fontsize=9, **PLAIN)
                continue
            for c in controllers:
                mine = [row for row in here if row["controller"] == c.name and _positive(row, metric)]
                front = sorted((row for row in mine if row.get("on_front")), key=lambda row: row["max_e"])
                if front:
                    ax.plot([row["max_e"] for row in front], [row[metric] for row in front], "-", marker=shapes[c.name],
                            color=colours[c.name], markersize=6, linewidth=1.2, markerfacecolor="none",
                            markeredgewidth=1.3)
                others = [row for row in mine if not row.get("on_front")]
                for row in others:
                    ax.plot(row["max_e"], row[metric], shapes[c.name], color=colours[c.name], alpha=0.3, markersize=6,
                            markerfacecolor=colours[c.name] if row["eligible"] else "none")
                for row in mine:
                    if row["kind"] == "shipped":
                        ax.plot(row["max_e"], row[metric], "*", color=colours[c.name], markersize=13,
                                markeredgecolor="black", markeredgewidth=0.6,
                                alpha=1.0 if row.get("on_front") else 0.5, zorder=5)
            ax.set_xscale("log")
            ax.set_yscale("log")
            _log_axis(ax.xaxis, ax.get_xlim, ax.set_xlim)
            _log_axis(ax.yaxis, ax.get_ylim, ax.set_ylim)
            ax.grid(alpha=0.3, which="both")
            ax.set_xlabel(f"late max |e|{where} (median)", **PLAIN)
            ax.set_ylabel(f"{name} (median)", **PLAIN)
            ax.set_title(_plain(text, 80), fontsize=9, **PLAIN)
    handles = [Line2D([], [], color=colours[c.name], marker=shapes[c.name], markerfacecolor="none",
                      label=_plain(c.label, 40) + " (front)") for c in controllers]
    handles += [Line2D([], [], color="0.5", marker="o", linestyle="", alpha=0.3, label="not on the front"),
                Line2D([], [], color="0.5", marker="o", linestyle="", markerfacecolor="none", alpha=0.4,
                       label="lost a draw (faint, hollow)"),
                Line2D([], [], color="0.5", marker="*", linestyle="", markersize=12, markeredgecolor="black",
                       label="shipped (own values)")]
    legend = fig.legend(handles=handles, loc="outside right center", fontsize=8, frameon=False)
    for label in legend.get_texts():
        label.set_parse_math(False)
    if title:
        words = _plain(title, 120)
        fig.suptitle(words if "front" in words.lower() else f"{words}: fronts", fontsize=10, **PLAIN)
    return fig


_SHAPES = ("o", "s", "^", "D", "v", "P", "X", "<", ">", "h")


def _log_axis(axis, get, set_):
    """A log axis that spans at least a factor 4 (padded about its geometric middle), ticked and
    labelled at 1, 2 and 5 times the powers of ten (at the powers alone beyond two decades; no
    crowded minor labels)."""
    from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter

    lo, hi = get()
    if lo > 0 and hi > 0 and hi / lo < 4:
        mid = (lo * hi) ** 0.5
        set_(mid / 2, mid * 2)
    lo, hi = get()
    subs = (1.0, 2.0, 5.0) if lo > 0 and hi / lo < 100 else (1.0,)  # wide: the powers of ten alone
    axis.set_major_locator(LogLocator(base=10, subs=subs))
    axis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
    axis.set_minor_locator(LogLocator(base=10, subs=tuple(range(1, 10))))
    axis.set_minor_formatter(NullFormatter())


def _positive(row, metric):
    """Whether a point can be drawn on the log-log axes: both values finite and above zero."""
    return all(np.isfinite(row[m]) and row[m] > 0 for m in ("max_e", metric))
