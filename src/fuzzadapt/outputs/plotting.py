"""Figures in the layout of the paper's Figs. 1-4 (only this module and report/cli import matplotlib).

(a) e1 dotted and e1' solid; (b) e2 and e2'; (c) v1 dotted and v2 solid over [0, 10];
(d) the same over [0.5, 10]. The controls are drawn as the record shows them at every sample: the
mean over each record interval as the line, the min-max over the interval's samples as a band
(a control that switches from sample to sample shows as a wide band, not as the value one sample
caught). :func:`run_figure` is the figure an engineer reads for any scenario.

A figure's cost does not grow with the run's length: each drawn series is reduced to the pixel
columns of its axes before it is drawn (:func:`pixel_envelope`, :func:`band_envelope`: the first,
least, largest and last sample of each of :data:`BINS_PER_COLUMN` bins per pixel column; a band's
least and largest), so every extreme (a chattering band, a one-sample spike, a saturation) is still
drawn and the picture is that of every sample; :func:`save_figure` reduces the series again for a
file of more dots per inch than the figure was drawn for.

Text that comes from a file (a scenario's title, varied paths and values) is drawn as plain text,
never parsed as mathtext (``$x^$`` would be an error after the CSV was written), and a title is cut
at :data:`TITLE_CHARS` characters.
"""

import dataclasses
import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402

from ..errors import ConfigError  # noqa: E402
from ..io import atomic_write  # noqa: E402

__all__ = ["paper_figure", "run_figure", "outcome_map", "save_figure", "sweep_map", "sweep_scatter", "sweep_histogram",
           "tune_history", "TITLE_CHARS", "FORMATS", "FigureFiles", "figure_files", "parse_window",
           "pixel_envelope", "band_envelope", "BINS_PER_COLUMN"]

#: The file formats a figure can be written in.
FORMATS = ("png", "pdf", "svg")
#: The dots per inch accepted (PNG; PDF and SVG are vector, and embed nothing rasterised at this size).
DPI_RANGE = (20, 1200)
DEFAULT_DPI = 110


@dataclasses.dataclass(frozen=True)
class FigureFiles:
    """The files a figure is written as: one per format (``png``, ``pdf``, ``svg``, in the order
    given), PNG at ``dpi`` dots per inch."""

    formats: tuple = ("png",)
    dpi: int = DEFAULT_DPI

    def paths(self, path):
        """The files of the figure ``path`` (its suffix replaced by each format's)."""
        path = Path(path)
        return [path.with_suffix(f".{fmt}") for fmt in self.formats]

    def shown(self, path):
        """The one file a Markdown page links (PNG if written, else SVG, else PDF), by name."""
        order = [f for f in ("png", "svg", "pdf") if f in self.formats]
        return Path(path).with_suffix(f".{order[0]}").name


def figure_files(formats=(), dpi=None):
    """A checked :class:`FigureFiles` from the ``--format`` values (each a format or a comma list;
    none: PNG) and ``--dpi`` (None: 110). Errors name the option and what it takes."""
    chosen = []
    for value in formats or ():
        for item in str(value).split(","):
            item = item.strip().lower()
            if item not in FORMATS:
                raise ConfigError(f"--format: expected {', '.join(FORMATS)} (repeatable, or a comma list such as "
                                  f"png,pdf), got `{item or value}`")
            if item not in chosen:
                chosen.append(item)
    if dpi is None:
        dpi = DEFAULT_DPI
    low, high = DPI_RANGE
    if isinstance(dpi, bool) or not isinstance(dpi, int) or not low <= dpi <= high:
        raise ConfigError(f"--dpi: expected a whole number of dots per inch in [{low}, {high}], got {dpi!r}")
    return FigureFiles(tuple(chosen) or ("png",), dpi)


def parse_window(text, option="--window"):
    """``(t0, t1)`` from ``"T0,T1"`` (seconds, finite, ``0 <= t0 < t1``); errors name ``option``."""
    parts = [p.strip() for p in str(text).split(",")]
    try:
        if len(parts) != 2:
            raise ValueError
        t0, t1 = float(parts[0]), float(parts[1])
    except ValueError:
        raise ConfigError(f"{option}: expected T0,T1 (two times in seconds), got `{text}`") from None
    if not (math.isfinite(t0) and math.isfinite(t1) and 0.0 <= t0 < t1):
        raise ConfigError(f"{option}: expected 0 <= T0 < T1, both finite, got `{text}`")
    return t0, t1

