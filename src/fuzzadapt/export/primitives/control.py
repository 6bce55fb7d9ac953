"""Control flow as C: ``cond`` (branch index clamped) as ``if``/``else``, ``while`` and ``scan`` as
loops over fixed-size arrays (a scan of one pass inlined), the carry updated in place where
nothing else reads it."""

import numpy as np

from ..views import View, constant_view
from .common import aval, index_text, offset_plus, region, reshaped
from .registry import control

__all__ = []


def _carry(tr, views):
    """Mutable slots for a loop's carry ``views``: the array of an initial value that nothing reads
    after the loop (:meth:`~..translate.Translator.donatable`) is the slot itself, as XLA's loops
    update a donated buffer (the delay history of a record interval's steps: 1.4 MB on
    delay-deadzone, copied in and out at every interval before); any other value is copied."""
    out, donated = [], set()
    for v in views:
        if not v.scalar and v.size and v.contiguous() and v.offset == 0 and v.base not in donated \
                and not any(v.base in w.bases() for w in views if w is not v) and tr.donatable(v, rescue=False):
            donated.add(v.base)
            out.append(tr.in_place(v))
            continue
        c = tr.declare(v.dtype, v.shape, "c", init=None if v.size != 1 else tr.element(v, [], (0,) * len(v.shape)))
        if not c.scalar and c.size:
            tr.copy_into(c, v)
        out.append(c)
    return out


def _aligned(view, target):
    """Whether every read of ``target``'s array in the fused expression ``view`` is of the element
    at the same flat index (so the expression may be written into ``target`` as it is computed)."""
    if view.lazy is not None:
        return all(_aligned(s, target) for s in view.lazy[1])
    if view.value is not None or view.text is not None or view.base != target.base:
        return True
    return tuple(view.shape) == tuple(target.shape) and view.contiguous() and view.offset == target.offset \
        and not view.scalar


def _update_carry(tr, carry, new):
    """``carry = new``, all at once, with no copy where it can be avoided: a fused new value that
    reads no other slot's array, and whose own slot nobody else reads, is computed straight into
    its slot (``theta += ...`` in place); a new value that is the slot itself (updated in place
    by ``dynamic_update_slice``) costs nothing; a new value that reads another slot is copied
    first, so that every new value is computed from the old carry."""
    bases = {c.base for c in carry if not c.scalar}
    reads = [v.bases() & bases for v in new]
    direct = []
    for i, (c, v) in enumerate(zip(carry, new)):
        ok = (v.lazy is not None and not c.scalar and c.size > 1 and tuple(v.shape) == tuple(c.shape)
              and reads[i] <= {c.base} and _aligned(v, c)
              and not any(c.base in reads[j] for j in range(len(new)) if j != i))
        direct.append(ok)
    staged = []
    for c, v, ok in zip(carry, new, direct):
        if ok:
            staged.append(v)
            continue
        if v.lazy is not None:
            v = tr.stored(v)
        if v.size and v.value is None and v.base in bases and not v.same_storage(c):
            staged.append(tr.compute(v.dtype, v.shape, [v], lambda a: a, hint="t"))
        else:
            staged.append(v)
    for c, v, ok in zip(carry, staged, direct):  # first the new values read from the old carry
        if ok:
            tr.copy_into(c, v)
    for c, v, ok in zip(carry, staged, direct):
        if not ok and c.size and not v.same_storage(c):
            tr.copy_into(c, v)


@control("cond")
def _cond(tr, eqn, ins, number):
    branches = eqn.params["branches"]
    index, args = ins[0], ins[1:]
    tr.comment(f"{number} cond: {len(branches)} branches")
    if index.value is not None:
        k = min(max(int(np.asarray(index.value)), 0), len(branches) - 1)
        return tr.run(branches[k].jaxpr, branches[k].consts, args, label=f"{number}.{k}.")
    outs = [tr.declare(*aval(eqn, k)) for k in range(len(eqn.outvars))]
    w = index_text(tr, index)
    last = len(branches) - 1
    for k, br in enumerate(branches):
        head = f"if ({w} <= {k})" if k == 0 else ("else" if k == last else f"else if ({w} <= {k})")
        with tr.block(head):
            res = tr.run(br.jaxpr, br.consts, args, label=f"{number}.{k}.")
            for o, r in zip(outs, res):
                if o.size:
                    tr.copy_into(o, r)
    return outs


