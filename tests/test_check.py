"""``fuzzadapt check``: the paper's assumptions checked numerically (src/fuzzadapt/check/).

Kept fast: small sample counts, and no coverage run (``run_seconds=0``) except where coverage is
what is tested (each run compiles the closed loop once, a few seconds)."""

import dataclasses
import json

import jax.numpy as jnp
import numpy as np
import pytest

from fuzzadapt._pytree import pytree_dataclass, static
from fuzzadapt.actuators import DeadZone
from fuzzadapt.check import (DERIVATIVE_TOL, check_command, check_loop, check_scenario, format_text,
                             state_domain)
from fuzzadapt.config import build, load_scenario, parse_scenario, scenario_data, scenario_names
from fuzzadapt.controllers import FuzzyApproximator
from fuzzadapt.delays import FunctionDelay
from fuzzadapt.errors import ConfigError
from fuzzadapt.fuzzy import GridBasis
from fuzzadapt.plants import FunctionPlant
from fuzzadapt.protocols import Controller
from fuzzadapt.reference import FunctionReference, Sinusoid

FAST = dict(samples=200, run_seconds=0)


def by_name(results):
    return {r.check: r for r in results}


def loop_of(name):
    spec = load_scenario(name)
    loop, x0 = build(spec)
    return loop, x0, spec.simulation.t_final, spec.simulation.dt


# --- plants, delays and references that break an assumption (module level: hashable) ----------

def F_zero(x):
    return jnp.zeros(2)


def G_on_velocity(x):
    """Depends on x2 = y1', the highest derivative of chain 1 (r = 2): breaks 3(c)."""
    return jnp.array([[2.0 + 0.5 * jnp.sin(x[1]), 0.0], [0.0, 1.0]])


def G_minor_changes_sign(x):
    """Delta_1 = 0.5 + x1 changes sign at x1 = -0.5, inside the fuzzy domain [-2, 2]."""
    return jnp.array([[0.5 + x[0], 0.1], [0.0, 1.0]])


def G_mixed_direction(x):
    """D = diag(1, -1): Lemma 1 holds, but not the single sign 3(a) asks of controller 1."""
    return jnp.array([[1.0, 0.0], [0.0, -1.0]])


def fast_delay(t):
    """tau' = 2 cos t reaches 2 >= 1: breaks Assumption 8."""
    return jnp.stack([1.5 + jnp.sin(2.0 * t), 1.5 + jnp.zeros_like(t)])


def negative_delay(t):
    return jnp.stack([0.2 * jnp.sin(t) - 0.1, jnp.ones_like(t)])


def log_reference(t):
    """-inf at t = 0: breaks Assumption 1."""
    return jnp.stack([jnp.log(t), jnp.sin(t)])


# --- every shipped scenario ----------------------------------------------------------------------

def test_every_shipped_scenario_passes():
    names = scenario_names()
    assert len(names) >= 20
    for name in names:
        results = by_name(check_scenario(name, **FAST))
        failed = [f"{r.check}: {r.message}" for r in results.values() if r.failed]
        assert not failed, (name, failed)
        for check in ("reference", "decomposition", "lemma1", "highest-derivative"):
            assert results[check].verdict == "PASS", (name, results[check])
        D = results["lemma1"].evidence["D"]
        assert D == ([-1, -1] if "reversed" in name else [1, 1]), (name, D)
        assert results["delays"].verdict == ("PASS" if name.startswith("delay-") else "N/A")
        baseline = load_scenario(name).controller.kind in ("pid", "computed-torque", "sliding-mode")  # no Assumption 4
        assert results["equal-slopes"].verdict == ("N/A" if name.startswith("delay-") or baseline else "PASS")
        assert results["sampling"].verdict == "PASS", (name, results["sampling"])


# --- the failing plants --------------------------------------------------------------------------

def test_gain_depending_on_a_highest_derivative_fails_3c():
    loop, x0, t_final, dt = loop_of("robot-deadzone")
    loop = dataclasses.replace(loop, plant=FunctionPlant(F_zero, G_on_velocity, (2, 2)))
    results = by_name(check_loop(loop, x0, t_final, dt, **FAST))
    r = results["highest-derivative"]
    assert r.verdict == "FAIL" and r.assumption == "Assumption 3(c)"
    assert "x2" in r.message and "y_1^(1)" in r.message
    assert r.evidence["at"]["entry"] == "G_11" and r.evidence["at"]["wrt"] == "x2"
    assert r.evidence["max_abs"] > DERIVATIVE_TOL
    assert results["lemma1"].verdict == "PASS"


