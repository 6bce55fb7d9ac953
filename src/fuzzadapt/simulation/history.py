"""The delay history: a ring buffer of past steps, read by cubic Hermite interpolation.

Row ``j mod M`` describes the step ``[t_j, t_(j+1)]``: ``x_j``, the right slope at ``t_j`` (the
first RK4 stage of that step) and the left slope at ``t_(j+1)`` (its last stage; the two differ
when the held input jumps at ``t_(j+1)``). A row is written once, when its step ends, in a single
update that depends on every read made during the step, so the buffer is updated in place.
``M = ceil(tau_max / dt) + 3``: memory is bounded by the longest delay, not by the run length.

A read at time ``s`` during the step from ``t_k`` (``s = t0 + offset dt``):
- ``s < t0``: the initial function ``phi(s)``, exactly;
- ``t_j <= s < t_(j+1) <= t_k``: the cubic Hermite interpolant on ``[t_j, t_(j+1)]`` (``x_(j+1)``
  from row ``j+1``, or the current state when ``j + 1 = k``), fourth-order accurate;
- ``s >= t_k`` (a delay shorter than the stage offset): ``x_k + (s - t_k) x_k'`` with the current
  right slope.
"""

import math

import jax
import jax.numpy as jnp

__all__ = ["history_size", "empty", "store", "read"]


def history_size(tau_max, dt):
    """Number of rows needed for delays up to ``tau_max``."""
    return int(math.ceil(tau_max / dt)) + 3


def empty(size, n):
    """An empty buffer for an ``n``-dimensional state: shape ``(size, 3, n)``."""
    return jnp.zeros((size, 3, n))


def store(hist, k, x, right_slope, left_slope_next):
    """Write the step from ``t_k``: ``x_k``, its right slope, the left slope at ``t_(k+1)``."""
    row = jnp.stack([x, right_slope, left_slope_next])
    # lax's update (not ``.at[].set``, whose negative-index select defeats the in-place update)
    return jax.lax.dynamic_update_index_in_dim(hist, row, k % hist.shape[0], axis=0)


def read(hist, k, offset, x_k, slope_k, phi, t0, dt):
    """The state at ``s = t0 + offset * dt`` while stepping from ``t_k`` (``offset`` in steps).

    ``offset`` is a vector of m offsets (one per delay); the result is ``(m, n)``.
    """
    M = hist.shape[0]
    offset = jnp.atleast_1d(offset)
    j = jnp.floor(offset)
    theta = (offset - j)[..., None]
    j = j.astype(k.dtype)
    # one dynamic slice per delay: a vector gather here compiles to a loop over the whole buffer
    row = jnp.stack([jax.lax.dynamic_index_in_dim(hist, j[m] % M, keepdims=False) for m in range(offset.shape[0])])
    after = jnp.stack([jax.lax.dynamic_index_in_dim(hist, (j[m] + 1) % M, keepdims=False)[0]
                       for m in range(offset.shape[0])])
    x_next = jnp.where((j + 1 >= k)[..., None], x_k, after)
    th2 = theta * theta
    th3 = th2 * theta
    hermite = (
        (2 * th3 - 3 * th2 + 1) * row[..., 0, :]
        + (th3 - 2 * th2 + theta) * dt * row[..., 1, :]
        + (-2 * th3 + 3 * th2) * x_next
        + (th3 - th2) * dt * row[..., 2, :]
    )
    ahead = x_k + (offset - k)[..., None] * dt * slope_k
    s = t0 + offset * dt
    before = jnp.vectorize(phi, signature="()->(n)")(s)
    return jnp.where((offset < 0)[..., None], before, jnp.where((j >= k)[..., None], ahead, hermite))
