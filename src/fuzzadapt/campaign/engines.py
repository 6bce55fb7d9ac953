"""Where a campaign's runs are computed: one interface, five engines.

- :class:`Inline`: in this process, one run after another;
- :class:`Processes`: N worker processes on this machine (``concurrent.futures``, spawned);
- :class:`Batched`: runs that share a structure (same shapes and static choices) ``vmap``ped B at
  a time on whatever device JAX has (CPU here; a GPU with a CUDA build of JAX: the same code);
- :class:`CBatch`: B runs per call of the compiled C engine, on N threads of this process;
- :class:`Dask`: a Dask distributed cluster: an existing scheduler (``tcp://host:8786``) or a
  ``LocalCluster`` of worker processes (``"local"``). This is how a campaign outgrows one machine.

Each engine's ``map(jobs)`` takes ``jobs = [(index, settings, values), ...]`` (the settings of the
run's case: its base tables, horizon, dt, window) and yields ``(index, row)`` as runs finish (in
any order). Inline, processes and Dask run the same function on each run and give the same rows
bit for bit; batched runs give the same numbers to rounding (measured within 1e-13 on a smooth
law; on a switching law a rounding difference can flip a decision, docs/campaigns.md).
``make_engine(..., compute="c")`` (``--engine c``) has inline, processes and Dask compute each run
with the compiled C engine (:func:`evaluate_c`; docs/export.md), one build per structure and process;
with ``batch`` (``--engine c --batch B``) it is :class:`CBatch`: B runs per C call, on threads of
this process (the same rows bit for bit, but for ``wall_s``).

The worker processes that :class:`Processes` and a local Dask cluster start keep their compiled
loops in JAX's persistent compilation cache (:func:`compilation_cache_dir`), so the next campaign's
workers load them instead of compiling: a fixed cost of each worker (import about 2 s, compiling
the loop about 3 s) is what bounds the speed-up of short campaigns.
"""

import concurrent.futures as cf
import multiprocessing
import os

from ..errors import ConfigError
from .runs import evaluate, evaluate_batch, prepare
from .spec_model import check_horizon_workers

__all__ = ["Inline", "Processes", "Batched", "CBatch", "Dask", "make_engine", "check_compute",
           "compilation_cache_dir", "evaluate_c", "evaluate_c_batch"]


def compilation_cache_dir():
    """Where the worker processes this module starts keep their compiled loops between campaigns:
    ``$JAX_COMPILATION_CACHE_DIR`` if set, else ``~/.cache/fuzzadapt/jax``; None (no cache) when
    ``FUZZADAPT_JAX_CACHE=0``. JAX's persistent compilation cache keys an entry by the program, the
    JAX and XLA versions and the flags, so a stale entry is never used."""
    if os.environ.get("FUZZADAPT_JAX_CACHE", "1") == "0":
        return None
    return os.environ.get("JAX_COMPILATION_CACHE_DIR") or os.path.join(os.path.expanduser("~"), ".cache",
                                                                         "fuzzadapt", "jax")


def _worker_init(cache_dir):
    """Set up a worker process: float64 and, with ``cache_dir``, JAX's persistent compilation cache
    (a fresh worker then loads the compiled loop, about 0.5 s, instead of compiling it, about 3 s)."""
    from .. import _jax  # noqa: F401  (float64)
    import jax

    import fuzzadapt  # noqa: F401  (float64)

    if cache_dir is not None:
        jax.config.update("jax_compilation_cache_dir", cache_dir)
        jax.config.update("jax_persistent_cache_min_compile_time_secs", 0.0)  # the small programs too (cli.use_jax_cache)


def evaluate_c(settings, values):
    """:func:`.runs.evaluate` on the compiled C engine (:func:`fuzzadapt.export.engine.summarize_c`:
    the same metrics; one build per structure in each process)."""
    import time

    import fuzzadapt  # noqa: F401  (float64 in a worker)
    from ..export.engine import summarize_c
    from .runs import row_of

    start = time.perf_counter()
    loop, x0, run, _, _ = prepare(settings, values)
    metrics = summarize_c(loop, x0, t_final=run["t_final"], dt=run["dt"], record_dt=run["record_dt"],
                          window=settings.window, control_from=settings.control_from, band=settings.band)
    return row_of(values, metrics, time.perf_counter() - start, run)


