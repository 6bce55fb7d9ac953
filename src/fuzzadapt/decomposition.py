"""Decomposition of the control gain matrix (Lemma 1, eq. 23; Lemma 2, eq. 24).

``G = Gs D T`` with ``Gs`` symmetric positive definite, ``D`` diagonal with entries +1/-1 (the
control direction) and ``T`` unit upper triangular. Construction (after Costa, Hsu et al.):
factor ``G = L Lam U`` without pivoting (L unit lower, U unit upper, ``Lam = diag(Delta_1,
Delta_2/Delta_1, ...)`` from the leading principal minors ``Delta_k``), then ``D = sign(Lam)``,
``Gs = L |Lam| L^T`` and ``T = D L^{-T} D U``.

Lemma 2: for diagonal positive ``B``, ``G B`` has the same D (its minors are ``b_11...b_kk Delta_k``).
"""

from . import _jax  # noqa: F401  (float64)
import jax
import jax.numpy as jnp
import numpy as np

from .errors import SingularMinorError

__all__ = ["ldu", "leading_minors", "minors_at", "decompose", "control_direction"]


def _unit_upper(A, pivots):
    """The strict upper part of ``A`` with exact zeros below the diagonal and exact ones on it
    (NaN instead of one in the rows whose pivot is zero or not finite)."""
    p = A.shape[0]
    rows, cols = jnp.arange(p)[:, None], jnp.arange(p)[None, :]
    one = jnp.where(jnp.isfinite(pivots) & (pivots != 0), 1.0, jnp.nan)
    return jnp.where(cols > rows, A, jnp.where(cols == rows, one[:, None], 0.0))


@jax.jit
def _ldu(G):
    p = G.shape[0]
    rows, cols = jnp.arange(p)[:, None], jnp.arange(p)[None, :]
    L = jnp.eye(p, dtype=G.dtype)
    A = G
    for k in range(p):
        factors = jnp.where(rows[:, 0] > k, A[:, k] / A[k, k], 0.0)
        L = L + jnp.where(cols == k, factors[:, None], 0.0)
        # update only the rows below k, so that a zero pivot cannot spread NaN (0 * inf) upwards;
        # the entries of column k below the pivot are eliminated: exact zeros, not rounding residue
        eliminated = jnp.where(cols == k, 0.0, A - factors[:, None] * A[k][None, :])
        A = jnp.where(rows > k, eliminated, A)
    pivots = jnp.diagonal(A)
    return L, pivots, _unit_upper(A / pivots[:, None], pivots)


def ldu(G):
    """``G = L diag(pivots) U`` by Gaussian elimination without pivoting.

    Returns ``(L, pivots, U)``; the k-th pivot is ``Delta_k / Delta_(k-1)``. ``L`` is exactly unit
    lower and ``U`` exactly unit upper triangular (the eliminated entries are zeros and the
    diagonals ones, not what rounding leaves there). A zero pivot leaves everything computed from
    the rows above it finite, and puts NaN on the diagonal of ``U`` from its row on. Works under
    ``jit`` and ``vmap``.
    """
    return _ldu(jnp.asarray(G, dtype=float))


def leading_minors(G):
    """``(Delta_1, ..., Delta_p)``, the leading principal minors of ``G``."""
    _, pivots, _ = ldu(G)
    return jnp.cumprod(pivots)


@jax.jit
def minors_at(plant, x):
    """The leading principal minors of the plant's ``G(x)``: one compiled program (kept by JAX's
    persistent cache), where ``leading_minors(plant.G(x))`` run eagerly is some fifteen small
    ones to compile at a run's start (issue 32)."""
    return leading_minors(plant.G(x))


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


@jax.jit
def _gs_d_t(L, pivots, U):
    d = jnp.sign(pivots)
    Gs = (L * jnp.abs(pivots)[None, :]) @ L.T
    eye = jnp.eye(L.shape[0], dtype=L.dtype)
    Linv_T = jax.scipy.linalg.solve_triangular(L, eye, lower=True, unit_diagonal=True).T
    # D L^-T D and U are unit upper triangular (d_i^2 = 1), so is their product: its structure is
    # set exactly, whatever rounding the triangular solve and the product leave
    T = _unit_upper((d[:, None] * Linv_T * d[None, :]) @ U, pivots)
    return Gs, jnp.diag(d), T


def decompose(G):
    """Lemma 1: return ``(Gs, D, T)`` with ``G = Gs @ D @ T``.

    ``D`` is returned as a matrix; ``T`` is exactly unit upper triangular. Raises
    :class:`SingularMinorError` (a ``ValueError``) when a leading principal minor is zero; under
    ``jit`` that check cannot run and the result is non-finite (NaN on the diagonal of ``T``).
    """
    L, pivots, U = ldu(G)
    _check_minors(pivots)
    return _gs_d_t(L, pivots, U)


def control_direction(G):
    """The control direction of Lemma 1: the diagonal of D in ``G = L D U`` (eq. 23).

    ``G``: the plant's input gain matrix at one state, shape (p, p) (a traced array works: the
    function is ``jit``/``vmap``-able). Returns an array of shape (p,) with entries +1 or -1:
    ``sign(Delta_1), sign(Delta_2 / Delta_1), ..., sign(Delta_p / Delta_{p-1})``, the signs of the
    ratios of G's leading principal minors (the pivots of its LDU factorisation). Raises
    :class:`SingularMinorError` (a ``ValueError``) when a leading minor is zero (Lemma 1 needs them
    nonzero); under ``jit`` that check cannot run and a zero minor gives 0 or NaN entries."""
    _, pivots, _ = ldu(G)
    _check_minors(pivots)
    return jnp.sign(pivots)
