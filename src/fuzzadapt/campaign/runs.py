"""One run of a campaign: the base scenario with the run's values set, built and summarised.

Everything a worker needs travels as plain data (the base tables, the run's values, the
settings), so a run is computed the same way in this process, in a worker process or on a Dask
worker, and gives the same numbers bit for bit.
"""

import copy
import dataclasses
import time

import numpy as np

from ..errors import ConfigError
from ..simulation.metric_definitions import DEFAULT_BAND, PER_OUTPUT, combine

__all__ = ["Settings", "scenario_for", "prepare", "evaluate", "row_of", "METRIC_COLUMNS"]


CONTROL_FROM = 1.0  # campaigns judge max_v from 1 s on (the start's transient is peak_v's)


@dataclasses.dataclass(frozen=True)
class Settings:
    """What every run of a campaign shares: the base tables and the run settings."""

    base: dict
    label: str
    horizon: float | None = None
    dt: float | None = None
    window: tuple | None = None
    control_from: float = CONTROL_FROM
    band: float = DEFAULT_BAND


def _broadcast(data, path, value):
    """A scalar for a key whose value is a list: the scalar for every entry."""
    from ..config.paths import get_path

    try:
        current = get_path(data, path)
    except ConfigError:
        return value
    if isinstance(current, list) and not isinstance(value, list) and all(not isinstance(c, list) for c in current):
        return [value] * len(current)
    return value


def scenario_for(settings, values):
    """``(tables, values)``: the tables of one run, the base with ``values`` (``((path, value),
    ...)``) and the campaign's horizon and dt set, and the values as set (a scalar for a list key
    broadcast). Errors name the path."""
    from ..config.paths import set_path
    from ..config.scenario import schema_allows

    data = settings.base
    sim = dict(data.get("simulation", {}))
    if settings.horizon is not None:
        sim["t_final"] = settings.horizon
    if settings.dt is not None:
        sim["dt"] = settings.dt
        if sim.get("record_dt") is not None and sim["record_dt"] < settings.dt:
            sim["record_dt"] = settings.dt
    data = data | {"simulation": sim}
    if values:
        data = copy.deepcopy(data)  # one copy, the values set in it
    effective = []
    for path, value in values:
        value = _broadcast(data, path, value)
        data = set_path(data, path, value, create=schema_allows(data), copy_data=False)
        effective.append((path, value))
    return data, tuple(effective)


def prepare(settings, values):
    """``(loop, x0, run settings dict, full tables, values as set)`` of a run, validated (a
    ConfigError names the run's path or key)."""
    from ..config import build, parse_scenario
    from ..simulation.driver import default_record_dt

    data, effective = scenario_for(settings, values)
    scenario = parse_scenario(data, settings.label)
    loop, x0 = build(scenario)
    sim = scenario.simulation
    run = {"t_final": sim.t_final, "dt": sim.dt, "record_dt": default_record_dt(sim.dt, sim.record_dt)}
    return loop, x0, run, data, effective


METRIC_COLUMNS = PER_OUTPUT  # defined in simulation/metric_definitions.py, as docs/metrics.md says


def row_of(values, metrics, wall_s, run=None):
    """A table row: the run's metrics (each per output ``name_i`` and combined over the outputs
    ``name``, :func:`~fuzzadapt.simulation.metric_definitions.combine`), the run's ``dt`` and
    ``record_dt`` (``run``) and the settling band."""
    row = {}
    for name in METRIC_COLUMNS:
        a = np.asarray(metrics[name], dtype=float)
        row[name] = combine(name, a)
        for i, v in enumerate(a):
            row[f"{name}_{i + 1}"] = float(v)
    row |= {"success": bool(metrics["success"]), "t_diverged": metrics["t_diverged"], "message": metrics["message"],
            "zeta_final": metrics["zeta_final"], "fuzzy_outside": metrics["fuzzy_outside"], "band": metrics["band"],
            "wall_s": wall_s}
    if run is not None:
        row |= {"dt": float(run["dt"]), "record_dt": float(run["record_dt"])}
    return row


def evaluate(settings, values):
    """Build and summarise one run; a dict of its metrics (JSON-ready)."""
    import fuzzadapt  # noqa: F401  (float64 in a worker)
    from ..simulation.summary import summarize

    start = time.perf_counter()
    loop, x0, run, _, _ = prepare(settings, values)
    metrics = summarize(loop, x0, t_final=run["t_final"], dt=run["dt"], record_dt=run["record_dt"],
                        window=settings.window, control_from=settings.control_from, band=settings.band)
    return row_of(values, metrics, time.perf_counter() - start, run)


def evaluate_batch(settings, batch):
    """Summarise runs that share one structure as one ``vmap``ped batch; their rows, in order."""
    import fuzzadapt  # noqa: F401
    from ..simulation.summary import summarize_batch

    start = time.perf_counter()
    prepared = [prepare(settings, values) for values in batch]
    run = prepared[0][2]
    metrics = summarize_batch([p[0] for p in prepared], [p[1] for p in prepared], t_final=run["t_final"],
                              dt=run["dt"], record_dt=run["record_dt"], window=settings.window,
                              control_from=settings.control_from, band=settings.band)
    wall = (time.perf_counter() - start) / len(batch)
    return [row_of(values, m, wall, p[2]) for values, m, p in zip(batch, metrics, prepared)]
