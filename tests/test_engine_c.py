"""The compiled engine (issue 19, part 4; docs/export.md, "The compiled engine"): the closed loop
translated to C gives what the JAX engine gives, on the library's functions and through the
commands; the translator's updates in place (``dynamic_update_slice`` on a dead operand, a loop's
carry) keep the results and drop the copies; and bad input says what to do, exit 2, nothing
written."""

import ctypes
import re

import jax
import jax.numpy as jnp
import numpy as np
import pandas as pd
import pytest

from fuzzadapt.config import build, load_scenario
from fuzzadapt.export import compile_shared
from fuzzadapt.export.engine import simulate_c, summarize_c, summarize_c_batch
from fuzzadapt.export.primitives import helper_text
from fuzzadapt.export.function import c_function
from fuzzadapt.simulation import divergence, simulate, summary

RTOL = 1e-12


@pytest.fixture(autouse=True, scope="module")
def c_cache(tmp_path_factory):
    """One C build cache for the test run (the base temporary folder is the session's; builds are
    keyed by the digest of their sources, compiler and flags, so a shared cache hands out only what
    the tests would build); the tests of the cache itself use their own."""
    path = tmp_path_factory.getbasetemp() / "c-cache"
    mp = pytest.MonkeyPatch()
    mp.setenv("FUZZADAPT_C_CACHE", str(path))
    yield path
    mp.undo()


def _close(a, b, what):
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    assert a.shape == b.shape, what
    same = (a == b) | (np.isnan(a) & np.isnan(b))
    scale = np.maximum(np.abs(b), 1e-300)
    assert np.all(same | (np.abs(a - b) <= RTOL * scale)), f"{what}: {a} vs {b}"


def _metrics_agree(mc, mj):
    assert set(mc) == set(mj)
    for k, v in mj.items():
        if isinstance(v, str) or v is None or isinstance(v, divergence.Verdict):
            assert mc[k] == v, k
        else:
            _close(mc[k], v, k)


@pytest.mark.parametrize("name,horizon", [("robot-deadzone", 0.3), ("delay-deadzone", 0.05)])
def test_summarize_c_gives_summarize_s_metrics(name, horizon):
    loop, x0 = build(load_scenario(name))
    dt = load_scenario(name).simulation.dt
    mc = summarize_c(loop, x0, t_final=horizon, dt=dt, window=(0.0, horizon))
    mj = summary.summarize(loop, x0, t_final=horizon, dt=dt, window=(0.0, horizon))
    assert mj["message"] == "completed"
    _metrics_agree(mc, mj)


def _same_metrics(a, b):
    """Metrics equal bit for bit (NaN as NaN)."""
    assert set(a) == set(b)
    for k, v in b.items():
        if isinstance(v, str) or v is None or isinstance(v, (bool, divergence.Verdict)):
            assert a[k] == v, k
        else:
            assert np.array_equal(np.asarray(a[k], dtype=float), np.asarray(v, dtype=float), equal_nan=True), k


def test_a_run_that_diverges_stops_in_c_with_the_jax_engine_s_metrics(robot_deadzone):
    """The C metrics loop stops at the first interval where a run no longer advances (summary_chunk
    with a traced count: a while loop), where the JAX engine stops at the end of its chunk; what
    they report is the same."""
    from fuzzadapt._pytree import evolve

    loop, x0 = robot_deadzone
    wild = evolve(loop, controller=evolve(loop.controller, gamma1=loop.controller.gamma1 * 1e4))
    mc = summarize_c(wild, x0, t_final=0.3, dt=1e-4, window=(0.0, 0.3))
    mj = summary.summarize(wild, x0, t_final=0.3, dt=1e-4, window=(0.0, 0.3))
    assert not mj["success"] and mj["t_diverged"] < 0.2, mj["message"]
    assert mc["message"] == mj["message"] and mc["t_diverged"] == mj["t_diverged"]
    for k, v in mj.items():  # a diverging state grows the engines' rounding (measured 2e-10 of tv)
        if not isinstance(v, (str, bool, type(None))):
            np.testing.assert_allclose(np.asarray(mc[k], float), np.asarray(v, float), rtol=1e-8, err_msg=k)


