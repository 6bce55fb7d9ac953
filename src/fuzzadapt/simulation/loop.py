"""The sampled-data closed loop (DESIGN.md, "Sampled-data semantics").

At each sample ``t_k = t0 + k dt`` (computed, never accumulated) the controller reads ``x_k`` and
the reference, computes ``v_k`` in the order v_p, ..., v_1 and its state derivative; the actuator
maps ``v_k`` to ``u_k`` (the hysteresis along the path from ``v_(k-1)``); the plant is integrated
over ``[t_k, t_(k+1)]`` by classical RK4 with ``u_k`` held; the controller state takes a forward
Euler step. Delayed states come from the history buffer (:mod:`.history`).

The loop is a ``lax.while_loop`` over recorded samples (every ``stride`` steps) inside a compiled
chunk; between chunks Python updates the progress bar and keeps the record, so memory is bounded.
Divergence (non-finite values, or the state, control or zeta beyond :class:`Bounds`) stops the run
with ``success = False`` and a message naming the time and the quantity.
"""

import math
import time

import jax
import jax.numpy as jnp
import numpy as np
from tqdm.auto import tqdm

from .._pytree import pytree_dataclass
from ..errors import ConfigError
from ..nussbaum import overflow_bound
from ..reference import derivatives, desired_state
from ..tracking import offsets
from . import history
from .result import SimulationResult

__all__ = ["Bounds", "ClosedLoop", "simulate"]

CHUNK = 1000  # recorded samples per compiled call


@pytree_dataclass
class Bounds:
    """Divergence thresholds: ``|x_j|``, ``|v_i|`` and ``|zeta|`` beyond these end the run."""

    state: float = 1.0e6
    control: float = 1.0e9
    zeta: float = 25.0


@pytree_dataclass
class ClosedLoop:
    """Plant, actuator, controller, reference and (for delayed plants) the delays and initial function."""

    plant: object
    actuator: object
    controller: object
    reference: object
    delay: object = None
    initial_function: object = None

    def __post_init__(self):
        p = self.plant.p
        if tuple(self.controller.relative_degrees) != tuple(self.plant.relative_degrees):
            raise ConfigError(
                f"controller relative degrees {list(self.controller.relative_degrees)} differ from the plant's "
                f"{list(self.plant.relative_degrees)}"
            )
        if getattr(self.actuator, "size", p) != p:
            raise ConfigError(f"the actuator has {self.actuator.size} channels but the plant has {p} inputs")
        if self.plant.has_delay and self.delay is None:
            raise ConfigError("the plant has a delayed term H(x_tau): pass `delay` (tau_i(t)) and `initial_function`")
        if self.delay is not None and not self.plant.has_delay:
            raise ConfigError("`delay` given but the plant has no delayed term H(x_tau)")
        if self.delay is not None and self.initial_function is None:
            raise ConfigError("a delayed plant needs `initial_function` (phi on [-tau_max, 0])")


def _rk4(f, x, dt):
    k1 = f(0.0, x)
    k2 = f(0.5, x + 0.5 * dt * k1)
    k3 = f(0.5, x + 0.5 * dt * k2)
    k4 = f(1.0, x + dt * k3)
    return x + (dt / 6.0) * (k1 + 2 * k2 + 2 * k3 + k4), k1, k4


def _delayed_rk4(system, hist, k, t0, dt, t, x, u):
    """RK4 over one step with ``x_tau`` read from the history; updates the history."""
    plant, delay, phi = system.plant, system.delay, system.initial_function
    rdeg = plant.relative_degrees

    def x_tau(c, slope):
        values = history.read(hist, k, k + c - delay(t + c * dt) / dt, x, slope, phi, t0, dt)
        return jnp.concatenate([values[i, o:o + r] for i, (o, r) in enumerate(zip(offsets(rdeg), rdeg))])

    k1 = plant.derivative(x, u, x_tau(0.0, jnp.zeros_like(x)))
    mid = x_tau(0.5, k1)  # the same for the two midpoint stages
    k2 = plant.derivative(x + 0.5 * dt * k1, u, mid)
    k3 = plant.derivative(x + 0.5 * dt * k2, u, mid)
    k4 = plant.derivative(x + dt * k3, u, x_tau(1.0, k1))
    x_new = x + (dt / 6.0) * (k1 + 2 * k2 + 2 * k3 + k4)
    return x_new, history.store(hist, k, x, k1, k4)


def _desired(system, t):
    rdeg = system.plant.relative_degrees
    return desired_state(derivatives(system.reference, t, max(rdeg)), rdeg)[0]


