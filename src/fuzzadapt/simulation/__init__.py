"""The sampled-data closed loop (docs/semantics.md), its delay history buffer and its result.

- :mod:`.closed_loop`: the parts and their checks;
- :mod:`.step`: one sample period (RK4 with a held input, delayed RK4, Euler controller step);
- :mod:`.record`: what is recorded and its flat row layout;
- :mod:`.chunk`: the compiled chunk of recorded samples;
- :mod:`.divergence`: the one judge of divergence (bounds, causes, messages);
- :mod:`.driver`: :func:`simulate`, which runs chunk after chunk;
- :mod:`.history`, :mod:`.result`: the delay buffer and the result object.
"""

from .closed_loop import ClosedLoop
from .divergence import Bounds
from .driver import simulate
from .result import SimulationResult

__all__ = ["Bounds", "ClosedLoop", "simulate", "SimulationResult"]
