"""Compiling the generated C and calling it from Python (ctypes): for the tests, the benchmark,
and whoever wants the exported law in this process.

- :func:`find_compiler`: ``$CC``, else ``cc``, ``gcc`` or ``clang`` on the ``PATH``; none is a
  :class:`CompilerNotFoundError` that says what to do (exporting the C needs no compiler);
- :func:`compile_shared`: the files compiled with :data:`FLAGS` into a shared library, cached by
  the digest of the sources, the compiler and the flags (``$FUZZADAPT_C_CACHE``, default
  ``~/.cache/fuzzadapt/c``), written atomically, one process compiling a library at a time
  (a file lock: the workers of a campaign compile each structure once);
- :func:`load_law`: a :class:`CompiledLaw` for a :class:`~.law.LawParts`: the code of its
  structure (shared by every controller of that structure, :attr:`.CSource.structure`), with
  its parameters and initial state passed in from Python.
"""

import contextlib
import ctypes
import hashlib
import os
import shlex
import shutil
import subprocess
import time
from pathlib import Path

import numpy as np

from ..errors import ConfigError
from ..io import atomic_write
from .law import group_name
from .source import generate

__all__ = ["FLAGS", "CompilerNotFoundError", "CompileError", "find_compiler", "compile_shared", "load_law",
           "CompiledLaw", "cache_dir"]

FLAGS = ("-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic", "-O2")


class CompilerNotFoundError(ConfigError):
    """No C compiler was found (``$CC``, ``cc``, ``gcc``, ``clang``)."""


class CompileError(RuntimeError):
    """The C compiler refused the generated code (a bug of the export: please report it)."""


def find_compiler():
    """The C compiler's command (a list): ``$CC`` if set, else the first of cc, gcc, clang on the PATH."""
    env = os.environ.get("CC", "").strip()
    if env:
        argv = shlex.split(env)
        if shutil.which(argv[0]) is None:
            raise CompilerNotFoundError(f"the C compiler `CC={env}` is not found on the PATH: install it, or set CC "
                                        "to a C99 compiler (the C export itself needs none: `fuzzadapt export` "
                                        "only writes the sources)")
        return argv
    for name in ("cc", "gcc", "clang"):
        if shutil.which(name):
            return [name]
    raise CompilerNotFoundError("no C compiler found (looked for $CC, cc, gcc and clang on the PATH): install one "
                                "(e.g. `apt install gcc`) or set CC; `fuzzadapt export` writes the C without one, and "
                                "everything else in fuzzadapt runs without one")


def cache_dir():
    """Where compiled libraries are kept: ``$FUZZADAPT_C_CACHE``, default ``~/.cache/fuzzadapt/c``."""
    env = os.environ.get("FUZZADAPT_C_CACHE")
    return Path(env) if env else Path.home() / ".cache" / "fuzzadapt" / "c"


def compile_shared(files, *, flags=(), directory=None):
    """The path of a shared library built from ``files`` (name -> text; the ``.c`` ones compiled),
    and the seconds the compiler took (0 when it came from the cache)."""
    cc = find_compiler()
    argv_flags = list(FLAGS) + list(flags) + ["-fPIC", "-shared"]
    digest = hashlib.sha256()
    for part in [" ".join(cc), " ".join(argv_flags)] + [f"{k}\0{v}" for k, v in sorted(files.items())]:
        digest.update(part.encode())
        digest.update(b"\1")
    key = digest.hexdigest()[:24]
    root = Path(directory) if directory is not None else cache_dir()
    lib = root / key / "law.so"
    if lib.exists():
        return lib, 0.0
    with _build_lock(root, key):  # processes building one library at once: one compiles, the others wait
        if lib.exists():
            return lib, 0.0
        return _build(cc, argv_flags, files, root, key, lib)


