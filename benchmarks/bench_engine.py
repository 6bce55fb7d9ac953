"""The compiled C engine against the JAX loop and the NumPy loop, in one process (docs/export.md,
"The compiled engine").

Prints, medians of ``--repeats`` timed runs after a first run that builds or compiles:

- per scenario (robot-deadzone, 243 + 81 rules, and a delay scenario, delay-deadzone): µs per
  closed-loop sample of ``fuzzadapt run``'s loop (the record path, ``simulate``: JAX, and
  ``simulate_c``: C) and of the in-loop metrics run of campaigns (``summarize``: JAX, and
  ``summarize_c``: C), with the ratios; for robot-deadzone also the NumPy loop
  (``benchmarks/numpy_reference.py``, the same law) and the ratio to it; the generated source's
  size, the translation time and the compiler's time (a fresh cache), and the delay scenario's
  cost relative to the robot's;
- the shipped ``robot-payload-montecarlo`` campaign (400 runs of 60 s at 1 kHz; ``--draws`` fewer)
  with ``--engine c --workers 2`` and ``--engine c --batch 32 --workers 2`` (32 runs per C call on
  2 threads of one process) against today's default engine (JAX, ``--workers 2``): wall seconds
  and the ratios (each engine's worker start-up and build or compilation included, as a user pays
  them; each C variant from a fresh C cache, JAX's persistent cache as it stands).

Run:  python benchmarks/bench_engine.py [--robot-s 5] [--delay-s 1] [--repeats 3] [--draws 200]
      [--batch 32] [--no-campaign | --campaign-only]
``FUZZADAPT_ENGINE_CFLAGS="-O3 -march=native"`` times a native build (docs/export.md).
"""

import argparse
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import numpy_reference  # noqa: E402

from fuzzadapt.config import build, load_scenario  # noqa: E402
from fuzzadapt.export import engine as c_engine  # noqa: E402
from fuzzadapt.simulation import simulate, summary  # noqa: E402


def _median_us(fn, samples, repeats):
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return 1e6 * statistics.median(times) / samples


def _run_us(fn, samples, repeats):
    """µs per sample of a ``simulate``-like call, from its own ``timing["run_s"]`` (the loop,
    without the set-up and the compilation)."""
    return 1e6 * statistics.median(fn().timing["run_s"] for _ in range(repeats)) / samples


