"""A run's metrics accumulated inside the compiled loop, with no record kept: memory is flat in
the horizon, and the same function runs one scenario, a batch of them under ``jax.vmap`` (one
structure, many values), or one scenario per process or Dask worker.

Every metric is defined once, in :mod:`.metric_definitions` (formula, samples, units; the source
of docs/metrics.md): per output the integrals ``iae``, ``ise``, ``itae`` and ``energy`` over the
run, ``max_e``, ``rms_e`` and the chattering ``tv`` over the judging window ``[w0, w1]``, ``max_v``
from ``control_from`` on, and the transient ``peak_e``, ``peak_v``, ``overshoot``,
``settle_time`` and ``enter_time`` (the band ``b``) from the first sample; per run
``zeta_final`` and ``fuzzy_outside``. Each is accumulated at every sample (left rectangles on
the sample grid, ``t_k < t_final``) by :func:`step_metrics`.

Divergence is judged as :func:`~.driver.simulate` judges it, once per record interval (``stride``
steps): the record at its start (state, the first step's control, the controller's health signals
such as zeta) and the state after it. A run that fails stops there, its state and metrics frozen at
the start of that interval; ``t_diverged`` is the time of the failing record (or, when only the
state after the interval fails, the end of the interval), and ``verdict`` (a
:class:`~.divergence.Verdict`) names what failed, in the words of :func:`~.divergence.message`.
"""

from .. import _jax  # noqa: F401  (float64)
import jax
import jax.numpy as jnp
import numpy as np

from ..tracking import offsets
from . import divergence
from .metric_definitions import DEFAULT_BAND, PER_OUTPUT
from .record import observe
from .step import desired, measured, sample_time, step

__all__ = ["summary_init", "step_metrics", "summary_chunk", "summary_chunk_jit", "summary_values", "run_metrics",
           "summarize", "summarize_batch", "judging_window", "metric_arrays", "METRICS", "STATUS"]

# per-output metrics (arrays of p), in the order of the table's columns
METRICS = PER_OUTPUT
# the accumulators that say how a run stands (not advanced with the metrics)
STATUS = ("alive", "intervals", "t_diverged", "verdict")

def summary_init(system):
    """The accumulators at the start of a run: zeros, ``alive``, a passed verdict (NumPy arrays,
    strongly typed: no eager JAX program to compile; each its own buffer, NumPy's being mutable)."""
    p = system.plant.p

    def z():
        return np.zeros(p)

    def zero():
        return np.asarray(0.0)

    return {
        "iae": z(), "ise": z(), "itae": z(), "max_e": z(), "sum_e2_window": z(), "n_window": zero(),
        "n_pairs": zero(), "max_v": z(), "n_after": zero(), "tv": z(), "energy": z(), "v_prev": z(),
        "outside": zero(), "n": zero(), "peak_e": z(), "peak_v": z(), "sign0": z(), "overshoot": z(),
        "last_out": np.full(p, -np.inf), "out_now": np.zeros(p, dtype=bool), "enter_time": np.full(p, np.inf),
        "t_first": zero(), "n_sat": z(),
        "alive": np.asarray(True), "intervals": np.asarray(0), "t_diverged": np.asarray(np.nan),
        "verdict": divergence.passed(),
    }