def evaluate_c_batch(settings, run, members, threads):
    """Rows of prepared runs of one case and run settings (``members``: ``(index, values, loop,
    x0, prepare_s)``) computed together by the compiled C engine
    (:func:`fuzzadapt.export.engine.summarize_c_batch`, ``threads`` threads): ``[(index, row)]``.
    A row's ``wall_s`` is its own preparation and its share of the batch's time."""
    import time

    from ..export.engine import summarize_c_batch
    from .runs import row_of

    start = time.perf_counter()
    metrics = summarize_c_batch([m[2] for m in members], [m[3] for m in members], t_final=run["t_final"],
                                dt=run["dt"], record_dt=run["record_dt"], window=settings.window,
                                control_from=settings.control_from, band=settings.band, threads=threads)
    share = (time.perf_counter() - start) / len(members)
    return [(index, row_of(values, m, share + prep, run)) for (index, values, _, _, prep), m in zip(members, metrics)]


def _evaluate_job(job, compute="jax"):
    index, settings, values = job
    return index, (evaluate_c if compute == "c" else evaluate)(settings, values)


class Inline:
    """One run after another, in this process."""

    name = "sequential (in-process)"
    compute = "jax"

    def map(self, jobs):
        for job in jobs:
            yield _evaluate_job(job, self.compute)

    def close(self):
        pass


class Processes:
    """``workers`` spawned processes, one run each at a time. The pool lives until :meth:`close`,
    so successive maps (a tuning's generations) reuse its processes and what they compiled."""

    compute = "jax"

    def __init__(self, workers):
        self.workers = workers
        self.name = f"{workers} processes"
        self.pool = None

    def map(self, jobs):
        if not jobs:
            return
        if self.pool is None:
            ctx = multiprocessing.get_context("spawn")
            self.pool = cf.ProcessPoolExecutor(max_workers=self.workers, mp_context=ctx, initializer=_worker_init,
                                               initargs=(compilation_cache_dir(),))
        futures = [self.pool.submit(_evaluate_job, job, self.compute) for job in jobs]
        try:
            for future in cf.as_completed(futures):
                yield future.result()
        finally:
            for future in futures:
                future.cancel()

    def close(self):
        if self.pool is not None:
            self.pool.shutdown(wait=True, cancel_futures=True)
            self.pool = None


def _structure(settings, values):
    """What runs must share to be one ``vmap``ped batch: the loop's pytree structure, the run
    settings, and the shapes of the initial carry (a delay history's length depends on each run's
    largest delay, so a drawn delay amplitude can change it)."""
    import warnings

    from .. import _jax  # noqa: F401  (float64)
    import jax
    import numpy as np

    from ..simulation.driver import initial_carry

    loop, x0, run, _, _ = prepare(settings, values)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # said once, by the run itself
        carry = initial_carry(loop, x0, 0.0, run["dt"], run["t_final"])
    shapes = tuple(np.shape(a) for a in jax.tree_util.tree_leaves(carry))
    return (jax.tree_util.tree_structure(loop), len(x0), tuple(sorted(run.items())), shapes)


class Batched:
    """Runs grouped by case and structure, each group ``vmap``ped ``batch`` runs at a time."""

    def __init__(self, batch):
        self.batch = batch
        self.name = f"batched (vmap, B = {batch})"

    def map(self, jobs):
        groups = {}
        for index, settings, values in jobs:
            groups.setdefault((id(settings), _structure(settings, values)), (settings, []))[1].append((index, values))
        for settings, members in groups.values():
            for start in range(0, len(members), self.batch):
                part = members[start:start + self.batch]
                rows = evaluate_batch(settings, [values for _, values in part])
                yield from ((index, row) for (index, _), row in zip(part, rows))

    def close(self):
        pass


