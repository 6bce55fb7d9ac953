"""Presets (``[controller] preset``), ranged params and ``fuzzadapt design`` (issue 21).

Fast: the presets' properties on the shipped plants (no simulation), the params syntax, the design
command end to end on a small plant with ``--quick`` (in this process, one worker), and its bad
inputs. The full-size designs of docs/design.md are the command's (`examples/design/Makefile`).
"""

import math
import tomllib
from pathlib import Path

import numpy as np
import pytest

from fuzzadapt.config import build, load_scenario, parse_scenario, scenario_data
from fuzzadapt.config.presets import PRESETS, plant_scales, resolve
from fuzzadapt.errors import ConfigError

EXAMPLES = Path(__file__).resolve().parents[1] / "examples" / "design"


def _write(path, text):
    path.write_text(text)
    return path


def _preset_file(tmp_path, base, preset, extra=""):
    return _write(tmp_path / "p.toml", f'base = "{base}"\nname = "p"\n[simulation]\ndt = 1.0e-3\n'
                                        f'[controller]\npreset = "{preset}"\n{extra}')


def _close(a, b, rtol=1e-3):
    if isinstance(a, list):
        return len(a) == len(b) and all(_close(x, y, rtol) for x, y in zip(a, b))
    if isinstance(a, dict):
        return set(a) == set(b) and all(_close(a[k], b[k], rtol) for k in a)
    if isinstance(a, float) or isinstance(b, float):
        return math.isclose(float(a), float(b), rel_tol=rtol, abs_tol=1e-12)
    return a == b


# --- presets -------------------------------------------------------------------------------------

def test_robust_1khz_preset_on_the_robot_is_the_shipped_configuration(tmp_path):
    """The preset's constants are the robot's values over the robot's scales: resolved on
    robot-deadzone it gives back robot-deadzone-robust-1khz (every gain, width, modification and
    fuzzy interval, within 0.1 %)."""
    preset = load_scenario(str(_preset_file(tmp_path, "robot-deadzone", "robust-1khz"))).controller
    shipped = load_scenario("robot-deadzone-robust-1khz").controller
    a, b = preset.model_dump(), shipped.model_dump()
    assert _close(a, b), {k: (a[k], b[k]) for k in a if not _close(a[k], b[k])}


def test_recommended_1khz_preset_on_the_robot_is_the_shipped_recommendation_but_one_dead_zone(tmp_path):
    """issue 34: the preset of the 1 kHz recommendation (a direction search switched per channel, the
    robust gain bounded) gives back robot-deadzone-recommended-1khz on the robot, every value within
    0.1 %, except the adaptation dead-zones: the presets' floor of 0.45 of one sample's step of S
    (0.0466 and 0.0310) is above the shipped 0.03."""
    preset = load_scenario(str(_preset_file(tmp_path, "robot-deadzone", "recommended-1khz"))).controller
    shipped = load_scenario("robot-deadzone-recommended-1khz").controller
    a, b = preset.model_dump(), shipped.model_dump()
    da, db = a["modifications"].pop("deadzone"), b["modifications"].pop("deadzone")
    assert _close(a, b), {k: (a[k], b[k]) for k in a if not _close(a[k], b[k])}
    assert db == [0.03, 0.03] and _close(da, [0.04657, 0.03105])
    assert a["modifications"]["direction_search"] == "hysteresis-channels" and a["modifications"]["k0_bound"] == 8.0


def test_smooth_1khz_preset_on_the_robot_is_the_shipped_gentle_law_but_the_dead_zones(tmp_path):
    """issue 34: the preset of the law gentle on the actuator gives back robot-deadzone-smooth-1khz on
    the robot with its amplifier (u_max 30 N m): lambda 12, the command filter of 10 sample periods,
    limit-aware at v = (30 + 6) / 2 = 18, every value within 0.1 %, except the adaptation dead-zones
    (the presets' floor, as the recommendation's) and the k0 layer, twice them (0.0931 and 0.0621
    against the shipped 0.06). Without u_max there is no limit."""
    path = _preset_file(tmp_path, "robot-deadzone", "smooth-1khz", "[conditions]\nu_max = [30.0, 30.0]\n")
    preset = load_scenario(str(path)).controller
    shipped = load_scenario("robot-deadzone-smooth-1khz").controller
    a, b = preset.model_dump(), shipped.model_dump()
    da, db = a["modifications"].pop("deadzone"), b["modifications"].pop("deadzone")
    la, lb = a["modifications"].pop("k0_layer"), b["modifications"].pop("k0_layer")
    assert _close(a, b), {k: (a[k], b[k]) for k in a if not _close(a[k], b[k])}
    assert _close(da, [0.04657, 0.03105]) and _close(la, [0.09314, 0.0621]) and lb == [0.06, 0.06]
    assert a["modifications"]["limit"] == [18.0, 18.0] and a["modifications"]["command_tau"] == [0.01, 0.01]
    bare = load_scenario(str(_preset_file(tmp_path, "robot-deadzone", "smooth-1khz"))).controller.model_dump()
    assert not bare["modifications"]["limit_aware"] and bare["modifications"]["command_tau"] == [0.01, 0.01]