@control("while")
def _while(tr, eqn, ins, number):
    p = eqn.params
    cn, bn = p["cond_nconsts"], p["body_nconsts"]
    cconsts, bconsts, init = ins[:cn], ins[cn:cn + bn], ins[cn + bn:]
    tr.comment(f"{number} while")
    carry = _carry(tr, init)
    with tr.block("for (;;)"), tr.protecting(list(cconsts) + list(bconsts)):
        (pred,) = tr.run(p["cond_jaxpr"].jaxpr, p["cond_jaxpr"].consts, list(cconsts) + carry, label=f"{number}.c.")
        tr.line(f"if (!{index_text(tr, pred)}) break;")
        new = tr.run(p["body_jaxpr"].jaxpr, p["body_jaxpr"].consts, list(bconsts) + carry, label=f"{number}.b.")
        _update_carry(tr, carry, new)
    return carry


@control("scan")
def _scan(tr, eqn, ins, number):
    p = eqn.params
    nc, ncarry, length, reverse = p["num_consts"], p["num_carry"], int(p["length"]), bool(p["reverse"])
    consts, init, xs = ins[:nc], ins[nc:nc + ncarry], ins[nc + ncarry:]
    tr.comment(f"{number} scan over {length}")
    if length == 1:  # one pass (a record interval of one step): the body inline, no carry to copy in and out
        slices = [constant_view(np.asarray(x.value)[0]) if x.value is not None else
                  View(x.dtype, x.shape[1:], x.base, x.offset, (0,) * (len(x.shape) - 1), x.scalar, text=x.text)
                  if x.scalar or x.text is not None else x.with_layout(x.shape[1:], x.offset, x.strides[1:])
                  for x in xs]
        res = tr.run(p["jaxpr"].jaxpr, p["jaxpr"].consts, list(consts) + list(init) + slices, label=f"{number}.")
        ys = []
        for k, r in enumerate(res[ncarry:]):
            dtype, shape = aval(eqn, ncarry + k)
            ys.append(reshaped(tr, r, shape))
        return list(res[:ncarry]) + ys
    carry = _carry(tr, init)
    ys = [tr.declare(*aval(eqn, k), "ys") for k in range(ncarry, len(eqn.outvars))]
    xs = [tr.addressable(x) for x in xs]
    k = tr.name("k")
    with tr.block(f"for (int {k} = 0; {k} < {length}; ++{k})"), tr.protecting(list(consts) + list(xs)):
        at = f"({length - 1} - {k})" if reverse else k
        slices = []
        for x in xs:
            shape = x.shape[1:]
            if x.scalar or x.text is not None:
                slices.append(View(x.dtype, shape, x.base, 0, (0,) * len(shape), x.scalar, text=x.text))
            else:
                off = offset_plus(x.offset, at if x.strides[0] == 1 else f"{at} * {x.strides[0]}")
                slices.append(x.with_layout(shape, off, x.strides[1:]))
        res = tr.run(p["jaxpr"].jaxpr, p["jaxpr"].consts, list(consts) + carry + slices, label=f"{number}.")
        for y, r in zip(ys, res[ncarry:]):
            if y.scalar:
                tr.copy_into(y, r)
            elif y.size:
                step = y.strides[0]
                tr.copy_into(region(y, y.shape[1:], at if step == 1 else f"{at} * {step}", y.strides[1:]), r)
        _update_carry(tr, carry, res[:ncarry])
    return carry + ys
