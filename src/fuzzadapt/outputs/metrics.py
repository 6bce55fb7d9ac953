"""The figures a run reports: the paper's panels as numbers (from the in-loop metrics, every sample),
chattering and how it is said, and :func:`max_abs` of a recorded signal over a window."""

import math

import numpy as np

__all__ = ["finite_or_none", "max_abs", "paper_metrics", "transient_line", "chattering", "chattering_line", "CHATTER_RATIO", "TRANSIENT"]

#: the transient metrics of a run (defined in :mod:`fuzzadapt.simulation.metric_definitions`)
TRANSIENT = ("peak_e", "peak_v", "overshoot", "settle_time", "enter_time")

#: v_i chatters when its total variation per second over the judging window exceeds this many
#: times its peak |v_i|: a smooth sinusoid of full amplitude travels 4 f times its amplitude per
#: second, so the threshold is what a 12.5 Hz oscillation would travel; the shipped smooth
#: configurations measure about 1 per second, the paper's Sign(S) law 2 500 to 8 000.
CHATTER_RATIO = 50.0


def finite_or_none(x):
    """``x`` as a float, or None where it is missing or not finite (a JSON-ready table cell)."""
    return None if x is None or not math.isfinite(x) else float(x)


def _window(result, t_start, t_end):
    mask = result.window(t_start, t_end)
    if not mask.any():
        return None
    return mask


def max_abs(result, signal, t_start=0.0, t_end=np.inf):
    """Channel-wise max |signal| over ``[t_start, t_end]``; NaN where the run did not reach it."""
    mask = _window(result, t_start, t_end)
    if mask is None:
        return np.full(signal.shape[1:], np.nan)
    return np.abs(signal[mask]).max(axis=0)


def paper_metrics(result):
    """The figures the paper's plots show, as numbers (lists per channel), from every sample.

    ``max_e``, ``rms_e`` and ``chattering_v`` (total variation of v per second) over the judging
    window of the run's in-loop metrics (``result.metrics["window"]``: pass ``window`` and
    ``control_from`` to :func:`~fuzzadapt.runner.run_scenario`), ``max_v`` from its
    ``control_from`` on, and ``energy`` over the run, all accumulated at every sample, not read
    from the record; the transient ones (:data:`TRANSIENT`, the settling ``band``) from the start.
    ``e0``: |e_i(0)|; ``max_edot``: max |e_i'| over the window on the record grid
    (e' is a state, continuous, so the record does not hide its peaks the way it can hide a
    chattering v).
    """
    end = float(result.t[-1]) if result.t.size else 0.0
    m = result.metrics
    w0, w1 = m["window"]
    edot = np.stack([result.error_derivative(i, 1) if r > 1 else np.full_like(result.t, np.nan)
                     for i, r in enumerate(result.relative_degrees)], axis=1)

    def tolist(a):
        return [float(v) for v in np.atleast_1d(a)]

    out = {
        "success": bool(result.success),
        "message": result.message,
        "t_end": end,
        "e0": tolist(np.abs(result.e[0])) if result.t.size else [],
        "max_e": tolist(m["max_e"]),
        "max_edot": tolist(max_abs(result, edot, w0, w1)),
        "max_v": tolist(m["max_v"]),
        "rms_e": tolist(m["rms_e"]),
        "chattering_v": tolist(m["tv"]),
        "energy": tolist(m["energy"]),
        "window": [w0, w1],
        "control_from": m["control_from"],
    }
    out |= {name: tolist(m[name]) for name in TRANSIENT} | {"band": m["band"]}
    out["chattering"] = chattering(result)
    if result.zeta is not None and result.t.size:
        out["zeta_final"] = float(result.zeta[-1])
        out["zeta_max"] = float(np.max(np.abs(result.zeta)))
    if "k0" in result.signals and result.t.size:
        out["k0_final"] = tolist(result.signals["k0"][-1])
    return out


def transient_line(m):
    """The transient in one line, from :func:`paper_metrics`' figures (every sample): peak |e| and
    |v| from the start, overshoot, and when each output enters and settles within the band."""
    def times(values):
        return "[" + ", ".join("never" if v != v else f"{v:.3g} s" for v in values) + "]"

    return (f"transient (every sample from t0): peak|e| = {_short(m['peak_e'])}, peak|v| = {_short(m['peak_v'])}, "
            f"overshoot = {_short(m['overshoot'])}; within +-{m['band']:g}: first at {times(m['enter_time'])}, "
            f"settled from {times(m['settle_time'])}")


def _short(values):
    return "[" + ", ".join(f"{v:.3g}" for v in values) + "]"


def chattering(result, ratio=CHATTER_RATIO):
    """The outputs whose control chatters (:data:`CHATTER_RATIO`), from every sample: a list of
    ``{"output": i (1-based), "rate": total variation of v_i per second over the judging window,
    "peak": max |v_i|, "ratio": rate / peak, "band": the mean over the window's record intervals of
    max v_i - min v_i within the interval}`` (empty when none chatters)."""
    m = result.metrics
    w0, w1 = m["window"]
    rows = result.window(w0, w1) & (result.t < w1 - 1e-12)
    width = result.signals["v_max"] - result.signals["v_min"]
    out = []
    for i, (rate, peak) in enumerate(zip(np.atleast_1d(m["tv"]), np.atleast_1d(m["max_v"]))):
        if np.isfinite(rate) and peak > 0 and rate > ratio * peak:
            band = float(width[rows, i].mean()) if rows.any() else float("nan")
            out.append({"output": i + 1, "rate": float(rate), "peak": float(peak), "ratio": float(rate / peak),
                        "band": band})
    return out


def chattering_line(result, entries=None, units=None):
    """One line saying that and how the control chatters, or None: what ``fuzzadapt run`` prints.
    ``units``: the inputs' units (the scenario's ``[units] inputs``), said with each rate (N m per
    second) and peak; without them, "units of v_i per second"."""
    entries = chattering(result) if entries is None else entries
    if not entries:
        return None
    w0, w1 = result.metrics["window"]
    record_dt = float(result.t[1] - result.t[0]) if result.t.size > 1 else result.dt
    parts = []
    for c in entries:
        i = c["output"] - 1
        unit = f" {units[i]}" if units is not None and i < len(units) and units[i] else ""
        text = (f"v{c['output']} travels {c['rate']:.3g}{unit or ' units of v' + str(c['output'])} per second, "
                f"{c['ratio']:.3g} times its peak |v{c['output']}| = {c['peak']:.3g}{unit}")
        if record_dt > result.dt * (1 + 1e-9):
            text += f" (it spans {c['band']:.3g} on average within a {record_dt * 1e3:g} ms record interval)"
        parts.append(text)
    return f"chattering over [{w0:g}, {w1:g}] s: " + "; ".join(parts)
