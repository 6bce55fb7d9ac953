"""``dot_general``, the reductions (sum, product, max, min, and, or, xor), ``argmax``/``argmin`` (the
first index of the extreme, NaN counted largest) and the cumulative reductions."""

import numpy as np

from ..views import c_constant, ctype_of, index_expr, merged_loops
from .common import aval, is_bool, is_float, read_strides
from .elementwise import unary
from .registry import RULES, rule

__all__ = ["SPLITTABLE", "reduce_parts"]


@rule("dot_general")
def _dot_general(tr, eqn, ins):
    dtype, shape = aval(eqn)
    lhs, rhs = ins
    (lc, rc), (lb, rb) = eqn.params["dimension_numbers"]
    lfree = [d for d in range(len(lhs.shape)) if d not in lc and d not in lb]
    rfree = [d for d in range(len(rhs.shape)) if d not in rc and d not in rb]
    ls, rs = read_strides(lhs), read_strides(rhs)
    lhs, rhs = tr.addressable(lhs), tr.addressable(rhs)
    csizes = [lhs.shape[d] for d in lc]
    ctype = ctype_of(dtype)
    out = tr.declare(dtype, shape, init=c_constant(0, dtype))

    def body(ov):
        lvars = [None] * len(lhs.shape)
        rvars = [None] * len(rhs.shape)
        nb = len(lb)
        for k, (a, b) in enumerate(zip(lb, rb)):
            lvars[a] = rvars[b] = ov[k]
        for k, d in enumerate(lfree):
            lvars[d] = ov[nb + k]
        for k, d in enumerate(rfree):
            rvars[d] = ov[nb + len(lfree) + k]
        acc = out.base if out.scalar else tr.name("acc")
        if not out.scalar:
            tr.line(f"{ctype} {acc} = {c_constant(0, dtype)};")
        with tr.loops(csizes) as cv:
            for k, (a, b) in enumerate(zip(lc, rc)):
                lvars[a] = rvars[b] = cv[k]
            x = tr.element(lhs, lvars, ls)
            y = tr.element(rhs, rvars, rs)
            tr.line(f"{acc} += {x} * {y};")
        if not out.scalar:
            tr.line(f"{out.base}[{index_expr(0, out.strides, ov)}] = {acc};")

    if out.scalar:
        body([None] * len(shape))
    else:
        with tr.loops(shape) as ov:
            body(ov)
    return [out]


_REDUCE = {"reduce_sum": "sum", "reduce_prod": "prod", "reduce_max": "max", "reduce_min": "min",
           "reduce_and": "and", "reduce_or": "or", "reduce_xor": "xor"}


def _reduce_init_combine(tr, kind, dtype):
    f, b = is_float(dtype), is_bool(dtype)
    if kind == "sum":
        return c_constant(0, dtype), (lambda a, x: f"({a} | {x})") if b else (lambda a, x: f"{a} + {x}")
    if kind == "prod":
        return c_constant(1, dtype), (lambda a, x: f"({a} & {x})") if b else (lambda a, x: f"{a} * {x}")
    if kind in ("max", "min"):
        if f:
            h = tr.helper(f"fa_{kind}" + ("" if dtype == np.float64 else "f"))
            return c_constant(-np.inf if kind == "max" else np.inf, dtype), lambda a, x: f"{h}({a}, {x})"
        if b:
            return ("0", lambda a, x: f"({a} | {x})") if kind == "max" else ("1", lambda a, x: f"({a} & {x})")
        info = np.iinfo(dtype)
        op = ">" if kind == "max" else "<"
        return c_constant(info.min if kind == "max" else info.max, dtype), lambda a, x: f"({x} {op} {a} ? {x} : {a})"
    if kind == "and":
        return ("1" if b else "(~0)"), lambda a, x: f"({a} & {x})"
    if kind == "or":
        return "0", lambda a, x: f"({a} | {x})"
    return "0", lambda a, x: f"({a} ^ {x})"


def _split_dims(view, axes, tr):
    """(kept dims, reduced dims) of a view, with its read strides."""
    axes = {a % len(view.shape) for a in axes}
    kept = [d for d in range(len(view.shape)) if d not in axes]
    red = [d for d in range(len(view.shape)) if d in axes]
    return kept, red, read_strides(view)


def _reduce(tr, eqn, ins):
    dtype, shape = aval(eqn)
    view = tr.addressable(ins[0])
    init, combine = _reduce_init_combine(tr, _REDUCE[eqn.primitive.name], dtype)
    kept, red, strides = _split_dims(view, eqn.params["axes"], tr)
    out = tr.declare(dtype, shape, init=init)
    rsizes, rstr = merged_loops([view.shape[d] for d in red], [[strides[d] for d in red]])
    ctype = ctype_of(dtype)

    def inner(kvars, kstr, acc):
        with tr.loops(rsizes) as rv:
            x = tr.element(view, list(kvars) + rv, list(kstr) + rstr[0])
            tr.line(f"{acc} = {combine(acc, x)};")

    if out.scalar:
        inner([], [], out.base)
        return [out]
    ksizes, (kout, kin) = merged_loops([view.shape[d] for d in kept], [list(out.strides), [strides[d] for d in kept]])
    with tr.loops(ksizes) as kv:
        acc = tr.name("acc")
        tr.line(f"{ctype} {acc} = {init};")
        inner(kv, kin, acc)
        tr.line(f"{out.base}[{index_expr(0, kout, kv)}] = {acc};")
    return [out]