def scenario(name, horizon, repeats, numpy_s=None):
    spec = load_scenario(name)
    loop, x0 = build(spec)
    dt = spec.simulation.dt
    n = int(round(horizon / dt))
    kw = {"t_final": horizon, "dt": dt}
    built = []
    for fn in (c_engine.simulate_c, c_engine.summarize_c):
        before = set(c_engine._ENGINES)
        fn(loop, x0, **kw)  # translate and build (a fresh cache)
        built += [c_engine._ENGINES[k] for k in set(c_engine._ENGINES) - before]
    simulate(loop, x0, progress=False, **kw)
    summary.summarize(loop, x0, **kw)  # compile
    out = {
        "samples": n,
        "record C": _run_us(lambda: c_engine.simulate_c(loop, x0, progress=False, **kw), n, repeats),
        "record JAX": _run_us(lambda: simulate(loop, x0, progress=False, **kw), n, repeats),
        "metrics C": _median_us(lambda: c_engine.summarize_c(loop, x0, **kw), n, repeats),
        "metrics JAX": _median_us(lambda: summary.summarize(loop, x0, **kw), n, repeats),
        "builds": [(e.source_bytes, e.translate_s, e.build_s) for e in built],
    }
    if numpy_s is not None:
        m = int(round(numpy_s / dt))
        out["NumPy"] = _median_us(lambda: numpy_reference.simulate(numpy_s, dt=dt, record_every=10), m,
                                  max(1, repeats // 2))
    return out


def campaign(draws, workers, batch):
    """Wall seconds of the shipped campaign on each engine (``draws`` per direction, default the
    spec's 200): the C engine in ``workers`` processes and in batches of ``batch`` runs per C call
    on ``workers`` threads of this process, and the JAX engine in ``workers`` processes."""
    import tomllib

    import fuzzadapt
    from fuzzadapt.campaign import run

    data = tomllib.loads((Path(fuzzadapt.__file__).parent / "specs" / "robot-payload-montecarlo.toml").read_text())
    if draws is not None:
        data["random"]["samples"] = draws
    out = {}
    for label, compute, b in (("C", "c", None), ("C batched", "c", batch), ("JAX", "jax", None)):
        if compute == "c":  # each C variant from a fresh build cache, as a first campaign pays it
            os.environ["FUZZADAPT_C_CACHE"] = tempfile.mkdtemp(prefix="fuzzadapt-bench-c-")
            c_engine._ENGINES.clear()
        start = time.perf_counter()
        frame = run(data, workers=workers, batch=b, compute=compute, progress=False)
        out[label] = (time.perf_counter() - start, len(frame), int(frame["success"].sum()), frame.attrs["engine"])
    return out


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--robot-s", type=float, default=5.0, help="robot-deadzone horizon (s, at dt = 1e-4)")
    parser.add_argument("--delay-s", type=float, default=1.0, help="delay-deadzone horizon (s)")
    parser.add_argument("--numpy-s", type=float, default=0.5, help="the NumPy loop's horizon (s)")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--draws", type=int, default=None, help="the campaign's draws per direction (default 200)")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--batch", type=int, default=32, help="runs per C call of the batched C campaign")
    parser.add_argument("--no-campaign", action="store_true")
    parser.add_argument("--campaign-only", action="store_true")
    args = parser.parse_args(argv)
    os.environ.setdefault("FUZZADAPT_C_CACHE", tempfile.mkdtemp(prefix="fuzzadapt-bench-c-"))
    flags = " ".join(c_engine.engine_flags())
    print(f"C engine flags: -std=c99 ... -O2 {flags}; {os.cpu_count()} cores, load {os.getloadavg()[0]:.1f}")
    results = {}
    for name, horizon, numpy_s in () if args.campaign_only else (
            ("robot-deadzone", args.robot_s, args.numpy_s), ("delay-deadzone", args.delay_s, None)):
        r = scenario(name, horizon, args.repeats, numpy_s)
        results[name] = r
        print(f"\n{name}, {r['samples']} samples (medians of {args.repeats}), µs per closed-loop sample:")
        print(f"  record (fuzzadapt run):   C {r['record C']:.3f}   JAX {r['record JAX']:.3f}   "
              f"JAX/C = {r['record JAX'] / r['record C']:.1f}x")
        print(f"  metrics (sweep, tune):    C {r['metrics C']:.3f}   JAX {r['metrics JAX']:.3f}   "
              f"JAX/C = {r['metrics JAX'] / r['metrics C']:.1f}x")
        if "NumPy" in r:
            print(f"  NumPy loop:               {r['NumPy']:.1f}   "
                  f"NumPy/C (record) = {r['NumPy'] / r['record C']:.0f}x")
        for size, tr_s, b_s in r["builds"]:
            print(f"  build: {size / 1024:.0f} KiB of C, translated in {tr_s:.2f} s, compiled in {b_s:.2f} s")
    if results:
        robot, delay = results["robot-deadzone"], results["delay-deadzone"]
        print(f"\ndelay-deadzone / robot-deadzone, C: record {delay['record C'] / robot['record C']:.1f}x, "
              f"metrics {delay['metrics C'] / robot['metrics C']:.1f}x")
    if not args.no_campaign:
        c = campaign(args.draws, args.workers, args.batch)
        (c_s, n, ok_c, c_name), (b_s, _, ok_b, b_name), (j_s, _, ok_j, j_name) = c["C"], c["C batched"], c["JAX"]
        print(f"\nrobot-payload-montecarlo, {n} runs, wall: JAX --workers {args.workers} {j_s:.1f} s ({j_name}, "
              f"{ok_j} bounded)")
        print(f"  --engine c --workers {args.workers}: {c_s:.1f} s ({c_name}, {ok_c} bounded), JAX/C {j_s / c_s:.1f}x")
        print(f"  --engine c --batch {args.batch} --workers {args.workers}: {b_s:.1f} s ({b_name}, {ok_b} bounded), "
              f"JAX/C {j_s / b_s:.1f}x")
    return 0


if __name__ == "__main__":
    sys.exit(main())
