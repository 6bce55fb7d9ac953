"""python-control blocks: the fuzzadapt controller and plant as ``control.NonlinearIOSystem``.

Signals are named so that ``control.interconnect`` joins the blocks by name: the plant takes
``v1..vp`` and gives ``x1..xn`` (its whole state, which the controller measures); the controller
takes ``x1..xn`` and the desired state ``xd1..xdn`` (stacked as x: ``[y_di, y_di', ...,
y_di^(r_i - 1)]`` per output) and gives ``v1..vp``.

python-control interconnects only systems of one timebase (``control.iosys.common_timebase``: a
continuous system, dt = 0, and a discrete one, dt > 0, are "incompatible timebases"), and it has
no zero-order hold between a discrete block and a continuous one. So a sampled-data loop as
fuzzadapt simulates it (docs/semantics.md: RK4 over each period with the control held) is built
from the *sampled* plant, ``plant_iosys(..., dt=ctrl.dt)``, whose update is exactly that; the
continuous plant, ``dt=0``, is for open-loop use or for your own loop (docs/online.md).

The controller block runs the controller's own engine (``OnlineController(..., engine="c")``: the
exported C law, a few us an update; the default, the compiled JAX law) or the one ``engine=``
names, and stops ``input_output_response`` with the OnlineController's DivergenceError at a sample
the divergence judge refuses (:func:`controller_iosys`).

::

    import control as ct
    from fuzzadapt.interop import controller_iosys, controller_x0, plant_iosys, plant_x0

    ctrl = OnlineController.from_scenario("robot-deadzone")
    system, x0 = fuzzadapt.build(fuzzadapt.load_scenario("robot-deadzone"))
    C, P = controller_iosys(ctrl), plant_iosys(system, dt=ctrl.dt)
    loop = ct.interconnect([P, C], inputs=C.input_labels[4:], outputs=P.output_labels + C.output_labels)
    T = np.arange(10001) * ctrl.dt
    resp = ct.input_output_response(loop, T, ctrl.desired_state(T).T,
                                    np.concatenate([plant_x0(system, x0), controller_x0(ctrl)]))
"""

import collections

from .. import _jax  # noqa: F401  (float64)
import jax
import jax.numpy as jnp
import numpy as np

try:
    import control as ct
except ImportError as exc:  # pragma: no cover - exercised only without the extra
    raise ImportError("fuzzadapt.interop needs python-control: pip install 'fuzzadapt[control]'") from exc

from ..online import engines
from ..online.law import verdict_of
from ..simulation import divergence
from ..simulation.step import rk4

__all__ = ["controller_iosys", "controller_x0", "plant_iosys", "plant_x0"]


def _names(prefix, count):
    return [f"{prefix}{i + 1}" for i in range(count)]


def _leaf_names(tree_obj):
    """Flat names for the entries of a pytree's leaves: ``theta0_12``, ``k0_1``, ``zeta``."""
    names = []
    for path, leaf in jax.tree_util.tree_flatten_with_path(tree_obj)[0]:
        base = "".join(ch if ch.isalnum() else "_" for ch in jax.tree_util.keystr(path))
        base = "_".join(part for part in base.split("_") if part)
        size = int(np.size(leaf))
        names += [base] if np.ndim(leaf) == 0 else [f"{base}_{j}" for j in range(size)]
    return names


def controller_x0(ctrl):
    """The controller block's state now: the OnlineController's adaptive state, flat (its
    initial state for a new controller, or what it has learned)."""
    flats = [np.asarray(a) for a in ctrl._state]
    if len(flats) != 1 or flats[0].dtype != np.float64:
        raise ValueError("the controller's adaptive state is not one float64 vector; python-control needs one")
    return flats[0].copy()


