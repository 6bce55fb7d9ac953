"""Saved states of :class:`~.controller.OnlineController`: the ``.npz`` format with its JSON
header and checksums, and the checks a saved state passes before a controller takes it.

A file holds the adaptive state's leaves (``state_0``, ...), the controller's parameters
(``param_0``, ...) and a JSON ``header``: format and version, the controller's identity (class,
structures, state shapes and dtypes), the sample period, the last sample time, the sample count,
the scenario it was built from and two SHA-256 digests (of the parameters, and of the whole
content less that digest). :func:`checked_state` accepts a saved state only if everything in it
fits the controller that restores it; otherwise a :class:`ControllerFileError` names what differs.
"""

import dataclasses
import hashlib
import json
import math
import os
import time
import zipfile

import numpy as np

from ..io import atomic_write

__all__ = ["FORMAT", "FORMAT_VERSION", "ControllerFileError", "Identity", "same_period", "write", "read",
           "checked_state"]

FORMAT = "fuzzadapt.online-controller"
FORMAT_VERSION = 1


class ControllerFileError(ValueError):
    """A saved controller file cannot be read, is corrupted, or was made for another controller."""


@dataclasses.dataclass(frozen=True)
class Identity:
    """What a saved state must match: the controller's ``signature`` (class, structures, state
    shapes and dtypes, as strings and lists for the header), the state leaves' ``shapes`` and
    ``dtypes``, the sample period ``dt`` and the parameters by name."""

    signature: dict
    shapes: tuple
    dtypes: tuple
    dt: float
    param_names: tuple
    param_arrays: tuple


def same_period(a, b):
    """Whether two sample periods agree to 1e-9 relative."""
    return abs(float(a) - float(b)) <= 1e-9 * max(abs(float(a)), abs(float(b)))


def _digest(arrays):
    """SHA-256 of a sequence of (name, array): names, dtypes, shapes and bytes."""
    h = hashlib.sha256()
    for name, a in arrays:
        a = np.ascontiguousarray(a)
        h.update(f"{name}|{a.dtype.str}|{a.shape}|".encode())
        h.update(a.tobytes())
    return h.hexdigest()


def _content_digest(header, arrays):
    """SHA-256 of a saved file's arrays and of its header (less this digest itself)."""
    text = json.dumps({k: v for k, v in header.items() if k != "content_sha256"}, sort_keys=True)
    return _digest(sorted(arrays.items()) + [("header", np.frombuffer(text.encode(), dtype=np.uint8))])


def write(path, identity, state, t, steps, source):
    """Write ``state`` (the leaves, NumPy arrays) with its identity, time and count to ``path``,
    atomically: a temporary file in the same folder, synced, then renamed over ``path``."""
    import fuzzadapt

    arrays = {f"state_{i}": a for i, a in enumerate(state)}
    arrays |= {f"param_{i}": a for i, a in enumerate(identity.param_arrays)}
    header = {
        "format": FORMAT,
        "version": FORMAT_VERSION,
        "fuzzadapt_version": fuzzadapt.__version__,
        **identity.signature,
        "parameter_names": list(identity.param_names),
        "parameters_sha256": _digest((f"param_{i}", a) for i, a in enumerate(identity.param_arrays)),
        "dt": identity.dt,
        "t": t,
        "steps": steps,
        "scenario": source,
        "saved_at": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
    }
    header["content_sha256"] = _content_digest(header, arrays)
    arrays["header"] = np.array(json.dumps(header, sort_keys=True))

    def write_to(tmp):
        with open(tmp, "wb") as f:
            np.savez(f, **arrays)
            f.flush()
            os.fsync(f.fileno())

    atomic_write(path, write_to)


def read(path):
    """``(header, state leaves, parameters by name)`` from a saved file, verified against its own
    checksum; a :class:`ControllerFileError` for anything unreadable."""
    path = os.fspath(path)
    try:
        with np.load(path, allow_pickle=False) as archive:
            arrays = {name: archive[name] for name in archive.files}
        header = json.loads(str(arrays.pop("header")[()]))
    except FileNotFoundError:
        raise ControllerFileError(f"{path}: no such file") from None
    except (OSError, ValueError, EOFError, KeyError, zipfile.BadZipFile, UnicodeDecodeError) as exc:
        raise ControllerFileError(f"{path}: not a readable fuzzadapt controller file "
                                  f"(truncated or corrupted? {type(exc).__name__}: {exc})") from None
    if not isinstance(header, dict):
        raise ControllerFileError(f"{path}: the header is not a JSON object")
    if header.get("format") != FORMAT:
        raise ControllerFileError(f"{path}: not a fuzzadapt online controller file (format {header.get('format')!r})")
    if header.get("content_sha256") != _content_digest(header, arrays):
        raise ControllerFileError(f"{path}: corrupted: its content does not match its checksum")
    n_state = sum(1 for k in arrays if k.startswith("state_"))
    n_param = sum(1 for k in arrays if k.startswith("param_"))
    try:
        state = [arrays[f"state_{i}"] for i in range(n_state)]
        params = [arrays[f"param_{i}"] for i in range(n_param)]
    except KeyError as exc:
        raise ControllerFileError(f"{path}: corrupted: missing entry {exc}") from None
    names = header.get("parameter_names") or []
    return header, state, dict(zip(names, params))


