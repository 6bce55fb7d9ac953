"""Frozen dataclasses registered as JAX pytrees.

Array-valued fields are pytree leaves (traced under ``jit``/``vmap``, so a new gain re-uses the
compiled loop); fields declared with :func:`static` are part of the tree structure (shapes, counts,
choices of function) and must be hashable.

Unflattening bypasses ``__init__``, so validation in ``__post_init__`` runs only when a user builds
an object, never on the tracers or placeholders JAX puts in the leaves.
"""

import dataclasses

import jax

__all__ = ["pytree_dataclass", "static"]


def static(**kwargs):
    """A dataclass field that is part of the pytree structure, not a leaf."""
    metadata = dict(kwargs.pop("metadata", {}) or {})
    metadata["static"] = True
    return dataclasses.field(metadata=metadata, **kwargs)


def pytree_dataclass(cls):
    """Make ``cls`` a frozen dataclass and register it as a pytree."""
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
