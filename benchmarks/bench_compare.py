"""`fuzzadapt compare` against `fuzzadapt sweep` on the same runs (issue 32): a comparison of three
controllers of the robot (the PID, the 1 kHz recommendation, the gentle law) on the same held-out
draws, both directions, without tuning, and the campaign its judgement is
(:func:`fuzzadapt.compare.spec.held_out_data`) run by the sweep command; each as the command a user
waits for (outputs written, every run computed: a fresh folder each time), alternated, in one
process. Prints each wall time, the cost per closed-loop sample and the median ratio.

    python benchmarks/bench_compare.py [--samples 8] [--horizon 20] [--engine jax|c] [--repeats 2]

Target (2-core machine): compare within 1.5x of sweep's cost per sample on the same runs.
"""

import argparse
import statistics
import tempfile
import time
from pathlib import Path

SPEC = """
name = "bench-compare"
title = "three controllers of the robot on the same draws"
base = "robot-deadzone-robust-1khz"
horizon = {horizon}
dt = 1.0e-3
window = [{w0}, {horizon}]

[set]
"conditions.u_max" = [30.0, 30.0]

[grid]
"plant.direction" = [1, -1]

[random]
samples = {samples}
seed = 2027
method = "lhs"
"plant.me" = {{ uniform = [1.0, 3.0] }}
"plant.x0[0]" = {{ uniform = [-0.5, 1.5] }}

[[controllers]]
name = "pid"
label = "PID (anti-windup)"
base = "robot-deadzone-pid-1khz"
set = {{ "controller.u_max" = [18.0, 18.0] }}

[[controllers]]
name = "recommended"
label = "1 kHz recommendation"
base = "robot-deadzone-recommended-1khz"

[[controllers]]
name = "smooth"
label = "gentle law"
base = "robot-deadzone-smooth-1khz"
"""


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=8)
    parser.add_argument("--horizon", type=float, default=20.0)
    parser.add_argument("--engine", default="jax", choices=["jax", "c"])
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--repeats", type=int, default=2)
    args = parser.parse_args()

    from fuzzadapt.campaign.command import sweep_command
    from fuzzadapt.compare import load_compare_spec
    from fuzzadapt.compare.command import compare_command
    from fuzzadapt.compare.spec import held_out_data

    root = Path(tempfile.mkdtemp(prefix="bench-compare-"))
    path = root / "spec.toml"
    path.write_text(SPEC.format(horizon=args.horizon, w0=args.horizon / 2, samples=args.samples))
    campaign = held_out_data(load_compare_spec(str(path)))
    runs = 3 * 2 * args.samples
    samples = runs * round(args.horizon / 1e-3)
    quiet = lambda *a, **k: None  # noqa: E731

    def timed(kind, k):
        out = root / f"{kind}-{k}"
        began = time.perf_counter()
        if kind == "compare":
            compare_command(str(path), out, workers=args.workers, engine=args.engine, echo=quiet)
        else:
            sweep_command(campaign, out, workers=args.workers, engine=args.engine, echo=quiet)
        return time.perf_counter() - began

    print(f"{runs} runs x {args.horizon:g} s at 1 kHz ({samples:.3g} closed-loop samples), engine {args.engine}, "
          f"{args.workers} workers")
    timed("sweep", "warm")  # compilations into JAX's persistent cache and the C builds, for both
    walls = {"compare": [], "sweep": []}
    for k in range(args.repeats):
        for kind in ("compare", "sweep"):
            walls[kind].append(timed(kind, k))
            print(f"  {kind:8s} {walls[kind][-1]:7.1f} s  {walls[kind][-1] / samples * 1e6:6.2f} us a sample")
    ratio = statistics.median(c / s for c, s in zip(walls["compare"], walls["sweep"]))
    print(f"compare / sweep, same runs: {ratio:.2f}x (median of {args.repeats}; target <= 1.5x)")


if __name__ == "__main__":
    main()