RIG = ('[measurement]\nmeasure = "outputs"\nresolution = [0.0015339807878856412, 0.0015339807878856412]\n'
       '[conditions]\nnoise_std = [{noise}, {noise}]\nu_max = [50.0, 22.0]\n')


def test_rig_1khz_preset_gives_the_estimator_and_lambda_from_the_noise(tmp_path):
    """issue 34: the rig preset on the robot's 4096-count encoders (noise 1e-4 rad: sigma_y = 4.5e-4)
    is the recommendation on positions only: a filtered derivative of T = 0.32 / lambda = 0.02 s,
    the k0 layer, limit-aware at (u_max + 6) / 2 = [28, 14] (robot-deadzone-encoders-1khz's limit),
    no command filter. Ten times the noise puts more on S than the dead-zone holds at lambda 16:
    lambda comes down (to dz / (sigma_y (1 + 1 / 0.32))), T goes up with it; an estimator the file
    chooses is kept whole."""
    from fuzzadapt.config.presets import RIG_LAG

    quiet = load_scenario(str(_preset_file(tmp_path, "robot-deadzone", "rig-1khz", RIG.format(noise=1e-4))))
    c = quiet.controller.model_dump()
    assert list(quiet.controller.lam) == [16.0, 16.0] and quiet.measurement.measure == "outputs"
    assert quiet.estimator.kind == "filtered-derivative" and list(quiet.estimator.T) == [0.02, 0.02]
    mods = c["modifications"]
    assert mods["limit_aware"] and mods["limit"] == [28.0, 14.0] and mods["command_tau"] is None
    assert mods["direction_search"] == "hysteresis-channels" and _close(mods["k0_layer"], [0.09314, 0.0621])
    noisy = load_scenario(str(_preset_file(tmp_path, "robot-deadzone", "rig-1khz", RIG.format(noise=1e-3))))
    lam, T = noisy.controller.lam, list(noisy.estimator.T)
    sigma = math.sqrt(1e-6 + 0.0015339807878856412 ** 2 / 12)
    dz = noisy.controller.modifications.deadzone
    assert lam[0] < 16.0 and _close(lam[0], dz[0] / (sigma * (1 + 1 / RIG_LAG)), rtol=2e-3)
    assert _close(T, [RIG_LAG / x for x in lam], rtol=1e-3)
    own = load_scenario(str(_preset_file(tmp_path, "robot-deadzone", "rig-1khz", RIG.format(noise=1e-4)
                                         + '[estimator]\nkind = "high-gain"\neps = 0.005\n')))
    assert own.estimator.kind == "high-gain"
    from fuzzadapt.config.origins import show_text

    path = _preset_file(tmp_path, "robot-deadzone", "rig-1khz", RIG.format(noise=1e-4))
    lines = {line.split(" = ")[0]: line for line in show_text(str(path)).splitlines()}
    assert "# preset `rig-1khz` (" in lines["estimator.T"] and lines["estimator.T"].endswith("p.toml:6)")
    assert "p.toml:" in lines["measurement.measure"]  # the file's own


def test_design_starts_from_the_preset_for_what_the_file_says_of_the_rig():
    from fuzzadapt.design.inputs import preset_for

    assert preset_for(1e-4, {}) == "robust"
    assert preset_for(1e-3, {}) == "recommended-1khz"
    assert preset_for(1e-3, {"conditions": {"u_max": [1.0]}}) == "smooth-1khz"
    assert preset_for(1e-3, {"conditions": {"u_max": [1.0]}, "measurement": {"measure": "outputs"}}) == "rig-1khz"
    assert preset_for(1e-3, {"measurement": {"measure": "state", "resolution": [0.1]}}) == "recommended-1khz"


def test_a_three_output_structure_past_4096_rules_is_reduced_and_the_others_kept():
    """issue 34: the paper's structure grows as 3^(n + p - 1): on the quadrotor's attitude (n = 6,
    p = 3) 6561 + 2187 + 729 rules. A preset keeps it up to 4096 rules in all (the robot's 243 + 81,
    the arm-belt's 2187 + 729 + 243) and past that gives each system of more than 729 rules 3 sets
    on its own channel's states and 2 on every other input: 576 + 288 + 729."""
    def rules(path):
        data, label = scenario_data(str(EXAMPLES / path))
        tables = resolve("robust-1khz", plant_scales(data, label, dt=1e-3))["fuzzy"]
        return [math.prod(t["sets"]) if isinstance(t["sets"], list) else 3 ** len(t["inputs"]) for t in tables], tables

    assert rules("robot.toml")[0] == [243, 81]
    assert rules("arm-belt.toml")[0] == [2187, 729, 243]
    counts, tables = rules("quadrotor.toml")
    assert counts == [576, 288, 729]
    assert tables[0]["sets"] == [3, 3, 2, 2, 2, 2, 2, 2] and tables[1]["sets"] == [2, 2, 3, 3, 2, 2, 2]
    assert tables[2]["sets"] == 3 and tables[0]["inputs"][-2:] == ["v2", "v3"]


