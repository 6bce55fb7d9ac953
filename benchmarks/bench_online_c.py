"""One ``OnlineController.step`` from Python on the C engine against the JAX engine, in one run.

``OnlineController(..., engine="c")`` runs the law exported to C (docs/export.md) through ctypes;
the default engine runs the ahead-of-time compiled XLA executable (synchronous dispatch, the
faster setting for a loop of tiny calls, docs/online.md). Both are fed the same measured states
(the reference plus a perturbation) in alternating blocks, so that a change in the machine's
load falls on both; their controls are compared (to 1e-12 of the largest |v|).

Prints the median and 99th percentile of one call per engine and the ratio of the medians.
Targets (issue 31): the C engine <= 5 us a step from Python, >= 30x the JAX engine.

Then the python-control block (``fuzzadapt.interop.controller_iosys``, where python-control is
installed) on each engine, in the same run: one update of the block at a new ``(t, x, u)`` (what
each sample costs the block: python-control's state vector into the engine, one step, the control
and the new state back; the repeated evaluations of a sample are remembered), fed the same inputs
and its own state along, in alternating blocks; and the whole sampled loop per sample (the plant
block, sampled with RK4 in JAX, the same for both, plus python-control's own work), through
``control.interconnect`` and ``input_output_response``. The engines' states are compared (to 1e-12
of the largest entry).

Run:  python benchmarks/bench_online_c.py [--scenario robot-deadzone] [--samples 5000]
          [--block-samples 5000] [--loop-samples 1000]
"""

import argparse
import time

import jax

jax.config.update("jax_cpu_enable_async_dispatch", False)  # before JAX's first computation

import numpy as np  # noqa: E402

from fuzzadapt.online import OnlineController  # noqa: E402

BLOCK = 500  # samples per alternating timing block
TARGET_US, TARGET_RATIO = 5.0, 30.0


def timed(ctrl, ts, xs, out):
    """Step ``ctrl`` through the samples, each call timed (seconds per call into ``out``)."""
    clock = time.perf_counter
    vs = []
    for t, x in zip(ts, xs):
        start = clock()
        v = ctrl.step(t, x)
        out.append(clock() - start)
        vs.append(v)
    return vs


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", default="robot-deadzone")
    parser.add_argument("--samples", type=int, default=5000, help="samples timed per engine")
    parser.add_argument("--block-samples", type=int, default=5000,
                        help="block updates timed per engine (python-control; 0: skip the blocks)")
    parser.add_argument("--loop-samples", type=int, default=1000,
                        help="samples of the python-control closed loop per engine (0: skip it)")
    args = parser.parse_args(argv)

    start = time.perf_counter()
    c = OnlineController.from_scenario(args.scenario, engine="c")
    build_s = time.perf_counter() - start
    j = OnlineController.from_scenario(args.scenario)
    warm_s = j.warmup()
    ts = np.arange(args.samples) * c.dt
    xs = c.desired_state(ts) + 0.05 * np.sin(3.0 * ts[:, None] + np.arange(c.n_states))
    if c.estimator is not None:
        xs = xs[:, np.cumsum((0,) + tuple(c.relative_degrees[:-1]))]
    times = {"c": [], "jax": []}
    vc, vj = [], []
    for k in range(0, args.samples, BLOCK):
        block = slice(k, k + BLOCK)
        vc += timed(c, ts[block], xs[block], times["c"])
        vj += timed(j, ts[block], xs[block], times["jax"])
    vc, vj = np.array(vc), np.array(vj)
    diff = float(np.max(np.abs(vc - vj)) / max(np.max(np.abs(vj)), 1e-300))
    print(f"{args.scenario}: {args.samples} samples per engine, alternating blocks of {BLOCK}; C built or loaded "
          f"in {build_s:.2f} s, JAX compiled in {warm_s:.2f} s; max |v_c - v_jax| / max |v| = {diff:.2g}")
    med = _print_medians(times)
    ratio = med["jax"] / med["c"]
    print(f"  JAX / C = {ratio:.1f}x (target >= {TARGET_RATIO:g}x); C median {med['c']:.2f} us "
          f"(target <= {TARGET_US:g} us): {'met' if med['c'] <= TARGET_US and ratio >= TARGET_RATIO else 'missed'}")
    if diff > 1e-12:
        raise SystemExit(f"the engines' controls differ by {diff:.3g} of max |v|")
    if args.block_samples > 0:
        blocks(args, c, j, xs)


