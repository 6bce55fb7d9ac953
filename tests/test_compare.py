"""``fuzzadapt compare`` (issue 20): the spec's checks, a tiny comparison end to end in a
subprocess, its rows against a plain ``fuzzadapt sweep`` of the same controllers and conditions,
resuming after an interruption (tuning trials and held-out runs) and ``--force``.

Cheap by design: one small scenario (two fuzzy inputs, two sets each) whose two controllers share
one structure, 2 grid points x 2 draws x 1 s per controller. Everything that runs the loop runs in
ONE subprocess (:data:`SESSION`: the CLI's entry point ``fuzzadapt.cli.main``, called as the
``fuzzadapt`` script calls it, once per command), so the loop is compiled once for the whole file;
the tests then read what it wrote."""

import json
import math
import os
import re
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest

TINY = """
base = "robot-deadzone"
name = "tiny"
[simulation]
dt = 1.0e-3
record_dt = 1.0e-2
[controller]
robust = "tanh"
robust_width = 0.2
[[controller.fuzzy]]
inputs = ["x1", "x3"]
intervals = [[-2.0, 2.0], [-2.0, 2.0]]
sets = 2
[[controller.fuzzy]]
inputs = ["x1", "x3"]
intervals = [[-2.0, 2.0], [-2.0, 2.0]]
sets = 2
"""

SPEC = """
name = "compare-tiny"
title = "tiny comparison"
base = "tiny.toml"
horizon = 1.0
dt = 1.0e-3
window = [0.5, 1.0]
reference = "a"

[set]
"conditions.noise_std" = [1e-3, 0.0, 1e-3, 0.0]

[grid]
"plant.x0[0]" = [0.5, 0.3]

[random]
samples = 2
seed = 3
"plant.me" = { uniform = [1.0, 3.0] }

[[controllers]]
name = "a"
label = "law A"

[[controllers]]
name = "b"
label = "law B"
set = { "controller.k1" = [5.0, 5.0] }
"""

# the same comparison with controller b first tuned: 2 trials on one training run
TUNED = SPEC + """
[tune]
trials = 2
population = 4
horizon = 1.0
window = [0.5, 1.0]
grid = { "plant.x0[0]" = [0.4] }
objective = { cost = "ise" }
[tune.params.b]
"controller.lambda" = { low = 1.0, high = 10.0, log = true }
"controller.gamma1" = { low = 10.0, high = 400.0, log = true }
"""

DOCS = """# docs
<!-- generated: compare-tiny-results -->
old
<!-- end: compare-tiny-results -->
<!-- generated: compare-tiny-paired -->
<!-- end: compare-tiny-paired -->
<!-- generated: compare-tiny-losses -->
<!-- end: compare-tiny-losses -->
<!-- generated: compare-tiny-tuning -->
<!-- end: compare-tiny-tuning -->
"""


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    """A folder with the tiny scenario, the spec and a docs page."""
    tmp = tmp_path_factory.mktemp("compare")
    (tmp / "tiny.toml").write_text(TINY)
    (tmp / "spec.toml").write_text(SPEC)
    (tmp / "tuned.toml").write_text(TUNED)
    (tmp / "docs.md").write_text(DOCS)
    return tmp


#: The commands of the subprocess, in order, each through ``fuzzadapt.cli.main`` as the ``fuzzadapt``
#: script runs it: (1) the tuned comparison, stopped by Ctrl-C (KeyboardInterrupt) at the tuning's
#: second run; (2) the same command again, with --docs (it resumes); (3) ``sweep`` of the same two
#: controllers (b with its tuned values from compare.json) on the same conditions; (4) the comparison
#: after three of its held-out rows were lost (its table and folder copied first); (5) the untuned
#: comparison with --force into the copy of the tuned one's folder. Then the tuning alone,
#: uninterrupted, in memory.
#: what a session script starts with (this module's and test_compare_fronts'): ``folder`` (its
#: argument), ``log``, ``cli(name, *args)`` (the command line in this process, its exit code and
#: output logged under ``name``) and ``interrupted``, an ``Inline.map`` stopped by Ctrl-C
#: (KeyboardInterrupt) at its second run
SESSION_PREAMBLE = """
import contextlib, io, json, shutil, sys
from pathlib import Path
from fuzzadapt.cli import main
from fuzzadapt.campaign import engines

folder = Path(sys.argv[1])
log = {}

def cli(name, *args):
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            main([str(a) for a in args])
            code = 0
        except SystemExit as exc:
            code = exc.code
    log[name] = {"code": code, "stdout": out.getvalue(), "stderr": err.getvalue()}

real = engines.Inline.map
def interrupted(self, jobs):
    for n, item in enumerate(real(self, jobs)):
        if n == 1:
            raise KeyboardInterrupt
        yield item
"""