def test_a_batch_in_one_c_call_gives_each_run_s_metrics_bit_for_bit(robot_deadzone):
    """summarize_c_batch: runs of two structures (the robot with a dead zone and with backlash)
    and one that diverges, in one call per structure on two threads, each run's metrics
    exactly summarize_c's."""
    from fuzzadapt._pytree import evolve

    loop, x0 = robot_deadzone
    x0 = np.asarray(x0, dtype=float)
    other, _ = build(load_scenario("robot-backlash"))
    wild = evolve(loop, controller=evolve(loop.controller, gamma1=loop.controller.gamma1 * 1e4))
    runs = [(loop, x0), (loop, x0 * 0.5), (wild, x0), (loop, x0 * 1.5), (other, x0 * 0.8)]
    kw = dict(t_final=0.3, dt=1e-4, window=(0.0, 0.3))
    batch = summarize_c_batch([r[0] for r in runs], [r[1] for r in runs], threads=2, **kw)
    assert len(batch) == len(runs) and not batch[2]["success"] and batch[0]["success"]
    for (system, start), got in zip(runs, batch):
        _same_metrics(got, summarize_c(system, start, **kw))
    # a delay plant, whose chunk holds its 1.4 MB history on the stack, on the pool's threads
    delayed, d0 = build(load_scenario("delay-deadzone"))
    d0 = np.asarray(d0, dtype=float)
    kw = dict(t_final=0.05, dt=load_scenario("delay-deadzone").simulation.dt, window=(0.0, 0.05))
    batch = summarize_c_batch([delayed] * 3, [d0, d0 * 0.5, d0 * 1.2], threads=2, **kw)
    for start, got in zip([d0, d0 * 0.5, d0 * 1.2], batch):
        _same_metrics(got, summarize_c(delayed, start, **kw))


def test_a_batch_runs_on_threads_whose_stacks_hold_the_chunk_s_arrays():
    """The pool's threads get the stack the chunk function needs (its delay history, 1.4 MB, is
    on the stack), whatever a thread gets by default: with 512 KiB (macOS's default for a
    thread) the delay plant's batch crashed with SIGSEGV before, and so did one run called from
    such a thread (a Dask worker's task). In a subprocess, so a crash is this test's failure."""
    import subprocess
    import sys

    script = (
        "import threading, numpy as np\n"
        "from fuzzadapt.config import build, load_scenario\n"
        "from fuzzadapt.export.engine import summarize_c_batch\n"
        "sc = load_scenario('delay-deadzone'); loop, x0 = build(sc)\n"
        "threading.stack_size(512 * 1024)\n"
        "kw = dict(t_final=0.05, dt=sc.simulation.dt, window=(0.0, 0.05))\n"
        "b = summarize_c_batch([loop] * 4, [x0] * 4, threads=2, **kw)\n"
        "print(b[0]['message'])\n"
        "from fuzzadapt.export.engine import summarize_c\n"  # one run from a thread of 512 KiB (a Dask task's)
        "t = threading.Thread(target=lambda: print(summarize_c(loop, x0, **kw)['message']))\n"
        "t.start(); t.join()\n")
    r = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, (r.returncode, r.stderr[-2000:])
    assert r.stdout.split() == ["completed", "completed"], r.stdout


def test_sweep_engine_c_in_batches_gives_the_table_run_by_run():
    """``--engine c --batch B`` (campaign.engines.CBatch: B runs per C call on threads of this
    process) gives the table the C engine gives run by run, bit for bit but for the wall time."""
    from fuzzadapt.campaign import run

    one = run(_small_spec(), workers=1, compute="c", progress=False)
    many = run(_small_spec(), workers=2, batch=3, compute="c", progress=False)
    assert many.attrs["engine"] == "compiled C, batches of 3 on 2 threads"
    pd.testing.assert_frame_equal(many.drop(columns="wall_s"), one.drop(columns="wall_s"))


@pytest.mark.slow  # a build and a compilation of their own (the record path at another structure's chunk)
def test_simulate_c_judges_a_diverging_run_as_simulate_does(robot_deadzone):
    loop, x0 = robot_deadzone
    tight = divergence.Bounds(state=0.6)  # q crosses 0.6 rad early on
    rc = simulate_c(loop, x0, t_final=0.3, dt=1e-4, bounds=tight)
    rj = simulate(loop, x0, t_final=0.3, dt=1e-4, bounds=tight)
    assert not rj.success and not rc.success
    assert rc.message == rj.message
    assert rc.t.shape == rj.t.shape
    _close(rc.x, rj.x, "x")
    _metrics_agree(rc.metrics, rj.metrics)