def G_on_first_output(x):
    """Relative degrees (1, 1): x1 = y1 is output 1's highest derivative, so G may not depend on it."""
    return jnp.array([[2.0 + 0.5 * jnp.sin(x[0]), 0.0], [0.0, 1.0]])


def test_relative_degree_one_says_g_may_not_depend_on_that_output():
    from types import SimpleNamespace

    from fuzzadapt.check.assumptions import check_highest_derivative

    plant = FunctionPlant(F_fn=F_zero, G_fn=G_on_first_output, relative_degrees=(1, 1))
    X = np.random.default_rng(0).uniform(-1, 1, size=(50, 2))
    r = check_highest_derivative(plant, SimpleNamespace(family=1), X)
    assert r.verdict == "FAIL"
    assert "G may not depend on output 1 at all" in r.message and "relative degree 1" in r.message


def test_first_minor_changing_sign_fails_lemma1_naming_delta_1():
    loop, x0, t_final, dt = loop_of("robot-deadzone")
    loop = dataclasses.replace(loop, plant=FunctionPlant(F_zero, G_minor_changes_sign, (2, 2)))
    results = check_loop(loop, x0, t_final, dt, **FAST)
    r = by_name(results)["lemma1"]
    assert r.verdict == "FAIL"
    assert "Delta_1 changes sign" in r.message
    change = r.evidence["sign_change"]
    assert change["minor"] == "Delta_1"
    assert change["min"] < 0 < change["max"]
    assert change["x_min"][0] < -0.5 < change["x_max"][0]
    assert by_name(results)["highest-derivative"].verdict == "PASS"
    assert "lemma1" in format_text(results).splitlines()[-1]


def test_mixed_direction_fails_3a_for_the_nussbaum_controller():
    loop, x0, t_final, dt = loop_of("robot-deadzone")
    loop = dataclasses.replace(loop, plant=FunctionPlant(F_zero, G_mixed_direction, (2, 2)))
    r = by_name(check_loop(loop, x0, t_final, dt, **FAST))["lemma1"]
    assert r.verdict == "FAIL" and "neither I nor -I" in r.message
    assert r.evidence["D"] == [1, -1]


def test_known_direction_must_match_D():
    data, label = scenario_data("robot-deadzone")
    table = {k: v for k, v in data["controller"].items() if k not in ("nussbaum", "zeta0")}
    for direction, verdict in (([1.0, 1.0], "PASS"), ([1.0, -1.0], "FAIL")):
        spec = parse_scenario(data | {"controller": table | {"kind": "known-direction", "direction": direction}}, label)
        results = by_name(check_scenario(spec, **FAST))
        assert results["lemma1"].verdict == verdict, results["lemma1"]
        assert results["equal-slopes"].verdict == "PASS"  # Remark 4 is controller 1's family
    assert "not D" in results["lemma1"].message


# --- actuator slopes -----------------------------------------------------------------------------

def _unequal_slopes(tmp_path, base):
    path = tmp_path / f"{base}-slopes.toml"
    path.write_text(f'base = "{base}"\nname = "{base}-slopes"\n[actuator]\nm_r = [2.0, 3.0]\nm_l = [2.0, 3.0]\n')
    return path


def test_unequal_slopes_flagged_for_controller_1(tmp_path):
    lines = []
    code = check_command(_unequal_slopes(tmp_path, "robot-deadzone"), samples=200, run_seconds=0, echo=lines.append)
    assert code == 1
    text = lines[0].splitlines()
    slopes = next(line for line in text if "equal-slopes" in line)
    assert slopes.startswith("FAIL") and "Assumption 4" in slopes and "controller 2" in slopes
    assert text[-1].startswith("FAIL: equal-slopes")
    assert next(line for line in text if "decomposition" in line).startswith("PASS")