#: The longest title drawn (characters); a longer one is cut with "...".
TITLE_CHARS = 300

#: Text properties of text that comes from a file: plain text, no mathtext, no TeX.
PLAIN = {"parse_math": False, "usetex": False}


_SUPERSCRIPT = str.maketrans("-0123456789", "\u207b\u2070\u00b9\u00b2\u00b3\u2074\u2075\u2076\u2077\u2078\u2079")


def _decade(value, _pos=None):
    """A log axis' major tick label, ``10`` and the exponent in Unicode superscripts (``10⁻³``)."""
    if not value > 0:
        return ""
    exponent = round(math.log10(value))
    return "10" + str(exponent).translate(_SUPERSCRIPT) if math.isclose(value, 10.0 ** exponent) else ""


def _log_y(ax):
    """A log y axis whose decades are labelled in plain text: matplotlib's own labels are mathtext,
    whose parser costs a figure about 0.15 s the first time (issue 32); the labels read the same."""
    from matplotlib.ticker import FuncFormatter

    ax.set_yscale("log")
    ax.yaxis.set_major_formatter(FuncFormatter(_decade))


def _plain(text, most=TITLE_CHARS):
    """``text`` for a figure: printable characters only, at most ``most`` of them."""
    text = "".join(c if c.isprintable() else " " for c in str(text)[: most + 1])
    return text if len(text) <= most else text[: most - 3] + "..."


def _label(text):
    """A legend label from a file: ``$`` escaped (legend entries take no text properties)."""
    return _plain(text).replace("$", r"\$")


#: Bins per pixel column of an axes that a drawn series is reduced to (two: a column's extremes are
#: kept whichever way the axes' final width, after the layout, rounds its columns).
BINS_PER_COLUMN = 2


def _segments(t, bins):
    """``(starts, ends, segment)`` of the samples of ``t`` (non-decreasing) in ``bins`` equal bins of
    ``[t[0], t[-1]]``: the first and last index of each bin that holds a sample, and each sample's bin
    (0, 1, ... over those bins)."""
    import numpy as np

    n = t.size
    width = float(t[-1] - t[0])
    if width > 0 and math.isfinite(width):
        b = np.minimum(((t - t[0]) * (bins / width)).astype(np.intp), bins - 1)
    else:
        b = np.zeros(n, dtype=np.intp)
    starts = np.flatnonzero(np.concatenate(([True], b[1:] != b[:-1])))
    ends = np.concatenate((starts[1:], [n])) - 1
    segment = np.repeat(np.arange(starts.size), ends - starts + 1)
    return starts, ends, segment


def _envelope_index(t, y, bins):
    """The indices (increasing) that :func:`pixel_envelope` keeps; None where it keeps them all."""
    import numpy as np

    n = t.size
    if n <= max(int(bins), 1):
        return None
    starts, ends, segment = _segments(t, int(bins))
    position = np.arange(n)
    keep = [starts, ends]
    with np.errstate(invalid="ignore"):
        for extreme in (np.fmin, np.fmax):  # a bin's least and largest value, NaN ignored
            value = extreme.reduceat(y, starts)
            keep.append(np.minimum.reduceat(np.where(y == value[segment], position, n), starts))
    gap = np.isnan(y)
    if gap.any():  # both sides of each edge of a gap (NaN: the line is broken there)
        edge = np.flatnonzero(gap[1:] != gap[:-1])
        keep += [edge, edge + 1]
    keep = np.unique(np.concatenate(keep))
    return keep[keep < n]


def pixel_envelope(t, y, bins):
    """A line's samples ``(t, y)`` reduced to what ``bins`` columns can show: ``(t_kept, y_kept)``.

    ``t`` (non-decreasing) is cut into ``bins`` equal bins over ``[t[0], t[-1]]``; of the samples in
    each bin, the first, the least, the largest and the last are kept, in time order (M4
    aggregation: Jugel et al., "M4: a visualization-oriented time series data aggregation", PVLDB
    7(10), 2014), so the global min and max, every bin's extremes and the first and last sample are
    kept: a line drawn from them covers the pixels the full line covers where each pixel column
    holds at least one bin. NaN (a gap in the line) is ignored by the extremes, and the samples on
    both sides of each gap's edges are kept. With no more samples than bins, ``(t, y)`` is returned
    as it is. Pure, vectorised (a few passes over the samples, no Python loop over them).
    """
    import numpy as np

    t, y = np.asarray(t), np.asarray(y)
    keep = _envelope_index(t, y, bins)
    return (t, y) if keep is None else (t[keep], y[keep])


