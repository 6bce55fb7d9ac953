"""Nussbaum functions (Section 2.3): the two defining limits, a closed-form integral, evenness."""

import math

import numpy as np
import pytest

import fuzzadapt  # noqa: F401  (float64)
from fuzzadapt.errors import ConfigError
from fuzzadapt.nussbaum import EVEN, NUSSBAUM_FUNCTIONS, check_nussbaum, nussbaum, running_average


@pytest.mark.parametrize("name", sorted(NUSSBAUM_FUNCTIONS))
def test_every_listed_function_grows_both_ways(name):
    # 1000 samples resolve the oscillation of each form on its default range (spacing <= period / 10)
    result = check_nussbaum(name, samples=1000)
    assert result["grows_both_ways"], result
    assert result["max_second"] > result["max_first"] > 0
    assert result["min_second"] < result["min_first"] < 0


def test_paper_choice_with_default_grid():
    result = check_nussbaum("N3")
    assert result["grows_both_ways"], result
    assert result["s_max"] == 20.0


def _n1_integral(s):
    return s**2 * np.sin(s) + 2 * s * np.cos(s) - 2 * np.sin(s)


def test_running_average_n1_closed_form():
    s = np.array([30.0, 0.5, 7.3, 100.0, 2.0, 55.5, 2.0 * math.pi, 250.0])  # unsorted on purpose
    got = running_average("N1", s)
    want = _n1_integral(s) / s
    np.testing.assert_allclose(got, want, rtol=1e-9, atol=1e-9)


def test_running_average_scalar():
    got = running_average("N1", 3.0)
    assert got.shape == (1,)
    assert got[0] == pytest.approx(_n1_integral(3.0) / 3.0, rel=1e-10)


def test_running_average_n3_small_s():
    # int_0^s cos(pi z / 2) exp(z^2) dz ~ s + (1 - pi^2/8) s^3 / 3 for small s
    s = 1e-2
    want = 1.0 + (1.0 - math.pi**2 / 8.0) * s**2 / 3.0
    assert running_average("N3", s)[0] == pytest.approx(want, rel=1e-9)


@pytest.mark.parametrize("name", ["N1", "N3"])
def test_even_functions(name):
    assert name in EVEN
    z = np.linspace(-7.0, 7.0, 141)
    fn = NUSSBAUM_FUNCTIONS[name]
    np.testing.assert_allclose(np.asarray(fn(z)), np.asarray(fn(-z)), rtol=1e-13, atol=0)


@pytest.mark.parametrize("name", ["N2", "N1-sin", "N2-sin", "N3-sin"])
def test_other_forms_are_not_even(name):
    assert name not in EVEN
    fn = NUSSBAUM_FUNCTIONS[name]
    z = np.array([0.7, 1.9, 3.3])
    assert not np.allclose(np.asarray(fn(z)), np.asarray(fn(-z)))


def test_values():
    assert float(nussbaum("N3")(0.0)) == 1.0  # the paper's N(zeta(0)) with zeta(0) = 0
    assert float(nussbaum("N3")(1.0)) == pytest.approx(0.0, abs=1e-15)  # cos(pi/2) e
    assert float(nussbaum("N3")(2.0)) == pytest.approx(-math.exp(4.0), rel=1e-14)
    assert float(nussbaum("N1")(math.pi)) == pytest.approx(-math.pi**2, rel=1e-14)
    assert float(nussbaum("N2")(4.0)) == pytest.approx(4.0 * math.cos(2.0), rel=1e-14)
    assert float(nussbaum("N2")(-4.0)) == pytest.approx(-4.0 * math.cos(2.0), rel=1e-14)
    assert float(nussbaum("N1-sin")(1.0)) == pytest.approx(math.sin(1.0), rel=1e-14)
    assert float(nussbaum("N3-sin")(1.0)) == pytest.approx(math.e, rel=1e-14)


def test_unknown_name():
    with pytest.raises(ConfigError, match="N7"):
        nussbaum("N7")
