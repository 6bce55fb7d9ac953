"""Where each value of a resolved scenario comes from: the file and line that set it, a base of
the ``base`` chain, or a ``--set`` override (what ``fuzzadapt show`` prints), and which whole
tables a file takes from a base of another plant kind (what ``run`` and ``check`` say).

A value's origin is the first of the ``--set`` overrides, the file itself and its bases (in that
order) that holds its path: that is the one the merge of :func:`~.base.merge_tables` keeps. Lines
are found by reading the file's text for the key under its table header (``[table]``,
``[[table]]``, dotted keys); a key inside an inline table (``params = { a = 0.5 }``) is given the
line of that table, which TOML keeps on one line; a key the reader cannot place is given its file
alone.
"""

import json
import re
import tomllib

from ..errors import ConfigError
from .base import base_chain, merge_chain, with_overrides
from .paths import format_path, parse_path

__all__ = ["origins", "inherited_tables", "show_text", "SECTIONS"]

# the scenario's tables, in the order a file writes them
SECTIONS = ("simulation", "plant", "actuator", "reference", "delay", "history", "controller", "conditions", "units")

_HEADER = re.compile(r"^\s*\[\[?\s*([^\]]+?)\s*\]\]?\s*(#.*)?$")
_KEY = re.compile(r'^\s*((?:"[^"]*"|\'[^\']*\'|[A-Za-z0-9_-]+)(?:\s*\.\s*(?:"[^"]*"|\'[^\']*\'|[A-Za-z0-9_-]+))*)\s*=')


def _parts(dotted):
    return tuple(p.strip().strip("\"'") for p in re.findall(r'"[^"]*"|\'[^\']*\'|[^.]+', dotted))


def _key_lines(text):
    """``{key path: line}`` of the keys a TOML text sets (first occurrence)."""
    lines, table = {}, ()
    for number, line in enumerate(text.splitlines(), start=1):
        header = _HEADER.match(line)
        if header:
            table = _parts(header.group(1))
            lines.setdefault(table, number)
            continue
        key = _KEY.match(line)
        if key:
            parts = _parts(key.group(1))
            lines.setdefault(table + parts, number)
            if line[key.end():].lstrip().startswith("{"):
                for inner in _inline_keys(line, parts):
                    lines.setdefault(table + parts + inner, number)
    return lines


def _inline_keys(line, key):
    """The key paths, relative to ``key`` (its parts), inside the inline table that a
    ``key = { ... }`` line sets (none when the line does not parse alone)."""
    try:
        parsed = tomllib.loads(line)
    except tomllib.TOMLDecodeError:
        return []
    return [path[len(key):] for path, _ in _leaves(parsed) if len(path) > len(key) and path[:len(key)] == key]


def _leaves(data, prefix=()):
    """``(path, value)`` of every value that is not a table (a list is one value)."""
    for key, value in data.items():
        if isinstance(value, dict):
            yield from _leaves(value, prefix + (key,))
        else:
            yield prefix + (key,), value


def _holds(data, path):
    for part in path:
        if not isinstance(data, dict) or part not in data:
            return False
        data = data[part]
    return True