def test_robust_preset_at_10khz_is_robot_deadzone_robust(tmp_path):
    path = _write(tmp_path / "p.toml", 'base = "robot-deadzone"\nname = "p"\n[controller]\npreset = "robust"\n')
    a = load_scenario(str(path)).controller.model_dump()
    b = load_scenario("robot-deadzone-robust").controller.model_dump()
    assert _close(a, b), {k: (a[k], b[k]) for k in a if not _close(a[k], b[k])}


def test_a_scaled_reference_scales_the_domains_and_widths(tmp_path):
    """Twice the reference's amplitude: twice the state domains, twice the robust width and the
    dead-zones (in units of S); lambda (the bandwidth) is unchanged."""
    data, _ = scenario_data("pendulums-deadzone")
    data = data | {"simulation": {"dt": 1e-3}}
    scaled = data | {"reference": dict(data["reference"]) | {"amplitude": [2.0, 2.0]}}
    one, two = (resolve("robust-1khz", plant_scales(d, "t")) for d in (data, scaled))
    for f1, f2 in zip(one["fuzzy"], two["fuzzy"]):
        for name, i1, i2 in zip(f1["inputs"], f1["intervals"], f2["intervals"]):
            if name.startswith("x"):
                assert _close([2 * x for x in i1], i2), (name, i1, i2)
    assert _close(2 * one["robust_width"], two["robust_width"])
    assert _close([2 * x for x in one["modifications"]["deadzone"]], two["modifications"]["deadzone"])
    assert _close(one["lambda"], two["lambda"])


def test_a_larger_input_gain_gives_smaller_gains(tmp_path):
    """G three times larger (inertias / 3): kappa three times larger, k1, gamma1, gamma0 a third."""
    data, _ = scenario_data("pendulums-deadzone")
    data = data | {"simulation": {"dt": 1e-3}}
    params = dict(data["plant"]["params"])
    light = data | {"plant": dict(data["plant"]) | {"params": params | {"J1": params["J1"] / 3,
                                                                      "J2": params["J2"] / 3}}}
    s1, s3 = plant_scales(data, "t"), plant_scales(light, "t")
    assert _close(3 * s1.kappa, s3.kappa)
    one, three = resolve("robust-1khz", s1), resolve("robust-1khz", s3)
    for key in ("k1", "gamma1", "gamma0"):
        assert _close([x / 3 for x in one[key]], three[key], rtol=2e-3), key


def test_noise_raises_the_widths_to_three_standard_deviations():
    data, _ = scenario_data("pendulums-deadzone")
    data = data | {"simulation": {"dt": 1e-3}, "conditions": {"noise_std": [0.0, 0.5, 0.0, 0.5]}}
    out = resolve("robust-1khz", plant_scales(data, "t"))
    assert out["robust_width"] == pytest.approx(1.5, rel=1e-3)
    assert out["modifications"]["deadzone"] == pytest.approx([1.5, 1.5], rel=1e-3)


def test_explicit_values_override_a_preset_and_a_deeper_base_does_not(tmp_path):
    path = _preset_file(tmp_path, "robot-deadzone", "robust-1khz", "lambda = [3.0, 3.0]\n")
    c = load_scenario(str(path)).controller
    assert list(c.lam) == [3.0, 3.0]  # the file's own value
    assert list(c.k1) == [8.0, 8.0] and c.robust == "tanh"  # the preset's, not robot-deadzone's k1 = 2, Sign
    above = _write(tmp_path / "above.toml", 'base = "p.toml"\nname = "q"\n[controller]\nk1 = [4.0, 4.0]\n')
    c = load_scenario(str(above)).controller
    assert list(c.k1) == [4.0, 4.0] and list(c.lam) == [3.0, 3.0] and c.robust_width == pytest.approx(0.2)
    # a preset given with --set keeps every value the tables already hold
    c = load_scenario("robot-deadzone", ["controller.preset=\"robust-1khz\""]).controller
    assert list(c.lam) == [2.0, 2.0] and c.modifications.zeta_limit == 1.5


def test_the_paper_preset_is_the_papers_laws(tmp_path):
    c = load_scenario(str(_preset_file(tmp_path, "robot-deadzone", "paper"))).controller
    paper = load_scenario("robot-deadzone").controller
    assert c.robust == "sign" and _close(c.model_dump(), paper.model_dump())


