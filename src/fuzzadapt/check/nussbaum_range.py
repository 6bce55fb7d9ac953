"""The ``nussbaum-range`` check, and the warning of ``fuzzadapt run``: a zeta interval on which the
Nussbaum gain N(zeta) has one sign only.

The unknown control direction is found by zeta wandering until N(zeta) (Section 2.3, in (38) and
(63)) takes the sign the plant needs; that needs both signs of N within the values zeta may take.
A projection ``modifications.zeta_limit = L`` keeps zeta in ``[-L, L]``; the run's divergence bound
on zeta (:meth:`~fuzzadapt.controllers.base.NussbaumGain.health_bounds`) caps it too. And while the
robust terms dominate (39), (64) — ``k0_i |S_i| + k1_i S_i^2 >= 0`` — zeta only rises from
zeta(0), so in practice it lives in ``[zeta0, L]``. The check evaluates N on a fine grid of both
intervals and warns when N has one sign on either, naming the function, the interval and the
range of N on it (issue 22: with ``zeta_limit = 1.5`` N1 and N2 are never negative on ``[0, 1.5]``,
so a comparison of Nussbaum functions under that limit is decided by the limit, not the functions).
"""

import numpy as np

from ..nussbaum import nussbaum
from .results import NA, PASS, WARN, CheckResult

__all__ = ["GRID_POINTS", "nussbaum_range", "nussbaum_warning", "check_nussbaum_range"]

GRID_POINTS = 20_001


def _interval(controller):
    """``([-L, L], [zeta0, L])`` with ``L`` the smaller of ``zeta_limit`` and the divergence bound."""
    cap = min(float(controller.modifications.zeta_limit), float(controller.health_bounds()["zeta"]))
    zeta0 = float(np.asarray(controller.zeta0))
    return (-cap, cap), (min(zeta0, cap), cap)


def _switched(controller):
    """Whether the controller's direction search is the hysteresis switching one."""
    return getattr(getattr(controller, "modifications", None), "search", None) is not None


def nussbaum_range(name, interval):
    """``(min N, max N)`` of the Nussbaum function ``name`` on ``interval`` (a fine grid)."""
    values = np.asarray(nussbaum(name)(np.linspace(interval[0], interval[1], GRID_POINTS)))
    return float(values.min()), float(values.max())


def nussbaum_warning(controller):
    """The one-line warning for a controller whose zeta interval gives N one sign only, or None
    (also for a controller without a Nussbaum gain, or whose hysteresis switching search replaces
    N(zeta): its gain takes both signs by construction)."""
    if not controller.has_nussbaum or _switched(controller):
        return None
    for interval, why in zip(_interval(controller), ("allowed", "reached while the robust terms dominate")):
        lo, hi = nussbaum_range(controller.nussbaum, interval)
        if lo >= 0 or hi <= 0:
            sign = "positive" if lo >= 0 else "negative"
            return (f"{controller.nussbaum}(zeta) is never {'negative' if sign == 'positive' else 'positive'} on the "
                    f"zeta interval [{interval[0]:g}, {interval[1]:g}] ({why}; N in [{lo:.3g}, {hi:.3g}]): "
                    "the direction search cannot reach the other sign (raise controller.modifications.zeta_limit "
                    "or choose another nussbaum)")
    return None


def check_nussbaum_range(controller):
    """``WARN`` where :func:`nussbaum_warning` warns, ``PASS`` with the ranges, ``N/A`` without a
    Nussbaum gain."""
    name, assumption = "nussbaum-range", "Section 2.3: N(zeta) takes both signs"
    if not controller.has_nussbaum:
        return CheckResult(name, assumption, NA, "the controller has no Nussbaum gain", {})
    if _switched(controller):
        search = controller.modifications.search
        return CheckResult(name, assumption, NA, "the hysteresis switching search (modifications.direction_search) "
                           f"replaces N(zeta): its gain is +-{float(np.max(np.asarray(search.gain))):g}, both signs "
                           "by construction", {})
    intervals = _interval(controller)
    ranges = [nussbaum_range(controller.nussbaum, i) for i in intervals]
    ev = {"nussbaum": controller.nussbaum, "intervals": [list(i) for i in intervals], "ranges": [list(r) for r in ranges]}
    warning = nussbaum_warning(controller)
    if warning is not None:
        return CheckResult(name, assumption, WARN, warning, ev)
    (a, b), (lo, hi) = intervals[1], ranges[1]
    return CheckResult(name, assumption, PASS,
                       f"{controller.nussbaum}(zeta) takes both signs on [{a:g}, {b:g}] (N in [{lo:.3g}, {hi:.3g}])", ev)
