"""``fuzzadapt study``: the grid, its outputs, and resuming an interrupted study."""

import json
import shutil
import subprocess
import sys

import pandas as pd
import pytest

from fuzzadapt.studies.study import NUSSBAUM, OPTIONS, grid, key, study_spec

pytestmark = pytest.mark.slow


def test_full_grid_covers_every_axis():
    runs = grid()
    assert {r[0] for r in runs} == {"robot-deadzone", "robot-backlash", "delay-deadzone", "delay-backlash"}
    assert {r[1] for r in runs} == {1, -1, (1, -1), (-1, 1)}  # every sign pattern of D for p = 2
    assert {r[2] for r in runs} == set(NUSSBAUM)
    assert {r[3] for r in runs} == set(OPTIONS)
    assert {r[4] for r in runs} == {1e-4, 1e-3}
    assert len(runs) == 4 * 4 * 3 * 5 * 2 and len({key(r) for r in runs}) == len(runs)
    assert {r[1] for r in grid(quick=True)} == {1, -1}
    assert key(("robot-deadzone", (1, -1), "N3", "paper", 1e-3)) == "robot-deadzone_pn_N3_paper_dt0.001"


def test_cases_apply_direction_nussbaum_and_option():
    from fuzzadapt.campaign import plan
    from fuzzadapt.campaign.runs import prepare
    from fuzzadapt.config import parse_scenario

    spec = study_spec(horizon=30.0)
    settings, runs, _ = plan(spec)

    def scenario(case, direction, nussbaum):
        run = next(r for r in runs if r.case == case and dict(r.values) == {"plant.direction": direction,
                                                                          "controller.nussbaum": nussbaum})
        return parse_scenario(prepare(settings[case], run.values)[3], case)

    s = scenario("robot-backlash_smooth_dt0.001", [-1, -1], "N2")
    assert list(s.plant.direction) == [-1, -1] and s.controller.nussbaum == "N2"
    mixed = scenario("robot-backlash_smooth_dt0.001", [1, -1], "N2")
    assert list(mixed.plant.direction) == [1, -1]
    assert s.controller.robust == "tanh" and s.simulation.dt == 1e-3 and s.simulation.t_final == 30.0
    assert s.actuator.kind == "backlash"
    paper = scenario("delay-deadzone_paper_dt0.0001", [1, 1], "N3")
    assert paper.controller.robust == "sign" and paper.controller.modifications.deadzone == 0.0
    recommended = scenario("robot-deadzone_recommended_dt0.001", [1, 1], "N3")
    assert recommended.controller.robust_width == 0.2  # robot-deadzone-robust-1khz


def _study(out, *extra):
    # one process (--workers 1: the runs inline): the suite's other worker has the second core, and
    # the engines are held equal to each other in test_campaign
    return subprocess.run([sys.executable, "-m", "fuzzadapt.cli", "study", "--quick", "--workers", "1", "--out", str(out),
                           *extra], capture_output=True, text=True, timeout=900)


def test_quick_study_writes_outputs_and_resumes(tmp_path):
    out = tmp_path / "study"
    proc = _study(out)
    assert proc.returncode == 0, proc.stderr
    rows = json.loads((out / "study.json").read_text())
    assert len(rows) == len(grid(quick=True))
    # measured (docs/robustness.md): the paper's laws diverge on the reversed robot within half a
    # second at either step and at 1 kHz in the paper's direction (at 1.6 s); at 10 kHz in the
    # paper's direction they drift to divergence only after 26 s, beyond this 20 s horizon; the
    # recommended configuration stays bounded everywhere
    expected = {key(("robot-deadzone", d, "N3", o, dt)): o == "recommended" or (d == 1 and dt == 1e-4)
                for d in (1, -1) for o in ("paper", "recommended") for dt in (1e-4, 1e-3)}
    assert {r["key"]: r["bounded"] for r in rows} == expected
    for r in rows:
        if r["bounded"]:
            assert r["diverged_at"] is None and r["message"] == "completed"
            # max |e| over [10, 20] s, measured 1.9e-3 to 6.0e-3 (paper's direction), 1.2e-2 and 1.4e-2
            # (reversed: the direction search is still settling)
            assert r["t_end"] == pytest.approx(20.0) and r["max_e_last"] < 2e-2
        else:
            assert "diverged at t =" in r["message"] and r["max_e_last"] is None
            assert r["diverged_at"] < (0.5 if r["direction"] < 0 else 2.0)
    assert (out / "outcome-map.png").stat().st_size > 5_000
    text = (out / "study.md").read_text()
    assert "option `paper`" in text and "option `recommended`" in text
    # an interrupted study: drop one run from the campaign's table; only that one runs again
    table = pd.read_parquet(out / "sweep.parquet")
    table.iloc[1:].to_parquet(out / "sweep.parquet", index=False)
    shutil.rmtree(out / "parts")  # the run lost from the whole store (its parts hold every run too)
    proc = _study(out)
    assert proc.returncode == 0, proc.stderr
    assert "(1 computed" in proc.stdout

    def results(rows):  # everything but the wall-clock time
        return [{k: v for k, v in r.items() if k != "run_s"} for r in rows]

    assert results(json.loads((out / "study.json").read_text())) == results(rows)  # deterministic