def step_metrics(system, window, t0, dt, carry, acc, outside=True):
    """One step and its contribution to the metrics; returns ``(carry, acc, (v_k, u_k, e_k))``:
    the actuator's input and output over the step and the tracking error at ``t_k`` (eq. 3).
    ``outside=False`` (static) leaves out the fuzzy-domain count, the costliest term (it doubles
    :func:`~.driver.simulate`'s cost per sample)."""
    p = system.plant.p
    w0, w1, control_from, band = window
    tol = 1e-9 * dt
    t = t0 + sample_time(carry["k"], dt)
    xd = desired(system, t)
    x = carry["x"]
    e = jnp.stack([xd[o] - x[o] for o in offsets(system.plant.relative_degrees)])
    ae = jnp.abs(e)
    new, vu = step(system, t0, dt, carry)
    v, u = vu[:p], vu[p:]
    one = jnp.ones((), dtype=dt.dtype)
    in_window = jnp.where((t >= w0 - tol) & (t <= w1 + tol), one, 0.0)
    pair_in_window = jnp.where((t - dt >= w0 - tol) & (acc["n"] > 0), in_window, 0.0)
    after = jnp.where(t >= control_from - tol, one, 0.0)
    outside = jnp.where(system.controller.fuzzy_outside(measured(system, carry), xd, v), one, 0.0) if outside else 0.0
    sign0 = jnp.where(acc["n"] > 0, acc["sign0"], jnp.sign(e))
    at_limit = _at_limit(system.conditions, v, u, acc["v_prev"], dt)
    past_zero = jnp.where(sign0 == 0, ae, -sign0 * e)
    acc = acc | {
        "iae": acc["iae"] + ae * dt,
        "ise": acc["ise"] + e * e * dt,
        "itae": acc["itae"] + t * ae * dt,
        "max_e": jnp.maximum(acc["max_e"], ae * in_window),
        "sum_e2_window": acc["sum_e2_window"] + e * e * in_window,
        "n_window": acc["n_window"] + in_window,
        "n_pairs": acc["n_pairs"] + pair_in_window,
        "max_v": jnp.maximum(acc["max_v"], jnp.abs(v) * after),
        "n_after": acc["n_after"] + after,
        "tv": acc["tv"] + jnp.abs(v - acc["v_prev"]) * pair_in_window,
        "peak_e": jnp.maximum(acc["peak_e"], ae),
        "peak_v": jnp.maximum(acc["peak_v"], jnp.abs(v)),
        "sign0": sign0,
        "overshoot": jnp.maximum(acc["overshoot"], past_zero),
        "last_out": jnp.where(ae > band, t + dt, acc["last_out"]),
        "out_now": ae > band,
        "enter_time": jnp.where((ae <= band) & jnp.isinf(acc["enter_time"]), t, acc["enter_time"]),
        "t_first": jnp.where(acc["n"] > 0, acc["t_first"], t),
        "n_sat": acc["n_sat"] + at_limit * in_window,
        "energy": acc["energy"] + u * u * dt,
        "v_prev": v,
        "outside": acc["outside"] + outside,
        "n": acc["n"] + 1.0,
    }
    return new, acc, (v, u, e)


def _at_limit(cond, v, u, v_prev, dt):
    """1.0 per channel where the actuator is at a limit over the step: its output at ``u_max``, or
    its input's change at ``rate_max dt`` (``sat_time``, :mod:`.metric_definitions`); 0 without."""
    at = jnp.zeros_like(v)
    if cond is None:
        return at
    if cond.u_max is not None:
        at = jnp.maximum(at, jnp.where(jnp.abs(u) >= cond.u_max * (1.0 - 1e-12), 1.0, 0.0))
    if cond.rate_max is not None:
        at = jnp.maximum(at, jnp.where(jnp.abs(v - v_prev) >= cond.rate_max * dt * (1.0 - 1e-9), 1.0, 0.0))
    return at


def summary_chunk(system, bounds, window, t0, dt, stride, n_intervals, carry, acc, total):
    """Advance up to ``n_intervals`` record intervals of ``stride`` steps (``stride`` static) from
    ``carry``, accumulating the metrics in ``acc``; a run whose ``intervals`` reached ``total`` or
    that failed is left as it is. Returns ``(carry, acc)``. Pure: ``jax.vmap`` batches it.

    ``n_intervals`` static (a Python int: the JAX engine, ``vmap``, gradients) is a loop of that
    many intervals, a scan reverse-mode differentiation can go through; the JAX driver checks
    between its calls of :data:`CHUNK_INTERVALS` whether the run is still going. Traced (the
    compiled C engine's call, whose chunk holds up to 200 000 samples: a whole run) it is a
    while loop that stops at the first interval where the run no longer advances: a run that
    diverged at 0.7 s of a 60 s horizon no longer computes the other 59 s (their intervals change
    nothing the metrics read: the carry and accumulators are held, only a delay history moves)."""
    p = system.plant.p

    def interval(_, state):
        carry, acc = state
        live = acc["alive"] & (acc["intervals"] < total)
        rec = observe(system, t0, dt, carry)

        def inner(j, st):
            c, a, v_first = st
            c, a, (v, _, _) = step_metrics(system, window, t0, dt, c, a)
            return c, a, jnp.where(j == 0, v, v_first)

        new_carry, new_acc, v_first = jax.lax.fori_loop(0, stride, inner, (carry, acc, jnp.zeros(p)))
        on_record = divergence.judge_record(rec | {"v": v_first}, bounds)
        verdict = divergence.first_of(on_record, divergence.judge_state(new_carry["x"], new_carry["controller"], bounds))
        t_end = t0 + sample_time(new_carry["k"], dt)
        t_fail = jnp.where(on_record.ok, t_end, rec["t"])
        advance = live & verdict.ok
        failed = live & ~verdict.ok
        # a run that does not advance is finished or failed for good: its delay history is never read
        # again, so it is not held back (selecting it copied the whole buffer, 1.4 MB on delay-deadzone
        # at 10 kHz, in and back at every interval: 16 us a sample in C)
        held = {k: v for k, v in carry.items() if k != "history"}
        carry = jax.tree_util.tree_map(lambda old, new: jnp.where(advance, new, old), held,
                                       {k: new_carry[k] for k in held}) | (
            {"history": new_carry["history"]} if "history" in new_carry else {})
        merged = {k: jnp.where(advance, new_acc[k], acc[k]) for k in acc if k not in STATUS}
        merged |= {
            "alive": acc["alive"] & ~failed,
            "intervals": acc["intervals"] + advance.astype(acc["intervals"].dtype),
            "t_diverged": jnp.where(failed, t_fail, acc["t_diverged"]),
            "verdict": divergence.first_of(verdict, acc["verdict"], use_first=failed),
        }
        return carry, merged

    if isinstance(n_intervals, int):
        return jax.lax.fori_loop(0, n_intervals, interval, (carry, acc))

    def going(state):
        i, (_, a) = state
        return (i < n_intervals) & a["alive"] & (a["intervals"] < total)

    def next_interval(state):
        i, pair = state
        return i + 1, interval(i, pair)

    start = jnp.zeros((), jnp.result_type(n_intervals))
    return jax.lax.while_loop(going, next_interval, (start, (carry, acc)))[1]