def test_unequal_slopes_not_flagged_for_controller_2(tmp_path):
    lines = []
    code = check_command(_unequal_slopes(tmp_path, "delay-deadzone"), samples=200, run_seconds=0, as_json=True,
                         echo=lines.append)
    assert code == 0
    data = json.loads(lines[0])
    assert all(set(d) >= {"check", "assumption", "verdict", "evidence"} for d in data)
    slopes = next(d for d in data if d["check"] == "equal-slopes")
    assert slopes["verdict"] == "N/A" and slopes["evidence"]["equal"] is False
    assert slopes["evidence"]["b"] == [2.0, 3.0]
    assert "does not need" in slopes["message"]


def test_dead_zone_with_unequal_left_and_right_slopes_fails_21():
    loop, x0, t_final, dt = loop_of("delay-deadzone")
    loop = dataclasses.replace(loop, actuator=DeadZone(b_r=3.0, b_l=-2.25, m_r=2.0, m_l=3.0, size=2))
    results = by_name(check_loop(loop, x0, t_final, dt, **FAST))
    assert results["decomposition"].verdict == "FAIL" and "m_r" in results["decomposition"].message
    assert results["equal-slopes"].verdict == "N/A"


def test_backlash_slopes_are_c():
    loop, x0, t_final, dt = loop_of("robot-backlash")
    r = by_name(check_loop(loop, x0, t_final, dt, **FAST))["decomposition"]
    assert r.evidence["b"] == pytest.approx(list(map(float, loop.actuator.c)))


# --- delays and reference ------------------------------------------------------------------------

@pytest.mark.parametrize("fn,words", [(fast_delay, ">= 1"), (negative_delay, "< 0")])
def test_delay_breaking_assumption_8_fails(fn, words):
    loop, x0, t_final, dt = loop_of("delay-deadzone")
    loop = dataclasses.replace(loop, delay=FunctionDelay(fn))
    r = by_name(check_loop(loop, x0, t_final, dt, **FAST))["delays"]
    assert r.verdict == "FAIL" and "tau_1" in r.message and words in r.message


def test_delays_report_their_extremes():
    loop, x0, t_final, dt = loop_of("delay-deadzone")
    r = by_name(check_loop(loop, x0, t_final, dt, **FAST))["delays"]
    assert r.verdict == "PASS"
    assert r.evidence["tau_min"] == pytest.approx([0.5, 0.5], abs=1e-6)
    assert r.evidence["tau_max"] == pytest.approx([1.5, 1.5], abs=1e-6)
    assert max(r.evidence["rate_max"]) == pytest.approx(0.5, abs=1e-6)


def test_reference_not_finite_fails_assumption_1():
    loop, x0, t_final, dt = loop_of("robot-deadzone")
    loop = dataclasses.replace(loop, reference=FunctionReference(log_reference))
    r = by_name(check_loop(loop, x0, t_final, dt, **FAST))["reference"]
    assert r.verdict == "FAIL" and "y_d1" in r.message and r.evidence["first_non_finite"]["t"] == 0.0


# --- the domain and coverage ---------------------------------------------------------------------

def test_domain_is_the_box_of_the_state_intervals():
    loop, *_ = loop_of("robot-deadzone")
    lo, hi, notes = state_domain(loop.controller, 4)
    assert lo.tolist() == [-2.0] * 4 and hi.tolist() == [2.0] * 4 and notes == []
    fuzzy = loop.controller.approximators
    narrow = dataclasses.replace(fuzzy[1], inputs=(("x", 0), ("x", 1), ("x", 0), ("x", 1)))
    lo, hi, notes = state_domain(dataclasses.replace(loop.controller, approximators=(fuzzy[0], narrow)), 5)
    assert lo.tolist() == [-2.0] * 5 and "x5 not a fuzzy input" in notes[0]


def test_coverage_from_short_runs():
    # the paper's laws diverge on the reversed robot within half a second (docs/robustness.md); both
    # runs share one compiled loop
    r = by_name(check_scenario("robot-deadzone-reversed", samples=20, run_seconds=0.05))["coverage"]
    assert r.verdict in ("PASS", "WARN")
    ev = r.evidence
    assert ev["success"] and ev["records"] == 51
    assert set(ev["systems"]) == {"controller.fuzzy[0]", "controller.fuzzy[1]"}
    assert set(ev["systems"]["controller.fuzzy[0]"]) == {"x1", "x2", "x3", "x4", "v2"}
    assert all(0.0 <= e["outside"] <= 1.0 for s in ev["systems"].values() for e in s.values())

    results = by_name(check_scenario("robot-deadzone-reversed", samples=20, run_seconds=0.6))
    r = results["coverage"]
    assert r.verdict == "WARN" and "diverged" in r.message and not r.evidence["success"]
    assert not any(x.failed for x in results.values())  # divergence is not a failed assumption


