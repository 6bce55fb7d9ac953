"""fuzzadapt.online.OnlineController: the simulator's control law one sample at a time, its state
across restarts, and its refusals of bad input (docs/online.md).

The plant is integrated outside the controller, as hardware would be: the scenario's actuator,
then one classical RK4 step of the plant with the input held (simulation.step.rk4), compiled
here with the loop's parts as arguments exactly as in the simulator.
"""

import json
import os
import subprocess
import sys
import textwrap
import zipfile

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import fuzzadapt  # noqa: F401  (float64)
from fuzzadapt.config import build, load_scenario
from fuzzadapt.errors import DivergenceError
from fuzzadapt.online import FORMAT_VERSION, ControllerFileError, OnlineController
from fuzzadapt.simulation import simulate
from fuzzadapt.simulation.driver import initial_carry
from fuzzadapt.simulation.step import rk4


class Hardware:
    """The simulated robot standing in for hardware: the actuator, then RK4 over one period."""

    def __init__(self, system, x0, dt):
        self.leaves, self.tree = jax.tree_util.tree_flatten(system)
        carry = initial_carry(system, x0, 0.0, dt, 1.0)
        self.x, self.act, self.dt = carry["x"], carry["actuator"], jnp.asarray(float(dt))
        tree = self.tree

        def advance(leaves, act, x, v, dt):
            s = jax.tree_util.tree_unflatten(tree, leaves)
            u, act = s.actuator(act, v)
            return rk4(lambda c, y: s.plant.derivative(y, u), x, dt)[0], act, u

        self._advance = jax.jit(advance)

    def read(self):
        return np.asarray(self.x)

    def write(self, v):
        self.x, self.act, u = self._advance(self.leaves, self.act, self.x, v, self.dt)
        return np.asarray(u)


def drive(ctrl, hw, k0, k1):
    """Samples k0 .. k1-1 at t = k dt; returns x (at each sample, and after the last), v, u."""
    xs, vs, us = [], [], []
    for k in range(k0, k1):
        x = hw.read()
        v = ctrl.step(k * ctrl.dt, x)
        xs.append(x), vs.append(v), us.append(hw.write(v))
    xs.append(hw.read())
    return np.array(xs), np.array(vs), np.array(us)


def snapshot(ctrl):
    d = ctrl.state_dict()
    return d["t"], d["steps"], [np.array(a) for a in jax.tree_util.tree_leaves(d["state"])]


def assert_same(a, b):
    assert a[0] == b[0] and a[1] == b[1]
    assert all(np.array_equal(x, y) for x, y in zip(a[2], b[2]))


# --- the simulator's controller -------------------------------------------------------------------

@pytest.mark.parametrize("name, t_final", [("robot-deadzone", 0.3), ("robot-backlash", 0.1)])
def test_reproduces_simulate_every_sample(name, t_final):
    scenario = load_scenario(name)
    system, x0 = build(scenario)
    dt = scenario.simulation.dt
    n = int(round(t_final / dt))
    ctrl = OnlineController.from_scenario(name)
    xs, vs, us = drive(ctrl, Hardware(system, x0, dt), 0, n)
    result = simulate(system, x0, t_final=t_final, dt=dt, record_dt=dt, progress=False)
    assert result.success
    assert np.abs(result.x - xs).max() <= 1e-12
    assert np.abs(result.v[:n] - vs).max() <= 1e-12
    assert np.abs(result.u[:n] - us).max() <= 1e-12
    assert abs(float(result.signals["zeta"][-1]) - float(ctrl.state["zeta"])) <= 1e-12


def test_reproduces_simulate_over_a_longer_span():
    """One second of the paper's robot at 10 kHz (10 000 samples), compared on a 10 ms record."""
    name, t_final, record_dt = "robot-deadzone", 1.0, 1e-2
    system, x0 = build(load_scenario(name))
    ctrl = OnlineController.from_scenario(name)
    dt = ctrl.dt
    xs, vs, _ = drive(ctrl, Hardware(system, x0, dt), 0, int(round(t_final / dt)))
    result = simulate(system, x0, t_final=t_final, dt=dt, record_dt=record_dt, progress=False)
    stride = int(round(record_dt / dt))
    assert result.success
    assert np.abs(result.x - xs[::stride]).max() <= 1e-12
    assert np.abs(result.v[:-1] - vs[::stride]).max() <= 1e-12
    k0 = result.signals["k0"][-1]
    assert np.abs(k0 - ctrl.state["k0"]).max() <= 1e-12


# --- restarts: saved at t = 5 s, continued in a fresh process --------------------------------------