def controller_iosys(ctrl, *, reference="input", engine=None, name="controller"):
    """An :class:`~fuzzadapt.online.OnlineController`'s law as a discrete-time
    ``control.NonlinearIOSystem`` with ``dt = ctrl.dt``.

    State: the adaptive state flattened (:func:`controller_x0`). Update: the Euler step of
    :meth:`OnlineController.step`; output: its ``v``, from the same call (evaluated once per
    distinct ``(t, x, u)`` however often python-control asks). ``reference="input"`` (default):
    inputs ``x1..xn, xd1..xdn``; ``reference="internal"``: inputs ``x1..xn`` only, the desired state
    being the controller's reference at python-control's ``t``. A controller with an estimator (a rig
    that measures positions only) takes the measured outputs ``y1..yp`` in place of ``x1..xn``. The
    OnlineController's own state and time are not touched (the block reads its parameters, so a gain
    set on it applies from the next evaluation).

    ``engine``: what evaluates the law, default the controller's own (:attr:`OnlineController.engine`):
    ``"jax"``, its compiled XLA law, or ``"c"``, a :class:`~fuzzadapt.online.engines.StepEngine` of
    the block's own (the exported C through ctypes, built or loaded when the block is made), whose
    state is set from python-control's state vector before each step and read back after it: the
    same numbers to about 1e-12 (docs/online.md).

    A sample the simulator's divergence judge refuses (the measured state, the control, a health
    signal such as zeta beyond its bound, or a new adaptive state that is not finite) makes the
    block's *update* raise what :meth:`OnlineController.step` raises for it: a
    :class:`~fuzzadapt.errors.DivergenceError` with the same message (``"diverged at t = 0.4850 s:
    control v[1] = ..."``, python-control's ``t``), or a ``ValueError`` naming a measurement or
    desired state that is not finite; so ``input_output_response`` stops at that sample. The output
    does not raise (python-control evaluates it on provisional inputs while it resolves an
    interconnection, before the update of the sample on the resolved ones): a refused evaluation's
    output is 0 (the C engine, like the JAX one, gives no control for a refused sample).
    """
    if reference not in ("input", "internal"):
        raise ValueError(f"`reference` must be 'input' or 'internal', got {reference!r}")
    if reference == "internal" and ctrl.reference is None:
        raise ValueError("the controller has no reference: use reference='input'")
    engine = ctrl.engine if engine is None else engines.check(engine)
    n, p, m = ctrl.n_states, ctrl.n_inputs, ctrl.n_measured
    mode = "reference" if reference == "internal" else "yd"
    state_names = _leaf_names(ctrl.state)
    if len(state_names) != controller_x0(ctrl).size:
        raise ValueError("the controller's state names do not match its size")
    compute = _jax_law(ctrl, mode) if engine == "jax" else _engine_law(ctrl, engine)
    zero = np.zeros(p)
    # python-control asks for the output several times per sample (its fixed-point pass over the
    # interconnection starts from zero inputs, then repeats until nothing changes) and then for
    # the update: remember the last few evaluations so that each distinct one costs one call.
    recent = collections.OrderedDict()
    seen = [ctrl._params]  # new gains set on ctrl make the remembered evaluations stale

    def evaluate(t, xs, u):
        xs = np.asarray(xs, dtype=np.float64)
        u = np.asarray(u, dtype=np.float64)
        if ctrl._params is not seen[0]:
            recent.clear()
            seen[0] = ctrl._params
        key = (float(t), xs.tobytes(), u.tobytes())
        hit = recent.get(key)
        if hit is None:
            hit = recent[key] = compute(float(t), xs, *split(u))
            if len(recent) > 4:
                recent.popitem(last=False)
        return hit

    def split(u):
        return u[:m], (None if mode == "reference" else u[m:m + n])

    def update(t, xs, u, params):
        u = np.asarray(u, dtype=np.float64)
        v, new, verdict = evaluate(t, xs, u)
        if verdict is not None:  # the words of OnlineController.step (a ValueError for an input not finite)
            ctrl._refuse(float(t), *(None if a is None else np.array(a, dtype=np.float64) for a in split(u)),
                         verdict)
        return new

    def output(t, xs, u, params):
        v = evaluate(t, xs, u)[0]
        return zero.copy() if v is None else v

    measured = _names("x", n) if ctrl.estimator is None else _names("y", m)
    inputs = measured + ([] if mode == "reference" else _names("xd", n))
    return ct.NonlinearIOSystem(update, output, inputs=inputs, outputs=_names("v", p), states=state_names,
                                dt=ctrl.dt, name=name)


def _jax_law(ctrl, mode):
    """``compute(t, xs, x, yd) -> (v, new_state, verdict)`` on the controller's compiled JAX law
    (``v`` and ``new_state`` None and the Verdict given when the judge refuses the sample)."""
    law, p = ctrl._law(mode), ctrl.n_inputs

    def compute(t, xs, x, yd):
        inp = np.concatenate([x, [t]]) if yd is None else np.concatenate([x, yd])
        out, new = law(ctrl._params, (xs,), inp)
        out = np.asarray(out)
        if out[p] != divergence.Cause.NONE:
            return None, None, verdict_of(out, p)
        return out[:p].copy(), np.asarray(new[0]).copy(), None

    return compute


def _engine_law(ctrl, name):
    """The same on a :class:`~fuzzadapt.online.engines.StepEngine` of the block's own: its state set
    from python-control's, one step, the control and the new state read back."""
    step = engines.make(name, ctrl)
    seen = [ctrl._params]

    def compute(t, xs, x, yd):
        if ctrl._params is not seen[0]:
            step.set_params(ctrl._params)
            seen[0] = ctrl._params
        step.set_state((xs,))
        if step.step(t, x, yd) != divergence.Cause.NONE:
            return None, None, step.verdict()
        return step.control(), np.asarray(step.state_flats()[0]), None

    return compute


