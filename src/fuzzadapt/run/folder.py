"""One run into an output folder (``fuzzadapt run``): every check before anything runs or is
written, the notes and warnings a user should read first, the run, its files and the manifest.

The order is the promise of the command line: bad input (a value, a setting the loop would refuse,
earlier outputs without ``--force``) is refused before any line is printed or any file written;
then the notes (tables taken from a base of another plant kind) and warnings (a sample period too
long for the run, a zeta interval on which N has one sign, a singular G at x(0)) are printed, one
line each; then the run; then ``<name>.csv``, ``<name>.png`` (or the ``--format`` files),
``<name>.resolved.toml`` and ``<name>.manifest.json`` (:mod:`.provenance`).
"""

import dataclasses
import time
from pathlib import Path

import numpy as np

from ..errors import ConfigError

__all__ = ["RunOutcome", "prepare_run", "run_to_folder", "opening_lines", "singular_g_warning", "manifest_path"]


def _positive(value, option):
    if value is not None and not value > 0:
        raise ConfigError(f"{option} must be > 0, got {value}")


@dataclasses.dataclass(frozen=True)
class RunOutcome:
    """What :func:`run_to_folder` did: the scenario, the result, the files written."""

    scenario: object
    result: object
    files: list


def manifest_path(scenario, out):
    """``out/<name>.manifest.json``: a run's manifest, so that runs of several scenarios can share
    a folder."""
    return Path(out) / f"{scenario.name}.manifest.json"


def singular_g_warning(loop, x0):
    """The one-line warning for a control gain matrix G(x0) with a leading principal minor that is
    zero or not finite (Lemma 1 does not hold at the start), or None."""
    from ..decomposition import minors_at

    with np.errstate(all="ignore"):
        minors = np.asarray(minors_at(loop.plant, np.asarray(x0, dtype=float)), dtype=float)
    bad = np.flatnonzero(~np.isfinite(minors) | (minors == 0))
    if not bad.size:
        return None
    return (f"G(x0) has the leading principal minor Delta_{int(bad[0]) + 1} = {minors[bad[0]]:g}: Lemma 1 does not "
            "hold at x(0), so the paper's laws have no control direction to find (`fuzzadapt check` tests the domain)")


def opening_lines(source, scenario, loop, x0, t_final, dt):
    """``(notes, warnings)``: the lines a run prints before it starts."""
    from ..check import estimator_warning, nussbaum_warning, sampling_warning
    from ..config.origins import inherited_tables

    notes = []
    inherited = inherited_tables(source) if isinstance(source, str) else None
    if inherited is not None:
        base, tables = inherited
        notes.append(f"{', '.join(tables)} from {base} (a scenario of another plant kind): check they suit this "
                     "plant (`fuzzadapt show` gives each value's origin)")
    warnings = [w for w in (sampling_warning(loop.reference, t_final, dt), nussbaum_warning(loop.controller),
                            singular_g_warning(loop, x0), estimator_warning(loop, dt)) if w is not None]
    return notes, warnings


def _check_window(window, t_final):
    """``window`` ``(t0, t1)`` (None: the default) within the run, or a ConfigError naming --window."""
    if window is None:
        return None
    t0, t1 = (float(w) for w in window)
    if not (0.0 <= t0 < t1 <= t_final + 1e-12):
        raise ConfigError(f"--window: expected 0 <= T0 < T1 <= the horizon ({t_final:g} s), got {t0:g},{t1:g}")
    return t0, t1


def prepare_run(source, out, *, t_final=None, dt=None, overrides=(), force=False, window=None, files=None):
    """Everything checked, nothing run or written: ``(scenario, resolved tables, loop, x0, settings,
    outputs)`` with ``settings`` the ``t_final``, ``dt`` and ``record_dt`` of the run and its
    judging ``window`` (the one given, else ``[min(5, t_final / 2), t_final]``); ``files`` the
    figure's formats (:class:`~fuzzadapt.outputs.plotting.FigureFiles`)."""
    from ..config import build, parse_scenario
    from ..config.base import resolved_data
    from ..outputs.provenance import refuse_overwrite
    from ..outputs.run_files import run_outputs
    from ..simulation.driver import check_run, default_record_dt

    _positive(t_final, "--t-final")
    _positive(dt, "--dt")
    resolved = resolved_data(source, overrides)
    scenario = parse_scenario(*resolved)
    sim = scenario.simulation
    t_final, dt = sim.t_final if t_final is None else t_final, sim.dt if dt is None else dt
    record_dt = default_record_dt(dt, sim.record_dt)
    data, label = resolved
    # the resolved scenario is the run as made: --t-final and --dt written into its [simulation]
    simulation = dict(data.get("simulation", {})) | {"t_final": t_final, "dt": dt, "record_dt": record_dt}
    resolved = (data | {"simulation": simulation}, label)
    loop, x0 = build(scenario)
    check_run(loop, t_final, dt, record_dt=record_dt)
    window = _check_window(window, t_final) or (min(5.0, 0.5 * t_final), t_final)
    outputs = run_outputs(scenario, out, files) + [manifest_path(scenario, out)]
    refuse_overwrite(outputs, force)
    settings = {"t_final": t_final, "dt": dt, "record_dt": record_dt, "window": window}
    return scenario, resolved, loop, x0, settings, outputs


def run_to_folder(source, out, *, t_final=None, dt=None, overrides=(), figure="auto", force=False, say=print,
                  window=None, files=None, engine="jax"):
    """Run ``source`` (a shipped name or a file) with the ``--set`` ``overrides`` into ``out``;
    ``say(kind, text)`` receives the opening notes and warnings (``kind`` "note" or "warning").
    The in-loop metrics judge errors over ``window`` (``(t0, t1)``, default ``[min(5, t_final /
    2), t_final]``; with a window given, the figure shows that span only) and the control from 0.5 s
    on (the paper's panels); ``files`` the figure's formats and dpi
    (:class:`~fuzzadapt.outputs.plotting.FigureFiles`, default PNG). ``engine``: ``"jax"`` (default) or
    ``"c"``, the compiled C engine (:func:`fuzzadapt.export.engine.simulate_c`, the same record and
    metrics). Returns a :class:`RunOutcome`."""
    from ..io import write_json
    from ..outputs.provenance import manifest, now
    from ..outputs.run_files import write_run
    from ..export.engine import check_engine, simulate_c
    from ..simulation import simulate

    simulate = simulate_c if check_engine(engine) == "c" else simulate
    scenario, resolved, loop, x0, run, _ = prepare_run(source, out, t_final=t_final, dt=dt, overrides=overrides,
                                                       force=force, window=window, files=files)
    notes, warnings = opening_lines(source, scenario, loop, x0, run["t_final"], run["dt"])
    for text in notes:
        say("note", text)
    for text in warnings:
        say("warning", text)
    started, clock = now(), time.perf_counter()
    result = simulate(loop, x0, t_final=run["t_final"], dt=run["dt"], record_dt=run["record_dt"],
                      window=run["window"], control_from=0.5)
    written = write_run(scenario, result, out, resolved, figure=figure, files=files,
                        span=run["window"] if window is not None else None)
    seeds = {"conditions.seed": scenario.conditions.seed} if scenario.conditions is not None else {}
    path = manifest_path(scenario, out)
    write_json(path, manifest(written, started=started, wall_s=time.perf_counter() - clock, overrides=overrides,
                              seeds=seeds), indent=2)
    return RunOutcome(scenario, result, written + [path])