RESTART = "robot-deadzone-robust-1khz"  # 1 kHz: 10 000 samples over 10 s (the 10 kHz robot: 100 000)
CONTINUE = textwrap.dedent("""
    import sys
    import numpy as np
    sys.path.insert(0, sys.argv[1])
    import jax.numpy as jnp
    from test_online import Hardware, drive
    from fuzzadapt.config import build, load_scenario
    from fuzzadapt.online import OnlineController

    ctrl = OnlineController.load(sys.argv[2])
    plant = np.load(sys.argv[3])
    system, x0 = build(load_scenario(ctrl.source))
    hw = Hardware(system, x0, ctrl.dt)
    hw.x = jnp.asarray(plant["x"])
    k0 = ctrl.steps
    xs, vs, us = drive(ctrl, hw, k0, 2 * k0)
    import jax
    np.savez(sys.argv[4], xs=xs, vs=vs, us=us, t=ctrl.t, steps=ctrl.steps,
             **{f"s{i}": a for i, a in enumerate(jax.tree_util.tree_leaves(ctrl.state))})
""")


@pytest.fixture(scope="module")
def uninterrupted(tmp_path_factory):
    """0 -> 10 s of RESTART driven sample by sample, saved at t = 5 s on the way."""
    tmp = tmp_path_factory.mktemp("restart")
    system, x0 = build(load_scenario(RESTART))
    ctrl = OnlineController.from_scenario(RESTART)
    half = int(round(5.0 / ctrl.dt))
    hw = Hardware(system, x0, ctrl.dt)
    xs1, vs1, us1 = drive(ctrl, hw, 0, half)
    assert jax.tree_util.tree_leaves(hw.act) == []  # a dead-zone: the plant's state is x alone
    ctrl.save(tmp / "ctrl.npz")
    np.savez(tmp / "plant.npz", x=hw.read())
    xs2, vs2, us2 = drive(ctrl, hw, half, 2 * half)
    return {
        "tmp": tmp, "system": system, "x0": x0, "dt": ctrl.dt, "half": half, "ctrl": ctrl,
        "xs": np.concatenate([xs1[:-1], xs2]), "vs": np.concatenate([vs1, vs2]), "us": np.concatenate([us1, us2]),
        "second": (xs2, vs2, us2),
    }


def test_ten_seconds_against_simulate(uninterrupted):
    """``simulate`` compiles the same law inside its loop, where XLA may round differently by an
    ulp; this scenario's transient at 1 kHz amplifies any perturbation by ~1e8 within 0.12 s (from
    t = 0.34 s), so the two agree to 1e-12 only up to there, then settle to the same tracking
    (docs/online.md). The 10 kHz robot is compared over its whole run above."""
    u = uninterrupted
    result = simulate(u["system"], u["x0"], t_final=10.0, dt=u["dt"], record_dt=u["dt"], progress=False)
    assert result.success
    early = result.t <= 0.3 + 1e-9
    assert np.abs(result.x[early] - u["xs"][early]).max() <= 1e-12
    assert np.abs(result.v[:-1][early[:-1]] - u["vs"][early[:-1]]).max() <= 1e-12
    e_sim = np.abs(result.e[result.window(5, 10)]).max()
    e_online = np.abs(np.array([np.sin(t) for t in result.t])[:, None] - u["xs"][:, [0, 2]])[result.window(5, 10)].max()
    assert e_sim < 1e-2 and e_online < 1e-2  # both runs track: the same steady state


def test_restart_in_a_fresh_process_is_bit_for_bit(uninterrupted):
    u = uninterrupted
    out = u["tmp"] / "continued.npz"
    here = os.path.dirname(os.path.abspath(__file__))
    proc = subprocess.run([sys.executable, "-c", CONTINUE, here, str(u["tmp"] / "ctrl.npz"),
                           str(u["tmp"] / "plant.npz"), str(out)], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-3000:]
    got = np.load(out)
    xs2, vs2, us2 = u["second"]
    assert np.array_equal(got["xs"], xs2)
    assert np.array_equal(got["vs"], vs2)
    assert np.array_equal(got["us"], us2)
    ctrl = u["ctrl"]
    assert float(got["t"]) == ctrl.t and int(got["steps"]) == ctrl.steps == 2 * u["half"]
    leaves = jax.tree_util.tree_leaves(ctrl.state)
    assert all(np.array_equal(got[f"s{i}"], a) for i, a in enumerate(leaves))


# --- the per-sample API ----------------------------------------------------------------------------

