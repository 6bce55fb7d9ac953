"""``fuzzadapt run SCENARIO``: the run into its folder (:mod:`.folder`), then the summary lines
from every sample: max|e| and max|v| over the metrics window, the transient, the chattering."""

__all__ = ["run_command", "short"]


def short(values):
    """``[v1, v2, ...]`` to 3 significant digits: a per-output value on one line."""
    return "[" + ", ".join(f"{v:.3g}" for v in values) + "]"


def run_command(scenario, out, *, t_final=None, dt=None, overrides=(), figure="auto", force=False, window=None,
                formats=(), dpi=None, engine="jax", echo=print, warn=print):
    """Simulate ``scenario`` into ``out`` (:func:`~.folder.run_to_folder`), print its summary
    through ``echo`` and its notes and warnings through ``warn``; returns the exit code (0, or 1
    when the run diverged; its outputs are written either way). ``window``: the ``--window``
    text ``"T0,T1"``; ``formats``, ``dpi``: the figure files
    (:func:`~fuzzadapt.outputs.plotting.figure_files`). Bad input raises
    :class:`~fuzzadapt.errors.ConfigError` before anything is written."""
    from ..outputs.metrics import chattering_line, paper_metrics, transient_line
    from ..outputs.plotting import figure_files, parse_window
    from .folder import run_to_folder

    files = figure_files(formats, dpi)
    span = parse_window(window) if window is not None else None
    outcome = run_to_folder(scenario, out, t_final=t_final, dt=dt, overrides=overrides, figure=figure, force=force,
                            say=lambda kind, text: warn(f"fuzzadapt: {kind}: {text}"),
                            window=span, files=files, engine=engine)
    spec, result = outcome.scenario, outcome.result
    m = paper_metrics(result)
    summary = f"{spec.name}: {result.message}"
    if result.t.size and result.t[-1] > m["window"][0]:
        end = "end" if span is None else f"{m['window'][1]:g}"
        judged = result.t[-1] > m["control_from"]
        max_v = (f"max|v| over [{m['control_from']:g}, end] = {short(m['max_v'])}" if judged else
                 f"max|v| not judged (the run ends at or before {m['control_from']:g} s)")
        summary += f"; max|e| over [{m['window'][0]:g}, {end}] = {short(m['max_e'])}, {max_v} (every sample)"
    echo(summary)
    if result.t.size:
        echo(transient_line(m))
    units = spec.units.inputs if spec.units is not None else None
    line = chattering_line(result, m["chattering"], units)
    if line is not None:
        echo(line)
    echo(f"wrote {', '.join(str(p) for p in outcome.files)}")
    return 0 if result.success else 1