@pytest.mark.parametrize("preset, words", [("robust1khz", "did you mean `robust-1khz`"), ("x", "one of paper")])
def test_an_unknown_preset_names_the_key(tmp_path, preset, words):
    with pytest.raises(ConfigError, match=r"controller\.preset: unknown preset") as info:
        load_scenario(str(_preset_file(tmp_path, "robot-deadzone", preset)))
    assert words in str(info.value)


def test_a_preset_belongs_to_controller_1(tmp_path):
    path = _write(tmp_path / "p.toml", 'base = "delay-deadzone"\nname = "p"\n[controller]\npreset = "robust"\n')
    with pytest.raises(ConfigError, match=r'controller\.preset: presets are for controller 1 \(kind = "nussbaum"\)'):
        load_scenario(str(path))


@pytest.mark.parametrize("name", ["robot.toml", "pendulums.toml", "arm-belt.toml", "flexible-joint.toml"])
def test_every_preset_builds_on_every_example_plant(name):
    from fuzzadapt.config.presets import expand

    data, _ = scenario_data(str(EXAMPLES / name))
    data = {k: v for k, v in data.items() if k != "controller"}
    scales = plant_scales(data, name)
    for preset in PRESETS:
        tables = expand(data | {"controller": {"preset": preset}}, name, scales=scales)
        loop, _ = build(parse_scenario(tables, name))
        assert len(loop.controller.fuzzy_systems()) == loop.plant.p


# --- params with a range -------------------------------------------------------------------------

def test_a_ranged_param_runs_with_its_value():
    s = load_scenario(str(EXAMPLES / "pendulums.toml"))
    assert s.plant.params["m1"] == 2.0


@pytest.mark.parametrize("entry, words", [
    ("{ value = 1.0, range = [1.5, 2.5] }", r"`m1\.range` = \[1\.5, 2\.5\] excludes its value 1"),
    ("{ value = 2.0, range = [2.5, 1.5] }", r"`m1\.range`: must be \[low, high\]"),
    ("{ value = 2.0, low = 1.0 }", r"`m1`: a param with a range is"),
])
def test_a_bad_range_names_the_param(tmp_path, entry, words):
    path = _write(tmp_path / "p.toml", f'base = "pendulums-deadzone"\nname = "p"\n[plant]\nparams = {{ m1 = {entry} }}\n')
    with pytest.raises(ConfigError, match=r"plant\.params.*" + words):
        load_scenario(str(path))


# --- fuzzadapt design ----------------------------------------------------------------------------

SMALL = """# a damped pendulum: one output, r = 2
name = "small"
[simulation]
t_final = 5.0
dt = 1.0e-3
[plant]
kind = "equations"
states = [["q", "dq"]]
params = {{ a = {{ value = 2.0, range = [1.5, 2.5] }}, c = 0.5 }}
F = ["a * sin(q) - c * dq"]
G = [["{gain}"]]
x0 = [0.3, 0.0]
[actuator]
kind = "dead-zone"
b_r = [0.2]
b_l = [-0.2]
m_r = [1.0]
m_l = [1.0]
[reference]
kind = "sinusoid"
amplitude = [0.5]
"""


def test_design_end_to_end(tmp_path, run_cli):
    """``--quick`` on a small plant restricted to one direction by ``--directions``: exit 0,
    designed.toml runs as it is, design.md says what was chosen and validates it against the preset
    and the paper's laws in that one direction, and both say the restriction; the --docs region is
    filled."""
    plant = _write(tmp_path / "small.toml", SMALL.format(gain="2.0").replace("x0 = [0.3, 0.0]",
                                                                           "x0 = [0.3, 0.0]\ndirection = 1"))
    docs = _write(tmp_path / "docs.md", "# x\n<!-- generated: design-small (by hand) -->\nold\n<!-- end: design-small -->\n")
    r = run_cli(["design", str(plant), "--quick", "--budget", "2m", "--workers", "1", "--out", "out",
                 "--docs", str(docs), "--directions", "+1"], tmp_path)
    assert r.returncode == 0, r.stderr + r.stdout
    # progress on stderr: each phase with the time spent and an estimate of what is left (issue 34)
    said = [line for line in r.stderr.splitlines() if line.startswith("design [")]
    assert "planned:" in said[0] and "s left" in said[0] and "generation 1 in" in r.stderr
    assert "validating 3 configurations on 2 held-out runs of 3 s" in said[-1]
    out = tmp_path / "out"
    designed = tomllib.loads((out / "designed.toml").read_text())
    assert "base" not in designed and "preset" not in designed["controller"]
    scenario = load_scenario(str(out / "designed.toml"))
    from fuzzadapt.simulation import simulate

    loop, x0 = build(scenario)
    result = simulate(loop, x0, t_final=scenario.simulation.t_final, dt=scenario.simulation.dt)
    assert result.success
    md = (out / "design.md").read_text()
    assert "preset (recommended-1khz)" in md and "paper's laws (preset paper)" in md and "**(chosen)**" in md
    assert "`plant.params.a` in [1.5, 2.5]" in md and "D = -I" not in md and "| D = I | 2 of 2 (100%) |" in md
    assert md.splitlines()[2].startswith("Sign patterns of D designed and validated for: D = I (given by --directions)")
    head = (out / "designed.toml").read_text().splitlines()
    assert head[0].startswith(f"# Designed by `fuzzadapt design {plant} --dt 0.001 --budget 120s --directions +1`")
    assert head[1].startswith("# Sign patterns of D designed and validated for: D = I")
    text = docs.read_text()
    assert "old" not in text and "paper's laws" in text
    again = run_cli(["design", str(plant), "--quick", "--budget", "2m", "--workers", "1", "--out", "out"], tmp_path)
    assert again.returncode == 2 and "--force" in again.stderr


