"""The compiled engine (issue 19, part 4): the whole sampled closed loop as C, translated from
the same jaxprs the JAX engine compiles, built once per structure and cached.

Two loops are translated, each the library's own function traced with the run's values as flat
inputs (:class:`~fuzzadapt.online.law.Packer`) and turned into one C function by
:mod:`.translate`:

- :func:`summarize_c` runs :func:`fuzzadapt.simulation.summary.summary_chunk` (the in-loop
  metrics run of campaigns, sweeps and CMA-ES tuning: RK4 of the plant with the input held, the
  actuator, the controller and its Euler step, the delay history, the conditions, the metrics,
  the divergence judge per record interval) and returns what
  :func:`~fuzzadapt.simulation.summary.summarize` returns, from the same
  :func:`~fuzzadapt.simulation.summary.summary_values`;
- :func:`simulate_c` runs :func:`fuzzadapt.simulation.chunk.run_chunk` (the record path of
  ``fuzzadapt run``: every recorded row, its bands of v, u and e over every sample, the metrics at
  every step) chunk after chunk as :func:`~fuzzadapt.simulation.driver.simulate` does, and
  returns the same :class:`~fuzzadapt.simulation.SimulationResult`.

Runs of one structure (the pytree structure and static fields, the shapes, the stride) share one
build: new gains, references, initial states or horizons only change the values passed in (the
metrics chunk takes its number of intervals as an input, at most :func:`capacity`; before, each
horizon was a build of its own, so a design's training, screening and validation runs built
three times per sign pattern).
Builds are kept in this process (:data:`CACHE_SIZE` of them) and on disk: the translations by
:mod:`.translations` and the libraries by :func:`.build.compile_shared` (both under
``$FUZZADAPT_C_CACHE``), so a structure is traced, translated and compiled once per version of
the package, not once per process (a warm ``fuzzadapt run --engine c`` traces nothing). :func:`engine_flags` gives the
compiler flags: the export's ``-O2`` set plus ``-fvect-cost-model=cheap`` (small loops vectorised)
and ``-march=native`` where the compiler takes it (this CPU's vector instructions: about 30 % off a
robot sample, the same numbers bit for bit, since ISO C forbids contracting ``a * b + c`` into an
FMA and GCC does not reorder sums without ``-ffast-math``; the cache keys such a build by the
CPU; ``FUZZADAPT_ENGINE_NATIVE=0`` builds portably), and ``$FUZZADAPT_ENGINE_CFLAGS`` added by a
user.

Where no C compiler exists, :func:`require_compiler` raises a
:class:`~fuzzadapt.errors.ConfigError` naming ``--engine c`` and what to install (the command
line exits 2, nothing written); a loop using a primitive with no C translation is an
:class:`~.translate.UnsupportedPrimitiveError` naming it, ``--engine c`` and ``--engine jax``. Gradients (``tune --method gradient``) and GPUs stay with JAX:
the C is a scalar loop on one core.

Sensor noise (``[conditions] noise_std``): the C does not draw. Before each call the engine
computes the standard normal draws of the samples the call runs with ``jax.random`` itself
(:func:`~fuzzadapt.simulation.conditions.normal_draws`: the same threefry keys ``(seed, k)``,
batched, bit for bit the JAX loop's), and the translated loop reads them from an input table
(:class:`~fuzzadapt.simulation.conditions.NoiseDraws`). The table has a row per sample of a call
(:data:`CHUNK_SAMPLES` for the metrics run, ``CHUNK`` records for the record path), 8 bytes per
entry; computing it costs about 25 ns an entry on this machine (20 ms for 200 000 samples of 4
entries), next to the loop's ~1 µs a sample. (Porting threefry and XLA's ``erf_inv`` to C bit for bit was not done: XLA's ``log1p``
and polynomial are its own, not libm's.)
"""

import ctypes
import dataclasses
import os
import threading
import time

