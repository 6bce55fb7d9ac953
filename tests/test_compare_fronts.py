"""``fuzzadapt compare`` with fronts (issue 30): ``tune.weightings`` (each tuned controller tuned
once per cost weighting) and ``variants`` (a hand family of settings) make each controller a
family of points; per group, its front is the Pareto-nondominated points that kept every draw, and
fronts are compared by dominance (:mod:`fuzzadapt.compare.front`).

The Pareto and dominance logic on hand-built points; the spec's checks (exit 2, the key named);
and one ``--quick`` comparison of the tiny scenario of ``test_compare`` in ONE subprocess
(interrupted in its tuning, resumed, then run again computing nothing), whose tables and figure the
tests read."""

import json
import math
import os
import re
import subprocess
import sys

import pandas as pd
import pytest

from fuzzadapt.compare.front import dominance_rows, dominates, front_dominance, pareto_front, point_rows

# test_compare's tiny scenario, spec and session helpers
from test_compare import SESSION_PREAMBLE, SPEC as TINY_SPEC, TINY as TINY_SCENARIO

TINY = TINY_SCENARIO + """[units]
inputs = ["N m", "N m"]
"""

# a: as it is; b: tuned at two weightings (points b-w1, b-w2, and b as shipped); c: three variants
SPEC = TINY_SPEC.replace('name = "compare-tiny"\ntitle = "tiny comparison"', 'name = "compare-fronts"\ntitle = "tiny fronts"') + """
[[controllers]]
name = "c"
label = "law C"
variants = [{ "controller.k1" = [3.0, 3.0] }, { "controller.k1" = [8.0, 8.0] }]

[tune]
trials = 2
population = 4
horizon = 1.0
window = [0.5, 1.0]
grid = { "plant.x0[0]" = [0.4] }
weightings = ["ise", "ise + 1e-2 * tv"]
[tune.params.b]
"controller.lambda" = { low = 1.0, high = 10.0, log = true }
"controller.gamma1" = { low = 10.0, high = 400.0, log = true }
"""

DOCS = "# docs\n" + "".join(f"<!-- generated: compare-fronts-{r} -->\nold\n<!-- end: compare-fronts-{r} -->\n"
                            for r in ("results", "paired", "losses", "tuning", "fronts", "dominance"))


# --- the Pareto and dominance logic --------------------------------------------------------------

def test_dominance_of_two_points():
    assert dominates((1, 1, 1), (1, 1, 2)) and dominates((0, 1, 1), (1, 2, 3))
    assert not dominates((1, 1, 1), (1, 1, 1))  # equal points: neither dominates
    assert not dominates((0, 2, 1), (1, 1, 1))  # better in one, worse in another
    assert not dominates((1, 1, math.nan), (2, 2, 2))
    with pytest.raises(ValueError):
        dominates((1, 1), (1, 1, 1))


def test_pareto_front_with_ties_a_lone_point_and_none():
    points = [(1, 5, 5), (2, 2, 2), (3, 3, 3), (2, 2, 2), (5, 1, 9)]
    assert pareto_front(points) == [True, True, False, True, True]  # the tie (1, 3) both on it; 2 dominated
    assert pareto_front([(7, 7, 7)]) == [True]  # a lone point is its own front
    assert pareto_front([]) == []
    # an ineligible point (it lost a draw) is never on the front and dominates nothing
    assert pareto_front([(1, 1, 1), (2, 2, 2)], [False, True]) == [False, True]
    assert pareto_front([(1, 1, 1), (2, 2, 2)], [False, False]) == [False, False]  # an empty front
    with pytest.raises(ValueError):
        pareto_front([(1, 1, 1)], [True, False])


def test_front_dominance_counts_and_pairs():
    a = [(1, 4, 4), (4, 1, 1)]
    b = [(2, 5, 5), (5, 2, 2)]
    ab = front_dominance(a, b)
    assert ab["dominates"] and ab["count"] == 2 and ab["of"] == 2
    assert ab["dominated"] == [(0, 0), (1, 1)]  # each with the nearest point that dominates it
    assert front_dominance(b, a) == {"dominated": [], "count": 0, "of": 2, "dominates": False}
    partial = front_dominance(a, [(2, 5, 5), (0.5, 9, 9)])
    assert (partial["count"], partial["of"], partial["dominates"]) == (1, 2, False)
    same = front_dominance(a, a)  # identical fronts: a point does not dominate its equal
    assert same["count"] == 0 and not same["dominates"]
    assert front_dominance([], b)["dominates"] is False and front_dominance([], b)["count"] == 0
    assert front_dominance(a, [])["dominates"] is False  # an empty front is dominated by nothing
    near = front_dominance([(0.1, 0.1, 0.1), (1.9, 4.9, 4.9)], [(2, 5, 5)])
    assert near["dominated"] == [(1, 0)]  # the nearer of the two dominating points


