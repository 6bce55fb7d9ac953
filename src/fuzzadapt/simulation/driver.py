"""``simulate``: run the sampled-data closed loop from ``t0`` to ``t_final`` (docs/semantics.md).

The driver checks the run settings, builds the initial carry, compiles the chunk once, then calls
it chunk after chunk; between chunks Python updates the progress bar and keeps the record, so
memory is bounded. Divergence (non-finite values, or the state, the control or a signal the
controller bounds beyond :class:`~.divergence.Bounds`) stops the run with ``success = False`` and a
message naming the time and the quantity: an outcome, not an exception.
"""

import math
import time

from .. import _jax  # noqa: F401  (float64)
import jax
import jax.numpy as jnp
import numpy as np
from tqdm.auto import tqdm

from ..errors import ConfigError, limit
from . import divergence, history, summary
from .chunk import run_chunk_jit
from .record import layout, unflatten_rows
from .result import SimulationResult

__all__ = ["CHUNK", "check_run", "default_record_dt", "drive_chunks", "history_rows", "initial_carry", "run_settings", "simulate",
           "steps_of"]

CHUNK = 1000  # recorded samples per compiled call


def steps_of(name, span, dt):
    """``span / dt`` as a whole number of steps; a :class:`ConfigError` naming ``name`` otherwise,
    also when it is more than ``FUZZADAPT_MAX_STEPS`` steps (docs/scenarios.md, "Limits")."""
    n = span / dt
    most = limit("FUZZADAPT_MAX_STEPS")
    if not n <= most:  # also inf and nan: a span of 1e308 s, a dt of 1e-320 s
        raise ConfigError(f"`{name}` ({span:g} s) is {n:.3g} steps of dt = {dt:g} s, more than the limit of "
                          f"{most:g} steps (set FUZZADAPT_MAX_STEPS to raise it)")
    if abs(n - round(n)) > 1e-6 * max(1.0, n):
        raise ConfigError(f"`{name}` ({span:g} s) must be a whole number of steps of dt = {dt:g} s")
    return int(round(n))


def default_record_dt(dt, record_dt=None):
    """The record interval of a run at sample period ``dt``: a scenario's ``record_dt`` where it is
    at least ``dt`` (a smaller one, left by ``--dt``, is dropped), else the default, 1e-3 s or
    ``dt`` if larger."""
    return record_dt if record_dt is not None and record_dt >= dt else max(1.0e-3, dt)


def run_settings(t_final, dt, t0=0.0, record_dt=None):
    """``(stride, n_steps, n_records)`` of a run, the settings checked (errors name the argument).

    ``record_dt`` defaults to :func:`default_record_dt`; it and ``t_final - t0`` must be whole
    numbers of steps, and ``t_final - t0`` a whole number of record intervals.
    """
    if not (dt > 0 and math.isfinite(dt)):
        raise ConfigError(f"`dt` must be a positive number, got {dt}")
    if not (t_final > t0 and math.isfinite(t_final)):
        raise ConfigError(f"`t_final` must be a finite number greater than t0 = {t0}, got {t_final}")
    record_dt = default_record_dt(dt) if record_dt is None else record_dt
    stride = steps_of("record_dt", record_dt, dt)
    if stride < 1:
        raise ConfigError(f"`record_dt` must be at least dt = {dt:g}, got {record_dt:g}")
    n_steps = steps_of("t_final", t_final - t0, dt)
    if n_steps < 1:  # e.g. t_final = 1e-320 s, or dt = 1e308 s: a run of no step at all
        raise ConfigError(f"`t_final` ({t_final - t0:g} s) must be at least one step of dt = {dt:g} s")
    if n_steps % stride:
        raise ConfigError(f"`t_final` must be a whole number of record intervals ({record_dt:g} s)")
    most = limit("FUZZADAPT_MAX_RECORDS")
    if n_steps // stride + 1 > most:
        raise ConfigError(f"`t_final` ({t_final - t0:g} s) is {n_steps // stride + 1:.3g} records of record_dt = "
                          f"{record_dt:g} s, more than the limit of {most:g} records (set FUZZADAPT_MAX_RECORDS "
                          "to raise it)")
    return stride, n_steps, n_steps // stride + 1


