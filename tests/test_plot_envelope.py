"""Issue 32: the figures draw each series reduced to their axes' pixel columns (``pixel_envelope``,
``band_envelope``), and the picture is that of every sample."""

import io
import types

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from fuzzadapt.outputs import plotting  # noqa: E402
from fuzzadapt.outputs.plotting import DEFAULT_DPI, band_envelope, pixel_envelope  # noqa: E402

#: The fraction of pixels that may differ clearly (by more than CLEAR of 255 in a channel) between a
#: long signal drawn from every sample and from its envelope, at the default dpi. Measured (Agg,
#: matplotlib 3.11): 0.26 % for the line of `chattering(200_000)` (antialiased edges where a line's
#: vertices moved), 0.27 % for `run_figure` of a 20 s run; every 50th sample instead: 3.3 %.
CLEAR, MOST = 32, 0.005
#: The fraction of pixels a band drawn from every sample fills and its envelope may leave out (the
#: envelope never leaves one out: measured 0.0 %; every 50th sample: 0.29 %). The envelope fills more:
#: the rows the samples of a pixel column cover less than half the time, which a non-antialiased fill
#: of every sample leaves out (about 5 % of this picture): the extremes of a chattering band.
MISSED = 0.001
#: The same for a figure with dotted lines (the paper's layout): a dotted line's dots sit along its
#: length, which the envelope shortens where noise zigzags within a pixel column, so the dots fall
#: elsewhere (measured: 1.2 % of the paper figure of a 20 s run; the solid run figure: 0.27 %).
DOTTED = 0.02


def chattering(n, seed=0):
    """A long noisy signal that chatters (a sign that switches at random, in bursts), with one-sample
    spikes and a saturated stretch: what a decimation would lose."""
    rng = np.random.default_rng(seed)
    t = np.linspace(0.0, 60.0, n)
    y = np.sin(0.5 * t) + 0.05 * rng.standard_normal(n)
    y += np.where(np.sin(0.9 * t) > 0.2, 0.6 * np.where(rng.random(n) < 0.5, 1.0, -1.0), 0.0)
    y[rng.integers(0, n, 25)] += rng.choice([-3.0, 3.0], 25)
    y[(t > 40) & (t < 45)] = np.clip(y[(t > 40) & (t < 45)], -0.4, 0.4)
    return t, y


def bins_of(t, bins):
    width = t[-1] - t[0]
    return np.minimum(((t - t[0]) * (bins / width)).astype(int), bins - 1)


def test_the_envelope_keeps_every_bins_first_last_least_and_largest_sample():
    t, y = chattering(200_000)
    bins = 700
    tr, yr = pixel_envelope(t, y, bins)
    assert 2 * bins <= tr.size <= 4 * bins
    assert np.all(np.diff(tr) >= 0)  # in time order
    assert (tr[0], yr[0], tr[-1], yr[-1]) == (t[0], y[0], t[-1], y[-1])
    assert yr.min() == y.min() and yr.max() == y.max()
    full, kept = bins_of(t, bins), bins_of(tr, bins)
    for b in range(bins):
        samples, chosen = y[full == b], yr[kept == b]
        assert chosen.min() == samples.min() and chosen.max() == samples.max()
        assert chosen[0] == samples[0] and chosen[-1] == samples[-1]
    # every kept point is a sample of the series
    index = np.searchsorted(t, tr)
    assert np.array_equal(t[index], tr) and np.array_equal(y[index], yr)


def test_the_band_envelope_covers_every_samples_band():
    t, y = chattering(200_000)
    low, high = y - np.abs(np.sin(t)), y + 0.1
    bins = 700
    tb, lb, hb = band_envelope(t, low, high, bins)
    assert tb.size <= bins + 1 and tb[0] == t[0] and tb[-1] == t[-1]
    assert lb.min() == low.min() and hb.max() == high.max()
    step = np.searchsorted(tb, t, side="right") - 1  # the reduced step that holds each sample
    assert np.all(lb[step] <= low) and np.all(hb[step] >= high)


