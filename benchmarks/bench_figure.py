"""Cost of the engineer figure (``run_figure`` + ``save_figure``) against the run's length.

``fuzzadapt run`` draws :func:`fuzzadapt.outputs.plotting.run_figure` from the run's record (one
row per sample at 1 kHz: 60 000 rows for 60 s). Each drawn series is reduced to its axes' pixel
columns before it is drawn (``pixel_envelope``, ``band_envelope``); ``reduce=False`` draws every
sample, as before issue 32. Both are timed, interleaved, for runs of 60 s and 600 s at 1 kHz: the
figure built and written as PNG at the default dpi (110, constrained layout), median of
``--repeats``; then the ratios full / reduced, and how the reduced cost grows from 60 s to 600 s.

The runs are synthetic by default (two outputs of relative degree 2, a control that chatters from
sample to sample in bursts, one-sample spikes, a saturated u, a Nussbaum gain: every panel of the
figure, the record's bands included), so nothing is simulated; ``--scenario NAME`` times the record
of a simulated run of that scenario instead (simulated once per length, not timed).

Run:  python benchmarks/bench_figure.py [--repeats 3] [--lengths 60,600] [--scenario robot-deadzone-robust-1khz]
"""

import argparse
import os
import platform
import statistics
import sys
import tempfile
import time
import types
from pathlib import Path

import matplotlib
import numpy as np

RATE = 1000.0  # samples per second


def synthetic(seconds, rate=RATE, seed=0):
    """``(result, scenario)`` of a synthetic run of ``seconds`` at ``rate`` (every signal the
    engineer figure draws), written directly as a ``SimulationResult``."""
    from fuzzadapt.simulation.result import SimulationResult

    rng = np.random.default_rng(seed)
    n = int(round(seconds * rate)) + 1
    t = np.arange(n) / rate
    yd = np.stack([np.sin(t), np.cos(0.7 * t)], 1)
    e = 0.05 * np.exp(-t / 5)[:, None] * np.sin(3 * t)[:, None] + 2e-4 * rng.standard_normal((n, 2))
    x = np.stack([(yd - e)[:, 0], np.cos(t), (yd - e)[:, 1], -0.7 * np.sin(0.7 * t)], 1)
    xd = np.stack([yd[:, 0], np.cos(t), yd[:, 1], -0.7 * np.sin(0.7 * t)], 1)
    bursts = (np.sin(0.3 * t) > 0.3)[:, None]  # chattering from sample to sample, in bursts
    v = 5 * np.sin(t)[:, None] + 3 * bursts * np.sign(rng.standard_normal((n, 2))) + 0.2 * rng.standard_normal((n, 2))
    v[rng.integers(0, n, 20), 0] = 40.0  # one-sample spikes
    u = np.clip(v, -6, 6)  # saturated
    signals = {"zeta": np.cumsum(np.abs(e[:, 0])) / rate}
    signals["N"] = signals["zeta"] ** 2 * np.cos(signals["zeta"])
    for name, a in (("v", v), ("u", u), ("e", e)):  # one sample per record interval: min = max = mean
        signals |= {f"{name}_min": a, f"{name}_max": a, f"{name}_mean": a}
    result = SimulationResult(t=t, x=x, xd=xd, v=v, u=u, S=e, signals=signals, relative_degrees=(2, 2),
                              success=True, message="", dt=1 / rate, timing={})
    return result, types.SimpleNamespace(units=None, title=f"synthetic, {seconds:g} s at 1 kHz",
                                         name=f"synthetic-{seconds:g}s")


def simulated(name, seconds):
    """``(result, scenario)`` of scenario ``name`` simulated for ``seconds`` at 1 kHz."""
    from fuzzadapt.config import build, load_scenario
    from fuzzadapt.simulation import simulate

    scenario = load_scenario(name)
    loop, x0 = build(scenario)
    return simulate(loop, x0, t_final=seconds, dt=1 / RATE, progress=False), scenario


def figure_seconds(result, scenario, reduce, folder):
    """Seconds to build the engineer figure of ``result`` and write it as PNG (default dpi)."""
    from fuzzadapt.outputs.plotting import run_figure, save_figure

    start = time.perf_counter()
    save_figure(run_figure(result, scenario, reduce=reduce), Path(folder) / f"{scenario.name}-{reduce}.png")
    return time.perf_counter() - start


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3, help="timed figures of each kind and length (default 3)")
    parser.add_argument("--lengths", default="60,600", help="run lengths in s, a comma list (default 60,600)")
    parser.add_argument("--scenario", default=None, help="a scenario to simulate (default: synthetic runs)")
    parser.add_argument("--keep", default=None, help="a folder to keep the last PNG of each kind and length in")
    args = parser.parse_args(argv)
    lengths = [float(s) for s in args.lengths.split(",")]

    print(f"engineer figure (run_figure + save_figure, PNG at 110 dpi) of {args.scenario or 'synthetic'} runs "
          f"at 1 kHz; median of {args.repeats} (interleaved), after one untimed figure of each")
    print(f"matplotlib {matplotlib.__version__}, numpy {np.__version__}, python {platform.python_version()}, "
          f"{os.cpu_count()} CPUs")
    medians = {}
    with tempfile.TemporaryDirectory() as scratch:
        folder = args.keep or scratch
        os.makedirs(folder, exist_ok=True)
        for seconds in lengths:
            result, scenario = synthetic(seconds) if args.scenario is None else simulated(args.scenario, seconds)
            for reduce in (True, False):  # warm: fonts, caches
                figure_seconds(result, scenario, reduce, folder)
            times = {True: [], False: []}
            for _ in range(args.repeats):
                for reduce in (True, False):
                    times[reduce].append(figure_seconds(result, scenario, reduce, folder))
            medians[seconds] = {k: statistics.median(v) for k, v in times.items()}
            m = medians[seconds]
            print(f"  {seconds:6g} s ({result.t.size:>7,} samples): reduced {m[True]:6.3f} s "
                  f"(min {min(times[True]):.3f}), every sample {m[False]:7.3f} s (min {min(times[False]):.3f}); "
                  f"full / reduced {m[False] / m[True]:5.1f}x")
            sys.stdout.flush()
    if len(lengths) > 1:
        a, b = lengths[0], lengths[-1]
        print(f"  {b:g} s / {a:g} s: reduced {medians[b][True] / medians[a][True]:.2f}x, "
              f"every sample {medians[b][False] / medians[a][False]:.2f}x (the run {b / a:g}x longer)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