def test_design_refuses_a_plant_that_fails_lemma_1(tmp_path, run_cli):
    plant = _write(tmp_path / "bad.toml", SMALL.format(gain="q + 0.1"))  # G changes sign inside the domain
    r = run_cli(["design", str(plant), "--quick", "--workers", "1", "--out", "out"], tmp_path)
    assert r.returncode == 1
    assert "FAIL lemma1" in r.stdout and "changes sign" in r.stdout
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("args, words", [
    (["--budget", "1s"], "--budget: 1 s is too short for one generation"),
    (["--budget", "soon"], "--budget: expected a duration"),
    (["--dt", "0"], "--dt: must be a sample period"),
    (["--docs", "missing.md"], "--docs: `missing.md` is not a file"),
    (["--docs", "small.toml"], "has no generated region `design-small`"),
    (["--directions", "+1,-1"], "--directions: '+1,-1' has 2 signs; the plant has 1 input "),
    (["--directions", "up"], "--directions: expected +1, -1"),
    (["--held-out", "0"], "--held-out: must be a whole number of draws >= 1, got 0"),
])
def test_design_bad_options_exit_2_naming_them(tmp_path, run_cli, args, words):
    plant = _write(tmp_path / "small.toml", SMALL.format(gain="2.0"))
    r = run_cli(["design", str(plant), "--workers", "1", "--out", "out"] + args, tmp_path)
    assert r.returncode == 2 and words in r.stderr and "Traceback" not in r.stderr
    assert not (tmp_path / "out").exists()


def test_design_a_range_excluding_its_value_exits_2(tmp_path, run_cli):
    text = SMALL.format(gain="2.0").replace("value = 2.0, range = [1.5, 2.5]", "value = 3.0, range = [1.5, 2.5]")
    plant = _write(tmp_path / "small.toml", text)
    r = run_cli(["design", str(plant), "--quick", "--workers", "1", "--out", "out"], tmp_path)
    assert r.returncode == 2 and "plant.params: `a.range` = [1.5, 2.5] excludes its value 3" in r.stderr
    assert not (tmp_path / "out").exists()


def test_show_names_the_preset_as_the_origin(tmp_path):
    from fuzzadapt.config.origins import show_text

    path = _preset_file(tmp_path, "robot-deadzone", "robust-1khz", "lambda = [3.0, 3.0]\n")
    lines = {line.split(" = ")[0]: line for line in show_text(str(path)).splitlines()}
    assert "preset `robust-1khz` (" in lines["controller.k1"] and "p.toml:6" in lines["controller.k1"]
    assert lines["controller.lambda"].endswith("p.toml:7")
    assert lines["plant.m1"].endswith("robot-deadzone.toml:17")


@pytest.mark.slow
def test_design_exits_1_when_no_candidate_passes_validation(tmp_path, run_cli, monkeypatch):
    """A pass mark no run can meet (more than all the held-out runs bounded): exit 1 with the
    reason on one line; design.md says why, and there is no designed.toml."""
    import fuzzadapt.design.command as command

    monkeypatch.setattr(command, "QUICK", command.QUICK | {"min_bounded": 1.5})
    plant = _write(tmp_path / "small.toml", SMALL.format(gain="2.0").replace("x0 = [0.3, 0.0]",
                                                                           "x0 = [0.3, 0.0]\ndirection = 1"))
    r = run_cli(["design", str(plant), "--quick", "--budget", "2m", "--workers", "1", "--out", "out"], tmp_path)
    assert r.returncode == 1
    assert "no candidate passes validation: designed (tuned) kept 2 of 2 held-out runs bounded" in r.stdout
    assert not (tmp_path / "out" / "designed.toml").exists()
    assert "**Nothing chosen**: no candidate passes validation" in (tmp_path / "out" / "design.md").read_text()