for _n in _REDUCE:
    RULES[_n] = _reduce

SPLITTABLE = set(_REDUCE)  # reductions that reduce_parts takes


def reduce_parts(tr, eqn, f, parts):
    """The reduction ``eqn`` over all of ``f(concatenate(parts))`` (``f`` an elementwise equation
    of one operand), one loop per part in the concatenation's order: the same result, and no
    array of the concatenation (the judge's finiteness check of the whole new state, 2.6 kB of
    stack for the robot law, otherwise).

    A boolean and/or accumulates in a 64-bit integer, converted once at the end: a ``uint8``
    accumulator made the vectorised loop pack each lane's comparison into bytes first. On the
    judge's ``all(isfinite(...))``, every record interval of the recommended robot law at
    1 kHz, measured A/B in one process: 0.70 -> 0.62 µs a sample (medians of 9), the same outputs
    bit for bit."""
    dtype, _ = aval(eqn)
    kind = _REDUCE[eqn.primitive.name]
    wide = is_bool(dtype) and kind in ("and", "or")
    init, combine = _reduce_init_combine(tr, kind, np.dtype(np.int64) if wide else dtype)
    acc = tr.declare(np.dtype(np.int64), (), hint="acc", init=init) if wide else tr.declare(dtype, (), init=init)
    for part in parts:
        if not part.size:
            continue
        view = tr.addressable(unary(tr, f, part))
        strides = read_strides(view)
        with tr.loops([view.size]) as iv:
            x = tr.element(view, iv if len(view.shape) else [], strides)
            tr.line(f"{acc.base} = {combine(acc.base, f'((int64_t){x})' if wide else x)};")
    return [tr.declare(dtype, (), init=f"({acc.base} != 0)")] if wide else [acc]


@rule("argmax", "argmin")
def _argextreme(tr, eqn, ins):
    dtype, shape = aval(eqn)
    view = tr.addressable(ins[0])
    axes = eqn.params["axes"]
    kept, red, strides = _split_dims(view, axes, tr)
    (axis,) = red
    n = view.shape[axis]
    op = ">" if eqn.primitive.name == "argmax" else "<"
    vtype, itype = ctype_of(view.dtype), ctype_of(dtype)
    out = tr.declare(dtype, shape)

    def one(kvars, kstr, dest):
        best, idx = tr.name("best"), tr.name("at")
        first = tr.element(view, list(kvars) + ["0"], list(kstr) + [strides[axis]])
        tr.line(f"{vtype} {best} = {first};")
        tr.line(f"{itype} {idx} = 0;")
        with tr.loops([n]) as (j,):
            x = tr.element(view, list(kvars) + [j], list(kstr) + [strides[axis]])
            better = f"{x} {op} {best}"
            if is_float(view.dtype):
                better = f"{better} || ({x} != {x} && {best} == {best})"
            tr.line(f"if ({better}) {{ {best} = {x}; {idx} = {j}; }}")
        tr.line(f"{dest} = {idx};")

    if out.scalar:
        one([], [], out.base)
        return [out]
    with tr.loops([view.shape[d] for d in kept]) as kv:
        one(kv, [strides[d] for d in kept], f"{out.base}[{index_expr(0, out.strides, kv)}]")
    return [out]


_CUMULATIVE = {"cumsum": "sum", "cumprod": "prod", "cummax": "max", "cummin": "min"}


@rule(*_CUMULATIVE)
def _cumulative(tr, eqn, ins):
    dtype, shape = aval(eqn)
    view = tr.addressable(ins[0])
    axis, reverse = eqn.params["axis"], eqn.params["reverse"]
    init, combine = _reduce_init_combine(tr, _CUMULATIVE[eqn.primitive.name], dtype)
    strides = read_strides(view)
    out = tr.declare(dtype, shape)
    if out.scalar:
        tr.copy_into(out, view)
        return [out]
    other = [d for d in range(len(shape)) if d != axis]
    n = shape[axis]
    with tr.loops([shape[d] for d in other]) as kv:
        acc = tr.name("acc")
        tr.line(f"{ctype_of(dtype)} {acc} = {init};")
        with tr.loops([n]) as (j,):
            pos = f"({n - 1} - {j})" if reverse else j
            ivars = [None] * len(shape)
            for d, v in zip(other, kv):
                ivars[d] = v
            ivars[axis] = pos
            x = tr.element(view, ivars, strides)
            tr.line(f"{acc} = {combine(acc, x)};")
            tr.line(f"{out.base}[{index_expr(0, out.strides, ivars)}] = {acc};")
    return [out]
