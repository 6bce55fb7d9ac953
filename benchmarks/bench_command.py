"""What a command costs as a whole process (issue 32: "a command that costs what its loop costs").

Prints, medians of ``--repeats`` runs of each command in a fresh process (the CPU time of the
child, user + system, from ``resource.getrusage(RUSAGE_CHILDREN)``, and its wall time):

- ``fuzzadapt --help``, ``fuzzadapt list`` and ``fuzzadapt show robot-deadzone``: what a command
  that computes nothing costs (the target: 0.3 s);
- ``fuzzadapt run robot-deadzone-robust --t-final 60`` with ``--engine jax`` and ``--engine c``
  (600 000 closed-loop samples, the record, the figure and the files): the ratio of the two CPU
  times. Each engine's first run fills its caches (JAX's persistent compilation cache, the C
  build cache) and is not counted: the medians are of warm runs, as a user's second run is.

Run:  python benchmarks/bench_command.py [--repeats 3] [--t-final 60] [--scenario robot-deadzone-robust]
"""

import argparse
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def _fuzzadapt():
    exe = Path(sys.executable).with_name("fuzzadapt")
    return [str(exe)] if exe.exists() else [sys.executable, "-m", "fuzzadapt"]


def timed(args, env):
    """``(cpu_s, wall_s)`` of one run of ``fuzzadapt args`` in a fresh process."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    done = subprocess.run(_fuzzadapt() + args, env=env, capture_output=True, text=True)
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if done.returncode != 0:
        raise SystemExit(f"fuzzadapt {' '.join(args)} failed ({done.returncode}):\n{done.stderr[-2000:]}")
    return after.ru_utime - before.ru_utime + after.ru_stime - before.ru_stime, wall


def medians(args, env, repeats, warm=0):
    for _ in range(warm):
        timed(args, env)
    runs = [timed(args, env) for _ in range(repeats)]
    return statistics.median(r[0] for r in runs), statistics.median(r[1] for r in runs)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--t-final", type=float, default=60.0)
    ap.add_argument("--scenario", default="robot-deadzone-robust")
    a = ap.parse_args()
    with tempfile.TemporaryDirectory(prefix="fuzzadapt-bench-command-") as tmp:
        env = dict(os.environ)
        env.setdefault("JAX_COMPILATION_CACHE_DIR", str(Path(tmp) / "jax-cache"))
        env.setdefault("FUZZADAPT_C_CACHE", str(Path(tmp) / "c-cache"))
        print(f"{os.cpu_count()} cores, load {os.getloadavg()[0]:.1f}; medians of {a.repeats} fresh processes "
              "(CPU = user + system of the child)")
        for args in (["--help"], ["list"], ["show", "robot-deadzone"]):
            cpu, wall = medians(args, env, a.repeats)
            print(f"  fuzzadapt {' '.join(args):<24} CPU {cpu:6.2f} s   wall {wall:6.2f} s")
        run = ["run", a.scenario, "--t-final", f"{a.t_final:g}", "--force"]
        figures = {}
        for engine in ("jax", "c"):
            out = str(Path(tmp) / f"out-{engine}")
            figures[engine] = medians(run + ["--engine", engine, "--out", out], env, a.repeats, warm=1)
            cpu, wall = figures[engine]
            print(f"  fuzzadapt run {a.scenario} --t-final {a.t_final:g} --engine {engine:<3}  CPU {cpu:6.2f} s   "
                  f"wall {wall:6.2f} s")
        print(f"  --engine c against --engine jax, whole process: CPU {figures['jax'][0] / figures['c'][0]:.2f}x, "
              f"wall {figures['jax'][1] / figures['c'][1]:.2f}x")


if __name__ == "__main__":
    main()
