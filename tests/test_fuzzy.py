"""Fuzzy sets and the grid basis (eq. 34) against scikit-fuzzy and an independent numpy product."""

import itertools

import numpy as np
import pytest
import skfuzzy
from hypothesis import given, settings
from hypothesis import strategies as st

import fuzzadapt  # noqa: F401  (float64)
from fuzzadapt.errors import ConfigError
from fuzzadapt.fuzzy import GridBasis, partition_from_shapes, trapmf, trimf, uniform_partition

SETTINGS = settings(deadline=None, max_examples=60)

# values rounded to 1e-6: XLA on CPU flushes subnormal floats to zero, numpy does not; a point
# such as 1e-311 would compare "equal" to a breakpoint at 0 in JAX only
start = st.floats(-10.0, 10.0, allow_nan=False).map(lambda v: round(v, 6))
# a gap of exactly zero exercises the degenerate (vertical-edge) shapes
gap = st.one_of(st.just(0.0), st.floats(1e-3, 5.0, allow_nan=False))
# fixed sizes keep JAX from compiling a new kernel per example
offsets = st.lists(st.floats(-1.0, 1.0, allow_nan=False).map(lambda v: round(v, 6)), min_size=20, max_size=20)


def _points(breaks, offsets):
    """Random points spread around the breakpoints, plus the breakpoints themselves."""
    lo, hi = min(breaks), max(breaks)
    width = max(hi - lo, 1.0)
    centre = 0.5 * (lo + hi)
    random = [centre + 0.75 * width * o for o in offsets]
    return np.array(list(breaks) + random, dtype=float)


@SETTINGS
@given(start, gap, gap, offsets)
def test_trimf_matches_skfuzzy(a, g1, g2, offs):
    b, c = a + g1, a + g1 + g2
    x = _points((a, b, c), offs)
    got = np.asarray(trimf(x, a, b, c))
    want = skfuzzy.trimf(x, [a, b, c])
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-12)


@SETTINGS
@given(start, gap, gap, gap, offsets)
def test_trapmf_matches_skfuzzy(a, g1, g2, g3, offs):
    b = a + g1
    c = b + g2
    d = c + g3
    x = _points((a, b, c, d), offs)
    got = np.asarray(trapmf(x, a, b, c, d))
    want = skfuzzy.trapmf(x, [a, b, c, d])
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-12)


@pytest.mark.parametrize("abc", [(0.0, 0.0, 1.0), (0.0, 1.0, 1.0), (0.0, 0.0, 0.0), (-1.0, 0.5, 2.0)])
def test_trimf_degenerate_and_breakpoints(abc):
    a, b, c = abc
    x = np.array([a - 1.0, a, 0.5 * (a + b), b, 0.5 * (b + c), c, c + 1.0])
    np.testing.assert_allclose(np.asarray(trimf(x, a, b, c)), skfuzzy.trimf(x, list(abc)), rtol=0, atol=1e-12)
    assert float(trimf(b, a, b, c)) == 1.0


@pytest.mark.parametrize("abcd", [(0.0, 0.0, 0.0, 1.0), (0.0, 1.0, 1.0, 1.0), (0.0, 0.0, 1.0, 1.0),
                                  (0.0, 1.0, 2.0, 3.0), (1.0, 1.0, 1.0, 1.0)])
def test_trapmf_degenerate_and_breakpoints(abcd):
    a, b, c, d = abcd
    x = np.array([a - 1.0, a, 0.5 * (a + b), b, 0.5 * (b + c), c, 0.5 * (c + d), d, d + 1.0])
    np.testing.assert_allclose(np.asarray(trapmf(x, a, b, c, d)), skfuzzy.trapmf(x, list(abcd)), rtol=0, atol=1e-12)


# --- uniform partitions --------------------------------------------------------------------------

interval = st.tuples(st.floats(-20.0, 20.0, allow_nan=False).map(lambda v: round(v, 6)), st.floats(0.1, 30.0, allow_nan=False))


@SETTINGS
@given(interval, st.integers(2, 6), st.lists(st.floats(-2.0, 3.0, allow_nan=False).map(lambda v: round(v, 6)), min_size=20, max_size=20))
def test_uniform_partition_matches_shapes_and_sums_to_one(iv, n, fractions):
    lo, width = iv
    hi = lo + width
    # fractions outside [0, 1] put the point outside [lo, hi]
    z = np.array([lo + f * width for f in fractions] + [lo, hi, lo - 1.0, hi + 1.0])
    got = np.asarray(uniform_partition(z, lo, hi, n))  # (k, n)
    assert got.shape == (z.size, n)
    want = np.asarray(partition_from_shapes(z, lo, hi, n)).T  # built set by set, (n, k)
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-12)
    np.testing.assert_allclose(got.sum(axis=1), 1.0, rtol=0, atol=1e-12)
    assert np.all(got >= 0.0) and np.all(got <= 1.0)


def test_three_sets_are_shoulder_triangle_shoulder():
    lo, hi = -2.0, 2.0
    mid = 0.0
    mu = lambda z: np.asarray(uniform_partition(z, lo, hi, 3))  # noqa: E731
    np.testing.assert_allclose(mu(lo), [1.0, 0.0, 0.0], atol=1e-15)
    np.testing.assert_allclose(mu(mid), [0.0, 1.0, 0.0], atol=1e-15)
    np.testing.assert_allclose(mu(hi), [0.0, 0.0, 1.0], atol=1e-15)
    # shoulders saturate outside the interval
    np.testing.assert_allclose(mu(lo - 5.0), [1.0, 0.0, 0.0], atol=1e-15)
    np.testing.assert_allclose(mu(hi + 5.0), [0.0, 0.0, 1.0], atol=1e-15)
    # linear in between: a quarter of the way
    np.testing.assert_allclose(mu(-1.0), [0.5, 0.5, 0.0], atol=1e-15)
    np.testing.assert_allclose(mu(1.5), [0.0, 0.25, 0.75], atol=1e-15)


