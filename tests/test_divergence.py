"""One judge of divergence (fuzzadapt.simulation.divergence): `simulate`, a campaign's in-loop
metrics and `OnlineController` say the same of the same diverging run: the time, the cause and
the message; and the judge's own rules at hand-made records."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import fuzzadapt.campaign as campaign
from fuzzadapt.config import build, load_scenario
from fuzzadapt.errors import DivergenceError
from fuzzadapt.online import OnlineController
from fuzzadapt.simulation import simulate
from fuzzadapt.simulation import divergence
from fuzzadapt.simulation.driver import initial_carry
from fuzzadapt.simulation.step import rk4

# the paper's law with the direction reversed at 1 kHz: v passes its bound at 0.485 s
NAME, DT, T_FINAL = "robot-deadzone-reversed", 1.0e-3, 1.0
SETS = [f"simulation.dt={DT}", f"simulation.record_dt={DT}", f"simulation.t_final={T_FINAL}"]


def online_divergence(system, x0):
    """Drive an OnlineController with the plant integrated outside it (the actuator, then one RK4
    step with the input held, as `simulate`), until it refuses a sample."""
    ctrl = OnlineController.from_system(system, dt=DT)
    carry = initial_carry(system, x0, 0.0, DT, T_FINAL)
    leaves, tree = jax.tree_util.tree_flatten(system)

    @jax.jit
    def hardware(leaves, act, x, v):
        s = jax.tree_util.tree_unflatten(tree, leaves)
        u, act = s.actuator(act, v)
        return rk4(lambda c, y: s.plant.derivative(y, u), x, jnp.asarray(DT))[0], act

    x, act = carry["x"], carry["actuator"]
    for k in range(int(round(T_FINAL / DT)) + 1):
        try:
            v = ctrl.step(k * DT, np.asarray(x))
        except DivergenceError as exc:
            return k * DT, str(exc)
        x, act = hardware(leaves, act, x, jnp.asarray(v))
    return None, "completed"


def test_simulate_campaign_and_online_controller_agree():
    scenario = load_scenario(NAME, SETS)
    system, x0 = build(scenario)
    result = simulate(system, x0, t_final=T_FINAL, dt=DT, record_dt=DT)
    assert not result.success
    assert result.message.startswith("diverged at t = 0.4850 s: control v[1] = ")

    table = campaign.run({"base": NAME, "horizon": T_FINAL, "dt": DT, "grid": {"simulation.record_dt": [DT]}},
                         workers=1, progress=False)
    row = table.iloc[0]
    assert not row["success"]
    assert row["message"] == result.message
    assert row["t_diverged"] == pytest.approx(0.485, abs=1e-12)

    t_online, message = online_divergence(system, x0)
    assert t_online == pytest.approx(0.485, abs=1e-12)
    assert message == result.message


BOUNDS = divergence.Bounds(state=10.0, control=100.0, signals=(("zeta", 25.0),))


def record(x=(0.0, 0.0), v=(0.0, 0.0), zeta=0.0):
    return {"x": jnp.asarray(x), "v": jnp.asarray(v), "zeta": jnp.asarray(zeta)}


@pytest.mark.parametrize("rec, cause, text", [
    (record(), divergence.Cause.NONE, "completed"),
    (record(x=(0.0, 11.0)), divergence.Cause.STATE, "state x[2] = 11 exceeds the bound 10"),
    (record(x=(np.nan, 11.0)), divergence.Cause.STATE, "state x[1] is not finite"),
    (record(v=(0.0, -1e3), zeta=30.0), divergence.Cause.CONTROL, "control v[2] = -1000 exceeds the bound 100"),
    (record(zeta=30.0), divergence.Cause.SIGNAL, "zeta = 30 exceeds the bound 25"),
])
def test_record_verdicts_name_the_first_failure(rec, cause, text):
    verdict = divergence.judge_record(rec, BOUNDS)
    assert int(verdict.cause) == cause
    assert bool(divergence.record_ok(rec, BOUNDS)) == (cause == divergence.Cause.NONE)
    assert divergence.message(verdict, BOUNDS, 1.25).endswith(text)


def test_state_verdicts():
    finite = {"theta": (jnp.ones(3),), "zeta": jnp.asarray(0.0)}
    broken = {"theta": (jnp.array([1.0, jnp.inf, 0.0]),), "zeta": jnp.asarray(0.0)}
    x_bad = jnp.array([0.0, 1e3])
    assert bool(divergence.judge_state(jnp.zeros(2), finite, BOUNDS).ok)
    assert int(divergence.judge_state(None, broken, BOUNDS).cause) == divergence.Cause.CONTROLLER
    # the plant state is judged before the controller state
    assert int(divergence.judge_state(x_bad, broken, BOUNDS).cause) == divergence.Cause.STATE
    assert not bool(divergence.state_ok(None, broken, BOUNDS))
    assert divergence.message(divergence.judge_state(None, broken, BOUNDS), BOUNDS, 2.0) == \
        "diverged at t = 2.0000 s: the controller state is not finite"
