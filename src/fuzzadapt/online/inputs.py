"""The checks of one sample's input to :class:`~.controller.OnlineController`: its time and its
vectors. Each raises ``ValueError`` naming the argument; none changes anything."""

import math

import numpy as np

from .persistence import same_period

__all__ = ["TIME_TOLERANCE", "sample_time", "vector"]

TIME_TOLERANCE = 1.0e-6  # |t - (t_last + dt)| allowed, as a fraction of dt (plus a few ulps of t)
_EPS = np.finfo(np.float64).eps


def sample_time(t, last, dt, *, caller_dt=None, check_time=True):
    """``t`` as a float once checked: finite, after ``last`` (the previous sample, or None) and,
    if ``check_time``, ``last + dt`` to ``TIME_TOLERANCE * dt``; ``caller_dt`` must be ``dt``."""
    if caller_dt is not None and not same_period(caller_dt, dt):
        raise ValueError(f"sample period dt = {float(caller_dt):g} s does not match the controller's dt = {dt:g} s")
    try:
        t = float(t)
    except (TypeError, ValueError):
        raise ValueError(f"the sample time `t` must be a number, got {t!r}") from None
    if not math.isfinite(t):
        raise ValueError(f"the sample time `t` must be finite, got {t}")
    if last is not None:
        if t <= last:
            what = "repeats" if t == last else "goes backwards"
            raise ValueError(f"the sample time t = {t!r} {what}: the last sample was at t = {last!r}")
        if check_time:
            expected = last + dt
            if abs(t - expected) > TIME_TOLERANCE * dt + 4 * _EPS * abs(t):
                raise ValueError(
                    f"the sample time t = {t!r} is not the next sample: the last was at t = {last!r} and "
                    f"the sample period is dt = {dt:g} s, so t = {expected!r} was expected "
                    "(pass check_time=False to allow other spacings)")
    return t


def vector(value, n, name, label, shape_hint):
    """``value`` as a float64 array of shape ``(n,)``; ``name`` and ``label`` name it in errors,
    ``shape_hint`` says what its entries are."""
    try:
        a = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"the {label} `{name}` must be {n} numbers, got {value!r}") from None
    if a.shape != (n,):
        raise ValueError(f"the {label} `{name}` must have shape ({n},) ({shape_hint}), got {a.shape}")
    return a
