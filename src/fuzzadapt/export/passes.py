"""What the translator decides about a jaxpr before it writes any C (:class:`.translate.Translator`):
the calls written as C functions of their own (:func:`outlined`: the rule systems), equations
identical to an earlier one (:func:`deduplicated`), the equations whose results are used
(:func:`live_equations`), and the reductions over an elementwise function of a concatenation that
are made part by part (:func:`split_reductions`: the divergence judge's
``all(isfinite(concatenate(new state leaves)))`` reads each leaf where it is, with no copy)."""

import numpy as np

from .. import _jax  # noqa: F401  (float64)
from jax.extend.core import DropVar, Literal

from ..fuzzy import RULES_PREFIX

__all__ = ["CALLS", "outlined", "deduplicated", "live_equations", "split_reductions"]

CALLS = ("jit", "pjit", "closed_call", "core_call", "custom_jvp_call", "custom_vjp_call", "custom_vjp_call_jaxpr",
         "checkpoint", "remat", "custom_lin")


def outlined(eqn):
    """Whether the call ``eqn`` is written as a C function of its own where the translator has a
    file's functions (:class:`.function.Functions`) rather than inlined: a rule system's evaluation,
    the jit call that :meth:`fuzzadapt.fuzzy.GridBasis.evaluate` names ``rules_<size>``."""
    return eqn.primitive.name in ("jit", "pjit") and str(eqn.params.get("name", "")).startswith(RULES_PREFIX)


def deduplicated(jaxpr):
    """``([(place, equation, operands)], outputs)``: an equation identical to an earlier one
    (same primitive, parameters and operands) dropped and its results read from the earlier's."""
    subst, seen, eqns = {}, {}, []

    def canon(a):
        return a if isinstance(a, Literal) else subst.get(a, a)

    def atom_key(a):
        if isinstance(a, Literal):
            return ("literal", str(a.aval), repr(np.asarray(a.val).tolist()))
        return id(a)

    for index, eqn in enumerate(jaxpr.eqns):
        invars = [canon(a) for a in eqn.invars]
        key = None
        if eqn.primitive.name not in CALLS and eqn.primitive.name not in ("cond", "while", "scan") \
                and not eqn.effects:
            try:
                key = (eqn.primitive.name, tuple(sorted((k, repr(v)) for k, v in eqn.params.items())),
                       tuple(atom_key(a) for a in invars))
            except Exception:  # noqa: BLE001 - an unprintable parameter: no sharing
                key = None
        if key is not None and key in seen:
            for o, earlier in zip(eqn.outvars, seen[key]):
                if not isinstance(o, DropVar):
                    subst[o] = earlier
            continue
        if key is not None and not any(isinstance(o, DropVar) for o in eqn.outvars):
            seen[key] = eqn.outvars
        eqns.append((index, eqn, invars))
    return eqns, [canon(v) for v in jaxpr.outvars]

def live_equations(eqns, outvars, needed):
    """Per equation, whether its results are used (backwards from the needed outputs)."""
    used = {id(v) for v, keep in zip(outvars, needed) if keep and not isinstance(v, Literal)}
    live = [False] * len(eqns)
    for k in range(len(eqns) - 1, -1, -1):
        _, eqn, invars = eqns[k]
        if eqn.effects or any(id(v) in used for v in eqn.outvars):
            live[k] = True
            used.update(id(v) for v in invars if not isinstance(v, Literal))
    return live


def split_reductions(eqns, live, uses):
    """``(skipped, split)``: the reductions over all of ``f(concatenate(parts))`` (``f``
    elementwise, each result read once: the judge's ``all(isfinite(concatenate(leaves)))``),
    which reduce part by part instead of copying the parts into one array."""
    from . import primitives

    readers = {}
    for k, (_, eqn, invars) in enumerate(eqns):
        if live[k]:
            for a in invars:
                if not isinstance(a, Literal):
                    readers.setdefault(a, []).append(k)
    skipped, split = set(), {}
    for k, (_, eqn, invars) in enumerate(eqns):
        if not live[k] or eqn.primitive.name != "concatenate":
            continue
        out = eqn.outvars[0]
        if eqn.params.get("dimension") != 0 \
                or len(out.aval.shape) != 1 or uses.get(out) != 1 or len(readers.get(out, ())) != 1:
            continue
        (b,) = readers[out]
        _, f, f_in = eqns[b]
        if f.primitive.name not in primitives.ELEMENTWISE or len(f_in) != 1 or uses.get(f.outvars[0]) != 1 \
                or len(readers.get(f.outvars[0], ())) != 1:
            continue
        (c,) = readers[f.outvars[0]]
        r = eqns[c][1]
        if r.primitive.name in primitives.SPLITTABLE and tuple(r.params.get("axes", ())) == (0,):
            skipped |= {k, b}
            split[c] = (f, invars)
    return skipped, split
