"""The recommended configuration beyond the paper's 10 s (issue: trusting the design beyond 10
seconds).

Each robot scenario's ``-robust-1khz`` variant (dt = 1e-3) over 120 s and its ``-robust`` variant
(dt = 1e-4) over 60 s (600 000 closed-loop samples, six times the paper's horizon; over 40 s
the reversed robot's error is still 1.2e-2 in the last 20 s: it settles slowly; over 60 s the
largest is 8.2e-3, robot-deadzone-robust-reversed). The full 600 s of
every variant is ``fuzzadapt long-runs``, docs/data/long-runs, kept out of the suite for its time),
positive and reversed direction: bounded, max |e_i| over the last 20 s <= 1e-2, max |v_i| after
the first second <= 100, both at every closed-loop sample (the run's in-loop metrics, not its
1 kHz record). Each class runs on its own test worker. The runs are the compiled engine's
(:func:`~fuzzadapt.export.engine.summarize_c`, about a sixth of the JAX loop's time; equal to it
to 1e-12 on these laws' structure, tests/test_engine_c.py) where a C compiler exists, JAX's
:func:`~fuzzadapt.simulation.summary.summarize` where none does.
"""

import numpy as np
import pytest

from conftest import HAS_COMPILER
from fuzzadapt.config import build, load_scenario
from fuzzadapt.simulation.summary import summarize

pytestmark = pytest.mark.slow

if HAS_COMPILER:
    from fuzzadapt.export.engine import summarize_c as summarize  # noqa: F811


def _check(name, dt=1e-4):
    """The run's metrics (the campaigns' and ``fuzzadapt long-runs``' path: accumulated at every
    sample, no record)."""
    end = 60.0 if dt < 1e-3 else 120.0
    scenario = load_scenario(name)
    assert scenario.simulation.dt == dt
    loop, x0 = build(scenario)
    m = summarize(loop, x0, t_final=end, dt=dt, record_dt=scenario.simulation.record_dt, window=(end - 20.0, end),
                  control_from=1.0)
    assert m["success"], m["message"]  # bounded, and every interval to t = end computed
    assert m["window"] == [end - 20.0, end] and m["control_from"] == 1.0
    assert np.max(m["max_e"]) <= 1e-2  # every sample of the last 20 s
    assert np.max(m["max_v"]) <= 100.0  # every sample from t = 1 s on


class TestRobotDeadzoneRobust:
    def test_positive_direction(self):
        _check("robot-deadzone-robust")

    def test_reversed_direction(self):
        _check("robot-deadzone-robust-reversed")

    def test_1khz_both_directions(self):
        _check("robot-deadzone-robust-1khz", 1e-3)
        _check("robot-deadzone-robust-1khz-reversed", 1e-3)


class TestRobotBacklashRobust:
    def test_positive_direction(self):
        _check("robot-backlash-robust")

    def test_reversed_direction(self):
        _check("robot-backlash-robust-reversed")

    def test_1khz_both_directions(self):
        _check("robot-backlash-robust-1khz", 1e-3)
        _check("robot-backlash-robust-1khz-reversed", 1e-3)
