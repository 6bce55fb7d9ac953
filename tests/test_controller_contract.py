"""The controller contract (protocols.Controller, controllers/update.py) as a property of every
shipped controller kind: a step returns the control and an Update that names every entry of the
state with its structure, and the one advance of SampledLaw applies it."""

import tomllib

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import fuzzadapt  # noqa: F401  (float64)
from fuzzadapt.config import build, load_scenario, parse_scenario, scenario_data
from fuzzadapt.controllers import DirectionSearch, OpenLoop, Update
from fuzzadapt.controllers.update import SampledLaw, SteppedRate
from fuzzadapt.fuzzy import RuleVector
from fuzzadapt.protocols import Controller

SMALL = """
[[controller.fuzzy]]
inputs = ["x1", "x3", "v2"]
intervals = [[-2.0, 2.0], [-2.0, 2.0], [-25.0, 25.0]]
sets = 3
[[controller.fuzzy]]
inputs = ["x1", "x3"]
intervals = [[-2.0, 2.0], [-2.0, 2.0]]
sets = 3
"""
SMALL_RHO = """
[[controller.rho_fuzzy]]
inputs = ["x1", "x3"]
intervals = [[-2.0, 2.0], [-2.0, 2.0]]
sets = 2
[[controller.rho_fuzzy]]
inputs = ["x2", "x4"]
intervals = [[-2.0, 2.0], [-2.0, 2.0]]
sets = 2
"""
HYSTERESIS = '\n[controller.modifications]\ndirection_search = "hysteresis"\nswitch_reset = true\n'

# name -> (base scenario, what the file adds); the fuzzy systems made small so eager calls are cheap
KINDS = {
    "nussbaum": ("robot-deadzone-robust-1khz", SMALL),
    "nussbaum-hysteresis": ("robot-deadzone-recommended-1khz", SMALL),
    "delay": ("delay-deadzone-robust-1khz", SMALL + SMALL_RHO),
    "delay-hysteresis": ("delay-deadzone", SMALL + SMALL_RHO + HYSTERESIS),
    "known-direction": None,
    "pid": ("robot-deadzone-pid-1khz", ""),
    "computed-torque": ("robot-deadzone-computed-torque-1khz", ""),
    "sliding-mode": ("robot-deadzone-sliding-mode-1khz", ""),
    "open-loop": None,
}
X = jnp.array([0.7, -0.2, 0.4, 0.3])
XD = jnp.array([0.0, 1.0, 0.1, 1.0])


@pytest.fixture(scope="module")
def controllers(tmp_path_factory):
    folder = tmp_path_factory.mktemp("kinds")
    out = {}
    for name, made in KINDS.items():
        if name == "known-direction":  # none shipped: robot-deadzone with D = I given
            data, label = scenario_data("robot-deadzone")
            table = {k: v for k, v in data["controller"].items() if k not in ("nussbaum", "zeta0")}
            data["controller"] = table | {"kind": "known-direction", "direction": [1.0, 1.0],
                                          "fuzzy": tomllib.loads(SMALL)["controller"]["fuzzy"]}
            out[name] = build(parse_scenario(data, label))[0].controller
        elif name == "open-loop":
            out[name] = OpenLoop(value=[0.5, -1.0], relative_degrees=(2, 2))
        else:
            out[name] = build(load_scenario(str(_file(folder, name, *made))))[0].controller
    return out


def _file(folder, name, base, text):
    path = folder / f"{name}.toml"
    path.write_text(f'base = "{base}"\nname = "{name}"\n' + text)
    return path


def _dense(rates):
    """The rates with each :class:`SteppedRate` (a whole vector's law over its firing rules) as the
    vector it stands for, held as its entry is (a RuleVector of one chunk)."""
    return jax.tree_util.tree_map(lambda r: RuleVector((r.vector(),)) if isinstance(r, SteppedRate) else r, rates,
                                  is_leaf=lambda r: isinstance(r, SteppedRate))


def _same_structure(a, b):
    return jax.tree_util.tree_structure(a) == jax.tree_util.tree_structure(b) and all(
        np.shape(x) == np.shape(y) for x, y in zip(jax.tree_util.tree_leaves(a), jax.tree_util.tree_leaves(b)))