def initial_carry(system, x0, t0, dt, t_final, host=False):
    """The loop state at ``t0``: plant, actuator and controller states, the history buffer, and
    where they apply the held control, the actuator's last input (0: at rest) and the
    estimator's state: ``initial_state(y_0)`` then one update with ``y_0``, the first sample's
    measurement (:mod:`.step`). On the device (:func:`strong`), or with ``host`` as NumPy arrays
    of the same dtypes (the compiled C engine packs them: no device copies)."""
    x0 = jnp.asarray(x0, dtype=float)
    n = system.plant.n_states
    if x0.shape != (n,):
        raise ConfigError(f"`x0` must have {n} entries (the plant state), got {list(x0.shape)}")
    carry = {
        "k": jnp.asarray(0),
        "x": x0,
        "actuator": system.actuator.initial_state(),
        "controller": system.controller.initial_state(),
    }
    cond = system.conditions
    if cond is not None and cond.compute_delay:
        carry["v_held"] = jnp.zeros(system.plant.p)
    if cond is not None and cond.rate_max is not None:
        carry["v_prev"] = jnp.zeros(system.plant.p)
    if system.estimator is not None:
        y0 = system.measurement.read_outputs(x0, jnp.asarray(0), cond)
        carry["estimator"] = system.estimator.update(system.estimator.initial_state(y0), y0, jnp.asarray(float(dt)))
    if system.delay is not None:
        carry["history"] = history.empty(history_rows(system, t0, dt, t_final), n)
    return jax.tree_util.tree_map(np.array, carry) if host else strong(carry)


def history_rows(system, t0, dt, t_final):
    """The rows of a delayed plant's history buffer, its delays checked (Assumption 8) and its
    length against the limit, before anything is allocated; a warning about the delays is given
    only once the length passes (a refused run says one line)."""
    import warnings

    from ..delays import check_delays

    with warnings.catch_warnings(record=True) as caught:  # said only if the history can be had
        warnings.simplefilter("always")
        tau_max = check_delays(system.delay, t0, t_final, dt)
    rows = history.history_size(tau_max, dt, system.plant.n_states)
    for w in caught:
        warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)
    return rows


def check_run(system, t_final, dt, t0=0.0, record_dt=None):
    """What :func:`simulate` and :func:`~.summary.summarize` would refuse, checked without running
    or allocating: the settings (:func:`run_settings`, returned) and, for a delayed plant, the
    delays and the history length. A campaign checks every run with it before it writes."""
    settings = run_settings(t_final, dt, t0, record_dt)
    if system.delay is not None:
        history_rows(system, t0, dt, t_final)
    return settings


def strong(tree):
    """``tree`` with strong types throughout, so that what a chunk returns has the avals it was
    given (one compilation). Through NumPy (a host copy put on the device): ``jnp.array`` would
    compile a copy program per leaf shape, some twenty of a run's start (issue 32)."""
    return jax.tree_util.tree_map(lambda a: jax.device_put(np.array(a)), tree)