def _buffer_loop(buf, xs):
    """A loop over a carried buffer updated in place (as a delay history is), and a value that
    reads the operand of an update after it (which must not be updated in place)."""
    buf = buf.reshape(7, 3)

    def body(k, c):
        b, acc = c
        row = jax.lax.dynamic_slice(b, (k % 7, 0), (1, 3))
        b = jax.lax.dynamic_update_slice(b, row * 0.5 + xs[k % 4], ((k + 3) % 7, 0))
        return b, acc + jnp.sum(row)

    b, acc = jax.lax.fori_loop(0, 20, body, (buf, 0.0))
    kept = jax.lax.dynamic_update_slice(b, jnp.ones((1, 3)), (2, 0))
    return jnp.concatenate([jnp.ravel(b), jnp.ravel(kept), jnp.ravel(b + kept), acc[None]])


def test_updates_in_place_drop_the_copies_and_keep_the_values(c_cache):
    buf, xs = jnp.arange(21.0), jnp.array([0.1, -0.2, 0.3, 0.05])
    closed = jax.make_jaxpr(_buffer_loop)(buf, xs)
    width = int(closed.out_avals[0].shape[0])
    statics, helpers = {}, set()
    body, _ = c_function("fa_t_loop", closed, [("buf", np.dtype(np.float64), 21), ("xs", np.dtype(np.float64), 4)],
                         [("out", np.dtype(np.float64), width)], part="test function", prefix="fa_t",
                         statics=statics, helpers=helpers, doc="the test loop")
    loop_body = body[body.index("for (int k"):body.index("/* the results */")]
    # inside the loop: no copy of the 21-entry buffer (the update is in place, the new carry is the slot)
    assert not re.search(r"for \(int i\d+ = 0; i\d+ < 21; \+\+i\d+\)", loop_body.split("\n    }\n")[0]), loop_body
    text = "\n".join(["#include <math.h>", "#include <stdint.h>", "#include <string.h>", "typedef double fa_real;",
                      "#define FA_M(fn) fn", "#define FA_C(x) ((fa_real)(x))"]
                     + helper_text(helpers) + [d for _, d in statics.values()] + [body]
                     + ["void fa_t_entry(const double *b, const double *x, double *out);",
                        "void fa_t_entry(const double *b, const double *x, double *out) { fa_t_loop(b, x, out); }"])
    lib = ctypes.CDLL(str(compile_shared({"loop.c": text}, directory=c_cache)[0]))
    out = np.zeros(width)
    b, x = np.ascontiguousarray(buf), np.ascontiguousarray(xs)
    lib.fa_t_entry(b.ctypes.data_as(ctypes.c_void_p), x.ctypes.data_as(ctypes.c_void_p),
                   out.ctypes.data_as(ctypes.c_void_p))
    np.testing.assert_array_equal(out, np.asarray(_buffer_loop(buf, xs)))


def _one_pass(x):
    """Loops of one pass (a record interval of one step: ``fori_loop(0, 1, ...)``), inlined."""
    c, ys = jax.lax.scan(lambda c, xi: (c * 2.0 + xi, c + xi), x[:3], x[3:].reshape(1, 3))
    d = jax.lax.fori_loop(0, 1, lambda k, v: v.at[k].set(v[2] * 3.0), x)
    return jnp.concatenate([c, ys.ravel(), d])


def _run_in_c(fn, x, name, directory):
    """``(C body, out)``: ``fn`` of one float64 vector translated to a C function, compiled alone
    and called on ``x``."""
    closed = jax.make_jaxpr(fn)(jnp.zeros_like(jnp.asarray(x)))
    width = int(closed.out_avals[0].shape[0])
    statics, helpers = {}, set()
    body, _ = c_function(f"fa_t_{name}", closed, [("x", np.dtype(np.float64), x.size)],
                         [("out", np.dtype(np.float64), width)], part="test function", prefix="fa_t",
                         statics=statics, helpers=helpers, doc=name)
    text = "\n".join(["#include <math.h>", "#include <stdint.h>", "typedef double fa_real;", "#define FA_M(fn) fn",
                      "#define FA_C(x) ((fa_real)(x))"] + helper_text(helpers)
                     + [d for _, d in statics.values()] + [body]
                     + ["void fa_t_entry(const double *x, double *out);",
                        f"void fa_t_entry(const double *x, double *out) {{ fa_t_{name}(x, out); }}"])
    lib = ctypes.CDLL(str(compile_shared({f"{name}.c": text}, directory=directory)[0]))
    out = np.zeros(width)
    lib.fa_t_entry(x.ctypes.data_as(ctypes.c_void_p), out.ctypes.data_as(ctypes.c_void_p))
    return body, out