def _parts(plant, actuator):
    if actuator is None and hasattr(plant, "plant") and hasattr(plant, "actuator"):
        plant, actuator = plant.plant, plant.actuator
    if actuator is None:
        raise ValueError("pass the actuator (or a ClosedLoop, which holds both)")
    if getattr(plant, "has_delay", False):
        raise ValueError("a delayed plant needs the simulator's history buffer; plant_iosys supports delay-free "
                         "plants only")
    return plant, actuator


def plant_x0(plant, x0, actuator=None):
    """The plant block's initial state: ``x0`` then the actuator's initial state (if any), flat."""
    plant, actuator = _parts(plant, actuator)
    x0 = np.asarray(x0, dtype=np.float64)
    if x0.shape != (plant.n_states,):
        raise ValueError(f"`x0` must have {plant.n_states} entries (the plant state), got {list(x0.shape)}")
    act = [np.ravel(np.asarray(a, dtype=np.float64)) for a in jax.tree_util.tree_leaves(actuator.initial_state())]
    return np.concatenate([x0] + act)


def plant_iosys(plant, actuator=None, *, dt=0.0, name="plant"):
    """A plant with its actuator as a ``control.NonlinearIOSystem``; ``plant`` may be a
    :class:`~fuzzadapt.simulation.ClosedLoop` (its plant and actuator are used).

    ``dt = 0`` (default): continuous, ``dx/dt = plant.derivative(x, N(v))``, for memoryless
    actuators only (the dead-zone, the ideal one): the backlash-like hysteresis of eq. (80) is
    driven by the path of v, which a continuous block given v(t) by python-control does not have
    (in the sampled loop v moves only at the sample instants), so it raises ``ValueError``.

    ``dt > 0``: sampled with the simulator's zero-order hold, ``x_(k+1)`` = one classical RK4
    step over ``dt`` with ``u_k = N(v_k)`` held (any actuator; its state, e.g. the backlash's last
    input and output, follows x in the block's state, :func:`plant_x0`).

    Inputs ``v1..vp``; outputs ``x1..xn`` (the whole plant state).
    """
    plant, actuator = _parts(plant, actuator)
    n, p = plant.n_states, plant.p
    act0 = actuator.initial_state()
    act_leaves, act_tree = jax.tree_util.tree_flatten(act0)
    act_sizes = [int(np.size(a)) for a in act_leaves]
    act_shapes = [np.shape(a) for a in act_leaves]
    leaves, tree = jax.tree_util.tree_flatten((plant, actuator))
    leaves = [jnp.asarray(a) for a in leaves]
    dt = float(dt)
    if dt < 0:
        raise ValueError(f"`dt` must be 0 (continuous) or a sample period, got {dt}")
    if dt == 0 and act_leaves:
        raise ValueError(f"{type(actuator).__name__} has a state (its output depends on the path of v, which moves "
                         "only at sample instants in a sampled loop): a continuous block cannot hold it; use the "
                         "sampled plant, plant_iosys(..., dt=sample_period)")

    def unpack_act(flat):
        out, o = [], 0
        for size, shape in zip(act_sizes, act_shapes):
            out.append(flat[o:o + size].reshape(shape))
            o += size
        return jax.tree_util.tree_unflatten(act_tree, out)

    if dt == 0:
        def rhs(leaves, x, v):
            plant_, actuator_ = jax.tree_util.tree_unflatten(tree, leaves)
            u, _ = actuator_(act0, v)
            return plant_.derivative(x, u)

        rhs = jax.jit(rhs)

        def updfcn(t, x, u, params):
            return np.asarray(rhs(leaves, np.asarray(x, dtype=np.float64), np.asarray(u, dtype=np.float64)[:p]))
    else:
        def update(leaves, dt, x, v):
            plant_, actuator_ = jax.tree_util.tree_unflatten(tree, leaves)
            u, act = actuator_(unpack_act(x[n:]), v)
            x_new = rk4(lambda c, y: plant_.derivative(y, u), x[:n], dt)[0]
            parts = [x_new] + [jnp.ravel(a) for a in jax.tree_util.tree_leaves(act)]
            return jnp.concatenate(parts)

        update = jax.jit(update)
        dt_arr = jnp.asarray(dt)

        def updfcn(t, x, u, params):
            return np.asarray(update(leaves, dt_arr, np.asarray(x, dtype=np.float64),
                                     np.asarray(u, dtype=np.float64)[:p]))

    def outfcn(t, x, u, params):
        return np.asarray(x, dtype=np.float64)[:n]

    states = _names("x", n) + [f"actuator_{j}" for j in range(sum(act_sizes))]
    return ct.NonlinearIOSystem(updfcn, outfcn, inputs=_names("v", p), outputs=_names("x", n), states=states,
                                dt=dt if dt > 0 else 0, name=name)