def _step(system, t0, dt, carry):
    """One sample period; returns the new carry and ``concat(v_k, u_k)``."""
    plant, controller = system.plant, system.controller
    k, x = carry["k"], carry["x"]
    t = t0 + k * dt
    v, dctrl = controller(x, _desired(system, t), carry["controller"])
    u, act = system.actuator(carry["actuator"], v)
    new = dict(carry)
    if system.delay is None:
        new["x"], _, _ = _rk4(lambda c, y: plant.derivative(y, u), x, dt)
    else:
        new["x"], new["history"] = _delayed_rk4(system, carry["history"], k, t0, dt, t, x, u)
    new["k"] = k + 1
    new["actuator"] = act
    new["controller"] = controller.advance(carry["controller"], dctrl, dt)
    return new, jnp.concatenate([v, u])


def _observe(system, t0, dt, carry):
    """The recorded signals at the sample the carry is at (all but v and u)."""
    t = t0 + carry["k"] * dt
    x, xd = carry["x"], _desired(system, t)
    record = {"t": t, "x": x, "xd": xd} | system.controller.observe(x, xd, carry["controller"])
    if system.delay is not None:
        record["tau"] = system.delay(t)
    return record


def _layout(system, t0, dt, carry):
    """Names and shapes of the recorded signals, in the order of the flat record row."""
    shapes = jax.eval_shape(lambda c: _observe(system, t0, dt, c), carry)
    p = system.plant.p
    layout = [(name, tuple(a.shape)) for name, a in shapes.items()]
    return tuple(layout + [("v", (p,)), ("u", (p,))])


def _flatten(record, layout):
    return jnp.concatenate([jnp.reshape(record[name], (-1,)) for name, _ in layout])


def unflatten_rows(rows, layout):
    """Split an array of flat record rows back into named signals."""
    out, start = {}, 0
    for name, shape in layout:
        size = int(np.prod(shape)) if shape else 1
        out[name] = rows[:, start:start + size].reshape((rows.shape[0],) + shape)
        start += size
    return out


def _healthy(record, carry, bounds):
    """Checks on a record and on the state that follows it."""
    def finite_within(a, bound):
        return jnp.all(jnp.isfinite(a) & (jnp.abs(a) <= bound))

    rec_ok = finite_within(record["x"], bounds.state) & finite_within(record["v"], bounds.control)
    if "zeta" in record:
        rec_ok = rec_ok & finite_within(record["zeta"], bounds.zeta)
    leaves = jax.tree_util.tree_leaves(carry["controller"])
    carry_ok = finite_within(carry["x"], bounds.state) & jnp.all(jnp.array([jnp.all(jnp.isfinite(a)) for a in leaves]))
    return rec_ok, carry_ok


def _run_chunk(system, bounds, t0, dt, stride, carry, n_rec, last_index, first_index, capacity):
    """Up to ``n_rec`` recorded samples (``stride`` steps each) into a ``(capacity, width)`` array."""
    p = system.plant.p
    layout = _layout(system, t0, dt, carry)
    width = sum(int(np.prod(shape)) if shape else 1 for _, shape in layout)
    rows = jnp.zeros((capacity, width))

    def cond(state):
        i, _, _, ok_rec, ok_carry = state
        return (i < n_rec) & ok_rec & ok_carry

    def body(state):
        i, carry, rows, _, _ = state
        rec = _observe(system, t0, dt, carry)

        def inner(j, acc):
            carry, vu = acc
            carry, new_vu = _step(system, t0, dt, carry)
            return carry, jnp.where(j == 0, new_vu, vu)

        # a static trip count compiles to a markedly faster loop than a traced one
        carry, vu = jax.lax.fori_loop(0, stride, inner, (carry, jnp.zeros(2 * p)))
        rec = rec | {"v": vu[:p], "u": vu[p:]}
        rows = jax.lax.dynamic_update_slice(rows, _flatten(rec, layout)[None, :], (i, 0))
        ok_rec, ok_carry = _healthy(rec, carry, bounds)
        # the steps after the last record lie beyond t_final: their state is not judged
        ok_carry = ok_carry | (first_index + i == last_index)
        return i + 1, carry, rows, ok_rec, ok_carry

    init = (jnp.asarray(0), carry, rows, jnp.asarray(True), jnp.asarray(True))
    return jax.lax.while_loop(cond, body, init)


_run_chunk_jit = jax.jit(_run_chunk, static_argnames=("stride", "capacity"))


def _steps(name, span, dt):
    n = span / dt
    if abs(n - round(n)) > 1e-6 * max(1.0, n):
        raise ConfigError(f"`{name}` ({span:g} s) must be a whole number of steps of dt = {dt:g} s")
    return int(round(n))


