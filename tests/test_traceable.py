"""Every run traceable (issue 16): the resolved scenario and the manifest in each output folder, no
silent overwrite, the tables a file takes from a base of another plant kind said, `fuzzadapt
show` with each value's origin, and a tuning that fails its validation exits 1."""

import hashlib
import json

import numpy as np
import pytest

from fuzzadapt.config.origins import inherited_tables, origins, show_text
from fuzzadapt.tune import failed_by_cause, validation_failure

HELI = """base = "robot-deadzone"
name = "heli"
title = "a two-output plant from equations"

[plant]
kind = "equations"
states = [["th", "dth"], ["ps", "dps"]]
params = { a = 1.0, b = 2.0 }
F = ["-a*sin(th)", "-b*dps"]
G = [["1.0", "0.1"], ["0.1", "1.0"]]
x0 = [0.5, 0.0, 0.5, 0.0]
"""


@pytest.fixture
def cli(run_cli, tmp_path):
    """``cli(args) -> (exit code, stdout, stderr)`` in this process, from ``tmp_path``."""
    def call(args):
        proc = run_cli(args, tmp_path)
        return proc.returncode, proc.stdout, proc.stderr
    return call


@pytest.fixture
def heli(tmp_path):
    path = tmp_path / "heli.toml"
    path.write_text(HELI)
    return path


def test_run_writes_the_resolved_scenario_and_a_manifest(heli, tmp_path, cli):
    out = tmp_path / "OUT"
    code, stdout, stderr = cli(["run", str(heli), "--t-final", "0.2", "--set", "controller.k1=[3, 3]",
                                    "--out", str(out)])
    assert code == 0, stderr
    names = sorted(p.name for p in out.iterdir())
    assert names == ["heli.csv", "heli.manifest.json", "heli.png", "heli.resolved.toml"]
    manifest = json.loads((out / "heli.manifest.json").read_text())
    assert manifest["overrides"] == ["controller.k1=[3, 3]"]
    for key in ("fuzzadapt_version", "jax_version", "platform", "command", "started", "wall_s", "git_commit"):
        assert key in manifest
    for name, digest in manifest["outputs"].items():
        assert hashlib.sha256((out / name).read_bytes()).hexdigest() == digest
    assert sorted(manifest["outputs"]) == ["heli.csv", "heli.png", "heli.resolved.toml"]
    # the resolved scenario runs as it is, to the same numbers
    again = tmp_path / "AGAIN"
    code, _, stderr = cli(["run", str(out / "heli.resolved.toml"), "--out", str(again)])
    assert code == 0, stderr
    first = np.loadtxt(out / "heli.csv", delimiter=",", skiprows=1)
    second = np.loadtxt(again / "heli.csv", delimiter=",", skiprows=1)
    assert np.array_equal(first, second)
    assert "base" not in (out / "heli.resolved.toml").read_text().split("\n", 3)[3]


def test_a_run_never_overwrites_silently(tmp_path, cli):
    out = tmp_path / "OUT"
    args = ["run", "robot-deadzone", "--t-final", "0.1", "--out", str(out)]
    assert cli(args)[0] == 0
    before = {p.name: p.stat().st_mtime_ns for p in out.iterdir()}
    code, _, stderr = cli(args)
    assert code == 2 and "--force" in stderr and len(stderr.strip().splitlines()) == 1
    assert {p.name: p.stat().st_mtime_ns for p in out.iterdir()} == before
    code, _, stderr = cli(args + ["--force"])
    assert code == 0, stderr
    # another scenario may share the folder
    assert cli(["run", "robot-backlash", "--t-final", "0.1", "--out", str(out)])[0] == 0


def test_tables_from_a_base_of_another_plant_kind_are_said(heli, tmp_path, cli):
    assert inherited_tables(str(heli)) == ("robot-deadzone", ["simulation", "actuator", "reference", "controller"])
    assert inherited_tables("robot-deadzone-robust") is None  # the same plant kind: nothing to say
    code, _, stderr = cli(["run", str(heli), "--t-final", "0.1", "--out", str(tmp_path / "OUT")])
    assert code == 0
    assert "note: simulation, actuator, reference, controller from robot-deadzone" in stderr


def test_show_gives_each_value_its_origin(heli):
    data, _, found = origins(str(heli), ["controller.gamma1=[10, 10]"])
    assert found[("plant", "kind")] == f"{heli}:6"
    assert found[("plant", "F")] == f"{heli}:9"
    assert found[("controller", "gamma1")] == "--set controller.gamma1=[10, 10]"
    assert found[("actuator", "b_r")].startswith("robot-deadzone.toml:")
    assert data["controller"]["gamma1"] == [10, 10]
    text = show_text(str(heli))
    assert 'plant.kind = "equations"  # ' in text and "controller.k1 = [2.0, 2.0]  # robot-deadzone.toml:" in text


def test_show_cli(heli, cli):
    code, stdout, _ = cli(["show", str(heli), "--set", "controller.k1=[3, 3]"])
    assert code == 0
    assert "controller.k1 = [3, 3]  # --set controller.k1=[3, 3]" in stdout
    code, _, stderr = cli(["show", str(heli), "--set", "controller.k9=1"])
    assert code == 2 and "k9" in stderr


class _Trial:
    def __init__(self, value, cause=None):
        self.value, self.user_attrs = value, {} if cause is None else {"cause": cause}


class _Result:
    def __init__(self, reason):
        self.validation = [{"config": "tuned", "reason": reason}, {"config": "base", "reason": ""}]


def test_tuning_failures_are_counted_by_cause_and_a_failed_validation_is_said():
    trials = [_Trial(1.0), _Trial(None, "diverged"), _Trial(None, "max_v over its bound"), _Trial(None, "diverged"),
              _Trial(None)]
    assert failed_by_cause(trials) == {"diverged": 2, "max_v over its bound": 1, "failed": 1}
    assert validation_failure(_Result("")) is None
    line = validation_failure(_Result("max_v = 33.6 exceeds its bound 24"))
    assert line == "validation: the tuned values fail on the held-out conditions: max_v = 33.6 exceeds its bound 24"


def test_a_singular_g_is_said_before_the_run_starts(heli, tmp_path, cli):
    singular = tmp_path / "singular.toml"
    singular.write_text(HELI.replace('G = [["1.0", "0.1"], ["0.1", "1.0"]]', 'G = [["0", "0"], ["0", "1.0"]]')
                        .replace('name = "heli"', 'name = "singular"'))
    code, _, stderr = cli(["run", str(singular), "--t-final", "0.05", "--out", str(tmp_path / "OUT")])
    assert code in (0, 1)
    assert "warning: G(x0) has the leading principal minor Delta_1 = 0: Lemma 1 does not hold at x(0)" in stderr
