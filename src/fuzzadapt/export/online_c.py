"""``OnlineController(..., engine="c")`` and ``controller_iosys`` of such a controller: the
controller's law as the exported C, called through ctypes at each sample. :class:`CStep` is a
:class:`fuzzadapt.online.engines.StepEngine`, named in that module's table (``FACTORIES``) and
imported from there on first use; this module registers nothing.

The C is the export of the controller's structure (:func:`.compiled.load_law`, built once per
structure with the compiled engine's flags, :func:`.engine.engine_flags`, and cached on disk),
its parameters and adaptive state in the C structs; a sample is
one ctypes call of ``<prefix>_step_time`` (or ``_step_yd_verdict`` with a given ``yd``) on buffers
made once, so that Python adds about a microsecond to the C's. The verdict is the same judge's,
so a refused sample raises the same :class:`~fuzzadapt.errors.DivergenceError` with the state
kept; saving and loading go through the online controller's own files.

The adaptive state is read and written as a whole (:meth:`CStep.state_flats`,
:meth:`CStep.set_state`: once per evaluation in the python-control block) through a view of the
C state struct as doubles and the permutation between it and the online controller's flat vector,
found once by writing ``0, 1, 2, ...`` through the member-by-member path (a few us instead of the
~150 us of that path for the shipped robot's 327 entries).
"""

import ctypes

import numpy as np

from ..simulation import divergence
from .compiled import load_law
from .engine import engine_flags
from .law import LawParts

__all__ = ["CStep"]

_P = ctypes.c_void_p


class CStep:
    """A :class:`fuzzadapt.online.engines.StepEngine` on the exported C law of ``online``."""

    def __init__(self, online):
        parts = LawParts(online, str(online.source or ""), "online")
        self._law = load_law(parts, mode="reference" if parts.has_reference else "yd", prefix="fa_online",
                             flags=engine_flags())  # the compiled engine's: small loops vectorised
        p, m, n = parts.p, parts.m, parts.n
        self._x, self._xd, self._v = np.zeros(m), np.zeros(n), np.zeros(p)
        law = self._law
        self._args = (ctypes.addressof(law.state), ctypes.addressof(law.params))
        self._xp, self._xdp, self._vp = (a.ctypes.data for a in (self._x, self._xd, self._v))
        self._verdict = ctypes.addressof(law.verdict)
        self._by_time = law.function("step_time") if parts.has_reference else None
        if self._by_time is not None:
            self._by_time.argtypes = [_P, _P, ctypes.c_double, _P, _P, _P]
        self._by_yd = law.function("step_yd_verdict")
        self._by_yd.argtypes = [_P, _P, _P, _P, _P, _P]
        self._order = self._state_order(online)

    def _state_order(self, online):
        """``order`` such that the C state struct, seen as doubles, is ``flat[order]`` for the online
        controller's one float64 state vector ``flat``; None where the state is not that (several
        groups, other types, padding): then the member-by-member path serves."""
        law, spack = self._law, online._spack
        size = sum(int(np.prod(s, dtype=np.int64)) for s in spack.shapes)
        reals = all(m.ctype in ("fa_real", "double") for m in law.csource.state)
        if spack.groups != (np.dtype(np.float64),) or not reals or size == 0 or ctypes.sizeof(law.state) != 8 * size:
            return None
        kept = law.state_flats()
        law.set_state((np.arange(size, dtype=np.float64),))
        view = np.ctypeslib.as_array((ctypes.c_double * size).from_address(ctypes.addressof(law.state)))
        order = view.astype(np.int64)
        law.set_state(kept)
        if not np.array_equal(np.sort(order), np.arange(size)):
            return None
        self._view, self._inverse = view, np.argsort(order)
        return order

    def step(self, t, x, yd):
        np.copyto(self._x, x)
        state, params = self._args
        if yd is None:
            return self._by_time(state, params, t, self._xp, self._vp, self._verdict)
        np.copyto(self._xd, yd)
        return self._by_yd(state, params, self._xp, self._xdp, self._vp, self._verdict)

    def control(self):
        return self._v.copy()

    def verdict(self):
        w = self._law.verdict
        return divergence.Verdict(w.cause, w.signal, w.index, w.value, bool(w.scalar))

    def set_params(self, flats):
        self._law.set_params(flats)

    def state_flats(self):
        if self._order is None:
            return self._law.state_flats()
        return (self._view[self._inverse],)

    def set_state(self, flats):
        if self._order is None:
            self._law.set_state(flats)
        else:
            (flat,) = flats
            self._view[:] = np.asarray(flat, dtype=np.float64)[self._order]