def origins(source, overrides=()):
    """``(tables, label, {path tuple: origin text})`` of the resolved scenario ``source`` with the
    ``--set`` ``overrides``: ``"file.toml:12"``, ``"file.toml"`` or ``"--set KEY=VALUE"``. Each
    file of the chain is read once."""
    chain = base_chain(str(source))
    label = chain[0].label
    data = with_overrides(merge_chain(chain), label, overrides)
    sets = []
    for text in overrides:
        key = text.split("=", 1)[0].strip()
        try:
            parts = parse_path(key)
        except ConfigError:
            continue
        names = []
        for part in parts:  # an indexed path sets the list it indexes
            if not isinstance(part, str):
                break
            names.append(part)
        sets.append((tuple(names), f"--set {text}"))
    lines = [_key_lines(link.text) for link in chain]
    # a [controller] preset (issue 21): the keys it sets come from it, not from the files below it
    from .presets import MANAGED

    named = next((i for i, link in enumerate(chain) if isinstance(link.tables.get("controller"), dict)
                  and "preset" in link.tables["controller"]), None)
    preset = None
    if named is not None:
        where = lines[named].get(("controller", "preset"))
        preset = (f"preset `{chain[named].tables['controller']['preset']}` "
                  f"({chain[named].label}{':' + str(where) if where else ''})")
    found = {}
    for path, _ in _leaves(data):
        origin = next((o for p, o in reversed(sets) if path[:len(p)] == p), None)
        if origin is None and named is not None and path[:1] == ("controller",) and path[1] in MANAGED \
                and not any(_holds(link.tables, path) for link in chain[:named + 1]):
            origin = preset
        if origin is None and named is not None and path[:1] in (("estimator",), ("measurement",)) \
                and not any(_holds(link.tables, path) for link in chain):
            origin = preset  # the rig preset's estimator and measure (presets.rig_tables)
        if origin is None:
            for link, known in zip(chain[:named + 1] if named is not None and path[:1] == ("controller",)
                                   and path[1:2] and path[1] in MANAGED else chain, lines):
                if _holds(link.tables, path):
                    line = known.get(path)
                    origin = f"{link.label}:{line}" if line else link.label
                    break
        found[path] = origin or "?"
    return data, label, found


def inherited_tables(source):
    """``(base label, [table, ...])``: the tables a file takes whole from its first base when that
    base is a scenario of another plant kind (its plant replaced, its actuator, reference,
    controller, ... kept), or None."""
    chain = base_chain(str(source))
    if len(chain) < 2:
        return None
    own, base_label = chain[0].tables, chain[1].label
    base_data = merge_chain(chain[1:])
    mine, theirs = own.get("plant"), base_data.get("plant")
    if not (isinstance(mine, dict) and isinstance(theirs, dict) and "kind" in mine
            and mine.get("kind") != theirs.get("kind")):
        return None
    kept = [name for name in SECTIONS if name in base_data and name not in own]
    return (base_label.removesuffix(".toml"), kept) if kept else None


def show_text(source, overrides=()):
    """The resolved scenario as ``path = value  # origin`` lines, grouped by table, then each default
    no file gives (``# default of Table.field``: issue 34, every value with its source); a scenario
    that does not validate is a :class:`ConfigError`, as for ``run``."""
    from .scenario import parse_scenario

    data, label, found = origins(source, overrides)
    scenario = parse_scenario(data, label)
    out = [f"# {label}, resolved: each value with the file and line (or --set) it comes from; then each default "
           "no file gives, with the schema table that defines it"]
    for path, value in _leaves(data):
        out.append(f"{format_path(path)} = {_inline(value)}  # {found[path]}")
    given = {path for path, _ in _leaves(data)}
    # a value the file writes as a table that the schema resolves to a number (a ranged param,
    # `m2 = { value = 0.5, range = [0.3, 0.7] }` -> plant.params.m2 = 0.5) is given, not a default
    tables = {path[:k] for path in given for k in range(1, len(path))}
    for path, value in _leaves(scenario.model_dump(by_alias=True, exclude_none=True)):
        if path not in given and path not in tables and not any(path[:k] in given for k in range(1, len(path))):
            out.append(f"{format_path(path)} = {_inline(value)}  # default of {_owner(scenario, path)}")
    return "\n".join(out)


def _owner(model, path):
    """``Class.field`` of the schema model that defines the leaf at ``path`` (TOML keys: aliases)."""
    for key in path[:-1]:
        model = getattr(model, _field(model, key))
    return f"{type(model).__name__}.{_field(model, path[-1])} (fuzzadapt.config.schema)"


def _field(model, key):
    """The field of ``model`` that the TOML key ``key`` names (its alias or its name)."""
    for name, info in type(model).model_fields.items():
        if key in (name, info.alias):
            return name
    return key


def _inline(value):
    """A value as one line of TOML (tables inline)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, dict):
        return "{" + ", ".join(f"{k} = {_inline(v)}" for k, v in value.items()) + "}"
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_inline(v) for v in value) + "]"
    return repr(value)