def _points(*specs):
    from fuzzadapt.compare.spec import Point

    return tuple(Point(name, name, None, (), (), controller, kind) for name, controller, kind in specs)


def _frame(values):
    """A held-out table: ``values`` is ``{case: [(max_e, tv, energy) or None (diverged), ...]}``,
    one entry per draw of one group."""
    rows = []
    for case, draws in values.items():
        for s, v in enumerate(draws):
            ok = v is not None
            max_e, tv, energy = v if ok else (math.nan, math.nan, math.nan)
            rows.append({"case": case, "grid_index": 0, "sample": s, "success": ok, "max_e": max_e, "tv": tv,
                         "energy": energy, "max_v": 1.0 if ok else math.nan})
    return pd.DataFrame(rows)


def test_point_rows_and_dominance_rows_from_a_table():
    points = _points(("p-w1", "p", "weighting"), ("p-w2", "p", "weighting"), ("p", "p", "shipped"),
                     ("q", "q", "own"), ("r-v1", "r", "variant"))
    frame = _frame({"p-w1": [(1, 10, 100), (1, 10, 100), (1, 10, 100)],
                    "p-w2": [(2, 5, 50), (2, 5, 50), (2, 5, 50)],
                    "p": [(3, 6, 60), (3, 6, 60), (3, 6, 60)],  # dominated by p-w2
                    "q": [(4, 8, 80), (3, 8, 80), (5, 8, 80)],  # dominated by p-w2
                    "r-v1": [(0.5, 1, 1), None, (0.5, 1, 1)]})  # lost a draw: ineligible, an empty front
    rows = point_rows(frame, points, ())
    by = {r["point"]: r for r in rows}
    assert [by[n]["on_front"] for n in ("p-w1", "p-w2", "p", "q", "r-v1")] == [True, True, False, True, False]
    assert by["q"]["max_e"] == 4.0 and by["r-v1"]["kept"] == 2 and not by["r-v1"]["eligible"]
    assert by["r-v1"]["max_e"] == 0.5  # its medians over the kept draws, listed, marked
    dom = {(r["a"], r["b"]): r for r in dominance_rows(frame, rows, ["p", "q", "r"])}
    pq = dom[("p", "q")]
    assert pq["verdict"] == "a" and pq["a_over_b"] == {"count": 1, "of": 1, "dominates": True}
    assert pq["b_over_a"]["count"] == 0 and pq["a_front"] == ["p-w1", "p-w2"]
    pair = pq["pairs"][0]
    assert (pair["better"], pair["worse"]) == ("p-w2", "q")
    m = pair["metrics"]["max_e"]
    assert m["pairs"] == 3 and m["lower"] == 3 and m["median_ratio"] == pytest.approx(0.5)
    assert dom[("p", "r")]["verdict"] == "empty" and dom[("q", "r")]["pairs"] == []


def test_the_tables_say_the_units_the_front_and_the_dominance():
    from fuzzadapt.compare.report import dominance_lines, fronts_table, results_table

    assert "chattering [units of v / s]: median" in results_table([])[0]
    assert "chattering [N m/s]: median" in results_table([], "N m/s")[0]

    class Spec:  # what the tables read of a CompareSpec
        tv_units = "N m/s"
        points = _points(("p-w1", "p", "weighting"), ("p", "p", "shipped"), ("q", "q", "own"))

        def point(self, name):
            return next(p for p in self.points if p.name == name)

        def controller(self, name):
            import types
            return types.SimpleNamespace(label=f"law {name}")

    import dataclasses
    spec = Spec()
    spec.points = (dataclasses.replace(spec.points[0], weighting=(1, "ise")),) + spec.points[1:]
    frame = _frame({"p-w1": [(1, 1, 1), (1, 1, 1)], "p": [(2, 2, 2), (2, 2, 2)], "q": [(3, 3, 3), None]})
    rows = point_rows(frame, spec.points, ())
    text = "\n".join(fronts_table(rows, spec, {}))
    assert "chattering [N m/s]: median" in text
    assert "| law p | all draws | `p-w1` | w1: `ise` | 2 of 2 | 1 | 1 | 1 | 1 | yes |" in text
    assert "| `p` (shipped) | shipped: its own values | 2 of 2 | 2 | 2 | 2 | 1 | no |" in text
    assert "| `q` | its own values | 1 of 2 | 3 | 3 | 3 | 1 | no: lost 1 draws |" in text
    lines = dominance_lines(dominance_rows(frame, rows, ["p", "q"]), spec)
    assert lines == ["- all draws: **law q** has no point on a front (none kept every draw): not compared with "
                     "**law p**."]