def band_envelope(t, low, high, bins):
    """A band ``low..high`` drawn as steps after each ``t`` (``fill_between(..., step="post")``),
    reduced to ``bins`` columns: ``(t_kept, low_kept, high_kept)``.

    Each of ``bins`` equal bins of ``[t[0], t[-1]]`` that holds samples becomes one step from its
    first sample's time to the next bin's, from the least ``low`` to the largest ``high`` of its
    samples (NaN ignored), and the last sample's time closes the last step: the reduced band covers
    every sample's band, and is wider only within a bin (a fraction of a pixel column). So it fills
    every pixel that a non-antialiased fill of every sample fills, and also the rows that the samples
    of a pixel column reach for less than half of it (which that fill leaves out: an extreme of a
    chattering band). With no more samples than bins, the band is returned as it is. Pure and
    vectorised, as :func:`pixel_envelope`.
    """
    import numpy as np

    t, low, high = np.asarray(t), np.asarray(low), np.asarray(high)
    if t.size <= max(int(bins), 1):
        return t, low, high
    starts, _, _ = _segments(t, int(bins))
    with np.errstate(invalid="ignore"):
        lows, highs = np.fmin.reduceat(low, starts), np.fmax.reduceat(high, starts)
    return (np.concatenate((t[starts], t[-1:])), np.concatenate((lows, lows[-1:])),
            np.concatenate((highs, highs[-1:])))


def _columns(ax, dpi):
    """The bins a series of ``ax`` is reduced to at ``dpi``: :data:`BINS_PER_COLUMN` per pixel
    column of the axes' width (the figure's width in inches x ``dpi`` x the axes' width fraction,
    before the layout shrinks it: never fewer than the columns drawn)."""
    width = ax.figure.get_figwidth() * float(dpi) * ax.get_position().width
    return max(1, math.ceil(BINS_PER_COLUMN * width))


class _Envelopes:
    """A figure's reduced series: the full data of each drawn line and band, with the dots per inch
    they were reduced for, so that :func:`save_figure` can reduce them again for more dots."""

    def __init__(self, dpi):
        self.dpi = float(dpi)
        self.series = []  # (artist, axes, kind, full data)

    def line(self, ax, t, y, *args, **kwargs):
        (line,) = ax.plot(*pixel_envelope(t, y, _columns(ax, self.dpi)), *args, **kwargs)
        self.series.append((line, ax, "line", (t, y)))
        return line

    def band(self, ax, t, low, high, **kwargs):
        band = ax.fill_between(*band_envelope(t, low, high, _columns(ax, self.dpi)), **kwargs)
        self.series.append((band, ax, "band", (t, low, high)))
        return band

    def refine(self, dpi):
        """Reduce every series again where ``dpi`` is more than the figure's series were reduced for."""
        if dpi <= self.dpi:
            return
        self.dpi = float(dpi)
        for artist, ax, kind, data in self.series:
            bins = _columns(ax, dpi)
            if kind == "line":
                artist.set_data(*pixel_envelope(*data, bins))
            else:
                artist.set_data(*band_envelope(*data, bins))


_ENVELOPES = "_fuzzadapt_envelopes"


def _reduced(fig, reduce, dpi):
    """Mark ``fig``'s series to be reduced for ``dpi`` (``reduce`` False: every sample is drawn)."""
    setattr(fig, _ENVELOPES, _Envelopes(dpi) if reduce else None)
    return fig


def _line(ax, t, y, *args, **kwargs):
    """``ax.plot(t, y, ...)``, each column of a 2-D ``y`` a line of its own, reduced to the axes'
    pixel columns where the figure is marked so (:func:`_reduced`)."""
    import numpy as np

    envelopes = getattr(ax.figure, _ENVELOPES, None)
    y = np.asarray(y)
    if envelopes is None:
        return ax.plot(t, y, *args, **kwargs)
    columns = [y] if y.ndim < 2 else [y[:, j] for j in range(y.shape[1])]
    return [envelopes.line(ax, np.asarray(t), c, *args, **kwargs) for c in columns]