def test_design_directions_cover_every_pattern_the_search_represents(tmp_path):
    # issue 29: without a direction in the file, a design covers every sign pattern of D its
    # controller's direction search can represent (D = +-I for one N(zeta), 2^p with a sign per channel)
    from fuzzadapt.config.presets import expand
    from fuzzadapt.design.inputs import design_directions, read_plant_file

    def start(extra=""):
        path = _preset_file(tmp_path, "robot-deadzone", "robust-1khz", extra)
        data = expand(scenario_data(str(path))[0], "p", dt=1e-3)
        return read_plant_file(path), data

    pf, data = start()
    assert pf.file_direction is None
    directions, words = design_directions(data, "p", 2)
    assert directions == (1, -1) and "2 mixed patterns" in words
    pf, data = start('modifications = { direction_search = "hysteresis-channels" }\n')
    directions, words = design_directions(data, "p", 2)
    assert directions == ([1, 1], [-1, -1], [1, -1], [-1, 1]) and "all 4" in words
    # the file's own direction is the simulated plant's: noted, not a restriction (issue 34)
    fixed = _write(tmp_path / "f.toml", 'base = "robot-deadzone"\nname = "f"\n[plant]\ndirection = [1, -1]\n')
    assert read_plant_file(fixed).file_direction == [1, -1]


def test_directions_option_is_parsed_and_checked():
    from fuzzadapt.design.inputs import parse_directions

    assert parse_directions((), 2) is None
    assert parse_directions(("+1", "-1", "1"), 2) == (1, -1)
    assert parse_directions(("+1,-1", " -1, +1 "), 2) == ([1, -1], [-1, 1])
    with pytest.raises(ConfigError, match="--directions: expected"):
        parse_directions(("2",), 2)
    with pytest.raises(ConfigError, match="--directions: '1,-1,1' has 3 signs; the plant has 2 inputs"):
        parse_directions(("1,-1,1",), 2)


def test_draws_over_sign_patterns_carry_the_pattern():
    from fuzzadapt.design.search import draw_conditions

    draws = draw_conditions(([1, -1], [-1, 1]), {"plant.me": (1.0, 2.0)}, 2, 0)
    assert [dict(d)["plant.direction"] for d in draws] == [[1, -1], [1, -1], [-1, 1], [-1, 1]]


def test_training_runs_that_all_compiled_do_not_overstate_a_generation(tmp_path, run_cli, monkeypatch):
    """Where every training run compiled (a structure per sign pattern of D, each new to its
    worker), their times overstate a generation: the plan's compiled sample (the ranges run timed
    again) bounds the cost of a run, so the budget is not refused on them; design.md says how the
    budget was planned and kept."""
    import fuzzadapt.design.core as core

    real, calls = core._rows, []

    def rows(engine, conds, objective, values=()):
        verdict, out = real(engine, conds, objective, values)
        calls.append(len(out))
        if len(calls) == 1:  # the first pass of the preset: as if each run had compiled for 10 minutes
            out = [r | {"wall_s": 600.0} for r in out]
        return verdict, out

    monkeypatch.setattr(core, "_rows", rows)
    plant = _write(tmp_path / "small.toml", SMALL.format(gain="2.0"))
    r = run_cli(["design", str(plant), "--quick", "--budget", "2m", "--workers", "1", "--out", "out",
                 "--directions", "+1"], tmp_path)
    assert r.returncode == 0, r.stderr + r.stdout
    md = (tmp_path / "out" / "design.md").read_text()
    assert "Budget 120 s, the whole command's: planned from the preset's ranges runs" in md


def test_a_budget_that_cannot_hold_the_design_is_refused_before_the_training_runs(tmp_path, run_cli, monkeypatch):
    """The plan (measured: a compiled sample, a compilation) says the training runs, one generation
    and the validation need more than the budget: exit 2 naming --budget, what each phase needs and
    a budget that fits, before any training run (nothing written), and planned from the first
    direction's ranges run: the other direction's never starts (issue 34: refused within seconds)."""
    import fuzzadapt.design.core as core
    import fuzzadapt.simulation

    def no_rows(*args, **kwargs):
        raise AssertionError("a training run started")

    runs, simulate = [], fuzzadapt.simulation.simulate

    def counted(loop, x0, **kwargs):
        runs.append(kwargs["t_final"])
        return simulate(loop, x0, **kwargs)

    monkeypatch.setattr(core, "_rows", no_rows)
    monkeypatch.setattr(fuzzadapt.simulation, "simulate", counted)
    plant = _write(tmp_path / "small.toml", SMALL.format(gain="2.0"))
    # the full sizes (64 held-out runs of 120 s, 16 training runs of 20 s) in 30 s on this machine: no
    r = run_cli(["design", str(plant), "--budget", "30s", "--workers", "1", "--out", "out"], tmp_path)
    assert r.returncode == 2 and "Traceback" not in r.stderr
    assert "--budget: 30 s cannot hold this design: measured here, the preset's training runs need about" in r.stderr
    assert "one generation of the search" in r.stderr and "Give --budget" in r.stderr
    assert len(runs) == 2  # the first direction's run and its compiled repeat, nothing else
    assert "--engine c" in r.stderr  # the JAX engine's refusal offers the C engine
    assert not (tmp_path / "out").exists()


