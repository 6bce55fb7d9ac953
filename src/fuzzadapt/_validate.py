"""Argument checks and field converters shared by the parameter objects.

Messages name the argument in backticks. The converters are used as
``field(converter=vector(...))`` (:mod:`._pytree`): each takes ``(value, name=, owner=)``.
"""

import math

import numpy as np
from . import _jax  # noqa: F401  (float64)
import jax.numpy as jnp

from .errors import ConfigError

__all__ = ["as_vector", "require", "vector", "scalar", "number", "int_tuple", "size_of", "inferred_size", "default",
           "optional_bound"]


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


_CHECKS = {
    "positive": (lambda a: a > 0, "> 0"),
    "nonnegative": (lambda a: a >= 0, ">= 0"),
    "negative": (lambda a: a < 0, "< 0"),
}


def _check(name, value, check, why):
    if check is None:
        return
    test, text = _CHECKS[check]
    require(test(np.asarray(value)), f"`{name}` must be {text}{f' ({why})' if why else ''}, got "
                                     f"{np.asarray(value).tolist()}")


def vector(size=None, check=None, why="", label=None):
    """Converter: a float64 vector, a scalar broadcast to ``size`` (an int, or a callable of the
    owner such as ``size_of("size")``), finite, and optionally ``check``ed (``"positive"``,
    ``"nonnegative"`` or ``"negative"``; ``why`` cites the equation). ``label`` replaces the field's
    name in messages."""
    def convert(value, *, name, owner):
        name = label or name
        n = size(owner) if callable(size) else size
        arr = as_vector(name, value, n)
        _check(name, arr, check, why)
        return arr
    return convert


def scalar(check=None, why="", finite=True):
    """Converter: a float64 0-d array, optionally ``check``ed."""
    def convert(value, *, name, owner):
        try:
            x = float(value)
        except (TypeError, ValueError):
            raise ConfigError(f"`{name}` must be a number, got {value!r}") from None
        if finite and not math.isfinite(x):
            raise ConfigError(f"`{name}` must be finite, got {x}")
        _check(name, x, check, why)
        return jnp.asarray(x)
    return convert


def number(check=None, why="", finite=True):
    """Converter: a Python float (for static fields), optionally ``check``ed."""
    to_array = scalar(check, why, finite)

    def convert(value, *, name, owner):
        return float(to_array(value, name=name, owner=owner))
    return convert


def int_tuple(minimum=1):
    """Converter: a tuple of ints, each at least ``minimum`` (relative degrees, set counts)."""
    def convert(value, *, name, owner):
        out = tuple(int(r) for r in np.atleast_1d(value))
        require(all(r >= minimum for r in out), f"`{name}` must all be >= {minimum}, got {list(out)}")
        return out
    return convert


def size_of(field_name):
    """A size given by another field of the owner (``None`` there: the size of ``field_name``'s
    sibling vectors is inferred by the converter that fills it)."""
    return lambda owner: getattr(owner, field_name)


def inferred_size(sibling):
    """Converter for a ``size`` field: the value, or when ``None`` the length of the field
    ``sibling`` as given (a scalar counts as one channel)."""
    def convert(value, *, name, owner):
        return int(np.size(getattr(owner, sibling))) if value is None else int(value)
    return convert


def default(make):
    """Converter: ``make(owner)`` when the value is ``None``, else the value unchanged."""
    def convert(value, *, name, owner):
        return make(owner) if value is None else value
    return convert


def optional_bound(value):
    """A projection bound as a parameter object holds it: ``None`` where ``value`` is inf (off: the
    structure), else the float as a scalar leaf (so that a traced law reads it as a parameter)."""
    value = float(value)
    return None if value == math.inf else jnp.asarray(value)