SESSION = SESSION_PREAMBLE + """
import pandas as pd
from fuzzadapt.compare import load_compare_spec
from fuzzadapt.compare.tuning import tune_controllers, tuning_specs

tuned = folder / "tuned-out"
engines.Inline.map = interrupted
cli("interrupted", "compare", folder / "tuned.toml", "--out", tuned, "--workers", 1)
engines.Inline.map = real
log["after_interrupt"] = sorted(p.name for p in tuned.iterdir())
cli("resumed", "compare", folder / "tuned.toml", "--out", tuned, "--workers", 1, "--docs", folder / "docs.md")
best = json.loads((tuned / "compare.json").read_text())["tunings"]["b"]["best"]
common = {"conditions.noise_std": [1e-3, 0.0, 1e-3, 0.0]}
sweep = {"base": str(folder / "tiny.toml"), "horizon": 1.0, "dt": 1.0e-3, "window": [0.5, 1.0],
         "grid": {"plant.x0[0]": [0.5, 0.3]}, "random": {"samples": 2, "seed": 3, "plant.me": {"uniform": [1.0, 3.0]}},
         "cases": [{"name": "a", "set": common}, {"name": "b", "set": common | {"controller.k1": [5.0, 5.0]} | best}]}
import tomli_w
(folder / "sweep.toml").write_text(tomli_w.dumps(sweep))
cli("sweep", "sweep", folder / "sweep.toml", "--out", folder / "sweep-out", "--workers", 1)
shutil.copy(tuned / "sweep.parquet", folder / "tuned-before.parquet")
shutil.copytree(tuned, folder / "forced-out")
table = pd.read_parquet(tuned / "sweep.parquet")
table.drop(index=[1, 4, 6]).to_parquet(tuned / "sweep.parquet", index=False)
shutil.rmtree(tuned / "parts")  # the rows lost from the whole store (its parts hold every run too)
cli("lost_rows", "compare", folder / "tuned.toml", "--out", tuned, "--workers", 1)
cli("forced", "compare", folder / "spec.toml", "--out", folder / "forced-out", "--workers", 1, "--force")
whole = tune_controllers(tuning_specs(load_compare_spec(folder / "tuned.toml")), engines.Inline(), None, progress=False)
log["uninterrupted_best"] = whole["b"].best
(folder / "session.json").write_text(json.dumps(log))
"""


@pytest.fixture(scope="module")
def session(folder):
    """The commands of :data:`SESSION`, run in one subprocess; ``{command: {code, stdout, stderr}}``."""
    env = dict(os.environ, JAX_PLATFORMS="cpu", PYTHONWARNINGS="ignore")
    proc = subprocess.run([sys.executable, "-c", SESSION, str(folder)], capture_output=True, text=True, env=env,
                          timeout=600)
    assert proc.returncode == 0, proc.stderr[-3000:]
    return json.loads((folder / "session.json").read_text())


def _computed(line):
    """``(held-out runs computed, trials computed)`` from the command's summary line."""
    runs = re.search(r"\((\d+) computed", line)
    trials = re.search(r"(\d+) trials computed", line)
    return int(runs.group(1)), int(trials.group(1))


def _write(tmp_path, text, name="spec.toml"):
    (tmp_path / "tiny.toml").write_text(TINY)
    (tmp_path / name).write_text(text)
    return tmp_path / name