summary_chunk_jit = jax.jit(summary_chunk, static_argnames=("stride", "n_intervals"))


def metric_arrays(acc, window, xp=jnp):
    """The per-output metrics (``iae`` ... ``energy``, module docstring) from the accumulators, in
    ``jnp`` (traced under ``jit``/``jvp``, as the tuning's gradient needs), or in NumPy (``xp=np``:
    a finished run's numbers, with no eager JAX program to compile). The windowed ones are NaN
    when no sample fell in the window."""
    w0, w1, _, _ = window
    has = acc["n_window"] > 0
    nan = xp.full_like(acc["max_e"], xp.nan)
    never_out = xp.isinf(acc["last_out"])
    return {
        "iae": acc["iae"], "ise": acc["ise"], "itae": acc["itae"],
        "max_e": xp.where(has, acc["max_e"], nan),
        "rms_e": xp.where(has, xp.sqrt(acc["sum_e2_window"] / xp.maximum(acc["n_window"], 1.0)), nan),
        "max_v": xp.where(acc["n_after"] > 0, acc["max_v"], nan),
        "tv": xp.where(acc["n_pairs"] > 0, acc["tv"] / (w1 - w0), nan), "energy": acc["energy"],
        "peak_e": acc["peak_e"], "peak_v": acc["peak_v"], "overshoot": acc["overshoot"],
        "settle_time": xp.where(never_out, acc["t_first"], xp.where(acc["out_now"], nan, acc["last_out"])),
        "enter_time": xp.where(xp.isinf(acc["enter_time"]), nan, acc["enter_time"]),
        "sat_time": xp.where(has, acc["n_sat"] / xp.maximum(acc["n_window"], 1.0), nan),
    }


def run_metrics(acc, carry, window, outside=True):
    """The metrics of one run as plain numbers: per-output arrays under their names (``iae`` ...)
    plus ``zeta_final`` and (if counted, ``outside``) ``fuzzy_outside``; what :func:`summarize`
    and :func:`~.driver.simulate` report."""
    acc = {k: np.asarray(v) for k, v in acc.items() if k != "verdict"}
    with np.errstate(invalid="ignore", divide="ignore"):
        out = {k: np.asarray(v) for k, v in metric_arrays(acc, tuple(np.asarray(w) for w in window), xp=np).items()}
    zeta = carry["controller"].get("zeta") if isinstance(carry["controller"], dict) else None
    out["zeta_final"] = float(np.asarray(zeta)) if zeta is not None else float("nan")
    out["window"], out["control_from"], out["band"] = [float(window[0]), float(window[1])], float(window[2]), float(window[3])
    if outside:
        n = float(acc["n"])
        out["fuzzy_outside"] = float(acc["outside"]) / n if n else float("nan")
    return out


def summary_values(acc, carry, bounds, window, completed):
    """:func:`run_metrics` plus ``success``, ``t_diverged`` and ``message``."""
    verdict = divergence.Verdict(*(np.asarray(a) for a in acc["verdict"]))
    success = bool(acc["alive"]) and completed
    t_diverged = float(acc["t_diverged"])
    return run_metrics(acc, carry, window) | {
        "success": success,
        "t_diverged": None if success else t_diverged,
        "message": "completed" if success else divergence.message(verdict, bounds, t_diverged),
    }


# --- running -------------------------------------------------------------------------------------

CHUNK_INTERVALS = 1000  # record intervals per compiled call


