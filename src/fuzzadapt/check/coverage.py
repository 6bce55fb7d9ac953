"""The ``coverage`` check: how much of a short closed-loop run each fuzzy input spent outside its
interval (the compact sets Omega_z of eq. 34; the package docstring). The run (:func:`short_run`) is
the one :mod:`.commands` judges too."""

import math
import warnings

import numpy as np

from ..delays import DelayWarning
from ..errors import ConfigError
from ..simulation import simulate
from ..simulation.driver import default_record_dt, steps_of
from .domain import fuzzy_systems, input_label
from .results import NA, PASS, WARN, CheckResult, num

__all__ = ["check_coverage", "short_run"]


def _record_dt(run_seconds, dt):
    """The run's record interval: the default (:func:`~fuzzadapt.simulation.driver.default_record_dt`)
    where the run is a whole number of it, else every sample."""
    record_dt = default_record_dt(dt)
    try:
        steps_of("--run", run_seconds, record_dt)
    except ConfigError:
        return dt
    return record_dt


def short_run(loop, x0, dt, run_seconds):
    """The check's closed-loop run of ``run_seconds`` s: a :class:`~fuzzadapt.simulation.SimulationResult`,
    or the text of why there is none (length 0, or a scenario that cannot be simulated)."""
    if run_seconds == 0:
        return "not run (run length 0)"
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", DelayWarning)  # the delays check reports it
            return simulate(loop, x0, t_final=run_seconds, dt=dt, record_dt=_record_dt(run_seconds, dt), progress=False)
    except ConfigError as exc:
        return f"cannot simulate: {exc}"


def check_coverage(loop, result, run_seconds, dt):
    """The fraction of a short run's samples (``result``, :func:`short_run`) in which each fuzzy
    input left its interval."""
    name, assumption = "coverage", "fuzzy domain (eq. 34, compact sets Omega_z)"
    systems = fuzzy_systems(loop.controller)
    if not systems:
        return CheckResult(name, assumption, NA, "the controller has no fuzzy systems", {})
    if isinstance(result, str):
        return CheckResult(name, assumption, NA, result, {})
    sources = {"x": result.x, "S": result.S, "v": result.v}
    K = int(result.t.size)
    ev = {"run_seconds": float(run_seconds), "dt": float(dt), "records": K, "success": bool(result.success),
          "message": result.message, "systems": {}}
    worst = None
    for label, approx in systems:
        lo, hi = np.asarray(approx.basis.lo, dtype=float), np.asarray(approx.basis.hi, dtype=float)
        entry = {}
        for m, (kind, j) in enumerate(approx.inputs):
            z = np.asarray(sources[kind][:, j], dtype=float)
            fin = np.isfinite(z)
            outside = float(np.mean(~fin | (z < lo[m]) | (z > hi[m]))) if K else 0.0
            zmin = float(z[fin].min()) if fin.any() else math.nan
            zmax = float(z[fin].max()) if fin.any() else math.nan
            name_in = input_label(kind, j)
            entry[name_in] = {"lo": float(lo[m]), "hi": float(hi[m]), "outside": outside,
                              "min": num(zmin), "max": num(zmax)}
            if worst is None or outside > worst[0]:
                worst = (outside, label, name_in, lo[m], hi[m], zmin, zmax)
        ev["systems"][label] = entry
    frac, label, name_in, lo_w, hi_w, zmin, zmax = worst
    detail = (f"worst: {label} {name_in} outside [{lo_w:g}, {hi_w:g}] in {100 * frac:.3g}% of {K} samples "
              f"(range [{zmin:.3g}, {zmax:.3g}])")
    if not result.success:
        # a diverging run is the controller's outcome, not a failed assumption (the paper's laws
        # diverge on the reversed plants although every assumption holds: docs/robustness.md)
        return CheckResult(name, assumption, WARN,
                           f"the {run_seconds:g} s run {result.message} (coverage up to there); {detail}", ev)
    if frac > 0:
        return CheckResult(name, assumption, WARN, f"{run_seconds:g} s run: {detail}", ev)
    return CheckResult(name, assumption, PASS,
                       f"{run_seconds:g} s run: every fuzzy input stayed in its interval ({K} samples)", ev)