# --- bad input -----------------------------------------------------------------------------------

@pytest.mark.parametrize("kwargs", [dict(samples=0), dict(samples=-3), dict(samples=2.5), dict(samples=True),
                                    dict(run_seconds=-1.0), dict(run_seconds=float("nan")),
                                    dict(run_seconds=float("inf")), dict(run_seconds=0.00015)])
def test_bad_options_are_config_errors(kwargs):
    options = dict(samples=10, run_seconds=0) | kwargs
    with pytest.raises(ConfigError, match="--samples|--run"):
        check_command("robot-deadzone", echo=lambda s: None, **options)


def test_unknown_scenario_is_a_config_error():
    with pytest.raises(ConfigError, match="unknown scenario"):
        check_command("no-such-scenario", samples=10, run_seconds=0, echo=lambda s: None)


def test_text_output_one_line_per_check():
    lines = []
    assert check_command("robot-deadzone", samples=20, run_seconds=0, echo=lines.append) == 0
    text = lines[0].splitlines()
    assert len(text) == 1 + 11 + 1
    # the paper's N(zeta) is one gain for all channels: D = +-I only, 2 of the 4 sign patterns (WARN)
    assert [line.split()[0] for line in text[1:-1]] == ["PASS", "PASS", "PASS", "WARN", "PASS", "PASS", "N/A", "N/A",
                                                        "N/A", "PASS", "PASS"]
    assert text[-1].startswith("all checks hold")


# --- --set, the sample period --------------------------------------------------------------------

def test_check_takes_set_like_run(tmp_path, run_cli):
    proc = run_cli(["check", "robot-deadzone", "--samples", "20", "--run", "0",
                    "--set", "actuator.m_r=[2.0, 3.0]", "--set", "actuator.m_l=[2.0, 3.0]"], tmp_path)
    assert proc.returncode == 1, proc.stderr
    assert proc.stdout.splitlines()[-1].startswith("FAIL: equal-slopes")
    proc = run_cli(["check", "robot-deadzone", "--samples", "20", "--run", "0", "--set", "controller.k1=[4.0, 4.0]"],
                   tmp_path)
    assert proc.returncode == 0, proc.stderr


@pytest.mark.parametrize("assignment,named", [("controller.nope=1", "nope"), ("controller.k1=-1", "controller.k1"),
                                              ("controller.k1", "KEY=VALUE")])
def test_check_bad_set_exits_2(tmp_path, run_cli, assignment, named):
    proc = run_cli(["check", "robot-deadzone", "--samples", "20", "--run", "0", "--set", assignment], tmp_path)
    assert proc.returncode == 2 and proc.stdout == ""
    assert named in proc.stderr and len(proc.stderr.strip().splitlines()) == 1


def test_a_sample_period_too_long_for_the_horizon_warns(tmp_path, run_cli):
    proc = run_cli(["check", "robot-deadzone", "--samples", "20", "--run", "0", "--set", "simulation.dt=0.2"], tmp_path)
    assert proc.returncode == 0, proc.stderr  # advisory: never a failure
    line = next(line for line in proc.stdout.splitlines() if " sampling " in line)
    assert line.startswith("WARN") and "50 samples over the 10 s horizon (fewer than 100)" in line
    assert proc.stdout.splitlines()[-1] == "all checks hold (3 N/A, 2 WARN)"  # and direction-patterns (N3: D = +-I)


def test_a_sample_period_too_long_for_the_reference_warns():
    loop, x0, t_final, _ = loop_of("robot-deadzone")
    fast = dataclasses.replace(loop, reference=Sinusoid(amplitude=[1.0, 0.0], omega=[400.0, 4000.0], phase=0.0,
                                                        offset=0.0, size=2))
    r = by_name(check_loop(fast, x0, t_final, 1e-3, **FAST))["sampling"]
    # channel 2 does not move: the period is channel 1's, 2 pi / 400 s = 15.7 samples of 1 ms
    assert r.verdict == "WARN" and "15.7 samples per period of the reference" in r.message
    assert r.evidence["samples_per_period"] == pytest.approx(2 * np.pi / 400 / 1e-3)
    r = by_name(check_loop(fast, x0, t_final, 1e-4, **FAST))["sampling"]
    assert r.verdict == "PASS" and r.evidence["samples_per_period"] == pytest.approx(157.08, abs=0.01)
    expression = dataclasses.replace(loop, reference=FunctionReference(log_reference))
    r = by_name(check_loop(expression, x0, t_final, 1e-3, **FAST))["sampling"]
    assert r.verdict == "PASS" and r.evidence["period"] is None  # no period known: the horizon alone