@contextlib.contextmanager
def _build_lock(root, key):
    """An exclusive lock on ``root/<key>.lock`` (``fcntl``; none where it is missing), so that the
    worker processes of a campaign compile each structure once."""
    try:
        import fcntl
    except ImportError:  # pragma: no cover - not POSIX
        yield
        return
    root.mkdir(parents=True, exist_ok=True)
    with open(root / f"{key}.lock", "w") as f:
        fcntl.flock(f, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(f, fcntl.LOCK_UN)


def _build(cc, argv_flags, files, root, key, lib):
    src = root / key
    src.mkdir(parents=True, exist_ok=True)
    for name, text in files.items():
        atomic_write(src / name, lambda tmp, text=text: Path(tmp).write_text(text))
    sources = [str(src / n) for n in sorted(files) if n.endswith(".c")]
    elapsed = []

    def build(tmp):
        start = time.perf_counter()
        proc = subprocess.run(cc + argv_flags + ["-o", tmp] + sources + ["-lm"], capture_output=True, text=True)
        elapsed.append(time.perf_counter() - start)
        if proc.returncode != 0:
            raise CompileError(f"{' '.join(cc)} refused the generated C ({src}):\n{proc.stderr[-4000:]}")

    atomic_write(lib, build)
    return lib, elapsed[0]


_RUN = """
#include "{prefix}.h"

/* Test and benchmark driver (not part of the export): n samples in one call. */
int64_t {prefix}_run({prefix}_state *state, const {prefix}_params *params, int64_t n, const fa_real *t,
                     const fa_real *x, fa_real *v, {prefix}_verdict *verdict)
{{
    for (int64_t k = 0; k < n; ++k) {{
        int status = {call};
        if (status != 0)
            return k;
    }}
    return n;
}}
"""


class CompiledLaw:
    """The exported law of one controller, compiled and loaded, with its own state.

    :meth:`run` takes ``n`` samples (times ``t`` (n,), states ``x`` (n, n_states) or, with an estimator,
    outputs y (n, p), or desired
    states ``xd`` in the ``"yd"`` form) in one call and returns the controls (n, p), stopping at the
    first refused sample (:attr:`verdict` then says why). :attr:`state` is the C state buffer
    (one array per dtype, in the layout of :class:`~fuzzadapt.online.OnlineController`'s
    packing); :attr:`params` likewise.
    """

    def __init__(self, parts, lib, csource, mode, build_s):
        self.parts = parts
        self.mode = mode
        self.build_s = build_s
        self.csource = csource
        self._lib = ctypes.CDLL(str(lib))
        prefix = csource.prefix
        self._struct_state = _struct(parts.state_groups, parts.state_sizes)
        self._struct_params = _struct(parts.param_groups, parts.param_sizes)
        self._verdict_t = type("Verdict", (ctypes.Structure,), {"_fields_": [
            ("cause", ctypes.c_int), ("signal", ctypes.c_int), ("index", ctypes.c_int64), ("value", ctypes.c_double),
            ("scalar", ctypes.c_int)]})
        self._fn = getattr(self._lib, f"{prefix}_run")
        self._fn.restype = ctypes.c_int64
        self.params = self._struct_params()
        self.state = self._struct_state()
        self.verdict = self._verdict_t()
        self.set_params(parts.param_values())
        self.set_state(parts.initial_state())

    def _arrays(self, struct, groups):
        return tuple(np.ctypeslib.as_array(getattr(struct, group_name(g))) for g in groups)

    def set_params(self, flats):
        for a, f in zip(self._arrays(self.params, self.parts.param_groups), flats):
            a[:] = np.asarray(f)[: a.size]

    def set_state(self, flats):
        for a, f in zip(self._arrays(self.state, self.parts.state_groups), flats):
            a[:] = np.asarray(f)[: a.size]

    def state_flats(self):
        return tuple(a.copy() for a in self._arrays(self.state, self.parts.state_groups))

    def run(self, t, x, xd=None):
        """``(v, k)``: the controls of the samples taken and their count ``k`` (less than ``n``
        when sample ``k`` was refused; its verdict is :attr:`verdict`)."""
        x = np.ascontiguousarray(x, dtype=np.float64)
        n = x.shape[0]
        second = np.ascontiguousarray(t if self.mode == "reference" else xd, dtype=np.float64)
        v = np.zeros((n, self.parts.p))
        ptr = ctypes.POINTER(ctypes.c_double)
        k = self._fn(ctypes.byref(self.state), ctypes.byref(self.params), ctypes.c_int64(n),
                     second.ctypes.data_as(ptr), x.ctypes.data_as(ptr), v.ctypes.data_as(ptr),
                     ctypes.byref(self.verdict))
        return v[:k], int(k)


def _struct(groups, sizes):
    ctype = {"f64": ctypes.c_double, "f32": ctypes.c_float, "i64": ctypes.c_int64, "i32": ctypes.c_int32,
             "b": ctypes.c_uint8, "u8": ctypes.c_uint8, "i8": ctypes.c_int8, "u32": ctypes.c_uint32}
    fields = [(group_name(g), ctype[group_name(g)] * max(int(s), 1)) for g, s in zip(groups, sizes)]
    return type("Struct", (ctypes.Structure,), {"_fields_": fields or [("unused", ctypes.c_double)]})


def load_law(parts, *, mode="reference", directory=None, prefix="fa_law"):
    """A :class:`CompiledLaw` of ``parts`` (:class:`~.law.LawParts`) for the input form ``mode``
    (double precision), built from the code its structure shares, or found in the cache."""
    csource = generate(parts, prefix, data=False)
    if mode == "reference":
        if not parts.has_reference:
            raise ValueError("this controller has no reference: load it with mode=\"yd\"")
        call = f"{prefix}_step_verdict(state, params, t[k], x + k * {parts.m}, v + k * {parts.p}, verdict)"
    else:
        call = (f"{prefix}_step_yd_verdict(state, params, x + k * {parts.m}, t + k * {parts.n}, "
                f"v + k * {parts.p}, verdict)")
    files = csource.files() | {"run.c": _RUN.format(prefix=prefix, call=call)}
    lib, seconds = compile_shared(files, directory=directory)
    return CompiledLaw(parts, lib, csource, mode, seconds)