def test_gaps_stay_gaps_and_short_series_are_unchanged():
    t, y = chattering(100_000)
    y[30_000:30_500] = np.nan
    tr, yr = pixel_envelope(t, y, 500)
    assert np.isnan(yr).any() and np.nanmax(yr) == np.nanmax(y) and np.nanmin(yr) == np.nanmin(y)
    gap = np.flatnonzero(np.isnan(yr))
    assert tr[gap[0]] == t[30_000] and tr[gap[-1]] == t[30_499]
    assert tr[gap[0] - 1] == t[29_999] and tr[gap[-1] + 1] == t[30_500]
    t, y = chattering(400)
    for bins in (400, 1000):
        tr, yr = pixel_envelope(t, y, bins)
        assert np.array_equal(tr, t) and np.array_equal(yr, y)
        tb, lb, hb = band_envelope(t, y - 1, y + 1, bins)
        assert np.array_equal(tb, t) and np.array_equal(lb, y - 1) and np.array_equal(hb, y + 1)


def picture(draw, size=(5.0, 3.0)):
    """The RGBA pixels of one axes drawn by ``draw(ax, bins)`` at the default dpi (Agg), limits fixed."""
    fig, ax = plt.subplots(figsize=size, dpi=DEFAULT_DPI)
    draw(ax, plotting._columns(ax, DEFAULT_DPI))
    ax.set_xlim(0, 60)
    ax.set_ylim(-5, 5)
    fig.canvas.draw()
    pixels = np.asarray(fig.canvas.buffer_rgba()).astype(int)
    plt.close(fig)
    return pixels


def differing(a, b):
    """The fraction of pixels that differ clearly (more than CLEAR in a channel)."""
    return float(np.mean(np.abs(a - b).max(axis=2) > CLEAR))


def test_the_picture_of_a_long_chattering_signal_is_that_of_every_sample():
    t, y = chattering(200_000)

    def line(reduce):
        def draw(ax, bins):
            ax.plot(*(reduce(bins) if reduce else (t, y)), lw=1.0, color="C0")
        return draw

    full = picture(line(None))
    reduced = differing(full, picture(line(lambda bins: pixel_envelope(t, y, bins))))
    decimated = differing(full, picture(line(lambda bins: (t[::50], y[::50]))))
    assert reduced <= MOST < decimated, (reduced, decimated)



def test_the_band_of_a_long_chattering_signal_fills_every_pixel_of_every_sample():
    t, y = chattering(200_000)
    low, high = y - 0.2, y + 0.2

    def band(reduce):  # opaque here, so that a pixel left out is plain
        def draw(ax, bins):
            ax.fill_between(*(reduce(bins) if reduce else (t, low, high)), step="post", lw=0, antialiased=False,
                            color="C2")
        return draw

    def missed(other):
        filled = [np.abs(a - 255).max(axis=2) > CLEAR for a in (full, other)]
        return float(np.mean(filled[0] & ~filled[1]))

    full = picture(band(None))
    reduced = missed(picture(band(lambda bins: band_envelope(t, low, high, bins))))
    decimated = missed(picture(band(lambda bins: (t[::50], low[::50], high[::50]))))
    assert reduced <= MISSED < decimated, (reduced, decimated)


