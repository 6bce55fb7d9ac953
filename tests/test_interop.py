"""fuzzadapt.interop: the controller and the plant as python-control blocks (docs/online.md).

Skipped when python-control (the extra ``fuzzadapt[control]``) is not installed.
"""

import numpy as np
import pytest

ct = pytest.importorskip("control")

from fuzzadapt.config import build, load_scenario  # noqa: E402
from fuzzadapt.errors import DivergenceError  # noqa: E402
from fuzzadapt.interop import controller_iosys, controller_x0, plant_iosys, plant_x0  # noqa: E402
from fuzzadapt.online import OnlineController  # noqa: E402
from fuzzadapt.simulation import simulate  # noqa: E402


def closed_loop(name, seconds, reference="input"):
    system, x0 = build(load_scenario(name))
    ctrl = OnlineController.from_scenario(name)
    dt, n = ctrl.dt, ctrl.n_states
    C, P = controller_iosys(ctrl, reference=reference), plant_iosys(system, dt=dt)
    assert C.dt == dt and P.dt == dt
    exogenous = C.input_labels[n:]
    loop = ct.interconnect([P, C], inputs=exogenous, outputs=P.output_labels + C.output_labels)
    T = np.arange(int(round(seconds / dt)) + 1) * dt
    U = ctrl.desired_state(T).T if exogenous else np.zeros((0, T.size))
    X0 = np.concatenate([plant_x0(system, x0), controller_x0(ctrl)])
    resp = ct.input_output_response(loop, T, U, X0)
    run = simulate(system, x0, t_final=seconds, dt=dt, record_dt=dt, progress=False)
    assert run.success
    return resp.outputs[:n].T, resp.outputs[n:].T, run


@pytest.mark.slow  # 10 000 samples through python-control's Python loop
def test_robot_deadzone_over_one_second_agrees_with_simulate():
    """The sampled plant block holds v over each period and takes the simulator's RK4 step, and
    python-control iterates a discrete interconnection sample by sample: the same loop."""
    x, v, run = closed_loop("robot-deadzone", 1.0)
    assert np.abs(x - run.x).max() <= 1e-12
    assert np.abs(v - run.v).max() <= 1e-12


def test_backlash_with_the_reference_inside_the_controller():
    """The backlash's state (last input and output) rides in the sampled plant's state."""
    x, v, run = closed_loop("robot-backlash", 0.1, reference="internal")
    assert np.abs(x - run.x).max() <= 1e-12
    assert np.abs(v - run.v).max() <= 1e-12


def test_blocks_and_their_signals():
    system, x0 = build(load_scenario("robot-deadzone"))
    ctrl = OnlineController.from_scenario("robot-deadzone")
    C = controller_iosys(ctrl)
    assert isinstance(C, ct.NonlinearIOSystem) and C.isdtime() and C.dt == ctrl.dt
    assert C.input_labels == ["x1", "x2", "x3", "x4", "xd1", "xd2", "xd3", "xd4"]
    assert C.output_labels == ["v1", "v2"] and C.nstates == controller_x0(ctrl).size == 243 + 81 + 2 + 1
    assert C.state_labels[0] == "k0_0" and C.state_labels[-1] == "zeta"
    P = plant_iosys(system)
    assert P.isctime() and P.input_labels == ["v1", "v2"] and P.output_labels == ["x1", "x2", "x3", "x4"]
    assert np.array_equal(plant_x0(system, x0), x0)
    backlash, xb = build(load_scenario("robot-backlash"))
    assert plant_x0(backlash, xb).size == 4 + 2 + 2


def test_the_controller_block_leaves_the_online_controller_alone():
    ctrl = OnlineController.from_scenario("robot-deadzone")
    C = controller_iosys(ctrl)
    x = np.array([0.5, 0.0, 0.5, 0.0])
    xd = ctrl.desired_state(0.0)
    v_block = C._out(0.0, controller_x0(ctrl), np.concatenate([x, xd]))
    nxt = C._rhs(0.0, controller_x0(ctrl), np.concatenate([x, xd]))
    assert ctrl.steps == 0 and ctrl.t is None
    assert np.array_equal(v_block, ctrl.step(0.0, x))
    assert np.array_equal(nxt, controller_x0(ctrl))