def _fill(ax, t, low, high, **kwargs):
    """``ax.fill_between(t, low, high, ...)``, reduced as :func:`_line` (``step="post"`` bands)."""
    import numpy as np

    envelopes = getattr(ax.figure, _ENVELOPES, None)
    if envelopes is None or kwargs.get("step") != "post":
        return ax.fill_between(t, low, high, **kwargs)
    return envelopes.band(ax, np.asarray(t), np.asarray(low), np.asarray(high), **kwargs)


def paper_figure(result, title="", zoom_from=0.5, span=None, dpi=DEFAULT_DPI, reduce=True):
    """A 2x2 figure of ``result`` as the paper lays out its figures; returns the Figure. ``span``
    ``(t0, t1)``: draw that time span only (panel (d) from ``max(t0, zoom_from)``). Each series is
    drawn reduced to its panel's pixel columns at ``dpi`` over the span the panel shows
    (:func:`pixel_envelope`; ``reduce=False``: every sample)."""
    fig, axes = plt.subplots(2, 2, figsize=(10, 7), constrained_layout=True)
    _reduced(fig, reduce, dpi)
    t = result.t
    t0, t1 = span if span is not None else (t[0] if t.size else 0.0, float("inf"))
    shown = result.window(t0, t1)
    for i, ax in enumerate(axes[0][: min(2, result.p)]):
        _line(ax, t[shown], result.e[shown, i], ":", color="C0", label=f"$e_{i + 1}$")
        if result.relative_degrees[i] > 1:
            _line(ax, t[shown], result.error_derivative(i, 1)[shown], "-", color="C3", lw=1.0,
                  label=rf"$\dot e_{i + 1}$")
        ax.set_title(f"({'ab'[i]}) tracking errors, output {i + 1}")
        ax.set_xlabel("t [s]")
        ax.legend(loc="upper right")
        ax.grid(alpha=0.3)
    styles = [":", "-", "--", "-."]
    for ax, start, tag in ((axes[1][0], t0, "c"), (axes[1][1], max(zoom_from, t0), "d")):
        mask = result.window(start, t1)
        for i in range(result.p):
            _band(ax, t[mask], result, "v", i, mask, styles[i % 4], f"$v_{i + 1}$", f"C{i}")
        shown_t = t[mask]
        span_text = f"t in [{start:g}, {shown_t[-1]:g}]" if shown_t.size else ""
        ax.set_title(f"({tag}) control inputs, {span_text}")
        ax.set_xlabel("t [s]")
        ax.legend(loc="upper right")
        ax.grid(alpha=0.3)
    status = "" if result.success else f"  [{result.message}]"
    fig.suptitle(_plain(title) + _plain(status), **PLAIN)
    return fig


def _band(ax, t, result, name, i, mask, style, label, color, zorder=None):
    """The mean of signal ``name`` (v or u) over each record interval as a line, and its min-max
    over every sample of the interval as a band; the record's own value where there are no bands.
    Both reduced to the axes' pixel columns where the figure is (:func:`band_envelope`). ``zorder``:
    the band's (its line half a step above), where another signal shares the axes."""
    sig = result.signals
    over = {} if zorder is None else {"zorder": zorder + 0.5}
    if f"{name}_mean" not in sig:
        _line(ax, t, getattr(result, name)[mask, i], style, lw=1.0, color=color, label=label, **over)
        return
    # not antialiased: a band that changes from one interval to the next would draw as faint stripes
    _fill(ax, t, sig[f"{name}_min"][mask, i], sig[f"{name}_max"][mask, i], color=color, alpha=0.3, lw=0,
          step="post", antialiased=False, label=f"{label}: min-max of every sample",
          **({} if zorder is None else {"zorder": zorder}))
    _line(ax, t, sig[f"{name}_mean"][mask, i], style, lw=1.0, color=color, label=f"{label}: mean per interval",
          **over)


#: v and u share an axis unless the larger one's range over the drawn span is this many times the other's
APART = 5.0


