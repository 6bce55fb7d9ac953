"""Filtered tracking error (eqs. 3-16) and the Lyapunov matrices (eqs. 61-62)."""

from math import comb

import numpy as np
import pytest
import scipy.linalg
from hypothesis import given, settings
from hypothesis import strategies as st

import fuzzadapt  # noqa: F401  (float64)
from fuzzadapt.tracking import (
    companion_matrix,
    derivative_coefficients,
    error_vector,
    filter_coefficients,
    filtered_error,
    lyapunov,
    offsets,
)

SETTINGS = settings(deadline=None, max_examples=50)


@pytest.mark.parametrize("r", [1, 2, 3, 4, 5, 6])
@pytest.mark.parametrize("lam", [0.5, 2.0, 3.7])
def test_filter_coefficients_are_binomial(lam, r):
    got = np.asarray(filter_coefficients(lam, r))
    want = np.array([comb(r - 1, j) * lam ** (r - 1 - j) for j in range(r)], dtype=float)
    assert got.shape == (r,)
    np.testing.assert_allclose(got, want, rtol=1e-14, atol=0)
    assert got[-1] == 1.0


def test_filter_coefficients_paper_example():
    # Example 1: lambda = 2, r = 2: S = 2 e + e'
    np.testing.assert_allclose(np.asarray(filter_coefficients(2.0, 2)), [2.0, 1.0])
    np.testing.assert_allclose(np.asarray(filter_coefficients(2.0, 4)), [8.0, 12.0, 6.0, 1.0])
    np.testing.assert_allclose(np.asarray(derivative_coefficients(2.0, 4)), [0.0, 8.0, 12.0, 6.0])


# e(t) = sum_k Re(c_k exp(mu_k t)): derivatives and (d/dt + lam)^n e in closed form
COEFFS = np.array([1.3, -0.7 + 0.4j, 2.1j])
RATES = np.array([-0.8, 1.5j, -0.3 + 2.0j])


def _e_derivative(t, j):
    return np.real(np.sum(COEFFS * RATES**j * np.exp(RATES * t)))


def _filtered(t, lam, n, extra=0):
    """d^extra/dt^extra of (d/dt + lam)^n e at t."""
    return np.real(np.sum(COEFFS * RATES**extra * (RATES + lam) ** n * np.exp(RATES * t)))


@pytest.mark.parametrize("r", [1, 2, 3, 4])
@pytest.mark.parametrize("t", [0.0, 0.37, 2.5])
def test_filtered_error_is_the_differential_operator(r, t):
    lam = 2.0
    E = np.array([_e_derivative(t, j) for j in range(r)])
    S = float(np.asarray(filter_coefficients(lam, r)) @ E)
    assert S == pytest.approx(_filtered(t, lam, r - 1), rel=1e-12, abs=1e-12)
    # eq. (14): dS/dt = C_r^T E + e^(r)
    dS = float(np.asarray(derivative_coefficients(lam, r)) @ E + _e_derivative(t, r))
    assert dS == pytest.approx(_filtered(t, lam, r - 1, extra=1), rel=1e-12, abs=1e-12)


def test_filtered_error_stacks_subsystems():
    # p = 3 subsystems with r = (1, 2, 3), lambdas differ
    rds = (1, 2, 3)
    lam = np.array([1.0, 2.0, 0.5])
    assert offsets(rds) == (0, 1, 3)
    t = 0.8
    blocks = [np.array([_e_derivative(t, j) for j in range(r)]) for r in rds]
    xd = np.concatenate(blocks) + 1.0
    x = np.full(6, 1.0)
    E = np.asarray(error_vector(x, xd))
    np.testing.assert_allclose(E, np.concatenate(blocks), rtol=0, atol=1e-15)
    S = np.asarray(filtered_error(E, lam, rds))
    want = [_filtered(t, lam[i], r - 1) for i, r in enumerate(rds)]
    np.testing.assert_allclose(S, want, rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("r", [2, 3, 4, 5])
@pytest.mark.parametrize("lam", [0.5, 2.0, 5.0])
def test_companion_matrix_is_hurwitz_at_minus_lambda(lam, r):
    A = np.asarray(companion_matrix(lam, r))
    n = r - 1
    assert A.shape == (n, n)
    # characteristic polynomial (s + lam)^(r-1), the S_i = 0 dynamics of eq. (61)
    np.testing.assert_allclose(np.poly(A), np.poly(np.full(n, -lam)), rtol=1e-12, atol=1e-12)
    eig = np.linalg.eigvals(A)
    assert np.all(eig.real < 0)
    # repeated roots are ill conditioned: an eigenvalue error of order eps^(1/n)
    np.testing.assert_allclose(eig, -lam, rtol=0, atol=1e-3 * lam)
    # a chain of integrators above the last row
    np.testing.assert_array_equal(A[:-1], np.eye(n, k=1)[:-1])


def test_companion_matrix_needs_r_at_least_2():
    with pytest.raises(ValueError, match="`r`"):
        companion_matrix(2.0, 1)


def _random_spd(rng, n):
    M = rng.normal(size=(n, n))
    return M @ M.T + 0.1 * np.eye(n)


def _check_lyapunov(A, Q):
    P = np.asarray(lyapunov(A, Q))
    want = scipy.linalg.solve_continuous_lyapunov(A.T, -Q)  # A^T X + X A = -Q
    scale = np.linalg.norm(want)
    assert np.linalg.norm(P - want) <= 1e-10 * scale
    assert np.linalg.norm(P @ A + A.T @ P + Q) <= 1e-10 * scale * max(1.0, np.linalg.norm(A))
    np.testing.assert_allclose(P, P.T, rtol=0, atol=1e-14 * scale)
    assert np.all(np.linalg.eigvalsh(P) > 0)  # A Hurwitz, Q > 0


@pytest.mark.parametrize("r", [2, 3, 4, 5])
@pytest.mark.parametrize("lam", [0.5, 2.0])
def test_lyapunov_companion(lam, r):
    rng = np.random.default_rng(r)
    A = np.asarray(companion_matrix(lam, r))
    _check_lyapunov(A, np.eye(r - 1))
    _check_lyapunov(A, _random_spd(rng, r - 1))


@SETTINGS
@given(st.integers(1, 5), st.integers(0, 2**32 - 1))
def test_lyapunov_random_hurwitz(n, seed):
    rng = np.random.default_rng(seed)
    M = rng.normal(size=(n, n))
    A = M - (np.max(np.linalg.eigvals(M).real) + rng.uniform(0.2, 2.0)) * np.eye(n)
    _check_lyapunov(A, _random_spd(rng, n))


def test_lyapunov_non_symmetric_convention():
    # a case where the two conventions (A X + X A^T vs A^T X + X A) differ
    A = np.array([[-1.0, 5.0], [0.0, -2.0]])
    Q = np.eye(2)
    P = np.asarray(lyapunov(A, Q))
    wrong = scipy.linalg.solve_continuous_lyapunov(A, -Q)
    assert np.linalg.norm(P - wrong) > 0.1
    np.testing.assert_allclose(P @ A + A.T @ P, -Q, rtol=0, atol=1e-12)
