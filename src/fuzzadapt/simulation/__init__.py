"""The sampled-data closed loop (DESIGN.md), its delay history buffer and its result."""

from .loop import Bounds, ClosedLoop, simulate
from .result import SimulationResult

__all__ = ["Bounds", "ClosedLoop", "simulate", "SimulationResult"]
