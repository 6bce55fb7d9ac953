"""Scenario files: the shipped ones load and build; bad files give ConfigErrors naming the key."""

import importlib.resources
import re

import numpy as np
import pytest

import fuzzadapt  # noqa: F401  (float64)
from fuzzadapt.config import build, load_scenario, scenario_names
from fuzzadapt.errors import ConfigError

SHIPPED = scenario_names()


def _write(tmp_path, text, name="scenario.toml"):
    path = tmp_path / name
    path.write_text(text)
    return path


def test_paper_scenarios_are_shipped():
    assert {"robot-deadzone", "robot-backlash"} <= set(SHIPPED)
    assert SHIPPED == sorted(SHIPPED)


@pytest.mark.parametrize("name", SHIPPED)
def test_shipped_scenario_loads_and_builds(name):
    scenario = load_scenario(name)
    assert scenario.name == name
    system, x0 = build(scenario)
    assert len(x0) == system.plant.n_states
    assert system.plant.p == len(getattr(scenario.controller, "fuzzy", system.controller.relative_degrees))  # baselines: none


def test_robot_deadzone_values():
    s = load_scenario("robot-deadzone")
    assert s.paper and s.figure == 1
    assert (s.plant.m1, s.plant.me, s.plant.I1, s.plant.Ie, s.plant.delta_e_deg) == (1.0, 2.0, 0.12, 0.25, 30.0)
    assert s.plant.x0 == [0.5, 0.0, 0.5, 0.0]
    assert s.actuator.kind == "dead-zone" and s.actuator.b_r == [3.0, 3.0] and s.actuator.b_l == [-2.25, -2.25]
    assert s.controller.gamma1 == [400.0, 400.0] and s.controller.sigma == [0.05, 0.05]
    assert s.controller.lam == [2.0, 2.0] and s.controller.nussbaum == "N3"


def test_robot_backlash_inherits_all_but_actuator():
    dz, bl = load_scenario("robot-deadzone"), load_scenario("robot-backlash")
    assert bl.actuator.kind == "backlash"
    assert (bl.actuator.a, bl.actuator.c, bl.actuator.h) == ([0.5, 0.5], [3.1635, 3.1635], [0.345, 0.345])
    assert bl.plant == dz.plant and bl.controller == dz.controller and bl.reference == dz.reference
    assert bl.simulation == dz.simulation


def test_unknown_key_names_dotted_path(tmp_path):
    path = _write(tmp_path, 'base = "robot-deadzone"\n[plant]\nm9 = 1.0\n')
    with pytest.raises(ConfigError) as info:
        load_scenario(path)
    msg = str(info.value)
    assert "plant.m9" in msg and "unknown key" in msg
    assert str(path) in msg


@pytest.mark.parametrize("body, pattern", [
    ('base = "robot-deadzone"\ncolour = "red"\n', r"colour.*unknown key"),
    ('base = "robot-deadzone"\n[controller.modifications]\nleak = 0.1\n', r"controller\.modifications\.leak.*unknown key"),
    ('base = "robot-deadzone"\n[plant]\nm1 = "heavy"\n', r"plant\.m1"),
    ('base = "robot-deadzone"\n[controller]\nk1 = "two"\n', r"controller\.k1"),
    ('base = "robot-deadzone"\n[plant]\nm1 = 0\n', r"plant\.m1"),
    ('base = "robot-deadzone"\n[simulation]\ndt = -1.0\n', r"simulation\.dt"),
], ids=["top-level-key", "nested-key", "type-plant", "type-controller", "range-plant", "range-simulation"])
def test_bad_value_names_its_key(tmp_path, body, pattern):
    path = _write(tmp_path, body)
    with pytest.raises(ConfigError, match=pattern):
        load_scenario(path)


def _load_and_build(path):
    return build(load_scenario(path))


@pytest.mark.parametrize(
    "table, line, key",
    [
        ("actuator", "b_r = -1.0", "b_r"),
        ("actuator", "m_l = [2.0, 0.0]", "m_l"),
        ("controller", "k1 = [-3.5, 4.0]", "k1"),
    ],
)
def test_out_of_range_value_names_key(tmp_path, table, line, key):
    path = _write(tmp_path, f'base = "robot-deadzone"\n[{table}]\n{line}\n')
    with pytest.raises(ConfigError) as info:
        _load_and_build(path)
    msg = str(info.value)
    assert re.search(rf"\b{table}\b", msg), msg
    assert f"`{key}`" in msg or f"{table}.{key}" in msg, msg