def test_uniform_partition_vector_inputs():
    lo = np.array([-2.0, -25.0])
    hi = np.array([2.0, 25.0])
    z = np.array([1.0, -12.5])
    got = np.asarray(uniform_partition(z, lo, hi, 3))
    np.testing.assert_allclose(got, [[0.0, 0.5, 0.5], [0.5, 0.5, 0.0]], atol=1e-15)


# --- grid basis ----------------------------------------------------------------------------------

PAPER_LO = [-2.0] * 4 + [-25.0]
PAPER_HI = [2.0] * 4 + [25.0]


def _reference_psi(z, lo, hi, sets):
    """prod_j mu_{j, l_j}(z_j) over l in C order (first input slowest), pure numpy."""
    mus = []
    for zj, a, b, n in zip(z, lo, hi, sets):
        w = (b - a) / (n - 1)
        zc = min(max(zj, a), b)
        centres = a + w * np.arange(n)
        mus.append(np.maximum(0.0, 1.0 - np.abs(zc - centres) / w))
    return np.array([np.prod([mus[j][l] for j, l in enumerate(idx)])
                     for idx in itertools.product(*[range(n) for n in sets])])


def test_sizes():
    assert GridBasis(lo=PAPER_LO, hi=PAPER_HI, sets=3).size == 243
    assert GridBasis(lo=PAPER_LO[:4], hi=PAPER_HI[:4], sets=3).size == 81
    assert GridBasis(lo=[0.0, 0.0, 0.0], hi=[1.0, 1.0, 1.0], sets=(2, 3, 4)).size == 24


@SETTINGS
@given(st.lists(st.floats(-1.5, 1.5, allow_nan=False), min_size=5, max_size=5))
def test_paper_basis_sums_to_one_and_matches_product(fractions):
    basis = GridBasis(lo=PAPER_LO, hi=PAPER_HI, sets=3)
    z = np.array([f * h for f, h in zip(fractions, PAPER_HI)])  # includes points outside the box
    psi = np.asarray(basis(z))
    assert psi.shape == (243,)
    assert abs(psi.sum() - 1.0) <= 1e-12
    np.testing.assert_allclose(psi, np.asarray(basis.normalised(z)), rtol=0, atol=1e-12)
    np.testing.assert_allclose(psi, _reference_psi(z, PAPER_LO, PAPER_HI, (3,) * 5), rtol=0, atol=1e-12)


@SETTINGS
@given(st.lists(st.floats(-0.5, 1.5, allow_nan=False), min_size=3, max_size=3))
def test_mixed_set_counts(fractions):
    lo, hi, sets = [-1.0, 0.0, 2.0], [1.0, 3.0, 10.0], (2, 3, 4)
    basis = GridBasis(lo=lo, hi=hi, sets=sets)
    z = np.array([a + f * (b - a) for f, a, b in zip(fractions, lo, hi)])
    psi = np.asarray(basis(z))
    assert psi.shape == (24,)
    assert abs(psi.sum() - 1.0) <= 1e-12
    np.testing.assert_allclose(psi, np.asarray(basis.normalised(z)), rtol=0, atol=1e-12)
    np.testing.assert_allclose(psi, _reference_psi(z, lo, hi, sets), rtol=0, atol=1e-12)


def test_c_order_first_input_slowest():
    # with inputs at set centres, exactly one rule fires; its index is C-order ravel of the set indices
    lo, hi, sets = [0.0, 0.0, 0.0], [1.0, 2.0, 3.0], (2, 3, 4)
    basis = GridBasis(lo=lo, hi=hi, sets=sets)
    for idx in itertools.product(*[range(n) for n in sets]):
        z = [a + l * (b - a) / (n - 1) for a, b, n, l in zip(lo, hi, sets, idx)]
        psi = np.asarray(basis(np.array(z)))
        expected = np.zeros(24)
        expected[np.ravel_multi_index(idx, sets)] = 1.0
        np.testing.assert_allclose(psi, expected, atol=1e-12)


@pytest.mark.parametrize(
    "kwargs, name",
    [
        (dict(lo=[0.0, 1.0], hi=[1.0, 1.0], sets=3), "lo"),  # lo == hi
        (dict(lo=[0.0, 2.0], hi=[1.0, 1.0], sets=3), "hi"),  # lo > hi
        (dict(lo=[0.0, 0.0], hi=[1.0, 1.0], sets=1), "sets"),
        (dict(lo=[0.0, 0.0], hi=[1.0, 1.0], sets=(3, 1)), "sets"),
        (dict(lo=[0.0, 0.0], hi=[1.0, 1.0], sets=(2, 3, 4)), "sets"),
        (dict(lo=[0.0, 0.0], hi=[1.0, 1.0, 1.0], sets=3), "hi"),
    ],
)
def test_bad_grid_raises_config_error_naming_parameter(kwargs, name):
    with pytest.raises(ConfigError) as info:
        GridBasis(**kwargs)
    assert name in str(info.value)
    assert isinstance(info.value, ValueError)
