"""Every check for a built loop or a scenario, and ``fuzzadapt check`` itself."""

import math
from pathlib import Path

import numpy as np

from ..config import Scenario, build, load_scenario
from ..config.origins import inherited_tables
from ..delays import time_grid
from ..errors import ConfigError
from ..simulation.driver import steps_of
from .assumptions import (check_decomposition, check_delays_assumption, check_direction_patterns, check_equal_slopes,
                          check_highest_derivative, check_lemma1, check_reference)
from .commands import check_commands
from .coverage import check_coverage, short_run
from .estimation import check_estimator
from .domain import sample_states, state_domain
from .results import failures, format_text, nums, to_json
from .nussbaum_range import check_nussbaum_range
from .sampling import check_sampling

__all__ = ["DEFAULT_SAMPLES", "DEFAULT_RUN_SECONDS", "MAX_SAMPLES", "check_loop", "check_scenario", "check_command"]

DEFAULT_SAMPLES = 5000
DEFAULT_RUN_SECONDS = 2.0
MAX_SAMPLES = 1_000_000


def _check_samples(samples):
    if isinstance(samples, bool) or not isinstance(samples, (int, np.integer)) or not 1 <= samples <= MAX_SAMPLES:
        raise ConfigError(f"`--samples` must be a whole number from 1 to {MAX_SAMPLES}, got {samples!r}")
    return int(samples)


def _validate(samples, run_seconds, dt, t_final):
    samples = _check_samples(samples)
    try:
        run = float(run_seconds)
    except (TypeError, ValueError):
        raise ConfigError(f"`--run` must be a number of seconds, got {run_seconds!r}") from None
    if not (math.isfinite(run) and run >= 0):
        raise ConfigError(f"`--run` must be a finite number of seconds >= 0, got {run_seconds!r}")
    if not (dt > 0 and math.isfinite(dt)):
        raise ConfigError(f"`dt` must be a positive number, got {dt!r}")
    if not (t_final > 0 and math.isfinite(t_final)):
        raise ConfigError(f"`t_final` must be a positive number, got {t_final!r}")
    if run > 0 and steps_of("--run", run, dt) < 1:
        raise ConfigError(f"`--run` ({run:g} s) must be at least one step of dt = {dt:g} s")
    return samples, run


def check_loop(loop, x0, t_final, dt, *, samples=DEFAULT_SAMPLES, run_seconds=DEFAULT_RUN_SECONDS, seed=0):
    """Every check for a built closed loop; returns a list of :class:`~.results.CheckResult`.

    Parameters
    ----------
    loop : ClosedLoop
    x0 : array_like, shape (n,)
    t_final, dt : float
        The horizon (Assumptions 1 and 8 are checked on ``[0, t_final]``) and the sample period
        (the coverage run's step, the time grid's spacing up to
        :data:`~fuzzadapt.delays.MAX_GRID_INTERVALS` intervals, and what the ``sampling`` check judges).
    samples : int
        States drawn in the fuzzy domain (x0 is added).
    run_seconds : float
        Length of the coverage run (0 skips it).
    seed : int
        Seed of the state samples.
    """
    samples, run_seconds = _validate(samples, run_seconds, dt, t_final)
    plant, controller = loop.plant, loop.controller
    x0 = np.asarray(x0, dtype=float)
    if x0.shape != (plant.n_states,):
        raise ConfigError(f"`x0` must have {plant.n_states} entries (the plant state), got {list(x0.shape)}")
    lo, hi, notes = state_domain(controller, plant.n_states)
    X = sample_states(lo, hi, x0, samples, seed)
    domain = {"lo": nums(lo), "hi": nums(hi), "samples": samples, "seed": int(seed), "x0_included": True}
    if notes:
        domain["notes"] = notes
    ts = time_grid(0.0, t_final, dt)
    run = short_run(loop, x0, dt, run_seconds)
    results = [
        check_reference(loop.reference, tuple(plant.relative_degrees), ts),
        check_decomposition(loop.actuator),
        check_lemma1(plant, controller, X, domain),
        check_direction_patterns(plant, controller),
        check_highest_derivative(plant, controller, X),
        check_equal_slopes(loop.actuator, controller),
        check_delays_assumption(loop.delay, ts),
        check_coverage(loop, run, run_seconds, dt),
        check_commands(loop, run, run_seconds),
        check_sampling(loop.reference, t_final, dt),
        check_nussbaum_range(controller),
    ]
    if loop.estimator is not None:  # only a loop with an estimator has this check
        results.append(check_estimator(loop, dt))
    return results


def check_scenario(source, *, samples=DEFAULT_SAMPLES, run_seconds=DEFAULT_RUN_SECONDS, seed=0):
    """:func:`check_loop` for a scenario: a shipped name, a TOML path or a validated
    :class:`~fuzzadapt.config.Scenario`; horizon and dt are the file's ``[simulation]``."""
    scenario = source if isinstance(source, Scenario) else load_scenario(str(source) if isinstance(source, Path) else source)
    loop, x0 = build(scenario)
    sim = scenario.simulation
    return check_loop(loop, x0, sim.t_final, sim.dt, samples=samples, run_seconds=run_seconds, seed=seed)


def check_command(scenario, samples=DEFAULT_SAMPLES, run_seconds=DEFAULT_RUN_SECONDS, as_json=False, echo=print,
                  overrides=()):
    """``fuzzadapt check``: load ``scenario`` (a name or a path, with the ``--set`` ``overrides``,
    ``"KEY=VALUE"`` texts as for ``fuzzadapt run``; or a validated Scenario), check, print (text
    or JSON through ``echo``); returns the exit code (0 when nothing fails, 1 otherwise). Bad
    input raises :class:`ConfigError` (exit 2)."""
    _check_samples(samples)  # bad options fail before anything is loaded or computed
    spec = scenario if isinstance(scenario, Scenario) else load_scenario(str(scenario), overrides)
    sim = spec.simulation
    _validate(samples, run_seconds, sim.dt, sim.t_final)
    loop, x0 = build(spec)
    inherited = inherited_tables(str(scenario)) if not isinstance(scenario, Scenario) else None
    if inherited is not None and not as_json:
        echo(f"note: {', '.join(inherited[1])} from {inherited[0]} (a scenario of another plant kind)")
    results = check_loop(loop, x0, sim.t_final, sim.dt, samples=samples, run_seconds=run_seconds)
    echo(to_json(results) if as_json else format_text(results, title=f"{spec.name}: {len(results)} checks "
                                                                       f"({samples} states, {run_seconds:g} s run)"))
    return 1 if failures(results) else 0