def test_base_override_changes_only_k1(tmp_path):
    path = _write(tmp_path, 'base = "robot-deadzone"\n[controller]\nk1 = [3.5, 4.0]\n')
    s, base = load_scenario(path), load_scenario("robot-deadzone")
    assert s.controller.k1 == [3.5, 4.0]
    assert s.controller.model_copy(update={"k1": base.controller.k1}) == base.controller
    for section in ("plant", "actuator", "reference", "simulation", "delay", "name", "title"):
        assert getattr(s, section) == getattr(base, section), section
    system, x0 = build(s)
    np.testing.assert_array_equal(np.asarray(system.controller.k1), [3.5, 4.0])
    np.testing.assert_array_equal(np.asarray(system.controller.lam), [2.0, 2.0])
    assert x0 == base.plant.x0


def test_base_override_by_relative_path(tmp_path):
    _write(tmp_path, 'base = "robot-deadzone"\nname = "mine"\n[controller]\nk1 = [3.0, 3.0]\n', "parent.toml")
    child = _write(tmp_path, 'base = "parent.toml"\nname = "child"\n[controller]\nsigma = [0.1, 0.1]\n', "child.toml")
    s = load_scenario(child)
    assert s.name == "child" and s.controller.k1 == [3.0, 3.0] and s.controller.sigma == [0.1, 0.1]
    assert s.controller.gamma1 == [400.0, 400.0]


def test_base_loop_is_an_error(tmp_path):
    _write(tmp_path, 'base = "b.toml"\n', "a.toml")
    _write(tmp_path, 'base = "a.toml"\n', "b.toml")
    with pytest.raises(ConfigError, match="loops"):
        load_scenario(tmp_path / "a.toml")


def test_table_of_another_kind_replaces_the_base_table(tmp_path):
    path = _write(tmp_path, 'base = "robot-deadzone"\n[actuator]\nkind = "backlash"\na = 1.0\nc = 3.0\nh = 0.5\n')
    s = load_scenario(path)
    assert s.actuator.kind == "backlash" and s.actuator.a == 1.0
    assert not hasattr(s.actuator, "b_r")


@pytest.mark.parametrize("source", ["robot-nothing", "missing.toml", "dir/missing.toml"])
def test_unknown_scenario_lists_shipped_names(source):
    with pytest.raises(ConfigError) as info:
        load_scenario(source)
    msg = str(info.value)
    assert source in msg
    for name in SHIPPED:
        assert name in msg


def test_invalid_toml_names_file(tmp_path):
    path = _write(tmp_path, 'base = "robot-deadzone"\n[plant\nm1 = 0\n', "broken.toml")
    with pytest.raises(ConfigError) as info:
        load_scenario(path)
    assert "broken.toml" in str(info.value)
    assert "TOML" in str(info.value)


# --- every paper value carries its citation ------------------------------------------------------

CITED_TABLES = ("plant", "actuator", "controller")
CITATION = re.compile(r"Section|eqs?\.|paper-notes|chosen|paper|Remark|Example|as \w+", re.IGNORECASE)


def _shipped_text(name):
    return (importlib.resources.files("fuzzadapt") / "scenarios" / f"{name}.toml").read_text()


def _uncited_lines(text):
    table, bad = None, []
    for number, raw in enumerate(text.splitlines(), 1):
        line = raw.strip()
        header = re.match(r"^\[\[?\s*([^\]]+?)\s*\]\]?", line)
        if header:
            table = header.group(1)
            continue
        if table not in CITED_TABLES or not line or line.startswith("#") or "=" not in line:
            continue
        code, _, comment = line.partition("#")
        if not comment.strip() or not CITATION.search(comment):
            bad.append((number, raw))
    return bad


PAPER = [n for n in SHIPPED if load_scenario(n).paper]


def test_the_four_paper_scenarios_are_marked():
    assert PAPER == ["delay-backlash", "delay-deadzone", "robot-backlash", "robot-deadzone"]


@pytest.mark.parametrize("name", PAPER)
def test_paper_scenario_values_are_cited(name):
    bad = _uncited_lines(_shipped_text(name))
    assert not bad, f"{name}.toml: assignments without a citation or `chosen`: {bad}"


def test_citation_check_can_fail():
    text = '[plant]\nm1 = 1.0   # Section 4.1\nme = 2.0\n[reference]\nomega = 1.0\n'
    assert _uncited_lines(text) == [(3, "me = 2.0")]


def test_a_scenario_without_a_controller_is_told_to_name_a_preset():
    # issue 34: a plant file's first run names the way forward, not only the missing key
    from fuzzadapt.config import parse_scenario, scenario_data

    data = {k: v for k, v in scenario_data("robot-deadzone")[0].items() if k != "controller"}
    with pytest.raises(ConfigError, match=r'plant: controller: missing table: give a \[controller\], or name a preset '
                                          r'scaled to the plant \(\[controller\] preset = "recommended-1khz"'):
        parse_scenario(data, "plant")
