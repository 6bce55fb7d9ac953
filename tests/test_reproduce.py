"""``fuzzadapt reproduce`` end to end, as ``make demo`` runs it (the four paper scenarios)."""

import json
import subprocess
import sys

import pytest

pytestmark = pytest.mark.slow

#: one scenario of each example (the backlash ones differ in the actuator only: `make demo` runs all four,
#: test_paper_examples holds each to the paper's claims)
REPRODUCED = ["delay-deadzone", "robot-deadzone"]


def test_reproduce_writes_figures_csvs_metrics_and_report(tmp_path):
    out = tmp_path / "results"
    only = [arg for name in REPRODUCED for arg in ("--only", name)]
    proc = subprocess.run([sys.executable, "-m", "fuzzadapt.cli", "reproduce", "--out", str(out), *only],
                          capture_output=True, text=True, cwd=tmp_path, timeout=600)
    assert proc.returncode == 0, proc.stderr
    for name in REPRODUCED:
        assert (out / f"{name}.png").stat().st_size > 10_000
        assert (out / f"{name}.csv").stat().st_size > 100_000
    metrics = json.loads((out / "metrics.json").read_text())
    assert sorted(k for k in metrics if k != "delay_sensitivity") == REPRODUCED
    for name in REPRODUCED:
        assert metrics[name]["success"] is True
        assert metrics[name]["e0"] == pytest.approx([0.5, 0.5])
    rows = metrics["delay_sensitivity"]
    assert {tuple(r["tau"])[0] for r in rows} >= {0.1, 1.0, 2.0}
    assert len({tuple(r["x0"]) for r in rows}) == 2
    report = (out / "report.md").read_text()
    for name in REPRODUCED:
        assert f"| {name} |" in report
    assert "sensitivity" in report
    assert "| robot-deadzone-reversed | [-1, -1] | the same at all sampled states |" in report
    assert not list(out.glob(".tmp-*"))  # atomic writes leave no temporary files


def test_reproduce_only_one_and_unknown_name(tmp_path):
    out = tmp_path / "r"
    proc = subprocess.run([sys.executable, "-m", "fuzzadapt.cli", "reproduce", "--out", str(out), "--only", "nope"],
                          capture_output=True, text=True, cwd=tmp_path)
    assert proc.returncode == 2
    assert "--only" in proc.stderr and "Traceback" not in proc.stderr
    assert not out.exists()
    proc = subprocess.run([sys.executable, "-m", "fuzzadapt.cli", "reproduce", "--out", str(out), "--only",
                           "robot-backlash"], capture_output=True, text=True, cwd=tmp_path, timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert sorted(p.name for p in out.iterdir()) == ["manifest.json", "metrics.json", "report.md", "robot-backlash.csv",
                                                     "robot-backlash.png", "robot-backlash.resolved.toml"]
