"""Tables validated by a pydantic model, and the wording of its errors.

Every file the package reads (scenarios, campaign and tuning specs) is validated by a frozen
pydantic model; :func:`validate` turns a failure into one :class:`~fuzzadapt.errors.ConfigError`
line that names the file and each key. An unknown key gets the closest names the table allows
(:func:`did_you_mean`, the same wording as an unknown ``--set`` path), else the list of them.
"""

import difflib
import re
import types
import typing

from pydantic import BaseModel, ValidationError

from ..errors import ConfigError

__all__ = ["validate", "format_errors", "did_you_mean", "table_keys", "keys_at"]

_BARE = re.compile(r"[A-Za-z0-9_-]+")
_FLOATS = {"float", "list[float]"}


def did_you_mean(name, names):
    """``"; did you mean `x`?"`` with the name of ``names`` closest to ``name`` (difflib), or ``""``."""
    close = difflib.get_close_matches(str(name), [str(n) for n in names], n=1)
    return f"; did you mean `{close[0]}`?" if close else ""


def table_keys(model):
    """The keys a table of ``model`` may hold, sorted: each field's alias, else its name (fields
    excluded from dumps, such as a scenario's ``source``, are not keys of a file)."""
    return sorted(f.alias or name for name, f in model.model_fields.items() if not f.exclude)


def _members(annotation):
    """The types ``annotation`` may hold, through ``Annotated`` and unions (``None`` included)."""
    origin = typing.get_origin(annotation)
    if origin is typing.Annotated:
        return _members(typing.get_args(annotation)[0])
    if origin in (typing.Union, types.UnionType):
        return [m for arg in typing.get_args(annotation) for m in _members(arg)]
    return [annotation]


def _extra_type(model):
    """The value type of a model's extra keys (a ``__pydantic_extra__: dict[K, V]`` annotation), or None."""
    for cls in model.__mro__:
        hint = getattr(cls, "__annotations__", {}).get("__pydantic_extra__")
        if hint is not None:
            return typing.get_args(hint)[1]
    return None


def _tags(model):
    """What pydantic may put in a location to say it chose ``model`` in a union: its class name
    and the values of its ``kind`` discriminator."""
    kind = model.model_fields.get("kind")
    return {model.__name__} | (set(typing.get_args(kind.annotation)) if kind is not None else set())


def keys_at(annotation, loc):
    """The keys of the table at ``loc`` (a pydantic error location) inside ``annotation``, or ``[]``
    where no model is found there."""
    for member in _members(annotation):
        origin = typing.get_origin(member)
        if isinstance(member, type) and issubclass(member, BaseModel):
            if not loc:
                return table_keys(member)
            part, found = loc[0], []
            field = next((f for name, f in member.model_fields.items() if part in (name, f.alias)), None)
            routes = ([member] if part in _tags(member) else []) + (
                [field.annotation] if field is not None else [_extra_type(member)])
            for inner in routes:
                found = found or (keys_at(inner, loc[1:]) if inner is not None else [])
        elif loc and origin in (list, tuple) and isinstance(loc[0], int):
            found = keys_at(typing.get_args(member)[0], loc[1:])
        elif loc and origin is dict:
            found = keys_at(typing.get_args(member)[1], loc[1:])
        else:
            found = []
        if found:
            return found
    return []


def _location(loc, tags):
    """``controller.gamma1[0]`` from a pydantic location: indices as ``[i]``, union tags dropped
    (never the first part, a key of the file's top level: a tag follows the key of its union), a
    key that is not a bare TOML key quoted (``grid."plant.x0[0]"``)."""
    text = ""
    for i, part in enumerate(loc):
        if isinstance(part, int):
            text += f"[{part}]"
        elif not (i and part in tags) and part != "[key]":
            key = part if _BARE.fullmatch(part) else f'"{part}"'
            text += f".{key}" if text else key
    return text


def _message(err, model):
    kind = err["type"]
    if kind == "extra_forbidden":
        keys = keys_at(model, err["loc"][:-1])
        hint = did_you_mean(err["loc"][-1], keys)
        return "unknown key" + (hint or (f" (keys there: {', '.join(keys)})" if keys else ""))
    if kind == "missing":
        if tuple(err["loc"]) == ("controller",):  # issue 34: a plant file's first run
            from .presets import PRESETS

            return ("missing table: give a [controller], or name a preset scaled to the plant "
                    f"([controller] preset = \"recommended-1khz\"; presets: {', '.join(PRESETS)}), or let "
                    "`fuzzadapt design` make one")
        return "missing key"
    if kind == "union_tag_invalid" and isinstance(err["input"], dict):
        expected = re.findall(r"'([^']*)'", err.get("ctx", {}).get("expected_tags", ""))
        return f"unknown kind {err['input'].get('kind')!r}" + did_you_mean(err["input"].get("kind"), expected)
    if kind in ("model_type", "model_attributes_type", "dict_type"):
        return f"expected a table, got {err['input']!r}"
    if kind == "finite_number":
        return f"must be a finite number, got {err['input']!r}"
    if _FLOATS & set(err["loc"]):
        return f"expected a number or a list of numbers, got {err['input']!r}"
    return err["msg"].removeprefix("Value error, ")


MAX_SHOWN = 10  # problems named in one message; the rest are counted


def format_errors(label, exc, model, tags=frozenset()):
    """One line for a :class:`~pydantic.ValidationError` of ``model``: ``label: key: problem; ...``.
    ``tags``: location parts that are not keys (the kinds pydantic names when it picks a model
    of a union)."""
    parts, seen, unknown = [], set(), set()
    for err in exc.errors():
        loc = _location(err["loc"], set(tags) | _FLOATS)
        if loc in unknown:
            continue  # the value of a key already reported unknown
        msg = _message(err, model)
        if msg.startswith("unknown key"):
            unknown.add(loc)
        text = f"{loc}: {msg}" if loc else msg
        if text not in seen:
            seen.add(text)
            parts.append(text)
    shown = parts[:MAX_SHOWN] + ([f"and {len(parts) - MAX_SHOWN} more"] if len(parts) > MAX_SHOWN else [])
    return f"{label}: " + "; ".join(shown)


def validate(model, data, label, tags=frozenset()):
    """``model`` validated from the tables ``data``; a ConfigError naming ``label`` and each key
    otherwise."""
    try:
        return model.model_validate(data)
    except ValidationError as exc:
        raise ConfigError(format_errors(label, exc, model, tags)) from None
