"""fuzzadapt: fuzzy adaptive control of MIMO nonlinear systems.

Implements Boulkroune, M'Saad and Chekireb, *Design of a fuzzy adaptive controller for MIMO
nonlinear time-delay systems with unknown actuator nonlinearities and unknown control direction*:
the plant class (1)-(2), the actuator models (79)-(80) and their decomposition (21), the gain
decomposition of Lemmas 1-2, the Nussbaum gain, controller 1 (38)-(41) and controller 2 (63)-(68),
run in a sampled-data loop.

The numerical core is JAX in float64; importing this package switches JAX to 64-bit.
"""

import jax as _jax

_jax.config.update("jax_enable_x64", True)

from .errors import ConfigError, DivergenceError, SingularMinorError  # noqa: E402

__version__ = "0.1.0"

__all__ = ["ConfigError", "DivergenceError", "SingularMinorError", "__version__"]