# --- the spec's checks ---------------------------------------------------------------------------

def _write(tmp_path, text):
    (tmp_path / "tiny.toml").write_text(TINY)
    (tmp_path / "spec.toml").write_text(text)
    return tmp_path / "spec.toml"


@pytest.mark.parametrize("change,words", [
    (('"ise + 1e-2 * tv"]', '"ise + speed"]'), ["tune.weightings[1]", "speed"]),
    (('weightings = ["ise", "ise + 1e-2 * tv"]', 'weightings = ["ise"]'), ["tune.weightings", "at least 2"]),
    (('weightings = ["ise", "ise + 1e-2 * tv"]', 'weightings = ["ise", "ise"]\nobjective = { cost = "ise" }'),
     ["tune.objective.cost", "weightings"]),
    (('{ "controller.k1" = [8.0, 8.0] }]', '{ "controller.kone" = [8.0, 8.0] }]'),
     ["controllers[2].variants[1]", "controller.kone"]),
    (('{ "controller.k1" = [3.0, 3.0] }', '{ "plant.me" = 2.0 }'), ["controllers[2].variants[0]", "plant.me",
                                                                    "varied"]),
    (('{ "controller.k1" = [3.0, 3.0] }', '{ "conditions.noise_std" = [0.0, 0.0, 0.0, 0.0] }'),
     ["controllers[2].variants[0]", "common [set]"]),
    (('name = "b"\nlabel = "law B"', 'name = "b"\nlabel = "law B"\nvariants = [{ "controller.k1" = [3.0, 3.0] }]'),
     ["controllers[1].variants", "tuned"]),
    (('name = "c"\n', 'name = "b-w1"\n'), ["controllers[2]", "`b-w1`", "point of `b`"]),
    (('reference = "a"', 'reference = "c"'), ["reference", "`c`", "c-v1"]),
])
def test_bad_fronts_spec_exits_2_naming_the_key(run_cli, tmp_path, change, words):
    assert SPEC.count(change[0]) == 1, change[0]
    spec = _write(tmp_path, SPEC.replace(*change))
    result = run_cli(["compare", str(spec), "--out", str(tmp_path / "out"), "--quick"], tmp_path)
    assert result.returncode == 2, result.stderr
    assert "Traceback" not in result.stderr
    for word in words:
        assert word in result.stderr, (word, result.stderr)
    assert not (tmp_path / "out").exists()


def test_a_point_may_be_the_reference_and_the_fronts_regions_are_required(run_cli, tmp_path):
    from fuzzadapt.compare import load_compare_spec
    from fuzzadapt.compare.report import region_names

    spec = load_compare_spec(_write(tmp_path, SPEC.replace('reference = "a"', 'reference = ["c-v2", "b"]')))
    assert spec.reference == ("c-v2", "b") and spec.fronts and spec.tv_units == "N m/s"
    assert [p.name for p in spec.points] == ["a", "b-w1", "b-w2", "b", "c-v1", "c-v2"]
    assert [p.kind for p in spec.points] == ["own", "weighting", "weighting", "shipped", "variant", "variant"]
    assert [(t[0], t[2]) for t in spec.tunings()] == [("b-w1", "ise"), ("b-w2", "ise + 1e-2 * tv")]
    assert region_names(spec)[-2:] == ("compare-fronts-fronts", "compare-fronts-dominance")
    (tmp_path / "docs.md").write_text(DOCS.split("<!-- generated: compare-fronts-fronts")[0])
    result = run_cli(["compare", str(tmp_path / "spec.toml"), "--out", str(tmp_path / "out"), "--docs",
                      str(tmp_path / "docs.md")], tmp_path)
    assert result.returncode == 2 and "compare-fronts-fronts" in result.stderr


def test_a_spec_without_weightings_or_variants_has_no_fronts(tmp_path):
    from fuzzadapt.compare import load_compare_spec
    from fuzzadapt.compare.report import region_names
    from fuzzadapt.compare.spec import held_out_data

    text = SPEC.replace('weightings = ["ise", "ise + 1e-2 * tv"]', 'objective = { cost = "ise" }')
    text = text.replace('variants = [{ "controller.k1" = [3.0, 3.0] }, { "controller.k1" = [8.0, 8.0] }]', "")
    spec = load_compare_spec(_write(tmp_path, text))
    assert not spec.fronts and [p.name for p in spec.points] == ["a", "b", "c"]
    assert [(t[0], t[2]) for t in spec.tunings()] == [("b", None)]
    assert region_names(spec) == tuple(f"compare-fronts-{r}" for r in ("results", "paired", "losses", "tuning"))
    assert all(set(c["labels"]) == {"label", "tuned"} for c in held_out_data(spec)["cases"])


