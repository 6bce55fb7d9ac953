"""The one path syntax into a scenario's tables (``--set KEY=VALUE``, and what a sweep varies).

A path is a dotted chain of keys with ``[i]`` for a list entry::

    controller.gamma1            plant.params.k            plant.x0[0]
    conditions.noise_std[1]      controller.fuzzy[0].intervals[1][0]

Keys are TOML bare keys (``A-Za-z0-9_-``); indices are non-negative integers. Paths act on the
raw scenario dict (``fuzzadapt.config.scenario_data(name)[0]``, its ``base`` chain merged in),
before validation.

Values of ``--set`` are TOML values (``120``, ``1e-3``, ``[100, 100]``, ``true``, ``"N2"``,
``{ k = 1 }``). A text that is not valid TOML is taken as a string when it does not start with
``[``, ``{``, ``"`` or ``'``, so ``controller.nussbaum=N2`` and ``plant.F[0]=-k*sin(q1)`` need no
quotes (a malformed list, table or quoted string is an error); the type check against the existing
value then catches a typo in a number (``gamma0=5,0`` is a string where a number is expected).

An expression (``plant.F``, ``delay.tau``, ``reference.y``, ``history.phi``,
``conditions.disturbance``: :data:`EXPRESSION_KEYS`) is text, and a number set, swept or drawn in
its place is refused with the way to vary a number in it: a name of its table's ``params``
(``delay.params.a``), whose value is a leaf of the compiled loop.
"""

import copy
import datetime
import re
import tomllib

from ..errors import ConfigError
from .validation import did_you_mean

__all__ = ["parse_path", "format_path", "get_path", "set_path", "parse_value", "parse_assignment",
           "apply_assignments", "EXPRESSION_KEYS"]

#: ``(section, key)`` of the scenario keys whose entries are expressions -> the table of the params
#: those expressions may use
EXPRESSION_KEYS = {
    ("plant", "F"): "plant.params", ("plant", "G"): "plant.params", ("plant", "H"): "plant.params",
    ("delay", "tau"): "delay.params", ("reference", "y"): "reference.params", ("history", "phi"): "history.params",
    ("conditions", "disturbance"): "conditions.params",
}

#: keys whose value is one sign or a list of signs (a number and a list of numbers replace each other)
SIGN_KEYS = {"direction"}

_KEY = re.compile(r"[A-Za-z0-9_-]+")
_NEXT = re.compile(r"\.([A-Za-z0-9_-]+)|\[([^\]]*)\]")


def _bad_path(path, pos):
    raise ConfigError(f"path `{path}`: unexpected `{path[pos:pos + 20]}` at position {pos + 1} (a path is keys "
                      "joined by `.` with `[i]` for a list entry, e.g. `controller.fuzzy[0].sets`)")


def _short(value, limit=60):
    text = repr(value) if not isinstance(value, str) else f'"{value}"'
    return text if len(text) <= limit else text[:limit - 3] + "..."


def parse_path(path):
    """``"plant.x0[0]"`` -> ``("plant", "x0", 0)``; a tuple or list of parts is checked and returned
    as a tuple."""
    if isinstance(path, (tuple, list)):
        parts = tuple(path)
        if not parts or not isinstance(parts[0], str):
            raise ConfigError(f"path {list(parts)!r}: must start with a key")
        for part in parts:
            if not (isinstance(part, str) and re.fullmatch(r"[A-Za-z0-9_-]+", part)) and not (
                    type(part) is int and part >= 0):
                raise ConfigError(f"path {format_path(parts)!r}: bad part {part!r}")
        return parts
    if not isinstance(path, str) or not path:
        raise ConfigError(f"path {path!r}: must be a non-empty string such as `plant.params.k` or `plant.x0[0]`")
    first = _KEY.match(path)
    if first is None:
        _bad_path(path, 0)
    parts, pos = [first.group()], first.end()
    while pos < len(path):
        match = _NEXT.match(path, pos)
        if match is None:
            _bad_path(path, pos)
        if match.group(1) is not None:
            parts.append(match.group(1))
        else:
            index = match.group(2).strip()
            if not re.fullmatch(r"[0-9]+", index):
                raise ConfigError(f"path `{path}`: `[{match.group(2)}]` must be a non-negative integer index")
            parts.append(int(index))
        pos = match.end()
    return tuple(parts)


def format_path(parts):
    """``("plant", "x0", 0)`` -> ``"plant.x0[0]"`` (the inverse of :func:`parse_path`)."""
    out = ""
    for part in parts:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else part)
    return out


def _kind(value):
    if isinstance(value, bool):
        return "a boolean"
    if isinstance(value, (int, float)):
        return "a number"
    if isinstance(value, str):
        return "a string"
    if isinstance(value, list):
        return "a list"
    if isinstance(value, dict):
        return "a table"
    if isinstance(value, (datetime.date, datetime.time)):
        return "a date/time"
    return type(value).__name__


def _where(parts):
    return f"in [{format_path(parts)}]" if parts else "at the top level"


def _walk(data, parts, path, create):
    """The container holding the last part (missing tables created where ``create`` allows)."""
    node = data
    for depth, part in enumerate(parts[:-1]):
        node = _step(node, part, parts, depth, path, create, last=False)
    return node


def _may_create(create, parts):
    return create(parts) if callable(create) else bool(create)