class CBatch:
    """Runs on the compiled C engine in this process, ``batch`` at a time: each batch one C call
    per chunk (``fa_engine_batch``) split over ``threads`` threads, which run in parallel because
    ctypes lets go of the GIL for the call. No worker process is started (each costs an import,
    about 1.5 s, and prepares its runs again), and this process prepares the next batch while
    the threads compute the last. Runs are grouped by case and run settings; a batch's builds
    are per structure (:func:`~fuzzadapt.export.engine.summarize_c_batch`)."""

    compute = "c"

    def __init__(self, batch, threads):
        self.batch, self.threads = batch, threads
        self.name = f"compiled C, batches of {batch} on {threads} threads"

    def map(self, jobs):
        import collections
        import time

        runner = cf.ThreadPoolExecutor(1, thread_name_prefix="fuzzadapt-batch")
        inflight = collections.deque()
        groups = {}
        try:
            for index, settings, values in jobs:
                start = time.perf_counter()
                loop, x0, run, _, _ = prepare(settings, values)
                key = (id(settings), tuple(sorted(run.items())))
                members = groups.setdefault(key, (settings, run, []))[2]
                members.append((index, values, loop, x0, time.perf_counter() - start))
                if len(members) == self.batch:
                    del groups[key]
                    inflight.append(runner.submit(evaluate_c_batch, settings, run, members, self.threads))
                    while len(inflight) > 1 or (inflight and inflight[0].done()):
                        yield from inflight.popleft().result()
            for settings, run, members in groups.values():
                inflight.append(runner.submit(evaluate_c_batch, settings, run, members, self.threads))
            while inflight:
                yield from inflight.popleft().result()
        finally:
            runner.shutdown(wait=True, cancel_futures=True)

    def close(self):
        pass


class Dask:
    """Runs submitted to a Dask distributed scheduler (``address``) or a ``LocalCluster``."""

    compute = "jax"

    def __init__(self, address, workers=None, timeout=5):
        try:
            from distributed import Client, LocalCluster
        except ImportError:  # pragma: no cover - a dependency
            raise ConfigError("--dask needs the `distributed` package (pip install distributed)") from None
        self.cluster = None
        try:
            if address == "local":
                n = workers or max(1, os.cpu_count() or 1)
                self.cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                                            dashboard_address=None)
                self.client = Client(self.cluster, timeout=timeout)
                self.client.run(_worker_init, compilation_cache_dir())  # our own workers: as Processes'
                self.name = f"Dask LocalCluster ({n} workers)"
            else:
                self.client = Client(address, timeout=timeout)
                self.name = f"Dask scheduler {address}"
        except (OSError, TimeoutError, ValueError) as exc:
            self.close()
            raise ConfigError(f"--dask: cannot reach a Dask scheduler at `{address}` within {timeout} s ({exc})") from None

    def map(self, jobs):
        from distributed import as_completed

        futures = [self.client.submit(_evaluate_job, job, self.compute, pure=False) for job in jobs]
        for future in as_completed(futures):
            yield future.result()

    def close(self):
        client = getattr(self, "client", None)
        if client is not None:
            client.close()
        if self.cluster is not None:
            self.cluster.close()


def check_compute(compute):
    """``compute`` (``--engine``) checked: ``"c"`` needs a C compiler (a :class:`ConfigError` naming
    what to do); nothing is started."""
    if compute == "jax":
        return
    from ..export.engine import check_engine

    check_engine(compute)


def make_engine(workers=None, batch=None, dask=None, compute="jax"):
    """The engine the options ask for (at most one of ``batch`` and ``dask``; ``workers`` sizes
    the processes or a local Dask cluster, or with ``batch`` and ``compute="c"`` the threads).
    Default: one process per core. ``compute``: what computes each run, ``"jax"`` (default) or
    ``"c"`` (the compiled C engine, built once per structure in each process or Dask worker; with
    ``batch``, :class:`CBatch`: ``batch`` runs per C call on threads of this process)."""
    if batch is not None and dask is not None:
        raise ConfigError("--batch and --dask are alternatives: give one")
    check_horizon_workers(None, workers, "--{}")
    check_compute(compute)
    if batch is not None:
        if batch < 1:
            raise ConfigError(f"--batch must be >= 1, got {batch}")
        if compute == "c":
            return CBatch(batch, workers or max(1, os.cpu_count() or 1))
        return Batched(batch)
    if dask is not None:
        engine = Dask(dask, workers)
    else:
        workers = workers or max(1, os.cpu_count() or 1)
        engine = Inline() if workers == 1 else Processes(workers)
    engine.compute = compute
    if compute == "c":
        engine.name = f"{engine.name}, compiled C"
    return engine