@pytest.fixture(scope="module")
def robot():
    """A 10 kHz robot-deadzone controller after 200 samples along its own closed loop."""
    system, x0 = build(load_scenario("robot-deadzone"))
    ctrl = OnlineController.from_scenario("robot-deadzone")
    hw = Hardware(system, x0, ctrl.dt)
    drive(ctrl, hw, 0, 200)
    return ctrl, hw


def test_an_explicit_desired_state_is_the_reference(robot):
    ctrl, hw = robot
    saved = ctrl.state_dict()
    t = ctrl.t + ctrl.dt
    x = hw.read()
    v_ref = ctrl.step(t, x)
    after_ref = snapshot(ctrl)
    ctrl.load_state_dict(saved)
    yd = ctrl.desired_state(t)
    assert yd.shape == (4,)
    assert np.allclose(yd, [np.sin(t), np.cos(t), np.sin(t), np.cos(t)], rtol=0, atol=1e-15)
    v_yd = ctrl.step(t, x, yd)
    assert np.abs(v_yd - v_ref).max() <= 1e-12
    assert all(np.abs(a - b).max() <= 1e-12 for a, b in zip(snapshot(ctrl)[2], after_ref[2]))
    ctrl.load_state_dict(saved)


def test_reset_starts_over():
    ctrl = OnlineController.from_scenario("robot-deadzone")
    first = ctrl.step(0.0, [0.5, 0.0, 0.5, 0.0])
    ctrl.step(ctrl.dt, [0.5, 0.0, 0.5, 0.0])
    ctrl.reset()
    assert ctrl.t is None and ctrl.steps == 0
    assert np.array_equal(ctrl.step(0.0, [0.5, 0.0, 0.5, 0.0]), first)


def test_warmup_compiles_every_form_once():
    ctrl = OnlineController.from_scenario("robot-deadzone", dt=2e-4)
    assert ctrl.warmup() >= 0
    compiled = dict(ctrl._compiled)
    assert set(compiled) == {"reference", "yd"}
    ctrl.step(0.0, np.zeros(4))
    ctrl.step(2e-4, np.zeros(4), np.zeros(4))
    assert all(ctrl._compiled[k] is compiled[k] for k in compiled)


def test_new_gains_reuse_the_compiled_law_and_keep_the_state(robot):
    ctrl, hw = robot
    saved = ctrl.state_dict()
    before = snapshot(ctrl)
    law = ctrl._law("reference")
    old = ctrl.controller
    ctrl.controller = jax.tree_util.tree_map(lambda a: a, old)  # same structure
    ctrl.controller = type(old)(**{**{f: getattr(old, f) for f in old.__dataclass_fields__}, "k1": old.k1 * 2})
    assert_same(snapshot(ctrl), before)
    ctrl.step(ctrl.t + ctrl.dt, hw.read())
    assert ctrl._law("reference") is law
    other = OnlineController.from_scenario("delay-deadzone").controller
    with pytest.raises(ValueError, match="another structure"):
        ctrl.controller = other
    ctrl.controller = old
    ctrl.load_state_dict(saved)


# --- bad input loses nothing -----------------------------------------------------------------------

BAD_STEPS = [
    ("wrong shape", lambda c, t, x: c.step(t, x[:3]), r"shape \(4,\)"),
    ("matrix", lambda c, t, x: c.step(t, x[None, :]), r"shape \(4,\)"),
    ("not numbers", lambda c, t, x: c.step(t, ["a", "b", "c", "d"]), "measurement `x`"),
    ("NaN", lambda c, t, x: c.step(t, np.where(np.arange(4) == 2, np.nan, x)), r"not finite at index \[2\]"),
    ("inf", lambda c, t, x: c.step(t, np.where(np.arange(4) == 0, np.inf, x)), r"not finite at index \[0\]"),
    ("NaN yd", lambda c, t, x: c.step(t, x, [0.0, np.nan, 0.0, 0.0]), r"desired state `yd` is not finite"),
    ("yd shape", lambda c, t, x: c.step(t, x, [0.0, 1.0]), r"`yd` must have shape \(4,\)"),
    ("backwards", lambda c, t, x: c.step(t - 2 * c.dt, x), "goes backwards"),
    ("backwards unchecked", lambda c, t, x: c.step(t - 2 * c.dt, x, check_time=False), "goes backwards"),
    ("repeated", lambda c, t, x: c.step(t - c.dt, x), "repeats"),
    ("skipped sample", lambda c, t, x: c.step(t + c.dt, x), "is not the next sample"),
    ("other spacing", lambda c, t, x: c.step(t + 1e-3 * c.dt, x), "is not the next sample"),
    ("time NaN", lambda c, t, x: c.step(float("nan"), x), "must be finite"),
    ("time not a number", lambda c, t, x: c.step("soon", x), "must be a number"),
    ("other dt", lambda c, t, x: c.step(t, x, dt=1e-3), r"sample period dt = 0.001 s does not match .* 0.0001"),
]