def _apart(result, a, b, i, mask):
    """Whether signals ``a`` and ``b`` (``"v"``, ``"u"``) of input ``i`` differ in scale by more than
    :data:`APART` over ``mask`` (from every sample where the bands exist): one would draw flat beside
    the other."""
    import numpy as np

    def scale(name):
        sig = result.signals
        values = (np.concatenate([sig[f"{name}_min"][mask, i], sig[f"{name}_max"][mask, i]]) if f"{name}_min" in sig
                  else getattr(result, name)[mask, i])
        values = values[np.isfinite(values)]
        return float(np.max(np.abs(values))) if values.size else 0.0

    sa, sb = scale(a), scale(b)
    return min(sa, sb) > 0 and max(sa, sb) > APART * min(sa, sb)


def _unit(units, key, i=None):
    """`` [unit]`` for an axis label, from the scenario's ``[units]`` (empty where none is given)."""
    if units is None:
        return ""
    value = getattr(units, key)
    if i is not None:
        value = None if value is None or i >= len(value) else value[i]
    return f" [{_plain(value, 20)}]" if value else ""


def run_figure(result, scenario, span=None, dpi=DEFAULT_DPI, reduce=True):
    """The figure an engineer reads: per output (a row), y and y_d; |e| on a log axis (the
    largest over each record interval); v commanded and u delivered (after the actuator) as the
    mean line with the min-max band over every sample, u on a right axis of its own where the two
    differ in scale by more than :data:`APART` (a command the actuator clips), else v drawn over u
    (a dead-zone's u has the wider band); and, for a controller with a Nussbaum gain,
    zeta and N(zeta) in a last row (a direction searched per channel: each channel's switched gain
    N_i and robust gain k0_i instead, zeta being no part of that search). Units from the scenario's ``[units]``; legends outside the data.
    ``span`` ``(t0, t1)``: draw that time span only. Each series is drawn reduced to its axes' pixel
    columns at ``dpi`` (:func:`pixel_envelope`, :func:`band_envelope`: its picture, at a cost that
    does not grow with the run's length; :func:`save_figure` refines it for a file of more dots per
    inch); ``reduce=False`` draws every sample."""
    import numpy as np

    from ..tracking import offsets

    p = result.p
    units = getattr(scenario, "units", None)
    time = f"t{_unit(units, 'time') or ' [s]'}"
    nussbaum = result.zeta is not None
    rows = p + (1 if nussbaum else 0)
    fig, axes = plt.subplots(rows, 3, figsize=(15, 2.8 * rows + 0.8), squeeze=False, constrained_layout=True)
    _reduced(fig, reduce, dpi)
    every = result.window(*span) if span is not None else np.ones(result.t.size, dtype=bool)
    t = result.t[every]
    twins = {}  # an inputs axis -> the right axis that holds u
    for i, state in enumerate(offsets(result.relative_degrees)):
        ax = axes[i][0]
        _line(ax, t, result.y[every, i], color="C0", lw=1.2, label=f"y{i + 1}")
        _line(ax, t, result.yd[every, i], "--", color="k", lw=1.0, label=f"y{i + 1}, desired")
        ax.set_ylabel(f"output {i + 1}{_unit(units, 'states', state)}")
        ax = axes[i][1]
        sig = result.signals
        worst = (np.maximum(np.abs(sig["e_min"][every, i]), np.abs(sig["e_max"][every, i])) if "e_min" in sig
                 else np.abs(result.e[every, i]))
        _log_y(ax)
        _line(ax, t, np.where(worst > 0, worst, np.nan), color="C3", lw=1.0, label=f"|e{i + 1}| (max per interval)")
        ax.set_ylabel(f"|e{i + 1}|{_unit(units, 'states', state)}")
        ax = axes[i][2]
        apart = _apart(result, "v", "u", i, every)
        # on a shared axis v is drawn over u: a dead-zone's u (2 (v - 3) on the robot) covers v's band
        _band(ax, t, result, "v", i, every, "-", f"v{i + 1} commanded", "C0", zorder=None if apart else 3)
        unit = _unit(units, "inputs", i)
        ax.set_ylabel(f"input {i + 1}{unit}")
        if apart:
            # v far larger than u (a command the actuator clips): u on its own axis, or it draws flat
            twin = ax.twinx()
            _band(twin, t, result, "u", i, every, "-", f"u{i + 1} delivered (right axis)", "C2")
            twin.set_ylabel(f"u{i + 1} delivered{unit}", color="C2")
            twin.tick_params(axis="y", colors="C2")
            ax.set_zorder(twin.get_zorder() + 1)  # v drawn over u, the left axis' background cleared
            ax.patch.set_visible(False)
            twins[ax] = twin
        else:
            _band(ax, t, result, "u", i, every, "-", f"u{i + 1} delivered", "C2")
        ax.set_ylabel(f"input {i + 1}{unit}" + (", v commanded" if ax in twins else ""))
    if nussbaum and np.ndim(result.N) == 2:
        # a direction searched per channel (hysteresis switching): a gain N_i per channel, no zeta
        def per_channel(ax, values, label):  # dashed after the first: equal gains stay visible
            for i in range(p):
                _line(ax, t, values[every, i], ("-", "--", ":")[i % 3], color=f"C{i}", lw=1.2, label=label(i + 1))

        per_channel(axes[p][0], result.N, lambda i: f"N{i} (channel {i})")
        axes[p][0].set_ylabel("switched gain N_i")
        k0 = result.signals.get("k0")
        if k0 is not None and np.ndim(k0) == 2:
            per_channel(axes[p][1], k0, lambda i: f"k0{i}")
            axes[p][1].set_ylabel("robust gain k0_i")
        else:
            axes[p][1].axis("off")
        axes[p][2].axis("off")
    elif nussbaum:
        ax = axes[p][0]
        _line(ax, t, result.zeta[every], color="C4", lw=1.2, label="zeta")
        ax.set_ylabel("zeta")
        ax = axes[p][1]
        _line(ax, t, result.N[every], color="C5", lw=1.2, label="N(zeta)")
        ax.set_ylabel("N(zeta)")
        axes[p][2].axis("off")
    for row in axes:
        for ax in row:
            if not ax.axison:
                continue
            ax.set_xlabel(time)
            ax.grid(alpha=0.3)
            handles, labels = ax.get_legend_handles_labels()
            if ax in twins:
                more = twins[ax].get_legend_handles_labels()
                handles, labels = handles + more[0], labels + more[1]
            ax.legend(handles, labels, loc="upper left", bbox_to_anchor=(1.24 if ax in twins else 1.01, 1.0),
                      fontsize=8, borderaxespad=0)
    status = "" if result.success else f"  [{result.message}]"
    fig.suptitle(_plain(scenario.title or scenario.name) + _plain(status), **PLAIN)
    return fig


