"""Outputs a paper takes as they are (issue 22, point 6): figures as PNG, PDF and SVG at a chosen
dpi, the same bytes for the same figure, a metrics window for `run`; tables as CSV and LaTeX
(`fuzzadapt table`); CITATION.cff and BibTeX (`fuzzadapt cite`). Every new option's bad input
exits 2 naming it, with nothing written."""

import json
import re
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from fuzzadapt.errors import ConfigError
from fuzzadapt.outputs.paired import paired
from fuzzadapt.outputs.plotting import FigureFiles, figure_files, parse_window, save_figure

ROOT = Path(__file__).resolve().parents[1]


# --- figures -------------------------------------------------------------------------------------

def test_formats_are_repeatable_or_a_comma_list():
    assert figure_files(("png,pdf", "svg", "pdf"), 300) == FigureFiles(("png", "pdf", "svg"), 300)
    assert figure_files((), None) == FigureFiles(("png",), 110)
    assert FigureFiles(("pdf", "svg")).shown("a.png") == "a.svg"
    for formats, dpi, named in [(("jpg",), None, "--format"), (("png,",), None, "--format"), ((), 0, "--dpi"),
                                ((), 5000, "--dpi")]:
        with pytest.raises(ConfigError, match=named):
            figure_files(formats, dpi)
    assert parse_window(" 1.5, 3") == (1.5, 3.0)
    for text in ("3,1", "1", "a,b", "-1,2", "1,inf"):
        with pytest.raises(ConfigError, match="--window"):
            parse_window(text)


def _figure():
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(3, 2))
    ax.plot([0, 1, 2], [0, 1, 4], label="y")
    ax.set_title("a figure")
    ax.legend()
    return fig


def test_pdf_and_svg_are_the_same_bytes_every_time(tmp_path):
    files = FigureFiles(("png", "pdf", "svg"), 72)
    first = save_figure(_figure(), tmp_path / "one" / "f.png", files=files)
    second = save_figure(_figure(), tmp_path / "two" / "f.png", files=files)
    assert [p.name for p in first] == ["f.png", "f.pdf", "f.svg"]
    for a, b in zip(first, second):
        assert a.read_bytes() == b.read_bytes(), a.name
    pdf = first[1].read_bytes()
    assert pdf.startswith(b"%PDF") and b"/FontFile2" in pdf and b"/Type3" not in pdf  # TrueType fonts embedded
    assert b"<svg" in first[2].read_bytes()[:400] and b"<dc:date>" not in first[2].read_bytes()
    from PIL import Image

    assert Image.open(first[0]).size == (216, 144)  # 3 x 2 inches at 72 dpi


def test_run_writes_the_formats_and_judges_the_window(tmp_path, run_cli):
    proc = run_cli(["run", "robot-deadzone", "--t-final", "0.2", "--window", "0.05,0.15", "--format", "pdf,svg",
                    "--dpi", "80", "--out", "OUT"], tmp_path)
    assert proc.returncode == 0, proc.stderr
    out = tmp_path / "OUT"
    names = sorted(p.name for p in out.iterdir())
    assert names == ["robot-deadzone.csv", "robot-deadzone.manifest.json", "robot-deadzone.pdf",
                     "robot-deadzone.resolved.toml", "robot-deadzone.svg"]
    assert "max|e| over [0.05, 0.15] = [" in proc.stdout
    manifest = json.loads((out / "robot-deadzone.manifest.json").read_text())
    assert {"robot-deadzone.pdf", "robot-deadzone.svg"} <= set(manifest["outputs"])
    # the in-loop max |e| over the window is the largest |e| of every sample in it: the record's
    # per-interval bands of the intervals that start in [0.05, 0.15) (and the sample at 0.15)
    shown = [float(v) for v in re.search(r"over \[0.05, 0.15\] = \[([^\]]+)\]", proc.stdout).group(1).split(",")]
    record = pd.read_csv(out / "robot-deadzone.csv")
    inside = record[(record["t"] >= 0.05 - 1e-9) & (record["t"] <= 0.15 + 1e-9)]
    for i, value in enumerate(shown, start=1):
        bands = np.maximum(inside[f"e{i}_min"].abs(), inside[f"e{i}_max"].abs())
        assert value == pytest.approx(bands.max(), rel=5e-3)
        assert value < record[f"e{i}"].abs().max()  # e(0) = -0.5 lies outside the window


