"""The recommended configuration over 600 s (issue: trusting the design beyond 10 seconds).

Each robot scenario's ``-robust`` variant at dt = 1e-4 and ``-robust-1khz`` variant at dt = 1e-3,
positive and reversed direction: bounded over 600 s, max |e_i| over the last 60 s <= 1e-2, max
|v_i| after the first second <= 100. A 1e-4 run is 6 million closed-loop samples (about 40 s here);
each class runs on its own test worker.
"""

import pytest

from fuzzadapt.metrics import max_abs
from fuzzadapt.runner import run_scenario

pytestmark = pytest.mark.slow


def _check(name, dt=1e-4):
    r = run_scenario(name)
    assert r.success, r.message
    assert r.t[-1] == pytest.approx(600.0)
    assert r.dt == dt
    assert max_abs(r, r.e, 540.0).max() <= 1e-2
    assert max_abs(r, r.v, 1.0).max() <= 100.0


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