def _print_medians(times):
    """Print each engine's median and 99th percentile (us) of ``times`` (seconds); return the medians."""
    us = {name: np.asarray(v) * 1e6 for name, v in times.items()}
    for name in ("c", "jax"):
        print(f"  engine={name:<4} median {np.median(us[name]):8.2f} us   p99 {np.percentile(us[name], 99):8.2f} us")
    return {name: float(np.median(v)) for name, v in us.items()}


def blocks(args, c, j, xs):
    """The python-control block of each engine: one update at a new sample, and the closed loop."""
    try:
        import control as ct
    except ImportError:
        print("python-control is not installed (pip install 'fuzzadapt[control]'): no block timings")
        return
    from fuzzadapt.config import build, load_scenario
    from fuzzadapt.interop import controller_iosys, controller_x0, plant_iosys, plant_x0

    start = time.perf_counter()
    block = {"c": controller_iosys(c), "jax": controller_iosys(j)}  # each runs its controller's engine
    make_s = time.perf_counter() - start
    count = args.block_samples
    ts = np.arange(count) * c.dt
    meas = np.resize(xs, (count, xs.shape[1])) if count > xs.shape[0] else xs[:count]
    us = np.concatenate([meas, c.desired_state(ts)], axis=1)
    state = {name: controller_x0(c if name == "c" else j) for name in block}
    times = {"c": [], "jax": []}
    clock = time.perf_counter
    for k in range(0, count, BLOCK):
        for name, C in block.items():
            s, out = state[name], times[name]
            for t, u in zip(ts[k:k + BLOCK], us[k:k + BLOCK]):
                begin = clock()
                s = C._rhs(t, s, u)  # what input_output_response calls once per sample, after the outputs
                out.append(clock() - begin)
            state[name] = s
    diff = float(np.max(np.abs(state["c"] - state["jax"])) / max(np.max(np.abs(state["jax"])), 1e-300))
    print(f"python-control block (controller_iosys), one update at a new sample, {count} per engine "
          f"(the C block's engine made in {make_s:.2f} s); max |state_c - state_jax| / max |state| = {diff:.2g}")
    med = _print_medians(times)
    print(f"  JAX block / C block = {med['jax'] / med['c']:.1f}x")
    if diff > 1e-12:
        raise SystemExit(f"the blocks' states differ by {diff:.3g} of their largest entry")
    if args.loop_samples <= 0:
        return
    if c.estimator is not None:
        print("  (no closed loop: this controller reads measured outputs, the plant block gives the state)")
        return
    system, x0 = build(load_scenario(args.scenario))
    n = c.n_states
    T = np.arange(args.loop_samples) * c.dt
    U = c.desired_state(T).T
    loop_s = {"c": [], "jax": []}
    outs = {}
    for _ in range(2):  # alternating, the better of two runs each
        for name, ctrl in (("c", c), ("jax", j)):
            C, P = block[name], plant_iosys(system, dt=ctrl.dt)
            loop = ct.interconnect([P, C], inputs=C.input_labels[n:], outputs=P.output_labels + C.output_labels)
            X0 = np.concatenate([plant_x0(system, x0), controller_x0(ctrl)])
            ct.input_output_response(loop, T[:2], U[:, :2], X0)  # the plant block's compilation
            begin = clock()
            outs[name] = ct.input_output_response(loop, T, U, X0).outputs
            loop_s[name].append((clock() - begin) / args.loop_samples)
    best = {name: min(v) * 1e6 for name, v in loop_s.items()}
    vdiff = float(np.max(np.abs(outs["c"][n:] - outs["jax"][n:])) / max(np.max(np.abs(outs["jax"][n:])), 1e-300))
    print(f"python-control closed loop (interconnect + input_output_response), {args.loop_samples} samples per "
          f"engine, the better of 2 runs; max |v_c - v_jax| / max |v| = {vdiff:.2g}")
    for name in ("c", "jax"):
        print(f"  engine={name:<4} {best[name]:8.1f} us a sample")
    print(f"  JAX / C = {best['jax'] / best['c']:.2f}x (the plant block and python-control's own work are the same "
          "in both)")
    if vdiff > 1e-12:
        raise SystemExit(f"the closed loops' controls differ by {vdiff:.3g} of max |v|")


if __name__ == "__main__":
    main()