@pytest.mark.parametrize("what, call, message", BAD_STEPS, ids=[b[0] for b in BAD_STEPS])
def test_bad_input_is_refused_and_changes_nothing(robot, what, call, message):
    ctrl, hw = robot
    before = snapshot(ctrl)
    t = ctrl.t + ctrl.dt
    with pytest.raises(ValueError, match=message):
        call(ctrl, t, hw.read())
    assert_same(snapshot(ctrl), before)


def test_time_checks(robot):
    ctrl, hw = robot
    saved = ctrl.state_dict()
    t = ctrl.t + ctrl.dt
    ctrl.step(t + 1e-9 * ctrl.dt, hw.read(), dt=ctrl.dt)  # within the tolerance, the caller's dt matches
    ctrl.step(ctrl.t + 3 * ctrl.dt, hw.read(), check_time=False)  # a skipped sample, allowed
    assert ctrl.steps == saved["steps"] + 2
    ctrl.load_state_dict(saved)


def test_divergence_keeps_the_state(robot):
    ctrl, _ = robot
    before = snapshot(ctrl)
    with pytest.raises(DivergenceError, match=r"state x\[1\] = 1e\+308 exceeds the bound 1e\+06"):
        ctrl.step(ctrl.t + ctrl.dt, [1e308, 0.0, 1e308, 0.0])
    assert_same(snapshot(ctrl), before)


def test_no_reference_needs_yd():
    base = OnlineController.from_scenario("robot-deadzone")
    ctrl = OnlineController(base.controller, dt=base.dt)
    with pytest.raises(ValueError, match="pass the desired state `yd`"):
        ctrl.step(0.0, np.zeros(4))
    assert ctrl.step(0.0, np.zeros(4), np.zeros(4)).shape == (2,)


# --- state dicts and files -------------------------------------------------------------------------

def test_state_dict_round_trip(robot):
    ctrl, hw = robot
    saved = ctrl.state_dict()
    x, t = hw.read(), ctrl.t + ctrl.dt
    v = ctrl.step(t, x)
    after = snapshot(ctrl)
    other = OnlineController.from_scenario("robot-deadzone")
    other.load_state_dict(saved)
    assert np.array_equal(other.step(t, x), v)
    assert_same(snapshot(other), after)
    ctrl.load_state_dict(saved)


def test_state_dict_refusals(robot):
    ctrl, _ = robot
    saved = ctrl.state_dict()
    before = snapshot(ctrl)
    state = saved["state"]
    bad = [
        ({**saved, "dt": 1e-3}, "sample period dt = 0.001"),
        ({**saved, "state": {**state, "k0": np.zeros(3)}}, r"shape \(3,\)"),
        ({**saved, "state": {**state, "zeta": np.nan}}, "not finite"),
        ({**saved, "state": {"theta": state["theta"], "k0": state["k0"]}}, "structure"),
        ({**saved, "version": FORMAT_VERSION + 1}, "newer"),
        ({k: v for k, v in saved.items() if k != "t"}, "missing"),
        ("not a dict", "is a dict"),
    ]
    for state_dict, message in bad:
        with pytest.raises(ValueError, match=message):
            ctrl.load_state_dict(state_dict)
        assert_same(snapshot(ctrl), before)
    gains = {**saved["parameters"], "controller.k1": saved["parameters"]["controller.k1"] * 2}
    with pytest.raises(ControllerFileError, match=r"other parameters: controller\.k1 differ"):
        ctrl.load_state_dict({**saved, "parameters": gains})
    ctrl.load_state_dict({**saved, "parameters": gains}, check_parameters=False)
    assert_same(snapshot(ctrl), before)


def test_save_is_atomic_and_load_rebuilds_the_controller(robot, tmp_path):
    ctrl, hw = robot
    path = tmp_path / "state" / "ctrl.npz"
    path.parent.mkdir()
    path.write_bytes(b"an older file")
    ctrl.save(path)
    assert sorted(p.name for p in path.parent.iterdir()) == ["ctrl.npz"]  # no temporary left behind
    header = json.loads(str(np.load(path)["header"][()]))
    assert header["version"] == FORMAT_VERSION and header["scenario"] == "robot-deadzone"
    assert header["controller_class"].endswith("NussbaumController") and header["dt"] == ctrl.dt
    loaded = OnlineController.load(path)
    assert_same(snapshot(loaded), snapshot(ctrl))
    x, t = hw.read(), ctrl.t + ctrl.dt
    saved = ctrl.state_dict()
    assert np.array_equal(loaded.step(t, x), ctrl.step(t, x))
    ctrl.load_state_dict(saved)
    plain = tmp_path / "no-suffix"
    ctrl.save(plain)  # any name: np.savez must not append ".npz"
    assert plain.is_file() and not (tmp_path / "no-suffix.npz").exists()


