"""The compiled law of :class:`~.controller.OnlineController`: one sample of the simulator's
control law as an ahead-of-time compiled XLA executable with three flat arguments.

- :class:`Packer` packs a fixed list of pytree leaves into one flat array per dtype and back, so a
  call passes few arguments;
- :func:`law_function` is one sample, flat in and out: for a controller that reads the measured
  outputs only, the estimator's update with the new measurement and its estimate
  (:mod:`fuzzadapt.estimators`); the desired state (eq. 19), the control ``v`` of eq. (32) or (63)
  with the update of the adaptive state, its step by
  :meth:`~fuzzadapt.protocols.Controller.advance`, and the verdict of the divergence judge
  (:mod:`fuzzadapt.simulation.divergence`) on that sample;
- :func:`compiled_law` compiles it once per structure, in a bounded cache shared by every
  controller of that structure.
"""

import collections

from .. import _jax  # noqa: F401  (float64)
import jax
import jax.numpy as jnp
import numpy as np

from ..reference import desired_at
from ..simulation import divergence

__all__ = ["Packer", "law_function", "compiled_law", "verdict_of", "input_width", "estimated_state",
           "CACHE_SIZE", "VERDICT_WIDTH"]

CACHE_SIZE = 32  # compiled laws kept (least recently used dropped first)
VERDICT_WIDTH = len(divergence.Verdict._fields)  # the verdict's entries after v in the output


class Packer:
    """Packs a fixed list of leaves (shapes, dtypes) into one flat array per dtype and back."""

    def __init__(self, leaves):
        self.shapes = tuple(tuple(np.shape(a)) for a in leaves)
        self.dtypes = tuple(np.dtype(a.dtype if isinstance(a, (np.ndarray, np.generic, jax.Array)) else jnp.asarray(a).dtype)
                            for a in leaves)
        self.groups = tuple(sorted(set(self.dtypes), key=str))
        self.slots = []  # (group index, offset, size) per leaf
        fill = [0] * len(self.groups)
        for shape, dtype in zip(self.shapes, self.dtypes):
            g = self.groups.index(dtype)
            size = int(np.prod(shape, dtype=np.int64))
            self.slots.append((g, fill[g], size))
            fill[g] += size
        self.sizes = tuple(fill)

    def key(self):
        return (self.shapes, tuple(map(str, self.dtypes)))

    def pack(self, leaves):
        """NumPy flats from concrete leaves."""
        flats = [np.empty(n, dtype=d) for n, d in zip(self.sizes, self.groups)]
        for leaf, (g, o, n) in zip(leaves, self.slots):
            flats[g][o:o + n] = np.ravel(np.asarray(leaf))
        return tuple(flats)

    def pack_traced(self, leaves):
        """JAX flats from traced leaves (inside a compiled function)."""
        parts = [[] for _ in self.groups]
        for leaf, dtype, (g, _, _) in zip(leaves, self.dtypes, self.slots):
            parts[g].append(jnp.ravel(jnp.asarray(leaf, dtype=dtype)))
        return tuple(jnp.concatenate(p) if p else jnp.zeros(0, d) for p, d in zip(parts, self.groups))

    def unpack(self, flats):
        """Leaves (views, reshaped) from flats; works on NumPy and traced arrays alike."""
        return [flats[g][o:o + n].reshape(shape) for (g, o, n), shape in zip(self.slots, self.shapes)]

    def abstract(self):
        return tuple(jax.ShapeDtypeStruct((n,), d) for n, d in zip(self.sizes, self.groups))


def input_width(rdeg, mode, estimator):
    """The length of a sample's input: the measurement (the state, n, or with an estimator the
    outputs, p) then the time (mode "reference") or the desired state (mode "yd", n)."""
    n, p = sum(rdeg), len(rdeg)
    return (p if estimator else n) + (1 if mode == "reference" else n)


def estimated_state(estimator, state, y, dt):
    """``(estimator state, x_hat)`` at a sample from the measured outputs ``y``: the estimator's
    update from its last state (from ``initial_state(y)`` at the first sample, when ``started``
    is 0) with ``y``, then its estimate: what the simulator's loop gives the controller
    (:func:`fuzzadapt.simulation.driver.initial_carry`, :func:`fuzzadapt.simulation.step.step`)."""
    fresh = estimator.initial_state(y)
    prev = jax.tree_util.tree_map(lambda a, b: jnp.where(state["started"] > 0, a, b), state["estimator"], fresh)
    new = estimator.update(prev, y, dt)
    return new, estimator.estimate(new)


