"""The controller in a real loop: one compiled call per sample, with an adaptive state that
survives restarts (docs/online.md).

:class:`OnlineController` runs the same control law as :func:`fuzzadapt.simulation.simulate`,
one sample at a time: at sample time ``t`` it reads the measured state ``x`` (n,) and the desired
state, returns the control ``v`` (p,) and advances the adaptive state (theta, W, k0, k2, zeta) by
the simulator's forward-Euler step of one sample period ``dt``. A scenario that measures the
outputs only (``[measurement] measure = "outputs"``) gives a controller that reads the measured
outputs y (p,) and runs the scenario's estimator before the law, its state saved with the
adaptive state (docs/online.md, "Positions only"). The actuator (dead-zone,
backlash) is not part of it: ``v`` is what is sent to the hardware, whose actuator it is.

::

    ctrl = OnlineController.from_scenario("robot-deadzone-robust-1khz")
    ctrl.warmup()                          # compile ahead of the first sample
    for k in range(n):
        v = ctrl.step(k * ctrl.dt, read_state())
        write_control(v)
    ctrl.save("ctrl.npz")                  # ...and after a restart:
    ctrl = OnlineController.load("ctrl.npz")

Time: the controller keeps the sample period ``dt``; each ``t`` must be the previous one plus
``dt`` (to ``1e-6 dt``) unless ``check_time=False``, and may never go backwards or repeat. Bad
input (a measurement of the wrong shape or not finite, a bad time, another ``dt``) raises
``ValueError`` naming it and changes nothing; so does a file that cannot be restored.

Latency: one :meth:`OnlineController.step` is one call of an ahead-of-time compiled XLA
executable with three flat arguments (the parameters, the adaptive state, ``[x, t]``). JAX's CPU
client hands each computation to a worker thread by default; for a loop of tiny calls it is
markedly faster to run it in the calling thread, a process-wide JAX setting that must be made
before JAX's first computation, so before importing fuzzadapt::

    import jax
    jax.config.update("jax_cpu_enable_async_dispatch", False)
    import fuzzadapt.online

The package, by job: :mod:`.law` (the compiled law: flat packing, one sample of the law with
the divergence judge's verdict, a bounded cache of compiled laws), :mod:`.inputs` (the checks of
a sample's time and measurement), :mod:`.persistence` (the saved ``.npz`` format and the checks a
saved state passes) and :mod:`.controller` (:class:`OnlineController`).
"""

from .controller import TIME_TOLERANCE, OnlineController
from .persistence import FORMAT, FORMAT_VERSION, ControllerFileError

__all__ = ["OnlineController", "ControllerFileError", "FORMAT", "FORMAT_VERSION", "TIME_TOLERANCE"]