def test_a_tuned_candidate_that_gives_up_the_preset_s_accuracy_in_one_pattern_is_less_accurate():
    """issue 34: the search trades the error against chattering and energy; on the robot's rig its
    best tracked 4.8x worse than the preset. The choice refuses a tuned candidate whose late max |e|
    median exceeds 2x the preset's, pooled or in any one sign pattern of D."""
    from fuzzadapt.design.core import _less_accurate

    def summary(pooled, **by):
        return {"median_max_e": pooled, "by_direction": {k: {"median_max_e": v} for k, v in by.items()}}

    preset = summary(1.0e-3, I=1.0e-3, minus=1.0e-3)
    assert _less_accurate(summary(1.5e-3, I=1.9e-3, minus=1.1e-3), preset, 2.0) == ""
    assert "pooled" in _less_accurate(summary(2.5e-3, I=1.0e-3, minus=1.0e-3), preset, 2.0)
    assert _less_accurate(summary(1.5e-3, I=1.0e-3, minus=3.0e-3), preset, 2.0).endswith("0.003 against 0.001, minus")
    assert _less_accurate(summary(None, I=None), preset, 2.0) == ""  # nothing bounded: not judged here


def test_the_plan_offers_the_held_out_draws_that_fit():
    """A refused budget offers ``--held-out N``: the most draws, a multiple of the sign patterns,
    whose validation (every configuration on each, plus its compilations) fits in the room left."""
    from fuzzadapt.design.plan import Plan, refusal

    plan = Plan(per_sample_s=1e-6, compile_s=2.0, parallel=2, dt=1e-3, patterns=4, across_horizons=True)
    # a draw: 3 configurations x 120 000 samples x 1 us / 2 workers = 0.18 s; the compilations (one
    # configuration new besides the tuned and the preset) 4 x 2 s = 8 s
    assert plan.validation_s(3, 0, 120.0) == 8.0 and plan.runs_s(3, 120.0) == 0.18
    assert plan.held_out_that_fit(8.0 + 0.18 * 13.5, 3, 120.0) == 12  # 13 draws fit: 12 of 4 patterns
    assert plan.held_out_that_fit(8.0 + 0.18 * 3.9, 3, 120.0) == 0  # not one per pattern
    text = refusal(10.0, 1.0, 2.0, 3.0, 20.0, engine="c", held_out=(12, 64))
    assert "--held-out 12 (a validation on 12 held-out draws instead of 64" in text and "--engine c" not in text
    assert "--held-out" not in refusal(10.0, 1.0, 2.0, 3.0, 20.0, held_out=(0, 64))
    # the design without its search, where it fits with the validation's margin
    assert "--no-search (the preset validated as it is: about 8 s)" in refusal(10.0, 1.0, 2.0, 3.0, 20.0,
                                                                               preset_alone=8.0)
    assert "--no-search" not in refusal(10.0, 1.0, 2.0, 3.0, 20.0, preset_alone=9.0)


def test_design_without_search_validates_the_preset_as_it_is(tmp_path, run_cli):
    """``--no-search``: no training runs and no tuned candidate; the preset and the paper's laws are
    validated and the preset chosen where it passes; design.md says so."""
    plant = _write(tmp_path / "small.toml", SMALL.format(gain="2.0"))
    r = run_cli(["design", str(plant), "--quick", "--no-search", "--workers", "1", "--out", "out"], tmp_path)
    assert r.returncode == 0, r.stderr + r.stdout
    assert r.stdout.startswith("preset (recommended-1khz): ") and "generation" not in r.stderr
    md = (tmp_path / "out" / "design.md").read_text()
    assert "No search (`--no-search`): the preset was validated as it is" in md and "designed (tuned)" not in md
    assert "No search (`--no-search`); validation of 2 configurations" in md
    assert "Chosen: preset (recommended-1khz) (the preset passed (no search: --no-search))" in md


def test_validation_summary_reports_the_share_at_the_actuator_s_limit():
    from fuzzadapt.design.search import summarise_rows

    rows = [dict(success=True, max_e=1e-3, max_v=2.0, sat_time=s, fuzzy_outside=0.0, message="completed")
            for s in (0.1, 0.3, 0.9)] + [dict(success=False, max_e=float("nan"), max_v=float("nan"),
                                              sat_time=float("nan"), fuzzy_outside=0.0, message="diverged")]
    v = summarise_rows(rows)
    assert v["bounded"] == 3 and v["median_sat"] == 0.3 and v["worst_sat"] == 0.9
    assert summarise_rows([r | {"sat_time": float("nan")} for r in rows])["median_sat"] is None