# --- a quick comparison end to end ---------------------------------------------------------------

#: (1) the comparison --quick, stopped by Ctrl-C at the second candidate of its first tuning;
#: (2) the same command again (it resumes); (3) once more: nothing new to compute.
SESSION = SESSION_PREAMBLE + """
out = folder / "out"
args = ("compare", folder / "spec.toml", "--out", out, "--workers", 1, "--quick")
engines.Inline.map = interrupted
cli("interrupted", *args)
engines.Inline.map = real
log["after_interrupt"] = sorted(p.name for p in out.iterdir())
cli("resumed", *args)
cli("again", *args)
(folder / "session.json").write_text(json.dumps(log))
"""


@pytest.fixture(scope="module")
def session(tmp_path_factory):
    folder = tmp_path_factory.mktemp("fronts")
    (folder / "tiny.toml").write_text(TINY)
    (folder / "spec.toml").write_text(SPEC)
    env = dict(os.environ, JAX_PLATFORMS="cpu", PYTHONWARNINGS="ignore")
    proc = subprocess.run([sys.executable, "-c", SESSION, str(folder)], capture_output=True, text=True, env=env,
                          timeout=600)
    assert proc.returncode == 0, proc.stderr[-3000:]
    return folder, json.loads((folder / "session.json").read_text())


def _computed(line):
    return int(re.search(r"\((\d+) computed", line).group(1)), int(re.search(r"(\d+) trials computed", line).group(1))


def test_quick_comparison_writes_the_fronts_table_dominance_and_figure(session):
    folder, log = session
    out = folder / "out"
    assert log["resumed"]["code"] == 0, log["resumed"]["stderr"]
    assert (out / "compare-fronts.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "compare-fronts.png" in json.loads((out / "manifest.json").read_text())["outputs"]
    frame = pd.read_parquet(out / "sweep.parquet")
    summary = json.loads((out / "compare.json").read_text())
    twins = summary["facts"].get("twins", {})  # two points of the same scenario share one row per draw
    assert sorted(set(frame["case"]) | set(twins)) == ["a", "b", "b-w1", "b-w2", "c-v1", "c-v2"]
    text = (out / "compare.md").read_text()
    assert "## Fronts" in text and "## Which front dominates" in text
    assert "![the fronts per group](compare-fronts.png)" in text
    assert "chattering [N m/s]: median" in text
    assert "| law B | plant.x0[0] = 0.5 | `b` (shipped) | shipped: its own values | 2 of 2 |" in text
    assert "| `b-w2` | w2: `ise + 1e-2 * tv` |" in text and "| `c-v2` | v2: `controller.k1 = [8.0, 8.0]` |" in text
    assert set(summary["tunings"]) == {"b-w1", "b-w2"}
    assert {(r["point"], r["grid_index"]) for r in summary["fronts"]} == {
        (p, g) for p in ("a", "b-w1", "b-w2", "b", "c-v1", "c-v2") for g in (0, 1)}
    assert len(summary["dominance"]) == 2 * 3  # per group, each pair of the three controllers
    for r in summary["fronts"]:  # a point is its draws' medians
        sub = frame[(frame["case"] == twins.get(r["point"], r["point"])) & (frame["grid_index"] == r["grid_index"])]
        assert r["max_e"] == pytest.approx(float(sub["max_e"].median()), rel=1e-12)
        assert r["energy"] == pytest.approx(float(sub["energy"].median()), rel=1e-12)
    if twins:
        assert "Points with the same scenario (and so the same runs): " in text
    dominance = text.split("## Which front dominates")[1].split("##")[0]
    assert len(re.findall(r"^- plant\.x0\[0\] = ", dominance, re.M)) == 6


def test_an_interrupted_fronts_comparison_resumes_and_then_computes_nothing(session):
    folder, log = session
    assert log["interrupted"]["code"] == 130 and "tune.db" in log["after_interrupt"]
    assert "sweep.parquet" not in log["after_interrupt"]
    runs, trials = _computed(log["resumed"]["stdout"])
    assert runs == 24 and trials == 3  # 6 points x 2 grid points x 2 draws; the 4 trials less the one stored
    assert _computed(log["again"]["stdout"]) == (0, 0)
    assert "2 tunings of 1 controllers" in log["again"]["stdout"]
