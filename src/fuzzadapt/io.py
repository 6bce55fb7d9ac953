"""Writing files so that a reader never sees half of one: a temporary file in the same folder,
then a rename (atomic on POSIX), with the usual file mode."""

import json
import os
import tempfile
from pathlib import Path

from .errors import ConfigError

__all__ = ["atomic_write", "write_text", "write_json"]


def atomic_write(path, write):
    """Call ``write(tmp_path)`` then move the file into place, so no half-written file is left.

    The folder is created if needed; the file gets the mode a plain ``open`` would give it
    (``0o666`` less the umask), not the ``0o600`` of the temporary. A path where no file can be
    made (a folder under a file, a name too long, no permission) is a :class:`ConfigError` naming
    it, and nothing is left there.
    """
    path = os.fspath(path)
    directory = os.path.dirname(os.path.abspath(path))
    try:
        os.makedirs(directory, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=directory, prefix=".tmp-", suffix=os.path.splitext(path)[1])
    except (OSError, ValueError) as exc:
        raise ConfigError(f"cannot write `{path}`: {getattr(exc, 'strerror', None) or exc}") from None
    os.close(fd)
    try:
        write(tmp)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
        try:
            os.replace(tmp, path)
        except OSError as exc:
            raise ConfigError(f"cannot write `{path}`: {exc.strerror or exc}") from None
    except BaseException:
        if os.path.exists(tmp):
            os.remove(tmp)
        raise


def write_text(path, text):
    """Write ``text`` to ``path`` atomically."""
    atomic_write(path, lambda tmp: Path(tmp).write_text(text))


def write_json(path, data, indent=1):
    """Write ``data`` as JSON (with a final newline) atomically."""
    write_text(path, json.dumps(data, indent=indent) + "\n")