def _check_header(header, identity, where):
    if header.get("format") != FORMAT:
        raise ControllerFileError(f"{where}: not a fuzzadapt online controller state (format "
                                  f"{header.get('format')!r}, expected {FORMAT!r})")
    version = header.get("version")
    if version != FORMAT_VERSION:
        newer = isinstance(version, int) and version > FORMAT_VERSION
        raise ControllerFileError(f"{where}: format version {version!r}"
                                  + (" is newer than this fuzzadapt reads" if newer else " is not supported")
                                  + f" (this one reads version {FORMAT_VERSION})")
    missing = [k for k in ("dt", "t", "steps") if k not in header]
    if missing:
        raise ControllerFileError(f"{where}: corrupted: the header lacks {missing}")
    if not isinstance(header["dt"], (int, float)) or isinstance(header["dt"], bool):
        raise ControllerFileError(f"{where}: the sample period {header['dt']!r} is not a number")
    mine = identity.signature
    for key, label in (("controller_class", "controller class"), ("controller_structure", "controller structure"),
                       ("state_structure", "adaptive-state structure"), ("state_shapes", "adaptive-state shapes")):
        if key in header and header[key] != mine[key]:
            raise ControllerFileError(f"{where} was made for another controller: its {label} is\n  "
                                      f"{header[key]}\nbut this controller's is\n  {mine[key]}")
    if not same_period(header["dt"], identity.dt):
        raise ControllerFileError(f"{where} was made for the sample period dt = {float(header['dt']):g} s, "
                                  f"this controller runs at dt = {identity.dt:g} s")


def _check_leaves(leaves, identity, where):
    leaves = list(leaves)
    if len(leaves) != len(identity.shapes):
        raise ControllerFileError(f"{where}: {len(leaves)} adaptive-state leaves, expected {len(identity.shapes)}")
    arrays = []
    for i, (leaf, shape, dtype) in enumerate(zip(leaves, identity.shapes, identity.dtypes)):
        try:
            a = np.asarray(leaf, dtype=dtype)
        except (TypeError, ValueError) as exc:
            raise ControllerFileError(f"{where}: adaptive-state leaf {i} is not numeric ({exc})") from None
        if a.shape != shape:
            raise ControllerFileError(f"{where}: adaptive-state leaf {i} has shape {a.shape}, expected {shape}")
        if np.issubdtype(a.dtype, np.inexact) and not np.all(np.isfinite(a)):
            raise ControllerFileError(f"{where}: adaptive-state leaf {i} is not finite")
        arrays.append(a)
    return arrays


def _check_parameters(param_leaves, identity, where):
    differ = []
    for name, theirs, ours in zip(identity.param_names, param_leaves, identity.param_arrays):
        if name == "dt":
            continue
        if theirs is None or np.shape(theirs) != ours.shape or not np.array_equal(np.asarray(theirs), ours):
            differ.append(name)
    if differ:
        raise ControllerFileError(
            f"{where} was made for a controller with other parameters: {', '.join(differ)} differ "
            "(pass check_parameters=False to keep the learned state with the new parameters)")


def checked_state(header, leaves, param_leaves, identity, check_parameters, where):
    """``(arrays, t, steps)`` of a saved state once it is checked against ``identity``: format
    and version, structure and shapes, sample period, finite leaves, and (if ``check_parameters``
    and the state carries them) the same parameters. A :class:`ControllerFileError` naming what
    differs otherwise; ``where`` names the file or "state dict" in the messages."""
    _check_header(header, identity, where)
    arrays = _check_leaves(leaves, identity, where)
    if check_parameters and param_leaves is not None:
        _check_parameters(param_leaves, identity, where)
    t = header["t"]
    if t is not None and not (isinstance(t, (int, float)) and math.isfinite(t)):
        raise ControllerFileError(f"{where}: the last sample time {t!r} is not a finite number")
    steps = header["steps"]
    if not (isinstance(steps, int) and steps >= 0):
        raise ControllerFileError(f"{where}: `steps` {steps!r} is not a count")
    return arrays, (None if t is None else float(t)), steps
