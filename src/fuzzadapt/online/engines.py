"""The engines an :class:`~.controller.OnlineController` runs its law on: ``"jax"`` (the default: the
ahead-of-time compiled XLA executable of :mod:`.law`, run by the controller itself) or ``"c"`` (the
exported C law called through ctypes, :class:`fuzzadapt.export.online_c.CStep`, a few us a sample
from Python). The python-control block (:func:`fuzzadapt.interop.controller_iosys`) runs the same
engines.

Every engine other than JAX is a line of :data:`FACTORIES`: its name and the ``"module:factory"``
path of a callable ``factory(online_controller)`` that returns a :class:`StepEngine`, the
contract the controller (and the python-control block) calls. The path is resolved with
:mod:`importlib` the first time the engine is asked for (:func:`factory`), and nothing registers
itself on import: the table is the whole list. The providers build on this package (the C export
translates the law that :mod:`.law` defines), so they are named here as text rather than imported
(``tests/test_layers.py``: ``online`` imports no ``export`` module). :func:`make` checks what the
factory returns against :class:`StepEngine` (a ``runtime_checkable`` protocol: the methods are
there), and ``tests/test_online_c.py`` checks :class:`~fuzzadapt.export.online_c.CStep` the same way.

Adding an engine: a class with the methods of :class:`StepEngine`, and one line here.
"""

import importlib
from typing import Protocol, runtime_checkable

__all__ = ["ENGINES", "FACTORIES", "StepEngine", "factory", "make", "check"]

FACTORIES = {
    "c": "fuzzadapt.export.online_c:CStep",  # the exported C law through ctypes (needs a C compiler)
}
"""Engine name -> ``"module:factory"``, resolved on first use (:func:`factory`)."""

ENGINES = ("jax",) + tuple(FACTORIES)
"""The engine names :func:`check` accepts: ``"jax"`` (the controller's own) and :data:`FACTORIES`'."""

_RESOLVED = {}


@runtime_checkable
class StepEngine(Protocol):
    """One controller's compiled law, with its own copy of the parameters and the adaptive state:
    what :class:`~.controller.OnlineController` (``engine != "jax"``) and the python-control block
    call. ``isinstance(obj, StepEngine)`` checks that the methods are there (not their signatures)."""

    def step(self, t, x, yd):
        """One sample at time ``t`` of the measurement ``x`` (``yd`` the desired state, or None: the
        reference's): its status, 0 when it passed (the state then advanced), else the judge's cause
        (the state and the control then as they were)."""

    def control(self):
        """The control ``v`` of the last sample that passed (a copy)."""

    def verdict(self):
        """The :class:`~fuzzadapt.simulation.divergence.Verdict` of the last refused sample."""

    def set_params(self, flats):
        """The online controller's parameter flats (after a change of gains)."""

    def state_flats(self):
        """The adaptive state now, packed as the online controller packs it (copies)."""

    def set_state(self, flats):
        """Take the adaptive state ``flats`` (checked by the caller)."""


def check(engine):
    """``engine`` if it is one of :data:`ENGINES`, else a ValueError naming it."""
    if engine not in ENGINES:
        raise ValueError(f"`engine` must be one of {', '.join(ENGINES)}, got {engine!r}")
    return engine


def factory(name):
    """The factory of the engine ``name`` (:data:`FACTORIES`), imported on first use."""
    found = _RESOLVED.get(name)
    if found is None:
        if name not in FACTORIES:
            raise ValueError(f"no step engine {name!r}: the engines with one are {', '.join(FACTORIES)} "
                             "('jax' is the controller's own)")
        module, _, attr = FACTORIES[name].partition(":")
        found = _RESOLVED[name] = getattr(importlib.import_module(module), attr)
    return found


def make(name, online):
    """A new :class:`StepEngine` ``name`` for ``online``, checked against the protocol: its own copy
    of the parameters (``online``'s now) and of the adaptive state (the initial one; the caller sets
    it)."""
    engine = factory(name)(online)
    if not isinstance(engine, StepEngine):
        missing = [m for m in ("step", "control", "verdict", "set_params", "state_flats", "set_state")
                   if not callable(getattr(engine, m, None))]
        raise TypeError(f"the engine {name!r} ({FACTORIES[name]}) made a {type(engine).__name__}, not a StepEngine: "
                        f"it lacks {', '.join(missing)}")
    return engine