BAD = {
    "run-window-order": (["run", "robot-deadzone", "--window", "2,1"], "--window"),
    "run-window-horizon": (["run", "robot-deadzone", "--t-final", "1", "--window", "0.5,2"], "--window"),
    "run-format": (["run", "robot-deadzone", "--format", "jpg"], "--format"),
    "run-dpi": (["run", "robot-deadzone", "--dpi", "0"], "--dpi"),
    "reproduce-format": (["reproduce", "--format", "png,tiff"], "--format"),
    "sweep-dpi": (["sweep", "robot-payload-montecarlo", "--quick", "--dpi", "99999"], "--dpi"),
    "tune-format": (["tune", "tune-robot-deadzone-1khz", "--quick", "--format", "eps"], "--format"),
    "table-no-folder": (["table", "missing"], "DIR"),
    "table-empty-folder": (["table", "."], "DIR"),
    "cite-unknown": (["cite", "no-such-scenario"], "no-such-scenario"),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_output_options_exit_2_and_write_nothing(tmp_path, case, run_cli):
    args, named = BAD[case]
    proc = run_cli([*args, "--out", "OUT"] if args[0] not in ("cite",) else args, tmp_path)
    assert proc.returncode == 2, proc.stderr
    assert named in proc.stderr and "Traceback" not in proc.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == []


# --- tables --------------------------------------------------------------------------------------

def _comparison_folder(folder):
    """A campaign table as `compare` writes one: two controllers (cases) x 2 directions x 8 draws."""
    rng = np.random.default_rng(4)
    rows = []
    for c, case in enumerate(("paper", "smooth_$x")):
        for g, direction in enumerate((1, -1)):
            for s in range(8):
                e = 0.01 * (1 + 0.1 * s) * (1.5 if case != "paper" and direction < 0 else 1.0)
                rows.append({"index": len(rows), "grid_index": g, "sample": s, "key": f"k{len(rows)}", "seed": 1,
                             "case": case, "plant.direction": direction, "plant.me": 1 + 0.1 * s,
                             "max_e": e, "max_e_1": e, "ise": e * rng.uniform(1, 2), "energy": 1e3, "tv": 2.0,
                             "max_v": 5.0, "success": not (case == "paper" and s == 7 and direction == 1),
                             "t_diverged": np.nan, "message": "completed"})
    folder.mkdir()
    pd.DataFrame(rows).to_parquet(folder / "sweep.parquet", index=False)
    return pd.DataFrame(rows)


def test_table_writes_grouped_and_paired_tables(tmp_path, run_cli):
    frame = _comparison_folder(tmp_path / "cmp")
    proc = run_cli(["table", "cmp", "--latex", "--csv"], tmp_path)
    assert proc.returncode == 0, proc.stderr
    out = tmp_path / "cmp" / "tables"
    assert sorted(p.name for p in out.iterdir()) == ["by-group.csv", "by-group.tex", "paired.csv", "paired.tex"]
    groups = pd.read_csv(out / "by-group.csv")
    assert list(groups.columns[:3]) == ["case", "plant.direction", "runs"]  # the draws are not groups
    assert list(groups["bounded"]) == [7, 8, 8, 8]
    assert groups["max_e: median"].iloc[0] == pytest.approx(np.median(frame["max_e"][:7]))
    pairs = pd.read_csv(out / "paired.csv")
    row = pairs[(pairs["metric"] == "max_e") & (pairs["plant.direction"] == -1)].iloc[0]
    a, b = frame[(frame["case"] != "paper") & (frame["plant.direction"] == -1)], frame[
        (frame["case"] == "paper") & (frame["plant.direction"] == -1)]
    direct = paired(a["max_e"], b["max_e"])
    assert row["median_ratio"] == pytest.approx(1.5) and row["p_value"] == pytest.approx(direct.p_value)
    tex = (out / "by-group.tex").read_text()
    assert "\\toprule" in tex and "smooth\\_\\$x" in tex and "\\label{tab:by-group}" in tex
    again = run_cli(["table", "cmp"], tmp_path)
    assert again.returncode == 2 and "--force" in again.stderr
    # a comparison's compare.json names the reference the others are paired against
    (tmp_path / "cmp" / "compare.json").write_text(json.dumps({"spec": {"reference": ["smooth_$x"]}}))
    assert run_cli(["table", "cmp", "--csv", "--force"], tmp_path).returncode == 0
    flipped = pd.read_csv(out / "paired.csv")
    assert set(flipped["reference"]) == {"smooth_$x"} and set(flipped["case"]) == {"paper"}


# --- citations -----------------------------------------------------------------------------------

def _entries(text):
    """``{key: (type, fields)}`` of BibTeX text, checking that every entry's braces balance."""
    entries = {}
    for match in re.finditer(r"@(\w+)\{([^,\s]+),\n(.*?)\n\}", text, re.S):
        kind, key, body = match.groups()
        assert body.count("{") == body.count("}"), key
        fields = dict(re.findall(r"^\s+(\w+) = \{(.*)\},?$", body, re.M))
        entries[key] = (kind, fields)
    assert text.count("@") == len(entries)
    return entries


def test_cite_prints_the_tool_the_paper_and_each_method(tmp_path, run_cli):
    plain = _entries(run_cli(["cite"], tmp_path).stdout)
    assert list(plain) == ["fuzzadapt", "boulkroune2010"]
    assert plain["boulkroune2010"][1]["journal"] == "Information Sciences"
    robust = run_cli(["cite", "robot-deadzone-robust"], tmp_path)
    assert robust.returncode == 0, robust.stderr
    keys = _entries(robust.stdout)
    for key in ("nussbaum1983", "tao1994", "polycarpou1996", "peterson1982", "ioannou1996"):
        assert key in keys
    for kind, fields in keys.values():
        needed = {"article": ("author", "title", "journal", "year"), "book": ("author", "title", "publisher", "year"),
                  "inproceedings": ("author", "title", "booktitle", "year"), "misc": ("author", "title")}[kind]
        assert all(f in fields for f in needed), fields
    # a folder: a comparison over baselines, drawn by Latin hypercube, and its paired report
    folder = tmp_path / "cmp"
    folder.mkdir()
    (folder / "sweep.json").write_text(json.dumps({"spec": {
        "base": "delay-backlash", "random": {"samples": 4, "seed": 1},
        "cases": [{"name": "pid", "set": {"controller.kind": "pid"}},
                  {"name": "smc", "set": {"controller.kind": "sliding-mode"}}]}}))
    (folder / "compare.md").write_text("# a comparison\n")
    found = _entries(run_cli(["cite", "cmp"], tmp_path).stdout)
    for key in ("su2000", "astrom2006", "utkin1977", "mckay1979", "wilcoxon1945", "mcnemar1947"):
        assert key in found, key
    assert "tao1994" not in found and "hansen2016" not in found


def test_citation_cff_names_this_version_and_the_paper():
    yaml = pytest.importorskip("yaml")
    from importlib.metadata import version

    from fuzzadapt.outputs.citation import REFERENCES, TOOL_TITLE

    cff = yaml.safe_load((ROOT / "CITATION.cff").read_text())
    assert cff["cff-version"] == "1.2.0" and cff["type"] == "software" and cff["message"]
    assert cff["title"] == TOOL_TITLE and str(cff["version"]) == version("fuzzadapt")
    assert all("name" in a or "family-names" in a for a in cff["authors"])
    paper = next(r for r in cff["references"] if r["type"] == "article")
    fields = REFERENCES["boulkroune2010"][1]
    assert paper["title"] == fields["title"].replace("{MIMO}", "MIMO")
    assert [a["family-names"] for a in paper["authors"]] == ["Boulkroune", "M'Saad", "Chekireb"]
    assert (str(paper["volume"]), f"{paper['start']}--{paper['end']}", str(paper["year"])) == (
        fields["volume"], fields["pages"], fields["year"])


def test_a_region_whose_name_begins_another_is_told_apart(tmp_path):
    from fuzzadapt.outputs.regions import check_regions, fill_regions

    doc = tmp_path / "page.md"
    doc.write_text("<!-- generated: t-1khz-ablation (by x) -->\nold b\n<!-- end: t-1khz-ablation -->\n"
                   "<!-- generated: t-1khz -->\nold a\n<!-- end: t-1khz -->\n")
    check_regions(doc, ["t-1khz", "t-1khz-ablation"])
    fill_regions(doc, {"t-1khz": ["new a"]})
    assert doc.read_text() == ("<!-- generated: t-1khz-ablation (by x) -->\nold b\n<!-- end: t-1khz-ablation -->\n"
                               "<!-- generated: t-1khz -->\nnew a\n<!-- end: t-1khz -->\n")
    doc.write_text("<!-- generated: t-1khz-ablation -->\nb\n<!-- end: t-1khz-ablation -->\n")
    with pytest.raises(ConfigError, match="no generated region `t-1khz`"):
        check_regions(doc, ["t-1khz"])


def test_the_engineer_figure_gives_u_its_own_axis_where_v_dwarfs_it():
    """issue 34: a command the actuator clips (|v| up to hundreds, |u| <= 20) drew u as a flat line
    beside v; u now has a right axis of its own there, and shares v's where the scales are alike."""
    from fuzzadapt.config import build, load_scenario
    from fuzzadapt.outputs.plotting import run_figure
    from fuzzadapt.simulation import simulate

    def input_axes(sets):
        scenario = load_scenario("robot-deadzone-robust-1khz", sets)
        loop, x0 = build(scenario)
        result = simulate(loop, x0, t_final=0.5, dt=1e-3, progress=False)
        fig = run_figure(result, scenario)
        twins = [ax for ax in fig.axes if "delivered" in ax.get_ylabel()]
        return result, twins, fig

    result, twins, _ = input_axes(("conditions.u_max=[2,2]",))
    assert np.max(np.abs(result.signals["v_max"])) > 5 * 2.0 and len(twins) == 2
    _, twins, fig = input_axes(())
    assert twins == []  # u and v alike in scale: one axis
    # and v drawn over u there: the dead-zone's u = 2 (v - 3) has the wider band and hid v's
    ax = next(a for a in fig.axes if a.get_ylabel() == "input 1")
    z = {artist.get_label(): artist.get_zorder() for artist in list(ax.lines) + list(ax.collections)}
    assert min(z["v1 commanded: min-max of every sample"], z["v1 commanded: mean per interval"]) > max(
        z["u1 delivered: min-max of every sample"], z["u1 delivered: mean per interval"])


def test_the_engineer_figure_shows_a_gain_per_channel_for_a_direction_searched_per_channel():
    """issue 34: with the direction switched per channel the last row drew one zeta that never moves
    and p lines each labelled N(zeta); it now draws N_i and k0_i, one labelled line per channel."""
    from fuzzadapt.config import build, load_scenario
    from fuzzadapt.outputs.plotting import run_figure
    from fuzzadapt.simulation import simulate

    scenario = load_scenario("robot-deadzone-recommended-1khz")
    loop, x0 = build(scenario)
    fig = run_figure(simulate(loop, x0, t_final=0.2, dt=1e-3, progress=False), scenario)
    labels = {ax.get_ylabel(): [line.get_label() for line in ax.get_lines()] for ax in fig.axes}
    assert labels["switched gain N_i"] == ["N1 (channel 1)", "N2 (channel 2)"]
    assert labels["robust gain k0_i"] == ["k01", "k02"] and "zeta" not in labels and "N(zeta)" not in labels