def test_a_loop_of_one_pass_is_inlined_and_computes_the_same(c_cache):
    x = np.array([1.0, 2.0, 3.0, 4.0, 5.0, 6.0])
    body, out = _run_in_c(_one_pass, x, "one", c_cache)
    assert "scan over 1" in body and "for (int k" not in body
    np.testing.assert_array_equal(out, np.asarray(_one_pass(jnp.asarray(x))))


def _nested_buffer_loop(x):
    """Record intervals (the outer loop) of steps (the inner loop) that write a carried buffer, as the
    delay history is written: the inner loop's initial buffer is read by nothing after it."""
    buf, step = x[:24].reshape(8, 3), x[24:27]

    def interval(i, c):
        b, total = c

        def inner(j, bj):
            k = (3 * i + j) % 8
            return jax.lax.dynamic_update_slice(bj, bj[(k + 5) % 8][None, :] * 0.5 + step, (k, 0))

        b = jax.lax.fori_loop(0, 3, inner, b)
        return b, total + jnp.sum(b[i % 8])

    b, total = jax.lax.fori_loop(0, 5, interval, (buf, 0.0))
    return jnp.concatenate([jnp.ravel(b), total[None]])


def test_a_loop_carry_nothing_reads_afterwards_is_not_copied(c_cache):
    # issue 32: the delay history was copied into each record interval's step loop and back
    x = np.linspace(-1.0, 1.0, 27)
    body, out = _run_in_c(_nested_buffer_loop, x, "nested", c_cache)
    outer = body[body.index("for (int k"):].split("\n    }\n")[0]  # the intervals' loop
    assert "scan over 3" in outer and not re.search(r"for \(int i\d+ = 0; i\d+ < 24; \+\+i\d+\)", outer), outer  # no copy of the buffer
    np.testing.assert_array_equal(out, np.asarray(_nested_buffer_loop(jnp.asarray(x))))


def _all_finite_of_parts(x):
    """The divergence judge's check, ``all(isfinite(concatenate(parts)))``, of parts that are views
    and an expression (x[3:5] * 2 overflows for 1e308)."""
    parts = [x[:3], x[3:5] * 2.0, x[5:]]
    return jnp.stack([jnp.all(jnp.isfinite(jnp.concatenate(parts))).astype(x.dtype), jnp.sum(x[:1])])


def test_the_judge_s_finiteness_check_is_isfinite_on_every_value(c_cache):
    """The split ``all(isfinite(...))`` is and-ed into a 64-bit integer (a boolean reduction of
    parts, export/primitives/reductions.py): the same answer as NumPy's ``isfinite`` on the
    largest double, -0.0, a subnormal, infinities, NaN and an overflow inside the expression."""
    ok = np.array([1.0, -0.0, 5e-324, np.finfo(float).max / 2, -3.0, np.finfo(float).max, 7.0, -1e-300])
    cases = [ok]
    for where, value in [(0, np.inf), (4, -np.inf), (7, np.nan), (3, 1e308), (6, -np.nan), (5, np.inf)]:
        bad = ok.copy()
        bad[where] = value
        cases.append(bad)
    for x in cases:
        body, out = _run_in_c(_all_finite_of_parts, x, "finite", c_cache)
        assert re.search(r"int64_t acc\d+ = \(~0\);", body) and re.search(r"acc\d+ = \(acc\d+ & \(\(int64_t\)", body), body
        with np.errstate(over="ignore"):
            expected = np.all(np.isfinite(np.concatenate([x[:3], x[3:5] * 2.0, x[5:]])))
        assert out[0] == float(expected), (x, out)


def _constant_in_a_loop(x):
    """A loop constant that the body updates (a new array each pass, never the constant itself)."""
    big = x * 2.0

    def body(k, acc):
        b = jax.lax.dynamic_update_slice(big, acc[:1], (k,))
        return acc + b[:3] * 0.5

    return jax.lax.fori_loop(0, 4, body, x[:3])


