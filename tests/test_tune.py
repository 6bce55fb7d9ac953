"""Tuning (fuzzadapt tune): the unit box, the cost against the campaign's, forward-mode gradients
against central differences, a gradient tuning that lowers the validation cost, CMA-ES trials
that fail with their reason, a killed tuning that resumes to the same best, the CLI end to end,
and bad input (exit 2, nothing written)."""

import math
import os
import shutil
import sqlite3
import subprocess
import sys
import types

import numpy as np
import pandas as pd
import pytest
from hypothesis import given
from hypothesis import strategies as st

import fuzzadapt.campaign as sweep
import fuzzadapt.tune as tune
from fuzzadapt.errors import ConfigError
from fuzzadapt.tune.gradient import check_differentiable
from fuzzadapt.tune.spec import Param

# the paper's robot at 1 kHz with a smooth law (tanh, no adaptation dead-zone): differentiable
SMOOTH = {
    "base": "robot-deadzone", "horizon": 1.0, "dt": 1.0e-3, "window": [0.5, 1.0],
    "set": {"controller.robust": "tanh", "controller.robust_width": 0.1},
    "params": {"controller.gamma1": {"low": 20.0, "high": 800.0, "log": True},
               "controller.k1": {"low": 0.5, "high": 20.0}},
    "train": {"random": {"samples": 2, "seed": 3, "plant.me": {"uniform": [1.5, 2.5]}}},
    "objective": {"cost": "ise + 1e-5 * energy + 1e-3 * tv"},
    "validate": {"horizon": 2.0, "random": {"samples": 2, "seed": 9, "plant.me": {"uniform": [1.5, 2.5]}}},
}


@given(st.floats(0.0, 1.0), st.booleans())
def test_unit_box_round_trip(u, log):
    prm = Param("controller.k1", 0.5, 20.0, log)
    value = prm.from_unit(u)
    assert prm.low <= value <= prm.high * (1 + 1e-15)
    assert math.isclose(prm.to_unit(value), u, abs_tol=1e-12)
    h = 1e-6
    if h <= u <= 1 - h:
        numeric = (prm.from_unit(u + h) - prm.from_unit(u - h)) / (2 * h)
        assert math.isclose(prm.dvalue_du(u), numeric, rel_tol=1e-6)


def test_cost_is_the_campaigns_metrics_through_the_formula(tmp_path):
    spec = tune.load_tune_spec(SMOOTH)
    values = {"controller.gamma1": 200.0, "controller.k1": 3.0}
    cost, _ = tune.cost_and_gradient(spec, values)
    table = sweep.run({"base": "robot-deadzone", "horizon": 1.0, "dt": 1.0e-3, "window": [0.5, 1.0],
                       "grid": {"controller.robust": ["tanh"], "controller.robust_width": [0.1],
                                "controller.gamma1": [200.0], "controller.k1": [3.0]},
                       "random": SMOOTH["train"]["random"]}, workers=1, progress=False)
    by_hand = np.mean(table["ise"] + 1e-5 * table["energy"] + 1e-3 * table["tv"])
    assert math.isclose(cost, by_hand, rel_tol=1e-12)


def test_gradient_agrees_with_central_differences():
    """The issue's check: a 2 s tanh run of the robot, relative 1e-4 (the cost has kinks where a
    sample crosses the dead-zone's corners, so the difference step is small: 1e-6 relative)."""
    spec = tune.load_tune_spec(SMOOTH | {"horizon": 2.0, "window": [1.0, 2.0], "train": {}})
    values = {"controller.gamma1": 150.0, "controller.k1": 4.0}
    _, gradient = tune.cost_and_gradient(spec, values)
    for path, value in values.items():
        h = 1e-6 * value
        plus, _ = tune.cost_and_gradient(spec, values | {path: value + h})
        minus, _ = tune.cost_and_gradient(spec, values | {path: value - h})
        fd = (plus - minus) / (2 * h)
        assert gradient[path] == pytest.approx(fd, rel=1e-4), path


def test_gradient_refuses_a_switching_law():
    with pytest.raises(ConfigError, match=r"controller.robust = \"sign\".*tanh"):
        tune.cost_and_gradient(SMOOTH | {"set": {}})
    with pytest.raises(ConfigError, match="modifications.deadzone"):
        tune.cost_and_gradient(SMOOTH | {"set": SMOOTH["set"] | {"controller.modifications.deadzone": [0.01, 0.01]}})