@pytest.mark.parametrize("change,words", [
    (('name = "a"\nlabel = "law A"', 'name = "a"\nlable = "law A"'), ["controllers[0]", "lable", "label"]),
    (('reference = "a"', 'reference = "c"'), ["reference", "`c`"]),
    (('reference = "a"', 'reference = "a"\nlost_above = -1.0'), ["lost_above", "greater than 0"]),
    (("[tune.params.b]", "[tune.params.z]"), ["tune.params.z", "no controller is named `z`"]),
    (('"controller.gamma1" = { low = 10.0, high = 400.0, log = true }\n', ""), ["tune.params.b", "at least 2"]),
    (('set = { "controller.k1" = [5.0, 5.0] }', 'set = { "plant.me" = 2.0 }'), ["controllers[1].set", "plant.me",
                                                                             "varied"]),
    (('set = { "controller.k1" = [5.0, 5.0] }', 'set = { "controller.kone" = [5.0, 5.0] }'), ["controllers[1].set",
                                                                                        "controller.kone"]),
    (('label = "law B"', 'label = "law B"\nbase = "nope"'), ["controllers[1].base", "`nope`"]),
    (('"controller.lambda" = { low = 1.0', '"controller.lamda" = { low = 1.0'), ["tune.params.b", "controller.lamda"]),
    (('objective = { cost = "ise" }', 'objective = { cost = "ise + speed" }'), ["objective.cost", "speed"]),
    (('[[controllers]]\nname = "b"', '[[controller]]\nname = "b"'), ["controller"]),
])
def test_bad_spec_exits_2_naming_the_key(run_cli, tmp_path, change, words):
    assert TUNED.count(change[0]) == 1
    spec = _write(tmp_path, TUNED.replace(*change))
    result = run_cli(["compare", str(spec), "--out", str(tmp_path / "out"), "--workers", "1"], tmp_path)
    assert result.returncode == 2, result.stderr
    assert "Traceback" not in result.stderr
    for word in words:
        assert word in result.stderr, (word, result.stderr)
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("args,words", [
    (["--workers", "0"], ["--workers"]),
    (["--batch", "2", "--dask", "local"], ["--batch", "--dask"]),
    (["--docs", "missing.md"], ["--docs", "missing.md"]),
    (["--docs", "docs.md"], ["--docs", "compare-tiny-results"]),
    (["--docs", "docs.md", "--quick"], ["--docs", "--quick"]),
])
def test_bad_options_exit_2_and_write_nothing(run_cli, tmp_path, args, words):
    spec = _write(tmp_path, SPEC)
    (tmp_path / "docs.md").write_text("# no regions\n")
    result = run_cli(["compare", str(spec), "--out", str(tmp_path / "out"), *args], tmp_path)
    assert result.returncode == 2, result.stderr
    for word in words:
        assert word in result.stderr, (word, result.stderr)
    assert not (tmp_path / "out").exists()
    assert (tmp_path / "docs.md").read_text() == "# no regions\n"


def test_a_single_controller_is_refused(run_cli, tmp_path):
    text = SPEC.split("[[controllers]]")[0] + '[[controllers]]\nname = "a"\n'
    result = run_cli(["compare", str(_write(tmp_path, text)), "--out", str(tmp_path / "out")], tmp_path)
    assert result.returncode == 2 and "controllers" in result.stderr and "at least 2" in result.stderr


