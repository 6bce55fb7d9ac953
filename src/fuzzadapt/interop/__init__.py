"""Blocks for other control toolkits. Needs the optional extra ``fuzzadapt[control]``
(python-control); importing this package without it raises an ImportError that says so.

- :func:`controller_iosys`: an :class:`~fuzzadapt.online.OnlineController` as a discrete-time
  ``control.NonlinearIOSystem`` (its dt the sample period), on the controller's engine (JAX, or
  the exported C of ``engine="c"``); a sample the divergence judge refuses raises the
  controller's ``DivergenceError`` from the block's update;
- :func:`plant_iosys`: a plant with its actuator, continuous (``dt=0``) or sampled with the
  simulator's zero-order hold and RK4 (``dt`` the sample period);
- :func:`controller_x0`, :func:`plant_x0`: their initial states, for
  ``control.input_output_response``.

See docs/online.md for how python-control treats a sampled block and what agrees with what.
"""

from .python_control import controller_iosys, controller_x0, plant_iosys, plant_x0

__all__ = ["controller_iosys", "controller_x0", "plant_iosys", "plant_x0"]