def test_design_refuses_controller_2_naming_what_is_missing(tmp_path, run_cli):
    """A plant with state delays (or a file choosing controller 2): exit 2 naming the delay table and
    what a design of controller 2 lacks, before anything runs (issue 34)."""
    plant = _write(tmp_path / "delayed.toml", 'base = "delay-deadzone"\nname = "delayed"\n')
    r = run_cli(["design", str(plant), "--quick", "--workers", "1", "--out", "out"], tmp_path)
    assert r.returncode == 2 and "Traceback" not in r.stderr
    assert "delay: the plant has state delays" in r.stderr and "has no preset scaled to a plant" in r.stderr
    r = run_cli(["design", "delay-deadzone", "--quick", "--workers", "1", "--out", "out"], tmp_path)
    assert r.returncode == 2 and 'controller 2 (kind = "delay", eqs. (63)-(68)) has no preset' in r.stderr
    assert not (tmp_path / "out").exists()


def test_each_generation_s_best_is_screened_on_long_runs_and_failed_if_they_diverge(monkeypatch):
    """issue 34: the best of a generation on the training runs diverges on a long run: its verdict
    becomes a failure (cause "diverged late") before CMA-ES and the choice of the best see it; the
    screen is recorded."""
    import fuzzadapt.tune.evaluate as evaluate
    from fuzzadapt.design.search import run_search, tuned_params
    from fuzzadapt.tune.objective import Objective, Verdict

    training, screen = object(), type("Screen", (), {"horizon": 120.0})()
    screened = []

    def judged(engine, conditions, objective, candidates):
        for key, values in candidates.items():
            if conditions is screen:  # the long runs: whatever is screened diverges at 85 s
                screened.append(key)
                yield key, None, [{"success": False, "message": "diverged at t = 85.0 s"}, {"success": True}]
            else:  # the training runs: every candidate bounded, the cost its lambda
                cost = float(np.max(dict(values)["controller.lambda"]))
                yield key, Verdict(cost, True, "", float("nan"), 1, 1, (cost,)), []

    monkeypatch.setattr(evaluate, "judge_candidates", judged)
    start = scenario_data("robot-deadzone-robust-1khz")[0]
    params = tuned_params(start, {})
    out = run_search(None, training, Objective("ise", "mean", True, (), 2), params, deadline=float("inf"),
                     max_generations=1, screen=screen)
    assert len(screened) == 1 and out.screens == ((1, 2, "diverged at t = 85.0 s"),)
    failed = [t for t in out.trials if t.value is None]
    assert len(failed) == 1 and len(out.trials) == 8  # the screened best, failed; the others stand
    assert out.best is not None and out.best_value == min(t.value for t in out.trials if t.value is not None)


def test_show_gives_every_default_its_source():
    # issue 34: a value no file writes is shown too, with the schema table that defines it
    from fuzzadapt.config.origins import show_text

    lines = {line.split(" = ")[0]: line for line in show_text("robot-deadzone").splitlines()}
    assert lines["controller.modifications.k0_bound"].endswith("# default of ModificationsSpec.k0_bound "
                                                               "(fuzzadapt.config.schema)")
    assert "= inf" in lines["controller.modifications.k0_bound"]
    assert lines["plant.m1"].endswith("robot-deadzone.toml:17")  # a file's value keeps its line


def test_show_of_a_ranged_param_gives_its_lines_not_a_default(tmp_path):
    """A param the file writes as ``{ value, range }`` (the schema resolves it to its value) is the
    file's, shown with its line; it is not a default, and the table of it broke ``show`` before."""
    from fuzzadapt.config.origins import show_text

    path = _write(tmp_path / "q.toml", f'base = "{EXAMPLES / "quadrotor.toml"}"\nname = "q"\n'
                                       '[controller]\npreset = "robust-1khz"\n')
    lines = {line.split(" = ")[0]: line for line in show_text(str(path)).splitlines()}
    assert lines["plant.params.Wr.value"].endswith("quadrotor.toml:20")
    assert lines["plant.params.Wr.range"].endswith("quadrotor.toml:20")
    assert "plant.params.Wr" not in lines


def test_the_plan_compiles_the_validation_once_per_structure_on_the_c_engine():
    """The tuned candidate and the preset are one structure. JAX compiles it again for the
    validation's horizon; a C build serves every horizon, so only the other configurations build
    (one per sign pattern each)."""
    from fuzzadapt.design.plan import Plan

    jax_plan = Plan(per_sample_s=1e-6, compile_s=5.0, parallel=2, dt=1e-3, patterns=8)
    c_plan = Plan(per_sample_s=1e-6, compile_s=5.0, parallel=2, dt=1e-3, patterns=8, across_horizons=True)
    runs = 3 * 64 * 120.0 / 1e-3 * 1e-6 / 2
    assert jax_plan.validation_s(3, 64, 120.0) == pytest.approx(runs + 2 * 8 * 5.0)
    assert c_plan.validation_s(3, 64, 120.0) == pytest.approx(runs + 1 * 8 * 5.0)
    assert jax_plan.validation_s(4, 64, 120.0) == pytest.approx(4 / 3 * runs + 3 * 8 * 5.0)
