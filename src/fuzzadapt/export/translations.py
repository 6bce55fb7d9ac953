"""The compiled engine's translations kept on disk (issue 32: no tracing on the C path with a warm cache).

Translating a closed loop for :mod:`.engine` traces it twice (``jax.eval_shape`` for its outputs,
``jax.make_jaxpr`` for the program) and writes the C from the jaxpr: about 1 s of a process's
start, paid again by every ``fuzzadapt run --engine c`` and every worker of a campaign even when
:func:`.build.compile_shared` finds the library built. This module keeps what a translation gives
the engine: the C text, the outputs' tree structure and their shapes and dtypes.

- :func:`translation_key`: the digest of what fixes a trace: the engine's structure key (the
  kind, the parameters' and inputs' tree structures with their static fields, their shapes and
  dtypes, the static arguments, the compiler flags) in :mod:`pickle`'s form, which names each
  node's class with its module, and :func:`code_stamp` (the package's source and the versions of
  JAX, jaxlib and NumPy): a changed fuzzadapt or JAX misses, and is translated anew. None where
  the structure does not pickle (a static field holding a lambda): such a loop is translated in
  every process, as before.
- :func:`load` / :func:`store`: ``<root>/translations/<key>.pkl``, with the SHA-256 of its bytes on
  the first line (``root`` the C build cache, ``$FUZZADAPT_C_CACHE``), written atomically. A file
  whose digest or content does not check out is a miss (with a one-line note) and is rewritten:
  a damaged cache costs a translation, never a wrong loop.

The file is unpickled (it holds a ``PyTreeDef``): it lives beside the shared libraries the engine
loads and runs, so it adds no trust the cache did not already need.
"""

import functools
import hashlib
import pickle
from pathlib import Path

from ..io import atomic_write, note
from .build import cache_dir

__all__ = ["code_stamp", "translation_key", "load", "store"]

#: the layout of a stored translation; a change of it misses every older file
FORMAT = b"fuzzadapt engine translation 1"


@functools.cache
def code_stamp():
    """The digest of what a trace runs besides its inputs: every ``.py`` file of the package (by
    content) and the versions of JAX, jaxlib and NumPy."""
    from importlib import metadata

    h = hashlib.sha256(FORMAT)
    h.update(" ".join(metadata.version(d) for d in ("jax", "jaxlib", "numpy")).encode())
    package = Path(__file__).resolve().parents[1]
    for path in sorted(package.rglob("*.py")):
        h.update(str(path.relative_to(package)).encode() + b"\0" + path.read_bytes() + b"\1")
    return h.hexdigest()


def translation_key(structure):
    """The file name stem of the translation of ``structure`` (the engine's in-process cache key),
    or None where it does not pickle."""
    try:
        blob = pickle.dumps(structure, protocol=4)
    except (pickle.PicklingError, TypeError, AttributeError):
        return None
    return hashlib.sha256(code_stamp().encode() + b"\0" + blob).hexdigest()[:32]


def _path(key, directory):
    return (Path(directory) if directory is not None else cache_dir()) / "translations" / f"{key}.pkl"


def load(key, directory=None):
    """``(c_text, out_tree, out_shapes)`` stored under ``key``, or None (no key, no file, or a
    damaged one: noted, then translated anew)."""
    if key is None:
        return None
    path = _path(key, directory)
    try:
        data = path.read_bytes()
    except OSError:
        return None
    head, _, body = data.partition(b"\n")
    try:
        if head.decode() != hashlib.sha256(body).hexdigest():
            raise ValueError("digest")
        text, otree, oshapes = pickle.loads(body)
        return str(text), otree, tuple((tuple(s), str(d)) for s, d in oshapes)
    except Exception:  # noqa: BLE001 - any damage is a miss: the loop is translated again
        note(f"the cached C translation {path} does not match the SHA-256 stored in it (damaged): translated again")
        return None


def store(key, text, otree, oshapes, directory=None):
    """Keep a translation under ``key`` (nothing where ``key`` is None)."""
    if key is None:
        return
    body = pickle.dumps((text, otree, tuple(oshapes)), protocol=4)
    path = _path(key, directory)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        atomic_write(path, lambda tmp: Path(tmp).write_bytes(hashlib.sha256(body).hexdigest().encode() + b"\n" + body))
    except OSError as exc:  # a full or read-only cache costs the next process a translation, not this run
        note(f"the C translation was not kept in {path.parent} ({exc.strerror or exc}): the next run translates again")