def test_gradient_asks_the_controller_for_its_switches():
    """A controller kind of its own says where its law switches (its protocol's nonsmooth_terms):
    the gradient method needs nothing else of it."""
    class Law:
        def __init__(self, terms):
            self.terms = terms

        def nonsmooth_terms(self):
            return self.terms

    check_differentiable(types.SimpleNamespace(controller=Law(())))
    with pytest.raises(ConfigError, match=r"but mine has controller.schedule = \[1, 2\] \(a lookup table\); "
                                          r"controller.clip = 3 \(a saturation\); or use --method cmaes"):
        check_differentiable(types.SimpleNamespace(controller=Law(("schedule = [1, 2] (a lookup table)",
                                                                   "clip = 3 (a saturation)"))), "mine")


def test_gradient_tuning_lowers_the_validation_cost():
    spec = SMOOTH | {"horizon": 2.0, "window": [1.0, 2.0]}  # trained on the validation's horizon
    result = tune.run(spec, trials=4, method="gradient", progress=False)
    trials = result.trials
    assert list(trials["step"]) == [0, 1, 2, 3] and (trials["state"] == "COMPLETE").all()
    assert result.best_value < trials["value"].iloc[0]
    tuned, base = result.validation[0], result.validation[1]
    assert tuned["config"] == "tuned" and base["config"].startswith("base")
    # the base is the paper's Sign law; the start of the search is the same values with tanh
    start = tune.run(spec, trials=1, method="gradient", progress=False).validation[0]
    assert tuned["bounded"] == tuned["runs"] == 2
    assert tuned["mean_cost"] < start["mean_cost"]


# --- CMA-ES, the store, resuming -----------------------------------------------------------------

CMA_SPEC = '''base = "robot-deadzone-robust-1khz"
horizon = 1.2
dt = 1.0e-3
window = [0.7, 1.2]
population = 4
seed = 5
trials = 8
[params]
"controller.gamma1" = { low = 20.0, high = 5000.0, log = true }
"controller.k1" = { low = 1.0, high = 30.0, log = true }
[train]
grid = { "plant.direction" = [1, -1] }
[objective]
cost = "ise + 1e-5 * energy"
[constraints]
max_v = 60.0
[validate]
horizon = 1.2
'''


@pytest.fixture(scope="module")
def cma_run(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("tune")
    (tmp / "spec.toml").write_text(CMA_SPEC)
    result = tune.run(tmp / "spec.toml", tmp / "whole", workers=1, progress=False)
    return tmp, result


def test_cmaes_trials_are_stored_with_their_reasons(cma_run):
    tmp, result = cma_run
    trials = pd.read_parquet(tmp / "whole" / "trials.parquet")
    assert len(trials) == 8 and list(trials["generation"]) == [0] * 4 + [1] * 4
    failed = trials[trials["state"] == "FAIL"]
    assert len(failed) >= 1  # gamma1 up to 5000 breaks the loop or its limit on |v|
    assert failed["reason"].str.contains("diverged|exceeds its bound").all()
    assert trials.loc[trials["state"] == "COMPLETE", "value"].min() == result.best_value
    text = (tmp / "whole" / "tuned.toml").read_text()
    assert "gamma1 = [" in text and "# tuned in [20, 5000] (log)" in text
    md = (tmp / "whole" / "tune.md").read_text()
    assert "## Validation" in md and "| tuned |" in md


def test_tuned_toml_runs_as_it_is(cma_run, tmp_path):
    tmp, result = cma_run
    proc = subprocess.run([sys.executable, "-m", "fuzzadapt.cli", "run", str(tmp / "whole" / "tuned.toml"),
                           "--t-final", "0.2", "--out", str(tmp_path)], capture_output=True, text=True, timeout=300,
                          env=dict(os.environ, JAX_PLATFORMS="cpu"))
    assert proc.returncode == 0, proc.stderr
    from fuzzadapt.config import load_scenario

    scenario = load_scenario(tmp / "whole" / "tuned.toml")
    assert scenario.controller.gamma1 == [pytest.approx(result.best["controller.gamma1"])] * 2
    assert scenario.simulation.dt == 1.0e-3


def test_resumed_tuning_continues_to_the_same_best(cma_run):
    tmp, result = cma_run
    first = tune.run(tmp / "spec.toml", tmp / "parts", trials=3, workers=1, progress=False)  # inside generation 0
    assert first.facts["trials"] == 3
    again = tune.run(tmp / "spec.toml", tmp / "parts", workers=1, progress=False)
    assert again.facts["computed"] == 5 and again.facts["trials"] == 8
    timing = ["number", "wall_s"]
    pd.testing.assert_frame_equal(again.trials.drop(columns=timing), result.trials.drop(columns=timing))
    assert again.best == result.best


def _stored(db):
    if not db.exists():
        return 0
    try:
        with sqlite3.connect(db) as con:
            return con.execute("select count(*) from trials").fetchone()[0]
    except sqlite3.Error:
        return 0


def test_killed_tuning_resumes_from_its_trials(cma_run, tmp_path, killed_cli):
    tmp, result = cma_run
    out = tmp_path / "OUT"
    cmd, env = killed_cli(["tune", tmp / "spec.toml", "--out", out, "--workers", "1"],
                          lambda: _stored(out / "tune.db") >= 2)
    killed_at = _stored(out / "tune.db")
    assert 2 <= killed_at < 8, killed_at
    resumed = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=300)
    assert resumed.returncode == 0, resumed.stderr
    trials = pd.read_parquet(out / "trials.parquet")
    assert len(trials) == 8 and list(trials["number"]) == list(range(8))
    assert trials["value"].min() == result.best_value
    assert f"best training cost {result.best_value:.6g} after 8 trials" in resumed.stdout