def outcome_map(rows, title="Outcome map"):
    """One cell per run: rows are scenario x direction (``+``/``-`` one sign for every channel,
    ``+-``, ``-+`` a sign per channel), columns option x Nussbaum x dt.

    Green: bounded over the horizon (annotated with max |e| over the last 20 s); red: diverged
    (annotated with the time).
    """
    import numpy as np

    from .directions import direction_key, direction_signs

    def order(d):  # one sign (D = +-I) first, then the mixed patterns
        return (0, -d) if isinstance(d, int) else (1, tuple(-s for s in d))

    rows = [r | {"direction": direction_key(r["direction"])} for r in rows]
    row_keys = sorted({(r["scenario"], r["direction"]) for r in rows}, key=lambda k: (k[0], order(k[1])))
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
            t_end = r["t_end"]
            text = (f"{r['max_e_last']:.0e}" if r["bounded"] and r["max_e_last"] is not None
                    else f"{t_end:.0f}s" if t_end >= 10 else f"{t_end:.1f}s")
            ax.text(j, i, text, ha="center", va="center", fontsize=6)
    cmap = matplotlib.colors.ListedColormap(["#e8a0a0", "#f2e3a0", "#a8d8a0"])
    ax.imshow(image, cmap=cmap, vmin=0, vmax=2, aspect="auto")
    ax.set_yticks(range(len(row_keys)), [f"{sc} {direction_signs(d)}" for sc, d in row_keys], fontsize=7)
    ax.set_xticks(range(len(col_keys)), [f"{o}\n{n} {dt:g}" for o, n, dt in col_keys], fontsize=6, rotation=90)
    ax.set_title(f"{title}\ngreen: bounded, max|e| <= 1e-2 over the closing window (value shown); "
                 "yellow: bounded, larger errors; red: diverged (time shown)", fontsize=8)
    return fig


