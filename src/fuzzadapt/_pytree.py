"""Frozen dataclasses registered as JAX pytrees, with a declared converter per field.

Array-valued fields are pytree leaves (traced under ``jit``/``vmap``, so a new gain re-uses the
compiled loop); fields declared with :func:`static` (or ``field(static=True)``) are part of the
tree structure (shapes, counts, choices of function) and must be hashable.

A field says what it accepts with ``field(converter=...)``: on construction each converter is
called as ``converter(value, name=..., owner=...)`` (``owner`` is the object being built, with the
fields converted so far: the static fields first, then the leaves, each group in declaration
order) and its result is stored. Then the ``__check_init__`` methods check what involves several
fields: every class of the MRO that defines one in its own body has it called, base classes first,
so a mixin's checks run without the subclass calling them. This is the idea of equinox's
``field(converter=...)`` and ``__check_init__``.

Unflattening bypasses ``__init__``, so converters and checks run only when a user builds an
object, never on the tracers or placeholders JAX puts in the leaves.
"""

import dataclasses

from . import _jax  # noqa: F401  (float64)
import jax

__all__ = ["pytree_dataclass", "field", "static", "evolve"]


def field(*, converter=None, static=False, **kwargs):
    """A dataclass field with an optional ``converter(value, name=, owner=)``; ``static=True`` makes
    it part of the pytree structure instead of a leaf."""
    metadata = dict(kwargs.pop("metadata", {}) or {})
    metadata["static"] = bool(static)
    if converter is not None:
        metadata["converter"] = converter
    return dataclasses.field(metadata=metadata, **kwargs)


def static(**kwargs):
    """A dataclass field that is part of the pytree structure, not a leaf."""
    return field(static=True, **kwargs)


def _post_init(self):
    fields = dataclasses.fields(self)
    ordered = [f for f in fields if f.metadata.get("static")] + [f for f in fields if not f.metadata.get("static")]
    for f in ordered:
        convert = f.metadata.get("converter")
        if convert is not None:
            object.__setattr__(self, f.name, convert(getattr(self, f.name), name=f.name, owner=self))
    for klass in reversed(type(self).__mro__):
        check = klass.__dict__.get("__check_init__")
        if check is not None:
            check(self)


def pytree_dataclass(cls):
    """Make ``cls`` a frozen dataclass whose fields are converted on construction, and register it
    as a pytree."""
    if "__post_init__" in cls.__dict__:
        raise TypeError(f"{cls.__name__}: declare converters with `field(converter=...)` and checks in "
                        "`__check_init__` instead of `__post_init__`")
    cls.__post_init__ = _post_init
    cls = dataclasses.dataclass(frozen=True)(cls)
    fields = dataclasses.fields(cls)
    data = tuple(f.name for f in fields if not f.metadata.get("static"))
    meta = tuple(f.name for f in fields if f.metadata.get("static"))

    def flatten_with_keys(obj):
        children = tuple((jax.tree_util.GetAttrKey(n), getattr(obj, n)) for n in data)
        return children, tuple(getattr(obj, n) for n in meta)

    def flatten(obj):
        return tuple(getattr(obj, n) for n in data), tuple(getattr(obj, n) for n in meta)

    def unflatten(aux, children):
        obj = object.__new__(cls)
        for name, value in zip(data, children):
            object.__setattr__(obj, name, value)
        for name, value in zip(meta, aux):
            object.__setattr__(obj, name, value)
        return obj

    jax.tree_util.register_pytree_with_keys(cls, flatten_with_keys, unflatten, flatten)
    return cls


def evolve(obj, **changes):
    """A copy of the pytree dataclass ``obj`` with ``changes`` to its fields, made as unflattening
    makes one: without converters or checks, so it works on the tracers JAX puts in the leaves."""
    copy = object.__new__(type(obj))
    copy.__dict__.update(obj.__dict__)
    for name, value in changes.items():
        if name not in {f.name for f in dataclasses.fields(obj)}:
            raise TypeError(f"{type(obj).__name__} has no field {name!r}")
        object.__setattr__(copy, name, value)
    return copy