def test_a_loop_constant_is_never_updated_in_place(c_cache):
    x = np.array([1.0, 2.0, 3.0, 4.0, 5.0, 6.0])
    _, out = _run_in_c(_constant_in_a_loop, x, "const", c_cache)
    np.testing.assert_array_equal(out, np.asarray(_constant_in_a_loop(jnp.asarray(x))))


@pytest.mark.needs_cc
def test_run_engine_c_writes_what_the_jax_engine_writes(run_cli, tmp_path):
    args = ["run", "robot-deadzone", "--t-final", "0.3", "--format", "svg"]
    c = run_cli(args + ["--engine", "c", "--out", str(tmp_path / "c")], tmp_path)
    j = run_cli(args + ["--out", str(tmp_path / "j")], tmp_path)
    assert c.returncode == j.returncode == 0, c.stderr + j.stderr
    assert c.stdout.splitlines()[0] == j.stdout.splitlines()[0]  # the summary line, from every sample
    tc, tj = pd.read_csv(tmp_path / "c" / "robot-deadzone.csv"), pd.read_csv(tmp_path / "j" / "robot-deadzone.csv")
    assert list(tc.columns) == list(tj.columns) and len(tc) == len(tj) == 301
    for col in tj.columns:
        _close(tc[col].to_numpy(), tj[col].to_numpy(), col)
    assert (tmp_path / "c" / "robot-deadzone.svg").is_file()


def _small_spec():
    # the horizon of test_summarize_c_gives_summarize_s_metrics's robot run: one build, one compilation
    return {"base": "robot-deadzone", "horizon": 0.3, "window": [0.0, 0.3],
            "grid": {"controller.gamma1": [[50.0, 50.0], [100.0, 100.0]], "plant.x0[0]": [0.3, 0.5]}}


def test_sweep_engine_c_gives_the_jax_table():
    from fuzzadapt.campaign import run

    c = run(_small_spec(), workers=1, compute="c", progress=False)
    j = run(_small_spec(), workers=1, progress=False)
    assert "compiled C" in c.attrs["engine"] and "compiled C" not in j.attrs["engine"]
    assert list(c.columns) == list(j.columns) and len(c) == 4
    for col in j.columns:
        if col == "wall_s":
            continue
        if j[col].dtype.kind == "f":
            _close(c[col].to_numpy(), j[col].to_numpy(), col)
        else:
            assert c[col].astype(str).tolist() == j[col].astype(str).tolist(), col


@pytest.mark.parametrize("args,says", [
    (["run", "robot-deadzone", "--engine", "c", "--t-final", "0.1"], "--engine c compiles the closed loop to C"),
    (["sweep", "robot-payload-montecarlo", "--quick", "--engine", "c"], "--engine c compiles the closed loop to C"),
    (["tune", "tune-robot-deadzone-1khz", "--quick", "--engine", "c"], "--engine c compiles the closed loop to C"),
])
def test_no_compiler_names_engine_c_and_what_to_install(run_cli, tmp_path, monkeypatch, args, says):
    monkeypatch.setenv("CC", "no-such-compiler-here")
    out = tmp_path / "out"
    r = run_cli(args + ["--out", str(out)], tmp_path)
    assert r.returncode == 2, r.stderr
    assert says in r.stderr and "apt install gcc" in r.stderr and "--engine jax" in r.stderr
    assert "Traceback" not in r.stderr
    assert not out.exists()


@pytest.mark.parametrize("args,says", [
    (["sweep", "robot-payload-montecarlo", "--quick", "--engine", "c", "--batch", "0"], "--batch must be >= 1"),
    (["tune", "tune-robot-deadzone-1khz", "--quick", "--engine", "c", "--method", "gradient"], "drop --engine c"),
    (["run", "robot-deadzone", "--engine", "fortran"], "--engine"),
])
@pytest.mark.needs_cc
def test_bad_engine_options_exit_2(run_cli, tmp_path, args, says):
    out = tmp_path / "out"
    r = run_cli(args + ["--out", str(out)], tmp_path)
    assert r.returncode == 2, r.stdout + r.stderr
    assert says in r.stderr and "Traceback" not in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1 and len(r.stderr) < 400, r.stderr  # no list of every primitive
    assert not out.exists()