def categorical(values):
    """Whether a varied column is a category rather than a number on an axis: text (``"N1"``,
    ``"tanh"``, a case name) or a sign (only -1 and +1: a control direction), whose values have no
    distance between them to plot."""
    values = list(values)
    return any(isinstance(v, str) for v in values) or (bool(values) and {float(v) for v in values} <= {-1.0, 1.0})


def _is_sequence(v):
    return isinstance(v, (list, tuple)) or hasattr(v, "__len__") and not isinstance(v, str)


def _sign_lists(values):
    """Whether every value is a list of signs (a control direction per input: a category)."""
    return bool(values) and all(_is_sequence(v) and len(v) and {float(s) for s in v} <= {-1.0, 1.0} for v in values)


def _axis_values(frame, column):
    """``(numbers, labels)``: a varied column as positions on an axis. A list value counts by its
    first entry (gains given per channel are usually equal), except lists of signs (a direction per
    input: :func:`~.directions.direction_words`); categories (:func:`categorical`) sit at 0, 1, ...
    in order of appearance (signs: -1 first), with their ``labels`` (None for numbers)."""
    import numpy as np

    from .directions import direction_words

    values = frame[column].tolist()
    if _sign_lists(values):
        texts = [direction_words(v) for v in values]
        labels = list(dict.fromkeys(texts))
        return np.array([labels.index(t) for t in texts], dtype=float), labels
    values = [v[0] if _is_sequence(v) else v for v in values]
    if categorical(values):
        texts = [v if isinstance(v, str) else f"{v:+g}" for v in values]
        labels = list(dict.fromkeys(sorted(texts) if not any(isinstance(v, str) for v in values) else texts))
        return np.array([labels.index(t) for t in texts], dtype=float), labels
    return np.array(values, dtype=float), None


def _case_groups(frame):
    """``[(label, mask)]``: one group per ``[[cases]]`` entry (the whole table when there are none)."""
    import numpy as np

    if "case" not in frame.columns:
        return [(None, np.ones(len(frame), dtype=bool))]
    return [(str(c), (frame["case"] == c).to_numpy()) for c in dict.fromkeys(frame["case"].tolist())]


def sweep_map(frame, x, y, title=""):
    """Bounded (green) or diverged (red) for each run, over two varied values."""
    import numpy as np

    fig, ax = plt.subplots(figsize=(6, 4.5), constrained_layout=True)
    ok = frame["success"].to_numpy(dtype=bool)
    (xs, x_labels), (ys, y_labels) = _axis_values(frame, x), _axis_values(frame, y)
    rng = np.random.default_rng(0)  # a small jitter so that repeated grid values stay visible
    jx = 0.01 * (np.ptp(xs) or 1.0) * rng.standard_normal(xs.size)
    jy = 0.01 * (np.ptp(ys) or 1.0) * rng.standard_normal(ys.size)
    markers = "osD^v<>p*h"
    groups = _case_groups(frame)
    for n, (case, mask) in enumerate(groups):
        if x_labels is not None and len(groups) > 1:  # cases side by side at each category
            jx = np.where(mask, jx + 0.3 * (n - (len(groups) - 1) / 2) / len(groups), jx)
        good, bad = mask & ok, mask & ~ok
        name = f"{case}: " if case is not None else ""
        ax.scatter(xs[good] + jx[good], ys[good] + jy[good], c="#2e8b57", marker=markers[n % len(markers)], s=18,
                   label=_label(f"{name}bounded ({good.sum()})"))
        ax.scatter(xs[bad] + jx[bad], ys[bad] + jy[bad], c="#c0392b", marker="x" if case is None else markers[n % 10],
                   s=22, label=_label(f"{name}diverged ({bad.sum()})"))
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
    """Each windowed metric (rows) against each varied parameter (columns), bounded runs only, one
    colour per ``[[cases]]`` entry; categories (:func:`categorical`) as labelled positions."""
    import numpy as np

    ok = frame["success"].to_numpy(dtype=bool)
    groups = _case_groups(frame)
    fig, axes = plt.subplots(len(metrics), len(parameters), squeeze=False,
                             figsize=(3.2 * len(parameters) + 1, 2.6 * len(metrics)), constrained_layout=True)
    for i, metric in enumerate(metrics):
        values = frame[metric].to_numpy(dtype=float)
        for j, param in enumerate(parameters):
            ax = axes[i][j]
            positions, labels = _axis_values(frame, param)
            for case, mask in groups:
                ax.scatter(positions[ok & mask], values[ok & mask], s=10, alpha=0.7, label=_label(case) if case else None)
            if len(groups) > 1 and i == 0 and j == 0:
                ax.legend(fontsize=7)
            if labels is not None:
                ax.set_xticks(range(len(labels)), [_plain(v) for v in labels], **PLAIN)
            if np.all(values[ok] > 0):
                _log_y(ax)
            ax.set_xlabel(_plain(param), fontsize=8, **PLAIN)
            ax.set_ylabel(metric, fontsize=8)
            ax.grid(alpha=0.3)
    fig.suptitle("windowed metrics of the bounded runs against the varied values", fontsize=9)
    return fig


