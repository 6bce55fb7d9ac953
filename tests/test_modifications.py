"""The optional robust modifications: off by default, each doing what its docstring says."""

import jax.numpy as jnp
import numpy as np
import pytest

import fuzzadapt  # noqa: F401
from fuzzadapt.config import build, load_scenario
from fuzzadapt.controllers import Modifications, NussbaumSearch
from fuzzadapt.errors import ConfigError


def test_defaults_leave_the_paper_laws_unchanged():
    m = Modifications.none(2)
    search = m.direction_search("N3")
    assert isinstance(search, NussbaumSearch)  # the paper's N(zeta), zeta' of (39)
    S = jnp.array([0.3, -0.2])
    assert np.all(np.asarray(m.active(S)) == 1.0)
    b = jnp.array([1.5, -2.0])
    assert float(search.rate(m.active(S), b, S, 0.7)) == pytest.approx(float(jnp.sum(b * S)))
    theta = jnp.arange(5.0)
    assert m.project(theta) is theta and search.limit(3.0) == 3.0


def test_deadzones_freeze_the_laws_and_the_search():
    m = Modifications.build(2, deadzone=0.1, zeta_deadzone=0.5, zeta_gain=0.1)
    search = m.direction_search("N3")
    S = jnp.array([0.05, 0.3])
    active = m.active(S)
    assert np.asarray(active).tolist() == [0.0, 1.0]
    b = jnp.array([2.0, 3.0])
    assert float(search.rate(active, b, S, 0.0)) == 0.0  # channel 2 is below the zeta dead-zone
    S = jnp.array([0.05, 0.8])
    assert float(search.rate(m.active(S), b, S, 0.0)) == pytest.approx(0.1 * 3.0 * 0.8)


def test_leakage_and_projections():
    m = Modifications.build(1, leak_zeta=0.5, theta_bound=2.0, zeta_limit=1.5)
    search = m.direction_search("N3")
    assert float(search.rate(jnp.ones(1), jnp.zeros(1), jnp.zeros(1), 2.0)) == pytest.approx(-1.0)
    assert float(jnp.linalg.norm(m.project(jnp.array([3.0, 4.0])))) == pytest.approx(2.0)
    assert np.allclose(m.project(jnp.array([0.3, 0.4])), [0.3, 0.4])
    assert float(search.limit(2.0)) == 1.5 and float(search.limit(-7.0)) == -1.5
    assert float(search.project({"zeta": jnp.asarray(-7.0), "k0": 9.0})["zeta"]) == -1.5


@pytest.mark.parametrize("kwargs, name", [
    (dict(deadzone=-1.0), "deadzone"), (dict(leak_k0=-0.1), "leak_k0"), (dict(zeta_gain=0.0), "zeta_gain"),
    (dict(zeta_limit=0.0), "zeta_limit"), (dict(theta_bound=-1.0), "theta_bound"),
    (dict(zeta_deadzone=-0.1), "zeta_deadzone"),
])
def test_bad_values_name_the_parameter(kwargs, name):
    with pytest.raises(ConfigError, match=name):
        Modifications.build(2, **kwargs)


def test_recommended_scenarios_set_the_modifications():
    loop, _ = build(load_scenario("robot-deadzone-robust"))
    mods = loop.controller.modifications
    assert mods.zeta_limit == 1.5 and float(mods.zeta_gain) == 0.01 and float(mods.zeta_deadzone) == 0.2
    assert loop.controller.robust.kind == "tanh"
    paper, _ = build(load_scenario("robot-deadzone"))
    assert paper.controller.modifications.zeta_limit is None  # off: no projection in the law
    assert float(paper.controller.modifications.zeta_gain) == 1.0
    fast, _ = build(load_scenario("robot-deadzone-robust-1khz-reversed"))
    assert fast.plant.direction_sign == -1.0 and np.allclose(fast.controller.modifications.deadzone, 0.05)