@pytest.mark.needs_cc
def test_a_noisy_rig_runs_in_c_as_in_jax():
    """Sensor noise on the C engine: the draws of ``jax.random`` on the same keys, handed to the C
    (conditions.NoiseDraws), so a rig's sweep (noise, quantisation, an estimator) gives the JAX
    engine's table to rounding (the rounding a noise-free loop shows too)."""
    from fuzzadapt.campaign import run

    spec = {"base": "robot-deadzone-encoders-1khz", "horizon": 0.2, "window": [0.0, 0.2],
            "grid": {"plant.x0[0]": [0.3, 0.5]}}
    c = run(spec, workers=1, compute="c", progress=False)
    j = run(spec, workers=1, progress=False)
    assert "compiled C" in c.attrs["engine"] and len(c) == 2 and j["success"].all()
    for col in ("max_e_1", "max_e_2", "tv_1", "energy_1"):
        _close(c[col].to_numpy(), j[col].to_numpy(), col)


def test_the_c_engine_reads_the_draws_jax_random_makes():
    """The noise table the C engine is handed holds, bit for bit, the z_k that ``jax.random`` draws
    for sample k on the loop's key, and ``measure`` reads row ``k - first`` of it (a table one
    sample off reads other draws). The sum ``x + std z`` itself may round differently where XLA
    fuses it otherwise (a fused multiply-add), hence 1e-15 there."""
    from fuzzadapt.simulation.conditions import Conditions, normal_draws

    cond = Conditions(noise_std=[1.0e-3, 2.0e-3, 0.0], seed=11)
    draws = normal_draws(11, 500, 400, 3)
    for k in (500, 501, 777, 899):
        one = jax.random.normal(jax.random.fold_in(jax.random.key(cond.seed), k), (3,), dtype=float)
        assert np.asarray(draws.z[k - 500]).tobytes() == np.asarray(one).tobytes()
    ks = jnp.arange(500, 900)

    def reads(c):
        return np.asarray(jax.jit(jax.vmap(lambda k: c.measure(jnp.zeros(3), k)))(ks))

    drawn = reads(cond)
    assert float(np.std(drawn[:, 0])) > 0.5e-3
    np.testing.assert_allclose(reads(cond.with_draws(draws)), drawn, rtol=1e-15, atol=0.0)
    assert np.max(np.abs(reads(cond.with_draws(normal_draws(11, 501, 400, 3))) - drawn)) > 1e-4


def test_a_damaged_cached_build_is_rebuilt_with_a_note(tmp_path, capsys):
    """A cached library whose bytes are not the ones stored with it (issue 33: cut to 1000 bytes,
    dlopen died of SIGBUS) is rebuilt with a one-line note, and the rebuilt one computes."""
    text = "double fa_t_twice(double x);\ndouble fa_t_twice(double x) { return 2.0 * x; }\n"
    lib, _ = compile_shared({"twice.c": text}, directory=tmp_path)
    assert lib.with_name("law.so.sha256").is_file()
    with open(lib, "r+b") as f:
        f.truncate(1000)
    capsys.readouterr()
    again, seconds = compile_shared({"twice.c": text}, directory=tmp_path)
    err = capsys.readouterr().err
    assert again == lib and seconds > 0
    assert err.count("\n") == 1 and "fuzzadapt: note: the cached C build" in err and "rebuilt" in err
    fn = ctypes.CDLL(str(again)).fa_t_twice
    fn.restype, fn.argtypes = ctypes.c_double, [ctypes.c_double]
    assert fn(1.25) == 2.5
    assert compile_shared({"twice.c": text}, directory=tmp_path)[1] == 0.0  # intact now: from the cache