def _step(node, part, parts, depth, path, create, last):
    here = parts[:depth]
    if isinstance(part, int):
        if not isinstance(node, list):
            raise ConfigError(f"{path}: `{format_path(here)}` is {_kind(node)}, not a list: cannot take [{part}]")
        if part >= len(node):
            raise ConfigError(f"{path}: index {part} out of range: `{format_path(here)}` has {len(node)} "
                              f"entr{'y' if len(node) == 1 else 'ies'}")
        return None if last else node[part]
    if not isinstance(node, dict):
        raise ConfigError(f"{path}: `{format_path(here)}` is {_kind(node)}, not a table: it has no key `{part}`")
    if part not in node:
        if _may_create(create, parts[:depth + 1]):
            if not last:
                node[part] = {}
                return node[part]
            return None
        keys = ", ".join(sorted(map(str, node))) or "none"
        raise ConfigError(f"{path}: unknown key `{part}` {_where(here)} (keys there: {keys})"
                          + did_you_mean(part, node))
    return None if last else node[part]


def get_path(data, path):
    """The value at ``path`` in ``data`` (a ConfigError naming the path if it does not exist)."""
    parts = parse_path(path)
    text = format_path(parts)
    node = _walk(data, parts, text, create=False)
    _step(node, parts[-1], parts, len(parts) - 1, text, False, last=True)
    return node[parts[-1]]


def _use_a_param(path, new):
    """Why a number cannot replace the expression at ``path``, and what to vary instead ("" for a
    path that is not an expression)."""
    parts = parse_path(path)
    table = EXPRESSION_KEYS.get(tuple(parts[:2]))
    if table is None or _kind(new) != "a number":
        return ""
    return (f"; `{format_path(parts[:2])}` holds expressions: to set, sweep or draw a number in one, name it in "
            f"`{table}` (e.g. `params = {{ a = 0.5 }}` and `\"1 + a * sin(t)\"`) and vary `{table}.a`")


def _check_type(path, old, new):
    """``new`` may replace ``old``: the same kind (ints and floats interchangeable); a list's
    entries as the existing entries when those are all of one kind. A number for an expression
    says to use a param (:data:`EXPRESSION_KEYS`)."""
    last = parse_path(path)[-1]
    if last in SIGN_KEYS and {_kind(old), _kind(new)} <= {"a number", "a list"}:
        return  # one sign or one per input: the schema checks the value
    if _kind(old) != _kind(new):
        hint = _use_a_param(path, new) if isinstance(old, str) else ""
        raise ConfigError(f"{path}: expected {_kind(old)} (the current value is {_short(old)}), got "
                          f"{_kind(new)} {_short(new)}{hint}")
    if isinstance(old, list) and old and new:
        kinds = {_kind(v) for v in old}
        if len(kinds) == 1:
            for i, entry in enumerate(new):
                _check_type(f"{path}[{i}]", old[0], entry)


def set_path(data, path, value, *, create=False, copy_data=True):
    """A copy of ``data`` with ``value`` at ``path``; ``data`` is not changed (with ``copy_data``
    False, ``data`` itself is changed and returned: for a caller setting several paths on a copy
    of its own, which a deep copy per path made cost a campaign's run about a millisecond).

    The new value must be of the existing value's kind (number, string, boolean, list, table;
    ints and floats interchangeable; a list's entries as the current entries). A key that does not
    exist is an error naming the keys that do (and the closest of them), unless ``create`` allows it: ``True`` (any missing
    key, missing tables on the way created), or a callable ``create(parts) -> bool`` asked with the
    path's parts up to the missing key (e.g. the keys the schema accepts). An index past the end of
    a list is always an error.
    """
    parts = parse_path(path)
    text = format_path(parts)
    out = copy.deepcopy(data) if copy_data else data
    node = _walk(out, parts, text, create)
    last = parts[-1]
    _step(node, last, parts, len(parts) - 1, text, create, last=True)
    if isinstance(last, int) or last in node:
        _check_type(text, node[last], value)
    node[last] = copy.deepcopy(value)
    return out


def parse_value(text):
    """A ``--set`` value: a TOML value, or (not valid TOML and not starting with ``[ { " '``) the
    text itself as a string."""
    if not isinstance(text, str):
        raise ConfigError(f"value {text!r}: must be text")
    raw = text.strip()
    if not raw:
        raise ConfigError("missing value after `=`")
    if "\n" in raw or "\r" in raw:
        raise ConfigError(f"value `{_short(raw)}`: must be on one line")
    try:
        parsed = tomllib.loads(f"v = {raw}")
    except tomllib.TOMLDecodeError as exc:
        if raw[0] in "[{\"'":
            raise ConfigError(f"value `{raw}`: not a valid TOML value ({exc})") from None
        return raw
    if set(parsed) != {"v"}:
        raise ConfigError(f"value `{raw}`: not a single TOML value")
    return parsed["v"]


def parse_assignment(text):
    """``"KEY=VALUE"`` -> ``(path, value)``: the path in canonical form (:func:`format_path`) and
    the value by :func:`parse_value`. Only the first ``=`` separates."""
    if not isinstance(text, str) or "=" not in text:
        raise ConfigError(f"`{text}`: expected KEY=VALUE, e.g. `plant.params.k=120` or `plant.x0[0]=0.3`")
    key, _, value = text.partition("=")
    key = key.strip()
    if not key:
        raise ConfigError(f"`{text}`: missing KEY before `=`")
    path = format_path(parse_path(key))
    try:
        return path, parse_value(value)
    except ConfigError as exc:
        raise ConfigError(f"{path}: {exc}") from None


def apply_assignments(data, assignments, *, create=False):
    """``data`` with each ``"KEY=VALUE"`` of ``assignments`` applied in order (a new dict)."""
    out = data
    for item in assignments:
        path, value = parse_assignment(item)
        out = set_path(out, path, value, create=create)
    return out