from .. import _jax  # noqa: F401  (float64)
import jax
import jax.numpy as jnp
import numpy as np

from .._pytree import evolve
from ..errors import ConfigError
from ..online.law import Packer
from ..simulation import summary
from .build import CompilerNotFoundError, compile_shared, find_compiler, native_flags
from .law import group_name
from .primitives import helper_text
from .function import c_function
from . import translations
from .translate import UnsupportedPrimitiveError
from .views import ctype_of

__all__ = ["summarize_c", "summarize_c_batch", "simulate_c", "Engine", "engine_for", "require_compiler", "engine_flags", "ENGINES",
           "check_engine", "prebuild", "capacity", "CACHE_SIZE", "CHUNK_SAMPLES", "DRAW_BLOCK"]

ENGINES = ("jax", "c")
CACHE_SIZE = 16
ENGINE_FLAGS = ("-fvect-cost-model=cheap",)
# closed-loop samples per call of the metrics chunk (at least summary.CHUNK_INTERVALS intervals): a
# call costs Python about 1 ms (packing the carry in and out), a sample of C about 1 µs
CHUNK_SAMPLES = 200_000
_ENGINES = {}  # structure key -> Engine (a bounded cache: the shared libraries stay loaded)
_CTYPES = {"f64": ctypes.c_double, "f32": ctypes.c_float, "i64": ctypes.c_int64, "i32": ctypes.c_int32,
           "b": ctypes.c_uint8, "u8": ctypes.c_uint8, "u32": ctypes.c_uint32}


def check_engine(engine, option="--engine"):
    """``engine`` checked: ``"jax"`` or ``"c"`` (``"c"`` also needs a C compiler, see
    :func:`require_compiler`); a :class:`ConfigError` naming ``option`` otherwise."""
    if engine not in ENGINES:
        raise ConfigError(f"{option}: expected jax or c, got {engine!r}")
    if engine == "c":
        require_compiler(option)
    return engine


def require_compiler(option="--engine c"):
    """The C compiler's command; a :class:`CompilerNotFoundError` (a :class:`ConfigError`)
    naming ``option`` and what to install when there is none."""
    try:
        return find_compiler()
    except CompilerNotFoundError as exc:
        raise CompilerNotFoundError(f"{option if option.endswith(' c') else option + ' c'} compiles the closed loop to C and "
                          f"needs a C compiler: {exc}. Install gcc (e.g. `apt install gcc`) or clang, or set CC; "
                          "without one, use the default engine (--engine jax)") from None


def engine_flags():
    """The compiler flags of an engine build beyond the export's ``-O2`` set: :data:`ENGINE_FLAGS`,
    ``-march=native`` where the compiler takes it (:func:`.build.native_flags`; the build is then
    for this CPU, and its cache key says which; ``FUZZADAPT_ENGINE_NATIVE=0`` builds portably) and
    ``$FUZZADAPT_ENGINE_CFLAGS`` (split on spaces)."""
    extra = os.environ.get("FUZZADAPT_ENGINE_CFLAGS", "").split()
    native = native_flags() if os.environ.get("FUZZADAPT_ENGINE_NATIVE", "1") != "0" else ()
    return tuple(ENGINE_FLAGS) + tuple(native) + tuple(extra)


def _struct(groups, sizes):
    fields = [(group_name(g), _CTYPES[group_name(g)] * max(int(s), 1)) for g, s in zip(groups, sizes)]
    return type("Flats", (ctypes.Structure,), {"_fields_": fields or [("unused", ctypes.c_double)]})


def _fill(struct_type, pack, flats):
    s = struct_type()
    for g, f in zip(pack.groups, flats):
        np.ctypeslib.as_array(getattr(s, group_name(g)))[: f.size] = f
    return s