def test_the_sampling_check_reads_the_period_a_reference_declares():
    """Any reference declaring ``shortest_period`` (the protocol's member) is judged by it, not only
    a Sinusoid: a reference of one's own with a period of 10 samples warns."""
    from fuzzadapt.check import sampling_warning
    from fuzzadapt.protocols import Reference

    @pytree_dataclass
    class Square:
        period: float = static()

        def __call__(self, t):
            return jnp.sign(jnp.sin(2 * jnp.pi * t / self.period))[None]

        def shortest_period(self):
            return self.period

    assert isinstance(Square(0.01), Reference)
    assert "10 samples per period of the reference (0.01 s" in sampling_warning(Square(0.01), 10.0, 1e-3)
    assert sampling_warning(Square(1.0), 10.0, 1e-3) is None


def test_run_warns_of_a_sample_period_too_long(tmp_path, run_cli):
    proc = run_cli(["run", "robot-deadzone", "--t-final", "1", "--dt", "0.05", "--out", "OUT"], tmp_path)
    warning = proc.stderr.splitlines()[0]
    assert warning == ("fuzzadapt: warning: dt = 0.05 s leaves 20 samples over the 1 s horizon (fewer than 100): "
                       "the sampled loop is far from the paper's continuous-time one")
    assert (tmp_path / "OUT" / "robot-deadzone.csv").is_file()
    proc = run_cli(["run", "robot-deadzone", "--t-final", "0.1", "--out", "OUT", "--force"], tmp_path)
    assert proc.returncode == 0 and "warning" not in proc.stderr


# --- a controller kind of its own: the checks read its protocol, nothing else --------------------

@pytree_dataclass
class SignFeedback:
    """Not one of the paper's laws: ``v = -D S`` with D known, and one fuzzy system it declares
    under a key of its own (only to be checked)."""

    family = None
    has_nussbaum = False

    direction: jnp.ndarray
    shape: FuzzyApproximator
    relative_degrees: tuple = static()

    def initial_state(self):
        return {}

    def __call__(self, x, xd, state):
        return -self.direction * (xd - x)[::2], {}

    def advance(self, state, dstate, dt):
        return state

    def observe(self, x, xd, state):
        return {"S": (xd - x)[::2]}

    def health_bounds(self):
        return {}

    def known_direction(self):
        return self.direction

    def direction_search(self):
        return None

    def fuzzy_systems(self):
        return {"shape[0]": self.shape}

    def fuzzy_outside(self, x, xd, v):
        return self.shape.outside(x, (xd - x)[::2], v)

    def nonsmooth_terms(self):
        return ()


def test_a_new_controller_kind_is_checked_from_its_protocol():
    loop, x0, t_final, dt = loop_of("robot-deadzone")
    basis = GridBasis(lo=[-1.0, -3.0], hi=[1.0, 3.0], sets=(3, 3))
    for direction, verdict in (([1.0, 1.0], "PASS"), ([-1.0, 1.0], "FAIL")):
        controller = SignFeedback(jnp.asarray(direction), FuzzyApproximator(basis, ("x1", "x3")), (2, 2))
        assert isinstance(controller, Controller)
        results = by_name(check_loop(dataclasses.replace(loop, controller=controller), x0, t_final, dt, samples=50,
                                     run_seconds=0.01))
        assert results["lemma1"].verdict == verdict and results["lemma1"].evidence["controller_direction"] == direction
        assert results["lemma1"].assumption.endswith("3(a)")
        assert results["equal-slopes"].verdict == "N/A"
        # the domain: x1 and x3 from the declared system, the hull [-3, 3] for the others
        assert results["lemma1"].evidence["domain"]["lo"] == [-1.0, -3.0, -3.0, -3.0]
        assert set(results["coverage"].evidence["systems"]) == {"controller.shape[0]"}