def _damage_db(db, point):
    """``header``: the file's first 16 bytes zeroed (SQLite: "file is not a database"); ``index``:
    the page of an index no read of the trials uses zeroed ("database disk image is malformed")."""
    data = bytearray(db.read_bytes())
    if point == "header":
        data[:16] = bytes(16)
    else:
        size = int.from_bytes(data[16:18], "big")
        con = sqlite3.connect(db)
        (page,), = con.execute("select rootpage from sqlite_master where name = "
                               "'sqlite_autoindex_trial_heartbeats_1'").fetchall()
        con.close()
        data[(page - 1) * size:page * size] = bytes(size)
    db.write_bytes(bytes(data))


@pytest.mark.parametrize("point", ["index", "header"])
def test_a_damaged_trial_storage_is_read_back_or_computed_again(cma_run, tmp_path, run_cli, point):
    """A damaged tune.db: one line says so and what could be read back (all 8 trials when only an
    index is damaged; none when the header is); the tuning resumes to the same trials."""
    tmp, result = cma_run
    out = tmp_path / "OUT"
    shutil.copytree(tmp / "whole", out)
    _damage_db(out / "tune.db", point)
    budget = 8 if point == "index" else 2  # what nothing read back costs: 2 trials computed again
    proc = run_cli(["tune", str(tmp / "spec.toml"), "--out", str(out), "--workers", "1", "--trials", str(budget)],
                   tmp_path)
    assert proc.returncode == 0 and "Traceback" not in proc.stderr, proc.stderr
    notes = [line for line in proc.stderr.splitlines() if line.startswith("fuzzadapt: note: ")]
    assert len(notes) == 1 and f"`{out / 'tune.db'}` is damaged" in notes[0], proc.stderr
    assert ("8 trials read back" if point == "index" else "no trial could be read") in notes[0]
    assert (out / "tune.db.damaged").is_file() and _stored(out / "tune.db") == budget
    same = ["state", "value", "controller.gamma1", "controller.k1", "generation", "member", "reason"]
    pd.testing.assert_frame_equal(pd.read_parquet(out / "trials.parquet")[same], result.trials.head(budget)[same])