def test_continuous_plant_block():
    """dx/dt of the continuous block is the plant's, with the dead-zone applied to v."""
    system, x0 = build(load_scenario("robot-deadzone"))
    P = plant_iosys(system)
    v = np.array([5.0, -4.0])
    u, _ = system.actuator((), v)
    assert np.allclose(P._rhs(0.0, x0, v), np.asarray(system.plant.derivative(np.asarray(x0), u)), rtol=1e-14, atol=0)
    # held v over one period: python-control's solver and the simulator's RK4 step agree closely
    dt = 1e-3
    resp = ct.input_output_response(P, [0.0, dt], np.array([v, v]).T, x0,
                                    solve_ivp_kwargs={"rtol": 1e-12, "atol": 1e-14})
    step = plant_iosys(system, dt=dt)._rhs(0.0, np.asarray(x0), v)
    assert np.abs(resp.states[:, -1] - step).max() <= 1e-10


def test_refusals():
    backlash, _ = build(load_scenario("robot-backlash"))
    with pytest.raises(ValueError, match="continuous block cannot hold it"):
        plant_iosys(backlash)
    delayed, _ = build(load_scenario("delay-deadzone"))
    with pytest.raises(ValueError, match="delay-free plants only"):
        plant_iosys(delayed, dt=1e-4)
    ctrl = OnlineController(OnlineController.from_scenario("robot-deadzone").controller, dt=1e-4)
    with pytest.raises(ValueError, match="no reference"):
        controller_iosys(ctrl, reference="internal")
    with pytest.raises(ValueError, match="'input' or 'internal'"):
        controller_iosys(ctrl, reference="outside")


# --- the controller's own engine in the block (engine="c": the exported C through ctypes) -------------------

SMOOTH = ("robot-deadzone", ('controller.robust="tanh"',))  # a smooth law: no switch for rounding to turn
RTOL = 1e-12  # tests/test_online_c.py's, C against JAX


@pytest.fixture(scope="module")
def smooth():
    scenario = load_scenario(*SMOOTH)
    system, x0 = build(scenario)
    return scenario, system, x0


def _response(system, x0, ctrl, C, samples, t0=0.0):
    n = ctrl.n_states
    P = plant_iosys(system, dt=ctrl.dt)
    exogenous = C.input_labels[n:]
    loop = ct.interconnect([P, C], inputs=exogenous, outputs=P.output_labels + C.output_labels)
    T = t0 + np.arange(samples) * ctrl.dt
    U = ctrl.desired_state(T).T if exogenous else np.zeros((0, T.size))
    return ct.input_output_response(loop, T, U, np.concatenate([plant_x0(system, x0), controller_x0(ctrl)]))


@pytest.mark.needs_cc
@pytest.mark.parametrize("reference,how", [("input", "the controller's engine"), ("internal", "engine=")])
def test_the_c_block_closes_the_loop_as_the_jax_block(smooth, reference, how):
    """The C block's controls, plant states and adaptive states equal the JAX block's at each of 300
    samples (30 ms at 10 kHz), with the desired state as an input or from the controller's reference."""
    scenario, system, x0 = smooth
    j = OnlineController.from_scenario(scenario)
    if how == "engine=":
        c, Cc = j, controller_iosys(j, reference=reference, engine="c")
    else:
        c = OnlineController.from_scenario(scenario, engine="c")
        Cc = controller_iosys(c, reference=reference)
    rc = _response(system, x0, c, Cc, 300)
    rj = _response(system, x0, j, controller_iosys(j, reference=reference, engine="jax"), 300)
    n = j.n_states
    vc, vj = np.asarray(rc.outputs[n:]), np.asarray(rj.outputs[n:])
    assert np.max(np.abs(vj)) > 0.1  # the law is working, not resting at 0
    np.testing.assert_allclose(vc, vj, rtol=0, atol=RTOL * np.max(np.abs(vj)))
    np.testing.assert_allclose(rc.outputs[:n], rj.outputs[:n], rtol=0, atol=RTOL * np.max(np.abs(rj.outputs[:n])))
    sc, sj = np.asarray(rc.states[n:]), np.asarray(rj.states[n:])  # the controller block's: theta, W, k0, zeta
    assert np.max(np.abs(sj[:, -1] - sj[:, 0])) > 1e-6  # and adapting
    np.testing.assert_allclose(sc, sj, rtol=RTOL, atol=RTOL * np.max(np.abs(sj)))
    assert c.steps == j.steps == 0 and c.t is None  # the blocks kept their own states