@pytest.mark.needs_cc
def test_run_engine_c_on_a_damaged_cache_notes_it_and_gives_the_result(run_cli, tmp_path, monkeypatch):
    """``fuzzadapt run --engine c`` on a cache whose library was cut to 1000 bytes (a copy of the
    cache the first run built, so that this process loads the rebuilt library from a path it has
    not loaded before): the note, and the same CSV as the run that built it."""
    import shutil

    from fuzzadapt.export import engine

    args = ["run", "robot-deadzone", "--t-final", "0.05", "--engine", "c", "--format", "svg"]
    monkeypatch.setattr(engine, "_ENGINES", {})  # this process's builds: the first run must build into `built`
    monkeypatch.setenv("FUZZADAPT_C_CACHE", str(tmp_path / "built"))
    first = run_cli(args + ["--out", str(tmp_path / "a")], tmp_path)
    assert first.returncode == 0, first.stderr
    shutil.copytree(tmp_path / "built", tmp_path / "damaged")
    (lib,) = (tmp_path / "damaged").glob("*/law.so")
    with open(lib, "r+b") as f:
        f.truncate(1000)
    monkeypatch.setattr(engine, "_ENGINES", {})
    monkeypatch.setenv("FUZZADAPT_C_CACHE", str(tmp_path / "damaged"))
    r = run_cli(args + ["--out", str(tmp_path / "b")], tmp_path)
    assert r.returncode == 0, r.stderr
    assert r.stderr.count("fuzzadapt: note: the cached C build") == 1 and "rebuilt" in r.stderr
    a = pd.read_csv(tmp_path / "a" / "robot-deadzone.csv")
    b = pd.read_csv(tmp_path / "b" / "robot-deadzone.csv")
    pd.testing.assert_frame_equal(a, b)


@pytest.mark.needs_cc
def test_compare_engine_c_gives_the_jax_comparison(tmp_path):
    """``compare --engine c``: the tunings and the held-out runs on the C engine (a noisy tiny
    comparison, test_compare's) give the JAX engine's trials and table to rounding."""
    from fuzzadapt import compare

    from test_compare import TINY, TUNED

    (tmp_path / "tiny.toml").write_text(TINY)
    spec = tmp_path / "spec.toml"
    spec.write_text(TUNED)
    c = compare.run(spec, None, workers=1, compute="c", progress=False)
    j = compare.run(spec, None, workers=1, progress=False)
    assert "compiled C" in c.facts["engine"] and "compiled C" not in j.facts["engine"]
    assert c.tunings["b"].best.keys() == j.tunings["b"].best.keys()
    for key, value in j.tunings["b"].best.items():
        _close(c.tunings["b"].best[key], value, key)
    fc, fj = c.frame.sort_values("index"), j.frame.sort_values("index")
    assert len(fc) == len(fj) and fj["success"].all()
    for col in ("max_e", "tv", "energy", "ise"):
        _close(fc[col].to_numpy(), fj[col].to_numpy(), col)


@pytest.mark.needs_cc
def test_design_engine_c_designs_on_the_c_engine(tmp_path):
    """``design --engine c``: the plan measured on the C engine, every run on it; the quick design
    of test_design's small pendulum validates and names the engine."""
    from fuzzadapt.design.command import QUICK
    from fuzzadapt.design.core import Settings, design

    from test_design import SMALL

    plant = tmp_path / "small.toml"
    plant.write_text(SMALL.format(gain="2.0"))
    result = design(plant, dt=1e-3, budget="2m", settings=Settings(**QUICK), workers=1, directions=("+1",),
                    compute="c")
    assert "compiled C" in result.facts["engine"]
    assert result.chosen is not None and result.ranges["per_sample_s"] > 0


def test_runs_of_one_structure_share_one_build_whatever_their_horizon():
    """The metrics chunk takes its number of intervals as an input: a 0.3 s and a 0.6 s run of
    robot-deadzone are one build (a design's training, screening and validation horizons were a
    build each), and both give the JAX engine's metrics."""
    from fuzzadapt.export.engine import prebuild

    loop, x0 = build(load_scenario("robot-deadzone"))
    dt = load_scenario("robot-deadzone").simulation.dt
    assert prebuild(loop, x0, t_final=0.3, dt=dt) is prebuild(loop, x0, t_final=0.6, dt=dt)
    for horizon in (0.3, 0.6):
        mc = summarize_c(loop, x0, t_final=horizon, dt=dt, window=(0.0, horizon))
        mj = summary.summarize(loop, x0, t_final=horizon, dt=dt, window=(0.0, horizon))
        _metrics_agree(mc, mj)