def law_function(ptree, ppack, stree, spack, rdeg, bounds, mode, estimator=False):
    """``(params, state, inp) -> (out, new_state)``: one sample of the law, flat in and out.

    ``inp`` is ``[x, t]`` (mode "reference": the desired state from the reference at t) or
    ``[x, xd]`` (mode "yd"); ``out`` is ``[v, verdict]``, the verdict's entries
    (:class:`~fuzzadapt.simulation.divergence.Verdict`) as floats: the record of the sample (the
    measured state, the control, the controller's health signals) and the new adaptive state,
    judged as the simulator judges a record and the state after it.

    With ``estimator`` the parameters are ``(controller, reference, estimator)``, ``inp`` starts
    with the measured outputs y (p,) instead of x, and the state is ``{"controller": ...,
    "estimator": ..., "started": ...}``: the estimator runs first (:func:`estimated_state`) and
    the controller reads its estimate x_hat, which the verdict judges as the measured state.
    """
    n, p = sum(rdeg), len(rdeg)
    m = p if estimator else n

    def law(pflats, sflats, inp):
        leaves = ppack.unpack(pflats)
        dt = leaves[-1]
        parts = jax.tree_util.tree_unflatten(ptree, leaves[:-1])
        controller, reference = parts[0], parts[1]
        state = jax.tree_util.tree_unflatten(stree, spack.unpack(sflats))
        xd = desired_at(reference, rdeg, inp[m]) if mode == "reference" else inp[m:]
        if estimator:
            est, x = estimated_state(parts[2], state, inp[:m], dt)
            cstate = state["controller"]
        else:
            x, cstate = inp[:n], state
        v, update = controller(x, xd, cstate)
        new = controller.advance(cstate, update, dt)
        if estimator:
            new = {"controller": new, "estimator": est, "started": jnp.ones_like(state["started"])}
        new_leaves, new_tree = jax.tree_util.tree_flatten(new)
        if new_tree != stree:
            raise TypeError(f"{type(controller).__name__}.advance changed the state's structure "
                            f"from {stree} to {new_tree}")
        v = jnp.asarray(v, dtype=jnp.float64).reshape(p)
        signals = controller.observe(x, xd, cstate)
        record = {"x": x, "v": v} | {name: signals[name] for name, _ in bounds.signals}
        verdict = divergence.first_of(divergence.judge_record(record, bounds),
                                      divergence.judge_state(None, new, bounds))
        flat = jnp.stack([jnp.asarray(a, dtype=jnp.float64) for a in verdict])
        return jnp.concatenate([v, flat]), spack.pack_traced(new_leaves)

    return law


_CACHE = collections.OrderedDict()  # structure key -> compiled law, at most CACHE_SIZE


def compiled_law(ptree, ppack, stree, spack, rdeg, bounds, mode, estimator=False):
    """The compiled :func:`law_function` for this structure, from the cache or compiled now."""
    key = (ptree, ppack.key(), stree, spack.key(), rdeg, bounds.state, bounds.control, bounds.signals, mode,
           estimator)
    fn = _CACHE.get(key)
    if fn is not None:
        _CACHE.move_to_end(key)
        return fn
    law = law_function(ptree, ppack, stree, spack, rdeg, bounds, mode, estimator)
    width = input_width(rdeg, mode, estimator)
    fn = jax.jit(law).lower(ppack.abstract(), spack.abstract(), jax.ShapeDtypeStruct((width,), jnp.float64)).compile()
    _CACHE[key] = fn
    while len(_CACHE) > CACHE_SIZE:
        _CACHE.popitem(last=False)
    return fn


def verdict_of(out, p):
    """The :class:`~fuzzadapt.simulation.divergence.Verdict` from a law's output ``[v, verdict]``."""
    cause, signal, index, value, scalar = out[p:p + VERDICT_WIDTH]
    return divergence.Verdict(int(cause), int(signal), int(index), float(value), bool(scalar))