def synthetic(seconds, rate=1000.0, seed=1):
    """A run's result (two outputs, the bands, a Nussbaum gain) and a scenario, written directly."""
    from fuzzadapt.simulation.result import SimulationResult

    rng = np.random.default_rng(seed)
    n = int(seconds * rate) + 1
    t = np.arange(n) / rate
    yd = np.stack([np.sin(t), np.cos(0.7 * t)], 1)
    e = 0.05 * np.exp(-t / 5)[:, None] * np.sin(3 * t)[:, None] + 2e-4 * rng.standard_normal((n, 2))
    x = np.stack([(yd - e)[:, 0], np.zeros(n), (yd - e)[:, 1], np.zeros(n)], 1)
    xd = np.stack([yd[:, 0], np.zeros(n), yd[:, 1], np.zeros(n)], 1)
    v = 5 * np.sin(t)[:, None] + 3 * np.sign(rng.standard_normal((n, 2))) + 0.2 * rng.standard_normal((n, 2))
    u = np.clip(v, -6, 6)
    signals = {"zeta": np.cumsum(np.abs(e[:, 0])) / rate}
    signals["N"] = signals["zeta"] ** 2 * np.cos(signals["zeta"])
    for name, a in (("v", v), ("u", u), ("e", e)):
        signals |= {f"{name}_min": a - 0.3, f"{name}_max": a + 0.3, f"{name}_mean": a}
    result = SimulationResult(t=t, x=x, xd=xd, v=v, u=u, S=e, signals=signals, relative_degrees=(2, 2),
                              success=True, message="", dt=1 / rate, timing={})
    return result, types.SimpleNamespace(units=None, title="synthetic", name="synthetic")


def png_pixels(fig, dpi=DEFAULT_DPI):
    buffer = io.BytesIO()
    fig.savefig(buffer, dpi=dpi, format="png")
    plt.close(fig)
    return plt.imread(io.BytesIO(buffer.getvalue()), format="png")


@pytest.mark.parametrize("figure", ["run", "paper"])
def test_the_figures_draw_the_envelope_and_look_the_same(figure):
    result, scenario = synthetic(20.0)

    def draw(reduce):
        if figure == "run":
            return plotting.run_figure(result, scenario, reduce=reduce)
        return plotting.paper_figure(result, "synthetic", span=(0.0, 15.0), reduce=reduce)

    fig = draw(True)
    drawn = [line.get_xdata().size for ax in fig.axes for line in ax.lines]
    assert max(drawn) < result.t.size / 4  # every series reduced
    full, reduced = png_pixels(draw(False)), png_pixels(fig)
    assert full.shape == reduced.shape
    assert np.mean(np.abs(full - reduced).max(axis=2) > CLEAR / 255) <= (MOST if figure == "run" else DOTTED)


def test_a_zoomed_panel_is_reduced_over_its_own_span_and_a_short_run_not_at_all():
    result, _ = synthetic(20.0)
    for start in (10.0, 19.5):  # 10 001 samples shown, reduced over [10, 20]; 501, fewer than the bins
        fig = plotting.paper_figure(result, "synthetic", zoom_from=start)
        zoom = fig.axes[3]  # panel (d); its first line: v1's mean
        shown = result.window(start)
        t, mean = pixel_envelope(result.t[shown], result.signals["v_mean"][shown, 0],
                                 plotting._columns(zoom, DEFAULT_DPI))
        assert t[0] == start and (t.size < shown.sum()) == (start == 10.0)
        assert np.array_equal(zoom.lines[0].get_xdata(), t) and np.array_equal(zoom.lines[0].get_ydata(), mean)
        plt.close(fig)
    short, scenario = synthetic(0.5)
    fig = plotting.run_figure(short, scenario)
    assert np.array_equal(fig.axes[0].lines[0].get_xdata(), short.t)
    assert np.array_equal(fig.axes[0].lines[0].get_ydata(), short.y[:, 0])
    plt.close(fig)


def test_a_file_of_more_dots_per_inch_is_drawn_from_a_finer_envelope(tmp_path):
    result, scenario = synthetic(60.0)
    fig = plotting.run_figure(result, scenario)
    line = fig.axes[0].lines[0]
    coarse = line.get_xdata().size
    bins = plotting._columns(fig.axes[0], 4 * DEFAULT_DPI)
    plotting.save_figure(fig, tmp_path / "fine.png", dpi=4 * DEFAULT_DPI)
    assert line.get_xdata().size > 2 * coarse
    assert np.array_equal(line.get_ydata(), pixel_envelope(result.t, result.y[:, 0], bins)[1])