def test_a_later_process_reads_the_translation_from_disk_and_traces_nothing(tmp_path, monkeypatch, capsys):
    """A structure translated once is kept on disk (:mod:`fuzzadapt.export.translations`): with
    this process's builds forgotten (a later process), the engine comes back without tracing
    (``_translate`` made to fail) and gives the same metrics; a stored file cut short is noted and
    translated again; a cache where it cannot be kept is noted and the run goes on; the package's
    source is in the key (a changed stamp misses)."""
    from fuzzadapt.export import engine, translations

    loop, x0 = build(load_scenario("robot-deadzone"))
    dt = load_scenario("robot-deadzone").simulation.dt
    run = dict(t_final=0.3, dt=dt, window=(0.0, 0.3), directory=tmp_path)
    monkeypatch.setattr(engine, "_ENGINES", {})
    first = summarize_c(loop, x0, **run)
    (stored,) = (tmp_path / "translations").glob("*.pkl")

    def traced(*args):
        raise AssertionError("traced again")

    monkeypatch.setattr(engine, "_ENGINES", {})
    with monkeypatch.context() as m:
        m.setattr(engine, "_translate", traced)
        _metrics_agree(summarize_c(loop, x0, **run), first)
    assert "note" not in capsys.readouterr().err

    stored.write_bytes(stored.read_bytes()[:-100])
    monkeypatch.setattr(engine, "_ENGINES", {})
    _metrics_agree(summarize_c(loop, x0, **run), first)
    assert "the cached C translation" in capsys.readouterr().err
    assert translations.load(stored.stem, tmp_path) is not None  # rewritten whole

    blocked = tmp_path / "blocked"
    blocked.mkdir()
    (blocked / "translations").write_text("not a folder")  # the translations cannot be kept here
    monkeypatch.setattr(engine, "_ENGINES", {})
    _metrics_agree(summarize_c(loop, x0, **(run | {"directory": blocked})), first)
    assert "the C translation was not kept" in capsys.readouterr().err
    assert (blocked / "translations").read_text() == "not a folder"

    before = translations.translation_key(("record", 1))
    monkeypatch.setattr(translations, "code_stamp", lambda: "another fuzzadapt")
    assert translations.translation_key(("record", 1)) != before
    assert translations.translation_key(("record", lambda: 0)) is None  # a structure that does not pickle


def test_the_native_build_gives_the_portable_builds_numbers_bit_for_bit(monkeypatch):
    """The engine builds with ``-march=native`` where the compiler takes it: this CPU's vector
    instructions change no number (ISO C keeps ``a * b + c`` unfused and GCC keeps the order of
    sums), so its metrics are the portable build's (``FUZZADAPT_ENGINE_NATIVE=0``) exactly."""
    from fuzzadapt.export import build as c_build
    from fuzzadapt.export.engine import engine_flags

    if not c_build.native_flags():
        pytest.skip("this compiler does not take -march=native")
    loop, x0 = build(load_scenario("robot-deadzone"))
    dt = load_scenario("robot-deadzone").simulation.dt
    run = dict(t_final=0.3, dt=dt, window=(0.0, 0.3))
    assert "-march=native" in engine_flags()
    native = summarize_c(loop, x0, **run)
    monkeypatch.setenv("FUZZADAPT_ENGINE_NATIVE", "0")
    assert "-march=native" not in engine_flags()
    portable = summarize_c(loop, x0, **run)
    for k, v in portable.items():
        if isinstance(v, np.ndarray) or isinstance(v, float):
            assert np.array_equal(np.asarray(native[k]), np.asarray(v), equal_nan=True), k
        else:
            assert native[k] == v, k


def test_a_native_build_is_keyed_by_the_cpu_and_a_compiler_without_it_builds_portably(tmp_path, monkeypatch):
    """A cache shared by two machines never hands one the other's native build (the CPU is in the
    key); a compiler that refuses ``-march=native`` gets the portable flags (the probe)."""
    from fuzzadapt.export import build as c_build

    text = "double fa_t_one(void) { return 1.0; }\n"
    monkeypatch.setattr(c_build, "machine", lambda: "cpu A")
    a = compile_shared({"one.c": text}, flags=c_build.NATIVE, directory=tmp_path)[0]
    monkeypatch.setattr(c_build, "machine", lambda: "cpu B")
    b = compile_shared({"one.c": text}, flags=c_build.NATIVE, directory=tmp_path)[0]
    assert a != b and compile_shared({"one.c": text}, directory=tmp_path)[0] not in (a, b)

    refuses = tmp_path / "cc-without-native"
    refuses.write_text('#!/bin/sh\nfor a in "$@"; do [ "$a" = "-march=native" ] && exit 1; done\nexec cc "$@"\n')
    refuses.chmod(0o755)
    monkeypatch.setenv("CC", str(refuses))
    c_build.native_flags.cache_clear()
    try:
        assert c_build.native_flags() == ()
    finally:
        c_build.native_flags.cache_clear()