# --- the Nussbaum gain's signs on the zeta interval (issue 22, point 1) ---------------------------------

@pytest.mark.parametrize("nussbaum, limit, warned", [
    ("N1", 1.5, True),    # z^2 cos z >= 0 on [-1.5, 1.5]: the search never sees N < 0
    ("N2", 1.5, True),    # both signs on [-1.5, 1.5], but positive on [0, 1.5] where zeta rises
    ("N3", 1.5, False),   # cos(pi z / 2) exp(z^2) < 0 beyond z = 1
    ("N1", None, False),  # no projection: the divergence bound 25 leaves both signs
])
def test_nussbaum_range_warns_when_n_has_one_sign(nussbaum, limit, warned):
    from fuzzadapt.check import PASS, WARN, check_nussbaum_range, nussbaum_warning

    sets = [f"controller.nussbaum={nussbaum!r}".replace("'", '"')]
    if limit is not None:
        sets.append(f"controller.modifications.zeta_limit={limit}")
    controller = build(load_scenario("robot-deadzone", sets))[0].controller
    result = check_nussbaum_range(controller)
    warning = nussbaum_warning(controller)
    assert (result.verdict == WARN) == warned == (warning is not None)
    if warned:
        assert warning.startswith(f"{nussbaum}(zeta) is never negative on the zeta interval")
        assert "N in [" in warning and "zeta_limit" in warning
    else:
        assert result.verdict == PASS and "takes both signs" in result.message


def test_nussbaum_range_is_na_without_a_nussbaum_gain():
    from fuzzadapt.check import NA, check_nussbaum_range

    data, label = scenario_data("robot-deadzone")
    controller_table = {k: v for k, v in data["controller"].items() if k not in ("nussbaum", "zeta0")}
    data["controller"] = controller_table | {"kind": "known-direction", "direction": [1.0, 1.0]}
    controller = build(parse_scenario(data, label))[0].controller
    assert check_nussbaum_range(controller).verdict == NA


def test_a_delay_above_its_declared_bound_fails_the_delay_check():
    from fuzzadapt.check.assumptions import check_delays_assumption

    def tau(t):
        return jnp.stack([0.5 + 0.2 * jnp.sin(t), 0.5 + 0.0 * t])

    ts = np.linspace(0.0, 10.0, 501)
    assert check_delays_assumption(FunctionDelay(tau, bound=0.8), ts).verdict == "PASS"
    r = check_delays_assumption(FunctionDelay(tau, bound=0.6), ts)
    assert r.verdict == "FAIL" and "exceeds the declared bound tau_max = 0.6" in r.message


def test_nussbaum_range_is_na_when_the_hysteresis_search_replaces_n():
    """With N1 and zeta_limit 1.5 the Nussbaum gain would never be negative (a warning above);
    the switching search's gain is +-switch_gain whatever zeta does."""
    from fuzzadapt.check import NA, check_nussbaum_range, nussbaum_warning

    sets = ['controller.nussbaum="N1"', "controller.modifications.zeta_limit=1.5",
            'controller.modifications.direction_search="hysteresis"', "controller.modifications.switch_gain=3.0"]
    controller = build(load_scenario("robot-deadzone", sets))[0].controller
    result = check_nussbaum_range(controller)
    assert result.verdict == NA and "+-3" in result.message
    assert nussbaum_warning(controller) is None


def test_commands_are_judged_against_the_actuator_s_limit():
    """issue 34: the check's own run's commands against [conditions] u_max, from every sample."""
    from fuzzadapt.check import check_scenario
    from fuzzadapt.config import load_scenario

    def commands(sets, run=2.0):
        results = check_scenario(load_scenario("robot-deadzone", sets), samples=200, run_seconds=run)
        return next(r for r in results if r.check == "commands")

    assert commands(()).verdict == "N/A" and "no [conditions] u_max" in commands(()).message
    sat = commands(("conditions.u_max=[20,20]",), run=4.0)
    assert sat.verdict == "WARN" and "input 1 sits at its limit longer than 20 %" in sat.message
    assert sat.evidence["sat_time"][0] > 0.2 and sat.evidence["peak_v"][0] > 20.0
    free = commands(("conditions.u_max=[1000,1000]",))
    assert free.verdict == "PASS" and "at the limit [0, 0] % of the window" in free.message