@pytest.mark.parametrize("name", list(KINDS))
def test_the_update_names_the_state_with_its_structure_and_one_advance_applies_it(controllers, name):
    ctrl = controllers[name]
    assert isinstance(ctrl, Controller)
    assert type(ctrl).advance is SampledLaw.advance  # no controller steps its state its own way
    state = ctrl.held(ctrl.initial_state())
    v, update = ctrl(X, XD, state)
    assert isinstance(update, Update) and np.shape(v) == (2,)
    assert set(update.rates) | set(update.exact) == set(state)
    assert set(update.lags) <= set(update.rates) and set(update.restarts) <= set(state)
    for part in (_dense(update.rates), update.exact):
        for key, value in part.items():
            assert _same_structure(value, state[key]), (name, key)
    new = ctrl.advance(state, update, 1e-3)
    assert _same_structure(new, state)
    plain = [k for k in update.rates if k not in update.exact and k not in update.lags and k not in update.restarts]
    for key in plain:  # a rate alone is forward Euler (before the projections, none of which acts here)
        euler = jax.tree_util.tree_map(lambda a, d: a + 1e-3 * d, state[key], _dense(ctrl.held(update.rates))[key])
        for got, want in zip(jax.tree_util.tree_leaves(new[key]), jax.tree_util.tree_leaves(euler)):
            np.testing.assert_array_equal(np.asarray(got), np.asarray(want), err_msg=f"{name}: {key}")
    for key in set(update.exact) - set(update.rates) - set(update.restarts):  # an exact value alone is the new one
        for got, want in zip(jax.tree_util.tree_leaves(new[key]), jax.tree_util.tree_leaves(update.exact[key])):
            np.testing.assert_array_equal(np.asarray(got), np.asarray(want), err_msg=f"{name}: {key}")


@pytest.mark.parametrize("name", list(KINDS))
def test_the_direction_search_is_declared(controllers, name):
    ctrl = controllers[name]
    search = ctrl.direction_search()
    assert (search is not None) == ctrl.has_nussbaum == name.startswith(("nussbaum", "delay"))
    if search is not None:
        assert isinstance(search, DirectionSearch)
        assert set(search.initial_state()) <= set(ctrl.initial_state()) and "zeta" in ctrl.initial_state()
        assert ctrl.health_bounds() == search.health_bounds()
        signs = search.signs(ctrl.initial_state())
        assert (signs.both is None) == (signs.function is not None) == (name in ("nussbaum", "delay"))


def test_the_pid_filter_takes_the_lag_step_and_computed_torque_its_clock(controllers):
    pid = controllers["pid"]
    state = pid.initial_state()
    _, update = pid(X, XD, state)
    tf = np.asarray(update.lags["filter"])
    new = pid.advance(state, update, 0.5)  # dt = 0.5 >> 2 tf: Euler would overshoot, the lag does not
    z, q_minus_z = np.asarray(state["filter"]), tf * np.asarray(update.rates["filter"])
    np.testing.assert_allclose(np.asarray(new["filter"]), z + (1.0 - np.exp(-0.5 / tf)) * q_minus_z, rtol=1e-14)
    ct = controllers["computed-torque"]
    state = ct.initial_state()
    for dt in (1e-3, 2e-3):
        _, update = ct(X, XD, state)
        state = ct.advance(state, update, dt)
        assert float(state["h"]) == dt  # the time since the stored sample, whatever h was
    np.testing.assert_array_equal(np.asarray(state["yd_last"]), np.asarray(XD)[[1, 3]])


def test_an_update_that_misses_an_entry_is_refused(controllers):
    ctrl = controllers["nussbaum"]
    state = ctrl.initial_state()
    _, update = ctrl(X, XD, state)
    partial = Update(rates={k: v for k, v in update.rates.items() if k != "zeta"})
    with pytest.raises(TypeError, match="zeta"):
        ctrl.advance(state, partial, 1e-3)
    with pytest.raises(ValueError, match="rates"):
        update.join(Update(rates={"zeta": jnp.zeros(())}))
