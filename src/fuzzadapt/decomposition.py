"""Decomposition of the control gain matrix (Lemma 1, eq. 23; Lemma 2, eq. 24).

``G = Gs D T`` with ``Gs`` symmetric positive definite, ``D`` diagonal with entries +1/-1 (the
control direction) and ``T`` unit upper triangular. Construction (after Costa, Hsu et al.):
factor ``G = L Lam U`` without pivoting (L unit lower, U unit upper, ``Lam = diag(Delta_1,
Delta_2/Delta_1, ...)`` from the leading principal minors ``Delta_k``), then ``D = sign(Lam)``,
``Gs = L |Lam| L^T`` and ``T = D L^{-T} D U``.

Lemma 2: for diagonal positive ``B``, ``G B`` has the same D (its minors are ``b_11...b_kk Delta_k``).
"""

import jax
import jax.numpy as jnp
import numpy as np

from .errors import SingularMinorError

__all__ = ["ldu", "leading_minors", "decompose", "control_direction"]


def ldu(G):
    """``G = L diag(pivots) U`` by Gaussian elimination without pivoting.

    Returns ``(L, pivots, U)``. The k-th pivot is ``Delta_k / Delta_(k-1)``.
    """
    G = jnp.asarray(G, dtype=float)
    p = G.shape[0]
    L = jnp.eye(p)
    A = G
    below = jnp.arange(p)[:, None]
    for k in range(p):
        pivot = A[k, k]
        factors = jnp.where(jnp.arange(p) > k, A[:, k] / pivot, 0.0)
        L = L.at[:, k].add(factors)
        # update only the rows below k, so that a zero pivot cannot spread NaN (0 * inf) upwards
        A = jnp.where(below > k, A - factors[:, None] * A[k][None, :], A)
    pivots = jnp.diagonal(A)
    U = A / pivots[:, None]
    return L, pivots, U


def leading_minors(G):
    """``(Delta_1, ..., Delta_p)``, the leading principal minors of ``G``."""
    _, pivots, _ = ldu(G)
    return jnp.cumprod(pivots)


def _check_minors(pivots):
    if isinstance(pivots, jax.core.Tracer):
        return
    piv = np.asarray(pivots)
    with np.errstate(invalid="ignore", over="ignore"):
        minors = np.cumprod(piv)
    bad = np.flatnonzero(~np.isfinite(piv) | (minors == 0))
    if bad.size:
        k = int(bad[0]) + 1
        raise SingularMinorError(
            f"leading principal minor Delta_{k} of the control gain matrix is zero: Lemma 1 needs all "
            f"leading minors non-zero (minors: {minors.tolist()})"
        )


def decompose(G):
    """Lemma 1: return ``(Gs, D, T)`` with ``G = Gs @ D @ T``.

    ``D`` is returned as a matrix. Raises :class:`SingularMinorError` (a ``ValueError``) when a
    leading principal minor is zero; under ``jit`` that check cannot run and the result is non-finite.
    """
    L, pivots, U = ldu(G)
    _check_minors(pivots)
    d = jnp.sign(pivots)
    Gs = (L * jnp.abs(pivots)[None, :]) @ L.T
    Linv_T = jax.scipy.linalg.solve_triangular(L, jnp.eye(L.shape[0]), lower=True, unit_diagonal=True).T
    T = (d[:, None] * Linv_T * d[None, :]) @ U
    return Gs, jnp.diag(d), T


def control_direction(G):
    """The diagonal of D: ``sign(Delta_1), sign(Delta_2/Delta_1), ...`` (Lemma 1)."""
    _, pivots, _ = ldu(G)
    _check_minors(pivots)
    return jnp.sign(pivots)
