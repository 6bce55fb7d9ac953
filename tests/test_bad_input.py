"""Bad input writes nothing, for every command: exit code 2, one line naming the problem, no
traceback, and the output folder never created.

The CLI's entry point is called in-process (``fuzzadapt.cli.main``, the function the
``fuzzadapt`` script runs), so the many cases stay fast; ``test_cli`` runs it in subprocesses.
"""


import pytest




def _bad_file(tmp_path, body, name="bad.toml"):
    path = tmp_path / name
    path.write_text(body)
    return str(path)


CASES = {
    "run-unknown-scenario": (["run", "no-such-scenario"], "no-such-scenario"),
    "run-negative-t-final": (["run", "robot-deadzone", "--t-final", "-1"], "--t-final"),
    "run-nan-dt": (["run", "robot-deadzone", "--dt", "nan"], "--dt"),
    "run-record-mismatch": (["run", "robot-deadzone", "--t-final", "1.0005"], "t_final"),
    "run-bad-value": (["run", "{bad}"], "controller.k1"),
    "run-bad-build": (["run", "{unbuildable}"], "b_r"),
    "reproduce-only": (["reproduce", "--only", "robot-deadzone-robust"], "--only"),
    "study-horizon": (["study", "--horizon", "-1"], "--horizon"),
    "study-workers": (["study", "--quick", "--workers", "0"], "--workers"),
    "study-docs": (["study", "--quick", "--docs", "{missing}"], "--docs"),
    "long-runs-horizon": (["long-runs", "--horizon", "0"], "--horizon"),
    "long-runs-workers": (["long-runs", "--workers", "-2"], "--workers"),
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_bad_input_exits_2_and_writes_nothing(tmp_path, case, run_cli):
    args, named = CASES[case]
    files = {
        "{bad}": _bad_file(tmp_path, 'base = "robot-deadzone"\n[controller]\nk1 = "two"\n'),
        "{unbuildable}": _bad_file(tmp_path, 'base = "robot-deadzone"\n[actuator]\nb_r = -1.0\n', "unbuildable.toml"),
        "{missing}": str(tmp_path / "missing.md"),
    }
    args = [files.get(a, a) for a in args]
    out = tmp_path / "OUT"
    before = sorted(p.name for p in tmp_path.iterdir())
    proc = run_cli([*args, "--out", str(out)], tmp_path)
    assert proc.returncode == 2, (proc.returncode, proc.stdout, proc.stderr)
    assert "Traceback" not in proc.stderr
    assert named in proc.stderr, proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1, proc.stderr
    assert not out.exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == before


def test_list_with_an_unknown_option_exits_2(tmp_path, run_cli):
    proc = run_cli(["list", "--colour"], tmp_path)
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    assert "--colour" in proc.stderr


# a misspelt key: the closest name the table allows (difflib), as for a misspelt --set path
MISSPELT = {
    "scenario-key": (["run", "{file}"], 'base = "robot-deadzone"\n[controller]\ngama1 = [1.0, 1.0]\n',
                     "bad.toml: controller.gama1: unknown key; did you mean `gamma1`?"),
    "scenario-section": (["run", "{file}"], 'base = "robot-deadzone"\n[simulaton]\ndt = 1e-3\n',
                         "simulaton: unknown key; did you mean `simulation`?"),
    "scenario-kind-table": (["run", "{file}"], 'base = "delay-deadzone"\n[delay]\namplitud = [0.1, 0.1]\n',
                            "delay.amplitud: unknown key; did you mean `amplitude`?"),
    "scenario-no-match": (["run", "{file}"], 'base = "robot-deadzone"\n[controller]\nzzzz = 1.0\n',
                          "controller.zzzz: unknown key (keys there: fuzzy, gamma0, gamma1,"),
    "set-path": (["run", "robot-deadzone", "--set", "controller.gama1=3"], None,
                 "unknown key `gama1` in [controller] (keys there: fuzzy,"),
    "sweep-key": (["sweep", "{file}"], 'base = "robot-deadzone"\nhorizn = 2.0\n[grid]\n"plant.direction" = [1]\n',
                  "bad.toml: horizn: unknown key; did you mean `horizon`?"),
    "sweep-random-key": (["sweep", "{file}"], 'base = "robot-deadzone"\n[random]\nsampels = 2\n'
                         '"plant.me" = { uniform = [1.0, 2.0] }\n', "random.sampels: unknown key; did you mean `samples`?"),
    "sweep-distribution": (["sweep", "{file}"], 'base = "robot-deadzone"\n[random]\nsamples = 2\n'
                           '"plant.me" = { unifrom = [1.0, 2.0] }\n',
                           'random."plant.me".unifrom: unknown key; did you mean `uniform`?'),
    "tune-key": (["tune", "{file}"], 'base = "robot-deadzone"\n[params]\n"controller.k1" = { low = 1.0, hihg = 2.0 }\n',
                 'params."controller.k1".hihg: unknown key; did you mean `high`?'),
    "tune-table": (["tune", "{file}"], 'base = "robot-deadzone"\n[params]\n"controller.k1" = { low = 1.0, high = 2.0 }\n'
                   '[validat]\nhorizon = 2.0\n', "validat: unknown key; did you mean `validate`?"),
}


@pytest.mark.parametrize("case", sorted(MISSPELT))
def test_misspelt_key_suggests_the_closest_name(tmp_path, case, run_cli):
    args, body, expected = MISSPELT[case]
    if body is not None:
        args = [_bad_file(tmp_path, body) if a == "{file}" else a for a in args]
    proc = run_cli([*args, "--out", str(tmp_path / "OUT")], tmp_path)
    assert proc.returncode == 2, (proc.returncode, proc.stdout, proc.stderr)
    assert expected in proc.stderr, proc.stderr
    if case == "set-path":
        assert proc.stderr.rstrip().endswith("did you mean `gamma1`?"), proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1, proc.stderr
    assert not (tmp_path / "OUT").exists()