def simulate(system, x0, *, t_final, dt=1.0e-4, t0=0.0, record_dt=None, bounds=None, progress=None, window=None,
             control_from=1.0, band=summary.DEFAULT_BAND):
    """Run the sampled-data closed loop from ``t0`` to ``t_final``.

    Parameters
    ----------
    system : ClosedLoop
    x0 : array_like, shape (n,)
        Plant state at ``t0`` (and, for delayed plants, phi(t0) should agree with it).
    t_final, dt, t0 : float
        Horizon and sample period (default 1e-4 s); ``t_final - t0`` must be a whole number of steps.
    record_dt : float, optional
        Spacing of the recorded samples (default 1e-3 s or ``dt`` if larger); a multiple of ``dt``.
    bounds : Bounds, optional
        Divergence thresholds; the bounds on recorded signals (zeta, for the Nussbaum controllers)
        default to the controller's own ``health_bounds()``.
    progress : bool, optional
        Show a progress bar; ``None`` shows one for runs of a million steps or more on a terminal.
    window : (float, float), optional
        The judging window of the windowed metrics (default the last 20 s, or the second half of
        a shorter run); ``control_from``: where ``max_v`` starts; ``band``: the settling band of
        ``settle_time`` and ``enter_time`` (:mod:`.metric_definitions`).

    Returns
    -------
    SimulationResult
        ``success`` is False if the run diverged; ``message`` then names the time and quantity.
        ``metrics`` holds the run's metrics, accumulated at every sample (not from the record),
        as :func:`~.summary.summarize` computes them; the record's rows carry the min, max and
        mean of v, u and e over every sample of each interval.
    """
    stride, n_steps, n_rec = run_settings(t_final, dt, t0, record_dt)
    bounds = divergence.resolve_bounds(system.controller, bounds)

    win = summary.judging_window(t_final, window, control_from, band)

    carry = initial_carry(system, x0, t0, dt, t_final)
    acc = strong(summary.summary_init(system))
    args = (system, bounds, tuple(jnp.asarray(w) for w in win), jnp.asarray(float(t0)), jnp.asarray(float(dt)))
    last = jnp.asarray(n_rec - 1)

    def chunk(carry, acc, todo, done):
        return run_chunk_jit(*args, stride, carry, acc, jnp.asarray(todo), last, jnp.asarray(done), capacity=CHUNK)

    # Compile ahead of the timed run by calling the chunk for zero samples: the while_loop's
    # condition fails at once, so the call costs the compilation only, and the calls below hit
    # jit's cache (same static arguments, same avals).
    start = time.perf_counter()
    jax.block_until_ready(chunk(carry, acc, 0, 0))
    compile_s = time.perf_counter() - start

    show = progress if progress is not None else (n_steps >= 1_000_000)
    names = layout(system, args[3], args[4], carry)
    return drive_chunks(system, chunk, carry, acc, n_rec, names, bounds, win, t0, dt, stride, compile_s,
                        show=show, desc="simulate")


def drive_chunks(system, chunk, carry, acc, n_rec, names, bounds, win, t0, dt, stride, compile_s, *, show,
                 desc):
    """The record of a run, chunk after chunk of record intervals, as a
    :class:`~.result.SimulationResult`: ``chunk(carry, acc, todo, done)`` runs ``todo`` intervals
    from interval ``done`` and returns ``(i, carry, acc, rows, ok_rec, ok_carry)``
    (:func:`~.chunk.run_chunk`: the intervals it ran, the loop state after them, the record's flat
    rows, and the divergence judge's verdicts on the last record and on the state). The JAX loop
    (:func:`simulate`) and the compiled C engine (:func:`fuzzadapt.export.engine.simulate_c`)
    drive their chunks through this one function, so their records, messages and metrics are
    made the same way."""
    bar = tqdm(total=n_rec, unit="rec", disable=None if show else True, leave=False, desc=desc)
    pieces, done, ok_rec, ok_carry = [], 0, True, True
    start = time.perf_counter()
    try:
        while done < n_rec and ok_rec and ok_carry:
            todo = min(CHUNK, n_rec - done)
            i, carry, acc, buf, ok_rec, ok_carry = chunk(carry, acc, todo, done)
            i, ok_rec, ok_carry = int(i), bool(ok_rec), bool(ok_carry)
            buf = np.asarray(buf)
            keep = i if ok_rec else i - 1
            pieces.append(buf[:keep])
            if not ok_rec:
                failed = {k: a[0] for k, a in unflatten_rows(buf[i - 1:i], names).items()}
            done += keep
            bar.update(keep)
    finally:
        bar.close()
    run_s = time.perf_counter() - start

    record = unflatten_rows(np.concatenate(pieces), names)
    message = "completed"
    if not ok_rec:  # the judge's verdict on the failing record, in its words
        message = divergence.message(divergence.judge_record(failed, bounds), bounds, float(failed["t"]))
    elif not ok_carry:
        verdict = divergence.judge_state(np.asarray(carry["x"]), carry["controller"], bounds)
        message = divergence.message(verdict, bounds, float(t0 + int(carry["k"]) * dt))
    return SimulationResult.from_record(
        record,
        relative_degrees=system.plant.relative_degrees,
        success=ok_rec and ok_carry,
        message=message,
        dt=dt,
        timing={"compile_s": compile_s, "run_s": run_s, "steps": max(done - 1, 0) * stride},
        metrics=summary.run_metrics(acc, carry, win, outside=False),
    )

