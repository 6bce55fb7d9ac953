"""The delay history: a ring buffer of past states and slopes, read by cubic Hermite interpolation.

Slot ``k mod M`` holds ``x_k``, the left slope at ``t_k`` (the last RK4 stage of the step that
ended there) and the right slope (the first RK4 stage of the step that starts there; they differ
when the held input jumps). ``M = ceil(tau_max / dt) + 3``, so memory is bounded by the longest
delay, not by the run length.

A read at time ``s`` during the step from ``t_k``:
- ``s < t0``: the initial function ``phi(s)``, exactly;
- ``t_j <= s < t_(j+1) <= t_k``: the cubic Hermite interpolant of slots j and j+1 (x, right
  slope at j, x, left slope at j+1), fourth-order accurate;
- ``s >= t_k`` (a delay shorter than the stage offset): ``x_k + (s - t_k) x_k'`` with the current
  right slope.
"""

import math

import jax.numpy as jnp

__all__ = ["history_size", "empty", "store_point", "store_slope", "read"]


def history_size(tau_max, dt):
    """Number of slots needed for delays up to ``tau_max``."""
    return int(math.ceil(tau_max / dt)) + 3


def empty(size, n):
    """An empty buffer for an ``n``-dimensional state: ``(xs, left_slopes, right_slopes)``."""
    z = jnp.zeros((size, n))
    return (z, z, z)


def store_point(hist, k, x, left_slope):
    """Write ``x_k`` and its left slope into slot ``k mod M``."""
    xs, dl, dr = hist
    slot = k % xs.shape[0]
    return (xs.at[slot].set(x), dl.at[slot].set(left_slope), dr)


def store_slope(hist, k, right_slope):
    """Write the right slope at ``t_k``."""
    xs, dl, dr = hist
    return (xs, dl, dr.at[k % xs.shape[0]].set(right_slope))


def read(hist, k, offset, x_k, slope_k, phi, t0, dt):
    """The state at ``s = t0 + offset * dt`` while stepping from ``t_k`` (``offset`` in steps)."""
    xs, dl, dr = hist
    M = xs.shape[0]
    j = jnp.floor(offset)
    theta = offset - j
    j = j.astype(jnp.int64)
    ja, jb = j % M, (j + 1) % M
    th2, th3 = theta * theta, theta * theta * theta
    hermite = (
        (2 * th3 - 3 * th2 + 1) * xs[ja]
        + (th3 - 2 * th2 + theta) * dt * dr[ja]
        + (-2 * th3 + 3 * th2) * xs[jb]
        + (th3 - th2) * dt * dl[jb]
    )
    ahead = x_k + (offset - k) * dt * slope_k
    before = phi(t0 + offset * dt)
    return jnp.where(offset < 0, before, jnp.where(j >= k, ahead, hermite))