@dataclasses.dataclass
class Engine:
    """One compiled chunk function: the packers of its parameters, inputs and outputs, the
    loaded library, and what it cost (``translate_s``, ``build_s``; 0 from the disk cache) and
    weighs (``source_bytes``)."""

    ppack: Packer
    ptree: object
    ipack: Packer
    itree: object
    opack: Packer
    otree: object
    lib: object
    build_s: float
    source_bytes: int
    translate_s: float

    def __post_init__(self):
        self._P = _struct(self.ppack.groups, self.ppack.sizes)
        self._I = _struct(self.ipack.groups, self.ipack.sizes)
        self._O = _struct(self.opack.groups, self.opack.sizes)
        self._fn = self.lib.fa_engine_chunk
        self._fn.restype = None
        self._batch = self.lib.fa_engine_batch
        self._batch.restype = None

    def params(self, leaves):
        """The C params struct of these parameter leaves (kept across calls of one run)."""
        return _fill(self._P, self.ppack, self.ppack.pack(leaves))

    def call(self, params, leaves):
        """One call of the C chunk on the input leaves: the output leaves (NumPy). Called from a
        thread other than the main one (a Dask worker's task, a user's thread), the call runs on
        a thread of :func:`_pool` with the stack it needs (:meth:`call_batch`)."""
        if threading.current_thread() is not threading.main_thread():
            return self.call_batch([params], [leaves], 1)[0]
        inputs = _fill(self._I, self.ipack, self.ipack.pack(leaves))
        out = self._O()
        self._fn(ctypes.byref(params), ctypes.byref(inputs), ctypes.byref(out))
        return self._unpack(out)

    def call_batch(self, params, leaves, threads=1):
        """:meth:`call` for many runs: ``params`` and ``leaves`` one per run; their outputs, in
        order. The runs go to ``fa_engine_batch`` in slices of a few runs, ``threads`` slices at a
        time on a pool of threads of this process (:func:`_pool`; ctypes lets go of the GIL for
        the call, so the slices run on as many cores, and the chunk function writes only its own
        locals and outputs). Slices of a few runs, not one per thread, so that a thread whose
        runs diverged early takes more."""
        n = len(params)
        size = max(1, n // (4 * max(threads, 1)))
        slices = [range(i, min(i + size, n)) for i in range(0, n, size)]

        def run(part):
            m = len(part)
            p = (self._P * m)(*(params[i] for i in part))
            inp = (self._I * m)(*(_fill(self._I, self.ipack, self.ipack.pack(leaves[i])) for i in part))
            out = (self._O * m)()
            self._batch(ctypes.c_int(m), p, inp, out)
            return [self._unpack(o) for o in out]

        # the chunk function keeps its loop's arrays on the stack (a delay history, 1.4 MB on
        # delay-deadzone, twice): the pool's threads get the main thread's 8 MiB and room for
        # those, also for one thread (the caller may itself be a thread with a small stack)
        need = 8 * 2**20 + 4 * (ctypes.sizeof(self._I) + ctypes.sizeof(self._O))
        return [r for done in _pool(max(threads, 1), need).map(run, slices) for r in done]

    def _unpack(self, out):
        flats = tuple(np.ctypeslib.as_array(getattr(out, group_name(g)))[:n].copy()
                      for g, n in zip(self.opack.groups, self.opack.sizes))
        return jax.tree_util.tree_unflatten(self.otree, self.opack.unpack(flats))


_POOLS = {}  # threads -> (stack bytes, pool)


def _pool(threads, stack):
    """A pool of ``threads`` threads with at least ``stack`` bytes of stack each, kept for the
    process (a campaign's batches reuse it; a larger need replaces it). The threads are started
    here, under ``threading.stack_size`` (a thread's stack is otherwise the platform's default:
    2 MiB where the stack limit is unlimited, 512 KiB on macOS), which is then put back."""
    import concurrent.futures

    stack = -(-int(stack) // 2**20) * 2**20
    held = _POOLS.get(threads)
    if held is not None and held[0] >= stack:
        return held[1]
    if held is not None:
        held[1].shutdown(wait=True)
    before = threading.stack_size(stack)
    try:
        pool = concurrent.futures.ThreadPoolExecutor(threads, thread_name_prefix="fuzzadapt-c")
        started = threading.Barrier(threads)
        for f in [pool.submit(started.wait, 60) for _ in range(threads)]:  # each submit starts a thread
            f.result()
    finally:
        threading.stack_size(before)
    _POOLS[threads] = (stack, pool)
    return pool


def _source(closed, ppack, ipack, opack):
    """The C file of one chunk function ``fa_engine_chunk(params, inputs, outputs)``."""
    inputs = [(f"p_{group_name(g)}", np.dtype(g), n) for g, n in zip(ppack.groups, ppack.sizes)]
    inputs += [(f"s_{group_name(g)}", np.dtype(g), n) for g, n in zip(ipack.groups, ipack.sizes)]
    outputs = [(f"next_{group_name(g)}", np.dtype(g), n) for g, n in zip(opack.groups, opack.sizes)]
    statics, helpers = {}, set()
    body, _ = c_function("fa_engine_run", closed, inputs, outputs, part="closed loop", prefix="fa_engine",
                         statics=statics, helpers=helpers,
                         doc="one chunk of the closed loop (fuzzadapt.simulation, translated from its jaxpr)")
    structs = []
    for name, pack in (("params", ppack), ("inputs", ipack), ("outputs", opack)):
        members = "".join(f"    {ctype_of(np.dtype(g))} {group_name(g)}[{max(n, 1)}];\n"
                          for g, n in zip(pack.groups, pack.sizes))
        structs.append(f"typedef struct {{\n{members or '    double unused[1];'}}} fa_engine_{name};\n")
    call = ", ".join([f"params->{group_name(g)}" for g in ppack.groups]
                     + [f"inputs->{group_name(g)}" for g in ipack.groups]
                     + [f"outputs->{group_name(g)}" for g in opack.groups])
    sig = ("void fa_engine_chunk(const fa_engine_params *params, const fa_engine_inputs *inputs, "
           "fa_engine_outputs *outputs)")
    batch = ("void fa_engine_batch(int n, const fa_engine_params *params, const fa_engine_inputs *inputs, "
             "fa_engine_outputs *outputs)")
    return "\n".join(["#include <math.h>", "#include <stdint.h>", "#include <string.h>", "",
                      "typedef double fa_real;", "#define FA_M(fn) fn", "#define FA_C(x) ((fa_real)(x))", ""]
                     + structs + helper_text(helpers) + [d for _, d in statics.values()] + [body]
                     + [f"{sig};", f"{sig}\n{{\n    fa_engine_run({call});\n}}\n",
                        "/* n runs, one after another: run r reads params[r] and inputs[r], writes outputs[r] */",
                        f"{batch};", f"{batch}\n{{\n    for (int r = 0; r < n; ++r)\n"
                        "        fa_engine_chunk(params + r, inputs + r, outputs + r);\n}\n"])


def _shapes(leaves):
    """The shapes and dtypes of leaves, cheaply (NumPy's view of them: no device transfer)."""
    return tuple((np.shape(a), (np.dtype(a.dtype) if hasattr(a, "dtype") else np.result_type(a)).str) for a in leaves)


def _translate(fn, params, inputs, ptree, ppack, itree, ipack):
    """``(c_text, out_tree, out_packer)`` of ``fn``: its outputs' structure from
    ``jax.eval_shape``, its jaxpr on the flat inputs, and the C of that jaxpr."""
    shape = jax.eval_shape(lambda p, i: fn(p, i), params, inputs)
    oleaves, otree = jax.tree_util.tree_flatten(shape)
    opack = Packer([jnp.zeros(o.shape, o.dtype) for o in oleaves])

    def flat(pflats, iflats):
        p = jax.tree_util.tree_unflatten(ptree, ppack.unpack(pflats))
        i = jax.tree_util.tree_unflatten(itree, ipack.unpack(iflats))
        return opack.pack_traced(jax.tree_util.tree_leaves(fn(p, i)))

    closed = jax.make_jaxpr(flat)(ppack.abstract(), ipack.abstract())
    try:
        return _source(closed, ppack, ipack, opack), otree, opack
    except UnsupportedPrimitiveError as exc:
        raise UnsupportedPrimitiveError(f"--engine c: {exc}. Run this scenario with the default engine "
                                        "(--engine jax)") from None


def _compile(kind, fn, params, inputs, statics, directory=None):
    """The :class:`Engine` of ``fn(params, inputs) -> outputs`` (pytrees; ``statics`` the static
    arguments): from this process's cache, else its translation from the disk
    (:mod:`.translations`) or translated now, and its library from the build cache or built now."""
    require_compiler()
    pleaves, ptree = jax.tree_util.tree_flatten(params)
    ileaves, itree = jax.tree_util.tree_flatten(inputs)
    flags = engine_flags()
    key = (kind, ptree, _shapes(pleaves), itree, _shapes(ileaves), statics, flags)
    found = _ENGINES.get(key)
    if found is not None:
        return found
    start = time.perf_counter()
    ppack, ipack = Packer(pleaves), Packer(ileaves)
    stored_as = translations.translation_key(key)
    stored = translations.load(stored_as, directory)
    if stored is not None:  # traced and translated by an earlier process: no tracing now
        text, otree, oshapes = stored
        opack = Packer([np.zeros(s, d) for s, d in oshapes])
    else:
        text, otree, opack = _translate(fn, params, inputs, ptree, ppack, itree, ipack)
        translations.store(stored_as, text, otree, tuple(zip(opack.shapes, map(str, opack.dtypes))), directory)
    translate_s = time.perf_counter() - start
    lib_path, build_s = compile_shared({"engine.c": text}, flags=flags, directory=directory)
    engine = Engine(ppack, ptree, ipack, itree, opack, otree, ctypes.CDLL(str(lib_path)), build_s, len(text),
                    translate_s)
    _ENGINES[key] = engine
    while len(_ENGINES) > CACHE_SIZE:
        _ENGINES.pop(next(iter(_ENGINES)))
    return engine


def _params(system, bounds, window, t0, dt):
    return (system, bounds, tuple(jnp.asarray(w) for w in window), jnp.asarray(float(t0)), jnp.asarray(float(dt)))


def _noise_size(system):
    """Entries of one sample's noise draw (the measured state's or outputs' size), or None for a
    loop without sensor noise."""
    cond = system.conditions
    if cond is None or cond.noise_std is None:
        return None
    return int(np.shape(cond.noise_std)[0])


#: rows of noise draws computed at a time (a call's table is padded with zeros past what it runs):
#: a few sizes, so ``normal_draws`` compiles a few times, not once per horizon
DRAW_BLOCK = 4096


def _draws(system, k, rows, samples=None):
    """The noise draws (:class:`~fuzzadapt.simulation.conditions.NoiseDraws`) of a call from sample
    ``k``: a table of ``rows`` rows (the build's size), of which the first ``samples + 2`` are
    drawn (a step also reads the sample after it, for an estimator; ``samples`` None: all) and the
    rest are zeros that the call does not reach; None without noise."""
    from ..simulation.conditions import normal_draws

    size = _noise_size(system)
    if size is None:
        return None
    need = rows if samples is None else min(rows, -(-(samples + 2) // DRAW_BLOCK) * DRAW_BLOCK)
    draws = normal_draws(system.conditions.seed, int(k), need, size)
    z = np.zeros((rows, size))
    z[:need] = np.asarray(draws.z)
    return type(draws)(np.asarray(draws.first), z)


def _with_draws(system, draws):
    """``system`` whose conditions read their noise from ``draws`` (traced leaves), or itself."""
    if draws is None:
        return system
    return evolve(system, conditions=system.conditions.with_draws(draws))


def capacity(stride):
    """Record intervals per call of the compiled metrics chunk: at least
    :data:`~fuzzadapt.simulation.summary.CHUNK_INTERVALS`, about :data:`CHUNK_SAMPLES` samples. The
    build's sizes depend on it alone, not on the horizon: a call runs ``min(capacity, left)``
    intervals (an input), so the training, screening and validation runs of a design or a tuning
    share one build per structure."""
    return max(summary.CHUNK_INTERVALS, CHUNK_SAMPLES // stride)


def engine_for(system, bounds, window, t0, dt, carry, acc, stride, *, directory=None):
    """The :class:`Engine` of :func:`~fuzzadapt.simulation.summary.summary_chunk` for this
    structure: parameters ``(system, bounds, window, t0, dt)``, inputs ``(carry, acc, total, todo,
    draws)``: the run's intervals, this call's (at most :func:`capacity`), and the call's noise
    (None without)."""
    def fn(p, i):
        carry_, acc_, total_, todo_, draws_ = i
        return summary.summary_chunk(_with_draws(p[0], draws_), *p[1:], stride, todo_, carry_, acc_, total_)

    inputs = (carry, acc, jnp.asarray(0), jnp.asarray(0), _draws(system, 0, capacity(stride) * stride + 2))
    return _compile("summary", fn, _params(system, bounds, window, t0, dt), inputs, (stride,), directory)


def summarize_c(system, x0, *, t_final, dt=1.0e-4, t0=0.0, record_dt=None, window=None, control_from=1.0,
                band=summary.DEFAULT_BAND, bounds=None, directory=None):
    """:func:`fuzzadapt.simulation.summary.summarize` run by the compiled C engine: the same
    arguments, the same metrics (a dict of per-output arrays and scalars). A batch of one run
    (:func:`summarize_c_batch`)."""
    return summarize_c_batch([system], [x0], t_final=t_final, dt=dt, t0=t0, record_dt=record_dt, window=window,
                             control_from=control_from, band=band, bounds=bounds, threads=1, directory=directory)[0]


def summarize_c_batch(systems, x0s, *, t_final, dt=1.0e-4, t0=0.0, record_dt=None, window=None, control_from=1.0,
                      band=summary.DEFAULT_BAND, bounds=None, threads=None, directory=None):
    """:func:`summarize_c` for many runs of one horizon and step: one C call per chunk runs all
    of them (``fa_engine_batch``, :meth:`Engine.call_batch`), on ``threads`` threads of this
    process (default one per core). Runs of different structures (a drawn delay that lengthens
    the history, another controller) go to their own builds. The same metrics as
    :func:`summarize_c` run by run, bit for bit; one dict per run, in order."""
    threads = threads or max(1, os.cpu_count() or 1)
    win = summary.judging_window(t_final, window, control_from, band)
    runs, groups = [], {}
    for system, x0 in zip(systems, x0s):
        stride, total, bounds_, carry = summary._prepare(system, x0, t_final, dt, t0, record_dt, bounds, host=True)
        acc = summary.summary_init(system)
        engine = engine_for(system, bounds_, win, t0, dt, carry, acc, stride, directory=directory)
        params = engine.params(jax.tree_util.tree_leaves(_params(system, bounds_, win, t0, dt)))
        groups.setdefault(id(engine), (engine, []))[1].append(len(runs))
        runs.append({"system": system, "stride": stride, "total": total, "bounds": bounds_, "carry": carry,
                     "acc": acc, "params": params})
    for engine, members in groups.values():
        cap = capacity(runs[members[0]]["stride"])
        going = members
        while going:
            todo = [min(cap, runs[i]["total"] - int(runs[i]["acc"]["intervals"])) for i in going]
            leaves = []
            for i, n in zip(going, todo):
                r = runs[i]
                draws = _draws(r["system"], r["carry"]["k"], cap * r["stride"] + 2, n * r["stride"])
                leaves.append(jax.tree_util.tree_leaves((r["carry"], r["acc"], np.asarray(r["total"]), np.asarray(n),
                                                         draws)))
            outs = engine.call_batch([runs[i]["params"] for i in going], leaves, threads)
            for i, (carry, acc) in zip(going, outs):
                runs[i]["carry"], runs[i]["acc"] = carry, acc
            going = [i for i in going if int(runs[i]["acc"]["intervals"]) < runs[i]["total"]
                     and bool(runs[i]["acc"]["alive"])]
    return [summary.summary_values(r["acc"], r["carry"], r["bounds"], win,
                                   completed=int(r["acc"]["intervals"]) == r["total"]) for r in runs]


def prebuild(system, x0, *, t_final, dt=1.0e-4, t0=0.0, record_dt=None, window=None, control_from=1.0,
             band=summary.DEFAULT_BAND, bounds=None):
    """Translate and build :func:`summarize_c`'s engine for this run now, without running it: a
    campaign checks its first run before it writes anything (an untranslatable loop is refused
    there), and its worker processes then find the library in the disk cache."""
    stride, total, bounds, carry = summary._prepare(system, x0, t_final, dt, t0, record_dt, bounds)
    win = summary.judging_window(t_final, window, control_from, band)
    return engine_for(system, bounds, win, t0, dt, carry, summary.summary_init(system), stride)


def simulate_c(system, x0, *, t_final, dt=1.0e-4, t0=0.0, record_dt=None, bounds=None, progress=None, window=None,
               control_from=1.0, band=summary.DEFAULT_BAND, directory=None):
    """:func:`fuzzadapt.simulation.simulate` run by the compiled C engine: the same arguments and
    the same :class:`~fuzzadapt.simulation.SimulationResult` (its record, message and metrics;
    ``timing["compile_s"]`` is the translation and build, 0 for a cached build)."""
    from ..simulation import divergence
    from ..simulation.chunk import run_chunk
    from ..simulation.driver import CHUNK, drive_chunks, initial_carry, run_settings, strong
    from ..simulation.record import layout

    stride, n_steps, n_rec = run_settings(t_final, dt, t0, record_dt)
    bounds = divergence.resolve_bounds(system.controller, bounds)
    win = summary.judging_window(t_final, window, control_from, band)
    carry = initial_carry(system, x0, t0, dt, t_final)
    acc = strong(summary.summary_init(system))
    start = time.perf_counter()
    last = np.asarray(n_rec - 1)

    def fn(p, i):
        carry_, acc_, todo, done, last_, draws_ = i
        return run_chunk(_with_draws(p[0], draws_), *p[1:], stride, carry_, acc_, todo, last_, done, capacity=CHUNK)

    inputs = (carry, acc, np.asarray(0), np.asarray(0), last, _draws(system, 0, CHUNK * stride + 2))
    engine = _compile("record", fn, _params(system, bounds, win, t0, dt), inputs, (stride, CHUNK), directory)
    params = engine.params(jax.tree_util.tree_leaves(_params(system, bounds, win, t0, dt)))
    compile_s = time.perf_counter() - start

    show = progress if progress is not None else (n_steps >= 1_000_000)
    names = layout(system, jnp.asarray(float(t0)), jnp.asarray(float(dt)), carry)

    def chunk(carry, acc, todo, done):
        draws = _draws(system, carry["k"], CHUNK * stride + 2, todo * stride)
        return engine.call(params, jax.tree_util.tree_leaves((carry, acc, np.asarray(todo), np.asarray(done), last,
                                                             draws)))

    return drive_chunks(system, chunk, carry, acc, n_rec, names, bounds, win, t0, dt, stride, compile_s,
                        show=show, desc="simulate (C)")