def histogram_by(frame, grid):
    """What a campaign's histogram is split by: ``"case"`` when it has ``[[cases]]``, else the
    first grid axis when it has at most 4 values, else nothing."""
    if "case" in frame.columns and frame["case"].nunique() > 1:
        return "case"
    return grid[0][0] if grid and len(grid[0][1]) <= 4 else None


def _value_groups(frame, column, ok):
    """``[(label, mask)]`` of the runs ``ok`` by the value of ``column`` (a list as a tuple, a list
    of signs in words), in sorted order of the values."""
    import numpy as np

    from .directions import direction_words

    values = frame[column].tolist()
    signs = _sign_lists(values)
    keys = [tuple(np.asarray(v).tolist()) if _is_sequence(v) else v for v in values]
    out = []
    for key in sorted(set(keys), key=lambda k: (str(type(k)), k)):
        mask = ok & np.array([k == key for k in keys], dtype=bool)
        out.append((direction_words(key) if signs else key, mask))
    return out


def sweep_histogram(frame, metric="max_e", by=None):
    """The distribution of ``metric`` over the bounded runs (one histogram per value of ``by``: the
    case, or a grid axis of few values; :func:`histogram_by` chooses)."""
    import numpy as np

    fig, ax = plt.subplots(figsize=(6, 4), constrained_layout=True)
    ok = frame["success"].to_numpy(dtype=bool)
    groups = [(None, ok)] if by is None else _value_groups(frame, by, ok)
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
        _log_y(ax)
    ax.set_xlabel("trial")
    ax.set_ylabel("training cost")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    return fig


#: What the vector files are written with: TrueType (Type 42) fonts in PDF, which journals' checks
#: accept (matplotlib's default Type 3 is refused by some); SVG ids from a fixed salt, and no
#: date in either, so that the same figure gives the same bytes.
_VECTOR = {"pdf.fonttype": 42, "svg.hashsalt": "fuzzadapt", "svg.fonttype": "path"}
_METADATA = {"png": None, "pdf": {"CreationDate": None, "ModDate": None}, "svg": {"Date": None}}


def save_figure(fig, path, dpi=DEFAULT_DPI, files=None):
    """Write a figure without leaving a half-written file: as PNG at ``path`` (``dpi``), or, with
    ``files`` (a :class:`FigureFiles`), in each of its formats beside ``path`` (its suffix
    replaced). Returns the paths written. A figure whose series were reduced to its pixel columns
    (:func:`run_figure`, :func:`paper_figure`) is reduced again for a larger ``dpi`` first."""
    targets = [("png", Path(path), dpi)] if files is None else [
        (fmt, target, files.dpi) for fmt, target in zip(files.formats, files.paths(path))]
    try:
        with matplotlib.rc_context(_VECTOR):
            for fmt, target, dots in targets:
                envelopes = getattr(fig, _ENVELOPES, None)
                if envelopes is not None:
                    envelopes.refine(dots)
                atomic_write(target, lambda tmp, fmt=fmt, dots=dots: fig.savefig(
                    tmp, dpi=dots, format=fmt, metadata=_METADATA[fmt]))
    finally:
        plt.close(fig)
    return [target for _, target, _ in targets]
