"""Compiling generated C with the system's compiler, into a cache of shared libraries.

- :func:`find_compiler`: ``$CC``, else ``cc``, ``gcc`` or ``clang`` on the ``PATH``; none is a
  :class:`CompilerNotFoundError` that says what to do (exporting the C needs no compiler);
- :func:`compile_shared`: the files compiled with :data:`FLAGS` into a shared library, cached by
  the digest of the sources, the compiler and the flags (``$FUZZADAPT_C_CACHE``, default
  ``~/.cache/fuzzadapt/c``), written atomically, one process compiling a library at a time
  (a file lock: the workers of a campaign compile each structure once). The SHA-256 of each
  library is stored beside it (``law.so.sha256``) and checked before the library is handed out:
  a damaged one (a truncated file would crash ``dlopen`` with SIGBUS) is rebuilt, with a
  one-line note (issue 33).
"""

import contextlib
import functools
import hashlib
import os
import platform
import shlex
import shutil
import subprocess
import time
from pathlib import Path

from ..errors import ConfigError
from ..io import atomic_write, note

__all__ = ["FLAGS", "NATIVE", "CompilerNotFoundError", "CompileError", "find_compiler", "compile_shared", "cache_dir",
           "library_digest", "native_flags", "machine"]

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


#: what a build for this machine alone adds (the compiled engine's default, where the compiler takes it)
NATIVE = ("-march=native",)


@functools.cache
def native_flags():
    """:data:`NATIVE` where the C compiler accepts it (probed once per process on an empty file),
    else ``()`` (a compiler or a target without ``-march=native``)."""
    try:
        probe = subprocess.run(find_compiler() + list(NATIVE) + ["-x", "c", "-c", "-o", os.devnull, "-"],
                               input="int fa_probe;\n", capture_output=True, text=True, timeout=60)
    except (OSError, subprocess.TimeoutExpired, CompilerNotFoundError):
        return ()
    return NATIVE if probe.returncode == 0 else ()


@functools.cache
def machine():
    """What identifies this CPU: its model and its instruction set extensions (a native build's
    cache key, so a cache shared by machines never hands one another's build); read once per
    process."""
    found = {}
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                key = line.split(":", 1)[0].strip()
                if key in ("model name", "flags", "Features", "CPU part") and key not in found:
                    found[key] = line.strip()
    except OSError:
        pass
    return "\n".join([platform.machine(), platform.processor()] + [found[k] for k in sorted(found)])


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
    native = [machine()] if any("native" in f for f in argv_flags) else []
    for part in [" ".join(cc), " ".join(argv_flags)] + native + [f"{k}\0{v}" for k, v in sorted(files.items())]:
        digest.update(part.encode())
        digest.update(b"\1")
    key = digest.hexdigest()[:24]
    root = Path(directory) if directory is not None else cache_dir()
    lib = root / key / "law.so"
    if _intact(lib):
        return lib, 0.0
    with _build_lock(root, key):  # processes building one library at once: one compiles, the others wait
        if _intact(lib):
            return lib, 0.0
        if lib.exists():
            note(f"the cached C build {lib} does not match the SHA-256 stored beside it (damaged, or from an older "
                 "fuzzadapt): rebuilt")
        return _build(cc, argv_flags, files, root, key, lib)


def library_digest(path):
    """The SHA-256 (hex) of a file's bytes."""
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def _intact(lib):
    """Whether the cached library exists and its bytes have the digest stored beside it."""
    stored = lib.with_name(lib.name + ".sha256")
    try:
        return stored.read_text().strip() == library_digest(lib)
    except OSError:
        return False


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
    digest = library_digest(lib)
    atomic_write(lib.with_name(lib.name + ".sha256"), lambda tmp: Path(tmp).write_text(digest + "\n"))
    return lib, elapsed[0]
