"""Hostile and extreme campaign specs (issue 23): every run is judged before the output folder is
made, the limits hold before anything is allocated, and the message names the spec and the key."""

import pytest

BASE = 'base = "robot-deadzone"\n'
GRID = '[grid]\n"controller.k1" = [2.0, 3.0]\n'


@pytest.mark.parametrize("text, words", [
    (BASE + "horizon = 0.0105\n" + GRID, ["`horizon`", "record intervals"]),
    (BASE + "horizon = 0.1\ndt = 3e-4\n" + GRID, ["record_dt", "whole number of steps"]),
    ('base = "delay-deadzone"\nhorizon = 0.1\n[grid]\n"delay.mean" = [[1.0, 1.0], [-2.0, -2.0]]\n', ["delay"]),
    (BASE + 'horizon = 0.1\n[[cases]]\nname = "good"\n[[cases]]\nname = "bad"\n'
     'set = { "simulation.record_dt" = 0.0015 }\n', ["case `bad`", "record"]),
    (BASE + "horizon = 1e-320\n" + GRID, ["horizon"]),
    (BASE + "horizon = 1e308\n" + GRID, ["steps", "FUZZADAPT_MAX_STEPS"]),
    (BASE + '[random]\nsamples = 2\nseed = 18446744073709551616\n"plant.me" = { uniform = [1.0, 2.0] }\n',
     ["random.seed"]),
    (BASE + '[random]\nsamples = 1000000000\n"plant.me" = { uniform = [1.0, 2.0] }\n', ["FUZZADAPT_MAX_RUNS"]),
    (BASE + '[random]\nsamples = 4611686018427387904\n"plant.me" = { uniform = [1.0, 2.0] }\n',
     ["FUZZADAPT_MAX_RUNS"]),
])
def test_a_bad_spec_is_refused_before_its_folder_is_made(tmp_path, run_cli, text, words):
    (tmp_path / "spec.toml").write_text(text)
    proc = run_cli(["sweep", "spec.toml", "--out", "DIR", "--workers", "1"], tmp_path)
    assert proc.returncode == 2, (proc.stdout, proc.stderr)
    line = proc.stderr.strip()
    assert len(line.splitlines()) == 1 and "Traceback" not in line
    assert "spec.toml" in line
    for word in words:
        assert word in line
    assert not (tmp_path / "DIR").exists()


def test_the_corrected_spec_then_runs(tmp_path, run_cli):
    (tmp_path / "spec.toml").write_text(BASE + "horizon = 0.0105\n" + GRID)
    assert run_cli(["sweep", "spec.toml", "--out", "DIR", "--workers", "1"], tmp_path).returncode == 2
    (tmp_path / "spec.toml").write_text(BASE + "horizon = 0.05\n" + GRID)
    proc = run_cli(["sweep", "spec.toml", "--out", "DIR", "--workers", "1"], tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert (tmp_path / "DIR" / "sweep.parquet").is_file()
    import json

    manifest = json.loads((tmp_path / "DIR" / "manifest.json").read_text())
    assert {"sweep.parquet", "sweep.json", "sweep.md"} <= set(manifest["outputs"])