def test_end_to_end_writes_the_tables_figure_and_docs(session, folder):
    out = folder / "tuned-out"
    assert session["resumed"]["code"] == 0, session["resumed"]["stderr"]
    for name in ("compare.md", "compare.png", "compare.json", "sweep.parquet", "sweep.json", "manifest.json", "tune.db",
                 "tuned/b.toml"):
        assert (out / name).is_file(), name
    assert set(json.loads((out / "manifest.json").read_text())["outputs"]) >= {"compare.md", "compare.png",
                                                                               "sweep.parquet", "tune.db"}
    assert (out / "compare.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    frame = pd.read_parquet(out / "sweep.parquet")
    assert len(frame) == 8 and sorted(set(frame["case"])) == ["a", "b"]
    assert list(frame["label"].unique()) == ["law A", "law B"]
    text = (out / "compare.md").read_text()
    assert "| law A | plant.x0[0] = 0.5 | no | 2 of 2 |" in text and "| law B | plant.x0[0] = 0.3 | yes | 2 of 2 |" in text
    assert "## Paired against law A (`a`)" in text and "| law B | plant.x0[0] = 0.3 | 2 of 2 |" in text
    summary = json.loads((out / "compare.json").read_text())
    rows = {(r["controller"], r["grid_index"]): r for r in summary["summary"]}
    for (name, g), row in rows.items():  # the table's numbers are the runs' own
        sub = frame[(frame["case"] == name) & (frame["grid_index"] == g)]
        assert row["max_e_median"] == pytest.approx(float(np.median(sub["max_e"])), rel=1e-12)
        assert row["max_e_worst"] == pytest.approx(float(np.max(sub["max_e"])), rel=1e-12)
        assert row["tv_median"] == pytest.approx(float(np.median(sub["tv"])), rel=1e-12)
    paired = [r for r in summary["paired"] if r["controller"] == "b" and r["grid_index"] == 0]
    a = frame[(frame["case"] == "a") & (frame["grid_index"] == 0)].sort_values("sample")["max_e"].to_numpy()
    b = frame[(frame["case"] == "b") & (frame["grid_index"] == 0)].sort_values("sample")["max_e"].to_numpy()
    assert paired[0]["metrics"]["max_e"]["median_ratio"] == pytest.approx(float(np.median(b / a)), rel=1e-12)
    docs = (folder / "docs.md").read_text()
    assert "old" not in docs and "| law B | plant.x0[0] = 0.3 | yes | 2 of 2 |" in docs
    assert "`controller.lambda` 2 -> " in docs.split("compare-tiny-tuning")[1]
    assert "8 of 8 held-out runs bounded" in session["resumed"]["stdout"]


def test_rows_equal_a_plain_sweep_of_the_same_controllers(session, folder):
    """The engine equivalence: each controller's rows are what `fuzzadapt sweep` computes for its
    scenario (its values, the common [set], b's tuned values) on the same conditions."""
    assert session["sweep"]["code"] == 0, session["sweep"]["stderr"]
    swept = pd.read_parquet(folder / "sweep-out" / "sweep.parquet").set_index("key")
    mine = pd.read_parquet(folder / "tuned-out" / "sweep.parquet").set_index("key")
    assert sorted(mine.index) == sorted(swept.index)  # the same scenarios, run for run
    assert (mine.loc[swept.index, "case"] == swept["case"]).all()
    for column in ("max_e", "ise", "iae", "tv", "energy", "max_v", "success"):
        np.testing.assert_array_equal(mine.loc[swept.index, column].to_numpy(), swept[column].to_numpy(), column)


def test_an_interrupted_comparison_resumes_from_its_trials_and_runs(session, folder):
    """Stopped by Ctrl-C inside the tuning (one trial of two stored, no held-out run), then run
    again: it computes the missing trial only, tunes to what an uninterrupted tuning finds, and runs
    the 8 held-out runs; with three held-out rows lost it computes those three only, and the table
    is the same."""
    out = folder / "tuned-out"
    assert session["interrupted"]["code"] == 130 and "aborted" in session["interrupted"]["stderr"]
    assert "tune.db" in session["after_interrupt"] and "sweep.parquet" not in session["after_interrupt"]
    assert session["resumed"]["code"] == 0, session["resumed"]["stderr"]
    assert _computed(session["resumed"]["stdout"]) == (8, 1)
    tunings = json.loads((out / "compare.json").read_text())["tunings"]
    assert tunings["b"]["best"] == session["uninterrupted_best"] and tunings["b"]["facts"]["trials"] == 2
    assert _computed(session["lost_rows"]["stdout"]) == (3, 0)
    before = pd.read_parquet(folder / "tuned-before.parquet")  # copied before the rows were lost
    after = pd.read_parquet(out / "sweep.parquet")
    assert list(after["key"]) == list(before["key"]) and list(after["tuned"]) == [False] * 4 + [True] * 4
    np.testing.assert_array_equal(after["max_e"].to_numpy(), before["max_e"].to_numpy())
    toml = (out / "tuned" / "b.toml").read_text()
    assert 'name = "compare-tiny-b"' in toml
    assert f"controller.lambda: 2 -> {tunings['b']['best']['controller.lambda']:.6g}" in toml
    assert "| law B | 2 | " in (out / "compare.md").read_text()


def test_another_comparison_in_the_folder_is_refused_unless_forced(session, folder, tmp_path, run_cli):
    other = _write(tmp_path, SPEC)
    result = run_cli(["compare", str(other), "--out", str(folder / "tuned-out"), "--workers", "1"], tmp_path)
    assert result.returncode == 2 and "holds another comparison" in result.stderr and "--force" in result.stderr
    forced = folder / "forced-out"  # a copy of the tuned comparison's folder, replaced by the untuned one
    assert session["forced"]["code"] == 0, session["forced"]["stderr"]
    assert json.loads((forced / "compare.json").read_text())["source"].endswith("spec.toml")
    assert not list((forced / "tuned").glob("*.toml"))  # the other comparison's tuned scenarios are gone
    assert not pd.read_parquet(forced / "sweep.parquet")["tuned"].any()
    assert "No controller was tuned." not in (forced / "compare.md").read_text() and "## Tuning" not in (
        forced / "compare.md").read_text()


def test_quantiles_count_a_diverged_run_as_worse_than_any_bounded_one():
    from fuzzadapt.compare.summary import quantile

    assert quantile([1.0, 2.0, 3.0], 0.5) == 2.0
    assert quantile([1.0, 2.0, math.inf], 0.5) == 2.0
    assert quantile([1.0, 2.0, math.inf], 0.9) == math.inf
    assert quantile([1.0, math.inf, math.inf], 0.5) == math.inf
    assert math.isnan(quantile([], 0.5))


def test_summary_and_figure_show_diverged_runs():
    """A controller that diverges in one of two draws: its worst late error is `diverged`, its
    bounded count 1 of 2, and the figure draws the diverged draw in the diverged band."""
    from fuzzadapt.compare.figure import distributions
    from fuzzadapt.compare.report import results_table
    from fuzzadapt.compare.spec import Controller
    from fuzzadapt.compare.summary import controller_rows, groups

    frame = pd.DataFrame({
        "case": ["a", "a", "b", "b"], "grid_index": [0] * 4, "sample": [0, 1, 0, 1], "success": [True, True, True, False],
        "max_e": [0.01, 0.02, 0.005, math.nan], "tv": [1.0, 2.0, 3.0, math.nan], "energy": [5.0, 6.0, 7.0, 8.0],
        "max_v": [3.0, 4.0, 5.0, math.nan], "t_diverged": [math.nan, math.nan, math.nan, 0.4],
        "message": ["completed", "completed", "completed", "diverged at t = 0.4 s: state x[0] is not finite"],
        "tuned": [False] * 4, "direction": [1] * 4})
    controllers = (Controller("a", "law A", None, (), ()), Controller("b", "law B", None, (), ()))
    rows = controller_rows(frame, controllers, ())
    b = next(r for r in rows if r["controller"] == "b")
    assert (b["bounded"], b["max_e_worst"], b["max_e_median"]) == (1, math.inf, math.inf)
    assert b["tv_median"] == 3.0 and b["first_failure"].startswith("diverged at t = 0.4")
    assert "| law B | all draws | no | 1 of 2 | 1 | diverged | diverged | diverged | 3 | 7 | 5 | - |" in "\n".join(results_table(rows))
    lost = {r["controller"]: r["kept"] for r in controller_rows(frame, controllers, (), lost_above=0.015)}
    assert lost == {"a": 1, "b": 1}  # a's 0.02 is bounded but above lost_above: lost
    fig = distributions(frame, controllers, groups(frame, ()), (0.5, 1.0))
    ax = fig.axes[0]
    crosses = [line for line in ax.get_lines() if line.get_marker() == "x"]
    assert len(crosses) == 1 and len(crosses[0].get_xdata()) == 1
    assert crosses[0].get_ydata()[0] > ax.get_ylim()[0] and crosses[0].get_ydata()[0] > 0.02 * 10


def test_groups_of_sign_patterns_keep_their_pattern():
    # issue 29: a comparison over the patterns of D groups each pattern apart, by its signs
    from fuzzadapt.compare.spec import Controller
    from fuzzadapt.compare.summary import controller_rows, groups, paired_rows, with_directions

    patterns = [[1, 1], [1, 1], [1, -1], [1, -1]]
    frame = pd.DataFrame({
        "case": ["a", "b"] * 4, "grid_index": [0, 0, 0, 0, 1, 1, 1, 1], "sample": [0, 0, 1, 1] * 2,
        "success": [True] * 8, "max_e": [0.01, 0.02] * 4, "tv": [1.0] * 8, "energy": [1.0] * 8,
        "max_v": [1.0] * 8, "t_diverged": [math.nan] * 8, "message": ["completed"] * 8, "tuned": [False] * 8,
        "plant.direction": [np.array(p) for p in patterns for _ in (0, 1)]})
    frame = with_directions(frame, {})
    assert frame["direction"].tolist()[::2] == [(1, 1), (1, 1), (1, -1), (1, -1)]
    grid = (("plant.direction", [[1, 1], [1, -1]]),)
    assert groups(frame, grid) == [(0, "direction = [1, 1]"), (1, "direction = [1, -1]")]
    controllers = (Controller("a", "law A", None, (), ()), Controller("b", "law B", None, (), ()))
    rows = controller_rows(frame, controllers, grid)
    assert [(r["controller"], r["direction"], r["runs"]) for r in rows] == [
        ("a", [1, 1], 2), ("b", [1, 1], 2), ("a", [1, -1], 2), ("b", [1, -1], 2)]
    assert [r["direction"] for r in paired_rows(frame, controllers, ("a",), grid)] == [[1, 1], [1, -1]]