def test_a_scenario_file_is_recorded_by_path(tmp_path):
    scenario = tmp_path / "mine.toml"
    scenario.write_text('base = "robot-deadzone"\nname = "mine"\n[controller]\nk1 = [3.0, 3.0]\n')
    ctrl = OnlineController.from_scenario(scenario)
    ctrl.step(0.0, [0.5, 0.0, 0.5, 0.0])
    ctrl.save(tmp_path / "c.npz")
    loaded = OnlineController.load(tmp_path / "c.npz")
    assert loaded.source == str(scenario.resolve()) and loaded.steps == 1
    assert np.array_equal(np.asarray(loaded.controller.k1), [3.0, 3.0])


def _corrupt_byte(path, offset_from_end):
    data = bytearray(path.read_bytes())
    data[len(data) - offset_from_end] ^= 0xFF
    path.write_bytes(bytes(data))


def test_bad_files_are_refused_and_change_nothing(robot, tmp_path):
    ctrl, _ = robot
    good = tmp_path / "good.npz"
    ctrl.save(good)
    before = snapshot(ctrl)
    data = good.read_bytes()
    cases = {}
    (tmp_path / "truncated.npz").write_bytes(data[: len(data) // 2])
    cases["truncated.npz"] = "not a readable"
    (tmp_path / "empty.npz").write_bytes(b"")
    cases["empty.npz"] = "not a readable"
    (tmp_path / "flipped.npz").write_bytes(data)
    with zipfile.ZipFile(good) as z:  # flip one byte inside the stored theta_1
        info = z.getinfo("state_1.npy")
    _corrupt_byte(tmp_path / "flipped.npz", len(data) - (info.header_offset + 30 + len(info.filename) + 200))
    cases["flipped.npz"] = "corrupted|not a readable"
    np.savez(tmp_path / "foreign.npz", a=np.zeros(3))
    cases["foreign.npz"] = "not a readable|not a fuzzadapt"
    cases["missing.npz"] = "no such file"

    OnlineController.from_scenario("delay-deadzone").save(tmp_path / "delay.npz")
    cases["delay.npz"] = "another controller: its controller class"
    OnlineController.from_scenario("robot-deadzone", dt=1e-3).save(tmp_path / "1khz.npz")
    cases["1khz.npz"] = r"sample period dt = 0.001 s, this controller runs at dt = 0.0001 s"
    OnlineController.from_scenario("robot-deadzone-robust").save(tmp_path / "robust.npz")
    cases["robust.npz"] = "another controller: its controller structure|other parameters"
    ctrl2 = OnlineController.from_scenario("robot-deadzone")
    ctrl2.controller = type(ctrl2.controller)(
        **{**{f: getattr(ctrl2.controller, f) for f in ctrl2.controller.__dataclass_fields__}, "gamma1": 1.0})
    ctrl2.save(tmp_path / "gains.npz")
    cases["gains.npz"] = r"other parameters: controller\.gamma1 differ"
    for name, message in cases.items():
        with pytest.raises(ControllerFileError, match=message):
            ctrl.restore(tmp_path / name)
        assert_same(snapshot(ctrl), before)
    with pytest.raises(ControllerFileError, match="not a readable"):
        OnlineController.load(tmp_path / "truncated.npz")
    ctrl.restore(tmp_path / "gains.npz", check_parameters=False)  # the learned state, new gains kept
    ctrl.restore(good)
    assert_same(snapshot(ctrl), before)


def test_a_file_from_objects_needs_them(tmp_path):
    system, _ = build(load_scenario("robot-deadzone"))
    ctrl = OnlineController.from_system(system, dt=1e-4)
    ctrl.step(0.0, [0.5, 0.0, 0.5, 0.0])
    ctrl.save(tmp_path / "c.npz")
    with pytest.raises(ControllerFileError, match="names no scenario"):
        OnlineController.load(tmp_path / "c.npz")
    again = OnlineController.from_system(system, dt=1e-4)
    again.restore(tmp_path / "c.npz")
    assert again.steps == 1 and again.t == 0.0
    assert OnlineController.load(tmp_path / "c.npz", scenario="robot-deadzone").steps == 1
