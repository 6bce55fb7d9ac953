"""Argument checks shared by the parameter objects. Messages name the argument in backticks."""

import numpy as np
import jax.numpy as jnp

from .errors import ConfigError

__all__ = ["as_vector", "require"]


def as_vector(name, value, size=None):
    """``value`` as a float64 1-D array (a scalar is broadcast to ``size``), checked finite."""
    arr = np.asarray(value, dtype=float)
    if arr.ndim == 0 and size is not None:
        arr = np.full(size, float(arr))
    if arr.ndim != 1:
        raise ConfigError(f"`{name}` must be a number or a list of numbers, got shape {arr.shape}")
    if size is not None and arr.shape[0] != size:
        raise ConfigError(f"`{name}` must have {size} entries (one per output), got {arr.shape[0]}")
    if not np.all(np.isfinite(arr)):
        raise ConfigError(f"`{name}` must be finite, got {arr.tolist()}")
    return jnp.asarray(arr)


def require(condition, message):
    """Raise :class:`ConfigError` with ``message`` unless ``condition`` holds for every entry."""
    if not bool(np.all(condition)):
        raise ConfigError(message)
