"""Metrics of a run: errors and control over time windows, chattering, adaptive-state summaries."""

import numpy as np

__all__ = ["max_abs", "rms", "total_variation_rate", "paper_metrics"]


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


def rms(result, signal, t_start=0.0, t_end=np.inf):
    mask = _window(result, t_start, t_end)
    if mask is None:
        return np.full(signal.shape[1:], np.nan)
    return np.sqrt(np.mean(signal[mask] ** 2, axis=0))


def total_variation_rate(result, signal, t_start=0.0, t_end=np.inf):
    """Chattering: total variation of ``signal`` per second over the window (on the record grid)."""
    mask = _window(result, t_start, t_end)
    if mask is None or mask.sum() < 2:
        return np.full(signal.shape[1:], np.nan)
    s, t = signal[mask], result.t[mask]
    return np.abs(np.diff(s, axis=0)).sum(axis=0) / (t[-1] - t[0])


def paper_metrics(result, settle=5.0, control_from=0.5):
    """The figures the paper's plots show, as numbers (lists per channel).

    ``e0``: |e_i(0)|; ``max_e`` / ``max_edot``: max |e_i| and |e_i'| over ``[settle, end]``;
    ``max_v``: max |v_i| over ``[control_from, end]`` (panel (d)); ``rms_e`` over
    ``[settle, end]``; ``chattering_v``: total variation of v per second over ``[settle, end]``.
    """
    end = float(result.t[-1]) if result.t.size else 0.0
    edot = np.stack([result.error_derivative(i, 1) if r > 1 else np.full_like(result.t, np.nan)
                     for i, r in enumerate(result.relative_degrees)], axis=1)

    def tolist(a):
        return [float(v) for v in np.atleast_1d(a)]

    out = {
        "success": bool(result.success),
        "message": result.message,
        "t_end": end,
        "e0": tolist(np.abs(result.e[0])) if result.t.size else [],
        "max_e": tolist(max_abs(result, result.e, settle)),
        "max_edot": tolist(max_abs(result, edot, settle)),
        "max_v": tolist(max_abs(result, result.v, control_from)),
        "rms_e": tolist(rms(result, result.e, settle)),
        "chattering_v": tolist(total_variation_rate(result, result.v, settle)),
        "window": [settle, end],
    }
    if result.zeta is not None and result.t.size:
        out["zeta_final"] = float(result.zeta[-1])
        out["zeta_max"] = float(np.max(np.abs(result.zeta)))
    if "k0" in result.signals and result.t.size:
        out["k0_final"] = tolist(result.signals["k0"][-1])
    return out