@pytest.mark.needs_cc
def test_the_c_block_leaves_its_controller_alone_and_takes_new_gains(smooth):
    import dataclasses

    scenario, _, _ = smooth
    c = OnlineController.from_scenario(scenario, engine="c")
    j = OnlineController.from_scenario(scenario)
    Cc, Cj = controller_iosys(c), controller_iosys(j)
    x = np.array([0.5, 0.1, 0.4, -0.2])
    u = np.concatenate([x, c.desired_state(0.0)])
    s0 = controller_x0(c)
    v_c, next_c = Cc._out(0.0, s0, u), Cc._rhs(0.0, s0, u)
    assert c.steps == 0 and c.t is None and np.array_equal(controller_x0(c), s0)
    np.testing.assert_allclose(v_c, Cj._out(0.0, s0, u), rtol=RTOL, atol=0)
    np.testing.assert_allclose(next_c, Cj._rhs(0.0, s0, u), rtol=RTOL, atol=RTOL * np.max(np.abs(next_c)))
    np.testing.assert_allclose(v_c, c.step(0.0, x), rtol=RTOL, atol=0)
    for ctrl in (c, j):  # the same (t, x, u) again, after new gains: not the remembered evaluation
        ctrl.controller = dataclasses.replace(ctrl.controller, k1=3.0 * np.asarray(ctrl.controller.k1))
    w_c = Cc._out(0.0, s0, u)
    assert np.abs(w_c - v_c).max() > 1e-3
    np.testing.assert_allclose(w_c, Cj._out(0.0, s0, u), rtol=RTOL, atol=0)


@pytest.mark.parametrize("engine", ["jax", pytest.param("c", marks=pytest.mark.needs_cc)])
def test_a_refused_sample_stops_the_block_with_the_online_controllers_words(smooth, engine):
    """The update of a sample the divergence judge refuses raises the DivergenceError that
    OnlineController.step raises for it (python-control's t in it); the output, which python-control
    also evaluates on provisional inputs, gives 0 instead; a measurement not finite is a ValueError."""
    scenario, system, x0 = smooth
    ctrl = OnlineController.from_scenario(scenario, engine=engine)
    C = controller_iosys(ctrl)
    far = np.array([0.5, 0.0, 2e6, 0.0])
    t = 0.25
    u = np.concatenate([far, ctrl.desired_state(t)])
    s0 = controller_x0(ctrl)
    assert np.array_equal(C._out(t, s0, u), np.zeros(2))
    with pytest.raises(DivergenceError) as got:
        C._rhs(t, s0, u)
    with pytest.raises(DivergenceError) as expected:
        OnlineController.from_scenario(scenario).step(t, far)
    assert str(got.value) == str(expected.value) and str(got.value).startswith("diverged at t = 0.2500 s: state x[")
    with pytest.raises(ValueError, match="measurement `x` is not finite at index \\[1\\]"):
        C._rhs(t, s0, np.concatenate([[0.5, np.nan, 0.5, 0.0], ctrl.desired_state(t)]))
    # in a closed loop: input_output_response stops at the sample, naming its time
    with pytest.raises(DivergenceError, match=r"^diverged at t = 0\.5000 s: state x\[3\]"):
        _response(system, far, ctrl, C, 3, t0=0.5)


@pytest.mark.needs_cc
def test_the_c_block_of_a_rig_that_measures_positions_only():
    """With an estimator in the law (inputs y1..yp, its state in the block's), the C block's updates
    and outputs along 60 samples are the JAX block's."""
    name = "robot-deadzone-encoders-1khz"
    c, j = OnlineController.from_scenario(name, engine="c"), OnlineController.from_scenario(name)
    Cc, Cj = controller_iosys(c, reference="internal"), controller_iosys(j, reference="internal")
    assert Cc.input_labels == Cj.input_labels == ["y1", "y2"]
    ts = np.arange(60) * c.dt
    ys = (c.desired_state(ts) + 0.05 * np.sin(3.0 * ts[:, None] + np.arange(4)))[:, [0, 2]]
    sc = sj = controller_x0(c)
    for t, y in zip(ts, ys):
        vc, vj = Cc._out(t, sc, y), Cj._out(t, sj, y)
        np.testing.assert_allclose(vc, vj, rtol=RTOL, atol=RTOL * np.max(np.abs(vj)) + 1e-300)
        sc, sj = Cc._rhs(t, sc, y), Cj._rhs(t, sj, y)
    np.testing.assert_allclose(sc, sj, rtol=RTOL, atol=RTOL * np.max(np.abs(sj)))