def initial_carry(system, x0, t0, dt, t_final):
    """The loop state at ``t0``: plant, actuator and controller states, and the history buffer."""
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
    if system.delay is not None:
        from ..delays import check_delays

        tau_max = check_delays(system.delay, t0, t_final, dt)
        carry["history"] = history.empty(history.history_size(tau_max, dt), n)
    # strong types throughout, so the carry a chunk returns has the avals it was given (one compile)
    return jax.tree_util.tree_map(lambda a: jnp.array(a, dtype=jnp.asarray(a).dtype), carry)


def simulate(system, x0, *, t_final, dt=1.0e-4, t0=0.0, record_dt=None, bounds=None, progress=None):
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
        Divergence thresholds; ``zeta`` defaults to where the Nussbaum function would overflow.
    progress : bool, optional
        Show a progress bar; ``None`` shows one for runs of a million steps or more on a terminal.

    Returns
    -------
    SimulationResult
        ``success`` is False if the run diverged; ``message`` then names the time and quantity.
    """
    if not (dt > 0 and math.isfinite(dt)):
        raise ConfigError(f"`dt` must be a positive number, got {dt}")
    if not t_final > t0:
        raise ConfigError(f"`t_final` must be greater than t0 = {t0}, got {t_final}")
    record_dt = max(1.0e-3, dt) if record_dt is None else record_dt
    stride = _steps("record_dt", record_dt, dt)
    if stride < 1:
        raise ConfigError(f"`record_dt` must be at least dt = {dt:g}, got {record_dt:g}")
    n_steps = _steps("t_final", t_final - t0, dt)
    if n_steps % stride:
        raise ConfigError(f"`t_final` must be a whole number of record intervals ({record_dt:g} s)")
    n_rec = n_steps // stride + 1
    if bounds is None:
        name = getattr(system.controller, "nussbaum", None)
        bounds = Bounds(zeta=min(25.0, overflow_bound(name)) if name else 25.0)

    carry = initial_carry(system, x0, t0, dt, t_final)
    args = (system, bounds, jnp.asarray(float(t0)), jnp.asarray(float(dt)))
    last = jnp.asarray(n_rec - 1)

    start = time.perf_counter()
    jax.block_until_ready(_run_chunk_jit(*args, stride, carry, jnp.asarray(0), last, jnp.asarray(0), capacity=CHUNK))
    compile_s = time.perf_counter() - start

    show = progress if progress is not None else (n_steps >= 1_000_000)
    bar = tqdm(total=n_rec, unit="rec", disable=None if show else True, leave=False, desc="simulate")
    layout = _layout(system, args[2], args[3], carry)
    pieces, done, ok_rec, ok_carry = [], 0, True, True
    start = time.perf_counter()
    try:
        while done < n_rec and ok_rec and ok_carry:
            todo = min(CHUNK, n_rec - done)
            i, carry, buf, ok_rec, ok_carry = _run_chunk_jit(
                *args, stride, carry, jnp.asarray(todo), last, jnp.asarray(done), capacity=CHUNK
            )
            i, ok_rec, ok_carry = int(i), bool(ok_rec), bool(ok_carry)
            buf = np.asarray(buf)
            keep = i if ok_rec else i - 1
            pieces.append(buf[:keep])
            if not ok_rec:
                failed = {k: a[0] for k, a in unflatten_rows(buf[i - 1:i], layout).items()}
            done += keep
            bar.update(keep)
    finally:
        bar.close()
    run_s = time.perf_counter() - start

    record = unflatten_rows(np.concatenate(pieces), layout)
    message = "completed"
    if not ok_rec:
        message = _divergence_message(failed, bounds, float(failed["t"]))
    elif not ok_carry:
        message = _divergence_message({"x": np.asarray(carry["x"]), "controller": carry["controller"]},
                                      bounds, float(t0 + int(carry["k"]) * dt))
    return SimulationResult.from_record(
        record,
        relative_degrees=system.plant.relative_degrees,
        success=ok_rec and ok_carry,
        message=message,
        dt=dt,
        timing={"compile_s": compile_s, "run_s": run_s, "steps": max(done - 1, 0) * stride},
    )


def _divergence_message(values, bounds, t):
    """Name the first quantity that is non-finite or beyond its bound."""
    checks = [("x", "state x", bounds.state), ("v", "control v", bounds.control), ("zeta", "zeta", bounds.zeta)]
    for key, label, bound in checks:
        if key not in values:
            continue
        a = np.atleast_1d(np.asarray(values[key], dtype=float))
        bad = np.flatnonzero(~np.isfinite(a) | (np.abs(a) > bound))
        if bad.size:
            j = int(bad[0])
            name = label if a.size == 1 else f"{label}[{j + 1}]"
            what = "is not finite" if not np.isfinite(a[j]) else f"= {a[j]:.4g} exceeds the bound {bound:g}"
            return f"diverged at t = {t:.4f} s: {name} {what}"
    return f"diverged at t = {t:.4f} s: the controller state is not finite"