def judging_window(t_final, window=None, control_from=1.0, band=DEFAULT_BAND):
    """``(w0, w1, control_from, band)``: the window the windowed metrics judge (default the last
    20 s, or the second half of a shorter run, as the study's), where ``max_v`` starts, and the
    settling band of ``settle_time`` and ``enter_time`` (:mod:`.metric_definitions`)."""
    from ..errors import ConfigError

    if window is None:
        window = (t_final - min(20.0, 0.5 * t_final), t_final)
    w0, w1 = (float(w) for w in window)
    if not (0.0 <= w0 < w1 <= t_final + 1e-12):
        raise ConfigError(f"`window` must be [w0, w1] with 0 <= w0 < w1 <= the horizon ({t_final:g}), got {list(window)}")
    band = float(band)
    if not band > 0.0 or band == float("inf"):
        raise ConfigError(f"`band` (the settling band of settle_time and enter_time) must be a positive number, got {band!r}")
    return w0, w1, float(control_from), band


def _prepare(system, x0, t_final, dt, t0, record_dt, bounds, host=False):
    from .driver import initial_carry, run_settings

    stride, n_steps, _ = run_settings(t_final, dt, t0, record_dt)
    bounds = divergence.resolve_bounds(system.controller, bounds)
    return stride, n_steps // stride, bounds, initial_carry(system, x0, t0, dt, t_final, host=host)


def summarize(system, x0, *, t_final, dt=1.0e-4, t0=0.0, record_dt=None, window=None, control_from=1.0,
              band=DEFAULT_BAND, bounds=None):
    """Run the closed loop as :func:`~.driver.simulate` does and return its metrics (module
    docstring) instead of a record: a dict of per-output arrays and scalars."""
    stride, total, bounds, carry = _prepare(system, x0, t_final, dt, t0, record_dt, bounds)
    win = judging_window(t_final, window, control_from, band)
    acc = summary_init(system)
    args = (system, bounds, tuple(jnp.asarray(w) for w in win), jnp.asarray(float(t0)), jnp.asarray(float(dt)))
    total_ = jnp.asarray(total)
    while int(acc["intervals"]) < total and bool(acc["alive"]):
        carry, acc = summary_chunk_jit(*args, stride, min(CHUNK_INTERVALS, total), carry, acc, total_)
    return summary_values(acc, carry, bounds, win, completed=int(acc["intervals"]) == total)


def summarize_batch(systems, x0s, *, t_final, dt=1.0e-4, t0=0.0, record_dt=None, window=None, control_from=1.0,
                    band=DEFAULT_BAND, bounds=None):
    """:func:`summarize` for runs that share one structure (the same pytree structure and static
    fields, differing only in leaf values), ``jax.vmap``ped as one batch on whatever device JAX
    has. Returns one dict per run, in order."""
    from ..errors import ConfigError

    structures = {jax.tree_util.tree_structure(s) for s in systems}
    if len(structures) != 1:
        raise ConfigError("a batch needs runs of one structure (shapes and static choices); group them first")
    prepared = [_prepare(s, x, t_final, dt, t0, record_dt, bounds) for s, x in zip(systems, x0s)]
    stride, total, bounds = prepared[0][:3]
    if any(p[2] != bounds for p in prepared):
        raise ConfigError("a batch needs runs with the same divergence bounds")
    win = judging_window(t_final, window, control_from, band)

    def stack(*leaves):
        return jnp.stack([jnp.asarray(a) for a in leaves])

    batch_system = jax.tree_util.tree_map(stack, *systems)
    carry = jax.tree_util.tree_map(stack, *[p[3] for p in prepared])
    acc = jax.tree_util.tree_map(stack, *[summary_init(s) for s in systems])
    win_ = tuple(jnp.asarray(w) for w in win)
    t0_, dt_, total_ = jnp.asarray(float(t0)), jnp.asarray(float(dt)), jnp.asarray(total)
    chunk = _batched_chunk(stride, min(CHUNK_INTERVALS, total))
    while bool(jnp.any((acc["intervals"] < total) & acc["alive"])):
        carry, acc = chunk(batch_system, bounds, win_, t0_, dt_, carry, acc, total_)
    out = []
    for i in range(len(systems)):
        pick = lambda a: a[i]  # noqa: E731
        acc_i = jax.tree_util.tree_map(pick, acc)
        carry_i = jax.tree_util.tree_map(pick, carry)
        out.append(summary_values(acc_i, carry_i, bounds, win, completed=int(acc_i["intervals"]) == total))
    return out


_BATCHED = {}


def _batched_chunk(stride, n_intervals):
    """The jitted ``vmap`` of :func:`summary_chunk` over systems, carries and accumulators."""
    key = (stride, n_intervals)
    if key not in _BATCHED:
        def one(system, bounds, window, t0, dt, carry, acc, total):
            return summary_chunk(system, bounds, window, t0, dt, stride, n_intervals, carry, acc, total)

        _BATCHED[key] = jax.jit(jax.vmap(one, in_axes=(0, None, None, None, None, 0, 0, None)))
    return _BATCHED[key]
