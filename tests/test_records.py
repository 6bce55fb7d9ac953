"""What a run records and reports is what the controller did at every sample (issue 16): the
record's bands of v, u and e over each interval, the reported figures from the in-loop metrics,
and the chattering line."""

import numpy as np
import pytest

from fuzzadapt.config import build, load_scenario
from fuzzadapt.outputs.metrics import chattering, chattering_line, paper_metrics
from fuzzadapt.simulation import simulate

T_FINAL, DT, CONTROL_FROM = 2.0, 1.0e-4, 0.5
WINDOW = (1.0, T_FINAL)


@pytest.fixture(scope="module")
def runs():
    """robot-deadzone (the paper's Sign(S) law, which switches at the sample rate) recorded at
    1 kHz and at every sample."""
    system, x0 = build(load_scenario("robot-deadzone"))
    kw = dict(t_final=T_FINAL, dt=DT, window=WINDOW, control_from=CONTROL_FROM)
    return simulate(system, x0, **kw), simulate(system, x0, record_dt=DT, **kw)


def test_reported_max_v_is_the_max_over_every_sample(runs):
    coarse, fine = runs
    every = (fine.t >= CONTROL_FROM - 1e-12) & (fine.t < T_FINAL - 1e-12)
    assert np.array_equal(coarse.metrics["max_v"], np.abs(fine.v[every]).max(axis=0))
    assert np.array_equal(fine.metrics["max_v"], coarse.metrics["max_v"])
    # the decimated record misses the peak: this is what the metrics are for
    decimated = np.abs(coarse.v[coarse.t >= CONTROL_FROM - 1e-12]).max(axis=0)
    assert np.any(decimated < coarse.metrics["max_v"])
    in_window = (fine.t >= WINDOW[0] - 1e-12) & (fine.t < T_FINAL - 1e-12)
    assert np.array_equal(coarse.metrics["max_e"], np.abs(fine.e[in_window]).max(axis=0))


def test_bands_are_min_max_mean_over_every_sample(runs):
    coarse, fine = runs
    stride = 10
    k = coarse.t.size - 1  # the last row's interval lies beyond t_final
    for name, fine_signal in (("v", fine.v), ("u", fine.u), ("e", fine.e)):
        blocks = fine_signal[:k * stride].reshape(k, stride, -1)
        assert np.array_equal(coarse.signals[f"{name}_min"][:k], blocks.min(axis=1))
        assert np.array_equal(coarse.signals[f"{name}_max"][:k], blocks.max(axis=1))
        np.testing.assert_allclose(coarse.signals[f"{name}_mean"][:k], blocks.mean(axis=1), rtol=1e-12, atol=1e-15)
    # at record_dt = dt each band is the sample itself
    assert np.array_equal(fine.signals["v_min"], fine.v) and np.array_equal(fine.signals["v_max"], fine.v)


def test_csv_carries_the_bands(runs, tmp_path):
    coarse, _ = runs
    coarse.to_csv(tmp_path / "run.csv")
    header = (tmp_path / "run.csv").read_text().splitlines()[0].split(",")
    for column in ("v1_min", "v2_max", "u1_mean", "e2_min"):
        assert column in header
    table = np.loadtxt(tmp_path / "run.csv", delimiter=",", skiprows=1)
    np.testing.assert_allclose(table[:, header.index("v2_max")], coarse.signals["v_max"][:, 1], rtol=1e-9)


def test_chattering_is_said_for_the_sign_law_only(runs):
    coarse, _ = runs
    entries = chattering(coarse)
    assert [c["output"] for c in entries] == [1, 2]
    assert all(c["ratio"] > 1000 and c["band"] > 1.0 for c in entries)
    line = chattering_line(coarse)
    assert line.startswith("chattering over [1, 2] s: v1 travels") and "record interval" in line
    assert "units of v1 per second" in line  # no [units]: v's own unit, not 1/s
    assert "N m per second" in chattering_line(coarse, units=["N m", "N m"])
    assert paper_metrics(coarse)["chattering"] == entries

    system, x0 = build(load_scenario("robot-deadzone-robust"))
    smooth = simulate(system, x0, t_final=T_FINAL, dt=DT, window=WINDOW, control_from=CONTROL_FROM)
    assert chattering(smooth) == [] and chattering_line(smooth) is None
