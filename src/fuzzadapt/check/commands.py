"""The ``commands`` check: the commands of the check's own short run (:func:`.coverage.short_run`)
against the actuator's limit ``[conditions] u_max`` (issue 34: a design that sat at its torque
limits 95-99 % of the time, commanding 525 N m of a 0.5 N m motor, and nothing said so).

From every sample of the run (the loop's metrics, not the record): the peak commanded |v_i| after
the start (``peak_v``) against ``u_max_i``, and the share of the judging window during which the
delivered u_i sat at its limit (``sat_time``). WARN when a channel sits at its limit longer than
:data:`LIMIT_SHARE` of the window (the bound ``fuzzadapt design`` puts on a design); PASS with both
figures otherwise; N/A without ``u_max``.
"""

import numpy as np

from .results import NA, PASS, WARN, CheckResult, nums, vec

__all__ = ["check_commands", "LIMIT_SHARE"]

LIMIT_SHARE = 0.2  # the share of the window at the limit past which a channel is flagged


def check_commands(loop, result, run_seconds):
    """The commands of ``result`` (the check's run, or the text of why there is none) against u_max."""
    name, assumption = "commands", "actuator limit ([conditions] u_max)"
    cond = loop.conditions
    if cond is None or cond.u_max is None:
        return CheckResult(name, assumption, NA, "no [conditions] u_max: no limit to compare the commands with", {})
    if isinstance(result, str):
        return CheckResult(name, assumption, NA, result, {})
    u_max = np.asarray(cond.u_max, dtype=float)
    peak = np.asarray(result.metrics.get("peak_v", np.full(u_max.shape, np.nan)), dtype=float)
    share = np.asarray(result.metrics.get("sat_time", np.full(u_max.shape, np.nan)), dtype=float)
    ev = {"u_max": nums(u_max), "peak_v": nums(peak), "sat_time": nums(share), "run_seconds": float(run_seconds),
          "window": list(result.metrics.get("window", ())), "success": bool(result.success)}
    ratio = peak / u_max
    judged = (f"at the limit {vec(100 * share, '.0f')} % of the window" if np.all(np.isfinite(share))
              else "the share at the limit not judged (the run ended before its window)")
    said = f"{run_seconds:g} s run: peak |v| = {vec(peak)} ({vec(ratio, '.2g')}x u_max = {vec(u_max)}), {judged}"
    if not result.success:
        return CheckResult(name, assumption, WARN, f"{said}; the run {result.message}", ev)
    over = [i for i in range(u_max.size) if np.isfinite(share[i]) and share[i] > LIMIT_SHARE]
    if over:
        i = max(over, key=lambda k: share[k])
        return CheckResult(name, assumption, WARN,
                           f"{said}: input {i + 1} sits at its limit longer than {100 * LIMIT_SHARE:.0f} % of the "
                           "window (the command asks more than the actuator gives: lower gains, a limit-aware law "
                           "with `modifications.limit_aware`, or a larger actuator)", ev)
    return CheckResult(name, assumption, PASS, said, ev)
