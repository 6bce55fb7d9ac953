"""Run a scenario: load or take a validated :class:`~fuzzadapt.config.Scenario`, build, simulate."""

from .config import build, load_scenario
from .simulation import simulate

__all__ = ["run_scenario"]


def run_scenario(scenario, *, t_final=None, dt=None, record_dt=None, progress=None):
    """Simulate ``scenario`` (a name, a path or a Scenario); ``t_final``/``dt`` override the file."""
    if isinstance(scenario, str):
        scenario = load_scenario(scenario)
    system, x0 = build(scenario)
    sim = scenario.simulation
    dt = sim.dt if dt is None else dt
    if record_dt is None:
        record_dt = sim.record_dt if sim.record_dt is not None and sim.record_dt >= dt else max(dt, 1.0e-3)
    return simulate(
        system, x0, t_final=sim.t_final if t_final is None else t_final, dt=dt, record_dt=record_dt, progress=progress
    )