def test_a_population_is_one_campaign_on_any_engine():
    """CMA-ES's first generation judged in this process and as one vmapped batch: the same costs to
    rounding on a smooth law (a switching law may flip a decision: docs/campaigns.md)."""
    # the trials compared here are the training runs; the validation that each tune.run ends with
    # (its held-out runs, SMOOTH's 2 s over 2 draws, on either engine) takes no part in the check:
    # one shorter held-out run keeps that step (and the batched engine's validation) exercised
    spec = SMOOTH | {"population": 4, "seed": 1,
                     "validate": {"horizon": 1.0, "window": [0.5, 1.0],
                                  "random": {"samples": 1, "seed": 9, "plant.me": {"uniform": [1.5, 2.5]}}}}
    inline = tune.run(spec, trials=4, workers=1, progress=False).trials
    batched = tune.run(spec, trials=4, batch=8, progress=False).trials
    # measured: 3e-10 and below, but 4.6e-6 for the candidate at k1's lower bound (cost 34, an
    # oscillating loop that amplifies rounding over the run)
    np.testing.assert_allclose(batched["value"], inline["value"], rtol=1e-5)
    assert list(batched["controller.k1"]) == list(inline["controller.k1"])  # the same asks


def test_another_spec_in_the_same_folder_is_refused(cma_run, run_cli):
    tmp, _ = cma_run
    (tmp / "other.toml").write_text(CMA_SPEC.replace("seed = 5", "seed = 6"))
    before = sorted(p.name for p in (tmp / "whole").iterdir())
    proc = run_cli(["tune", "other.toml", "--out", "whole", "--workers", "1"], tmp)
    assert proc.returncode == 2 and "another spec" in proc.stderr and "--force" in proc.stderr
    assert sorted(p.name for p in (tmp / "whole").iterdir()) == before


# --- bad input ----------------------------------------------------------------------------------

BAD = {
    "unknown-path": ('"controller.gama1" = { low = 1.0, high = 2.0 }', "controller.gama1"),
    "not-numeric": ('"controller.robust" = { low = 1.0, high = 2.0 }', "not a numeric value"),
    "bounds-order": ('"controller.k1" = { low = 5.0, high = 1.0 }', "wrong order"),
    "log-nonpositive": ('"controller.k1" = { low = 0.0, high = 1.0, log = true }', "log = true needs low > 0"),
    "unknown-metric": ('"controller.k1" = { low = 1.0, high = 2.0 }\n"controller.gamma1" = { low = 1.0, high = 2.0 }'
                       '\n[objective]\ncost = "ise + chatter"', "chatter"),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_tuning_spec_exits_2_and_writes_nothing(tmp_path, case, run_cli):
    body, named = BAD[case]
    (tmp_path / "spec.toml").write_text('base = "robot-deadzone"\nhorizon = 1.0\n[params]\n' + body + "\n")
    proc = run_cli(["tune", "spec.toml", "--out", "OUT", "--workers", "1"], tmp_path)
    assert proc.returncode == 2, proc.stderr
    assert named in proc.stderr and "Traceback" not in proc.stderr
    assert not (tmp_path / "OUT").exists()


OPTIONS = {
    "no-trials": (["--trials", "0"], "--trials must be >= 1"),
    "gradient-workers": (["--method", "gradient", "--workers", "2"], "drop --workers"),
    "bad-storage": (["--storage", "nosuchdb://x/y"], "--storage: cannot open"),
}


@pytest.mark.parametrize("case", sorted(OPTIONS))
def test_bad_tune_option_exits_2_and_writes_nothing(tmp_path, case, run_cli):
    args, named = OPTIONS[case]
    (tmp_path / "spec.toml").write_text(CMA_SPEC)
    proc = run_cli(["tune", "spec.toml", "--out", "OUT", *args], tmp_path)
    assert proc.returncode == 2, proc.stderr
    assert named in proc.stderr and "Traceback" not in proc.stderr
    assert not (tmp_path / "OUT").exists()


def test_gradient_on_sign_law_exits_2_and_writes_nothing(tmp_path, run_cli):
    (tmp_path / "spec.toml").write_text('base = "robot-deadzone"\nhorizon = 1.0\n[params]\n'
                                        '"controller.k1" = { low = 1.0, high = 5.0 }\n')
    proc = run_cli(["tune", "spec.toml", "--out", "OUT", "--method", "gradient"], tmp_path)
    assert proc.returncode == 2 and "tanh" in proc.stderr and "Traceback" not in proc.stderr
    assert not (tmp_path / "OUT").exists()


def test_shipped_tuning_specs_parse():
    names = tune.tune_spec_names()
    assert {"tune-robot-deadzone-1khz", "tune-pendulums-deadzone-1khz"} <= set(names)
    for name in names:
        spec = tune.load_tune_spec(name)
        assert spec.params and spec.validate["horizon"] == 120.0
