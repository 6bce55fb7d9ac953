"""One C function translated from a closed jaxpr: its arguments, the body the
:class:`~.translate.Translator` writes, its results written into their destinations (the
caller's buffers or struct members, a local array renamed to its destination where it is the
result entirely, so that nothing is copied), and what its local arrays weigh on the stack.

:class:`CFunction` is the general form (any argument list, any input views: the law reads each
parameter as ``params->controller_gamma1[i]``); :func:`c_function` the flat one that the
compiled engine, the plant and the tests use (pointer arguments, one flat array each).
:class:`Functions` holds the ``static`` functions of one file that a body's calls of a rule
system became (:func:`.passes.outlined`): one per distinct text, called wherever its call is.
"""

import re

import numpy as np

from .origin import source_of
from .translate import Translator
from .views import View, constant_view, ctype_of, row_major

__all__ = ["CFunction", "Functions", "c_function", "destination", "ARRAY_BYTES"]

# bytes of an element of each C type (fa_real as double; the float build's is 4, `ARRAY_BYTES_FLOAT`)
ARRAY_BYTES = {"fa_real": 8, "fa_time": 8, "double": 8, "float": 4, "int64_t": 8, "uint64_t": 8, "int32_t": 4,
               "uint32_t": 4, "int16_t": 2, "uint16_t": 2, "int8_t": 1, "uint8_t": 1}
_ARRAY = re.compile(r"^\s*([a-z_0-9]+) ([A-Za-z_][A-Za-z0-9_]*)\[([0-9]+)\];")


def destination(base, dtype, shape):
    """The view of a result's destination: the C lvalue ``base`` (an array, or a scalar for a
    result of shape ``()``)."""
    shape = tuple(int(d) for d in shape)
    if shape == ():
        return View(np.dtype(dtype), (), base, 0, (), scalar=True)
    return View(np.dtype(dtype), shape, base, 0, row_major(shape))


class CFunction:
    """A C function being translated: :meth:`run` a jaxpr on input views, :meth:`write` its results
    into destinations, then :meth:`text`. ``statics`` (the file's ``static const`` tables),
    ``helpers`` (the helper functions used) and ``functions`` (the :class:`Functions` its rule
    systems' calls become; None inlines them) are shared by the functions of one file."""

    def __init__(self, part, prefix, statics, helpers, functions=None):
        self.tr = Translator(part, statics, prefix, helpers, functions)
        self._renames = {}

    @property
    def callees(self):
        """The names of the file's :class:`Functions` that the body calls."""
        return set(self.tr.callees)

    def touch(self, names):
        """``(void)name;`` for each argument (an argument the body does not read is no warning)."""
        for name in names:
            self.tr.line(f"(void){name};")

    def run(self, closed, in_views):
        """The views of ``closed``'s outputs, its equations translated into the body."""
        return self.tr.run(closed.jaxpr, closed.consts, in_views)

    def comment(self, text):
        self.tr.pending = None
        self.tr.comment(text)

    def write(self, dest, view):
        """Write ``view`` into ``dest`` (a :func:`destination`): the local array itself when it is
        the whole result (renamed to ``dest``), else a copy."""
        self.tr.pending = None
        if not dest.size:
            return
        local = self._forwardable(view, dest)
        if local is not None and local not in self._renames:
            self._renames[local] = dest.base
        else:
            self.tr.copy_into(dest, view)

    def _forwardable(self, view, dest):
        """The name of a local array of the body that ``view`` is entirely, so that ``dest`` can
        take its place, or None."""
        if dest.scalar or view.lazy is not None or view.value is not None or view.scalar or view.offset != 0 \
                or view.size != dest.size or not view.contiguous() or view.base not in self.tr.declared \
                or view.dtype != dest.dtype:
            return None
        decl = re.compile(rf"^    [a-z_0-9]+ {re.escape(view.base)}\[{dest.size}\];")
        return view.base if any(decl.match(line) for line in self.tr.lines) else None

    def lines(self):
        """The body's lines, unread scalars pruned, renamed arrays written into their destinations."""
        lines = self.tr.pruned_lines()
        if not self._renames:
            return lines
        out = []
        for line in lines:
            m = _ARRAY.match(line)
            if m and m.group(2) in self._renames:
                out.append(f"    /* {m.group(2)}: written into {self._renames[m.group(2)]} */")
                continue
            for old, new in self._renames.items():  # its elements, or the array passed to a function
                line = re.sub(rf"\b{old}\b", new, line)
            out.append(line)
        return out

    def text(self, name, args, doc, storage="static void"):
        """The C text of the function ``storage name(args...)``, headed by the comment ``doc``."""
        body = "\n".join(self.lines())
        return f"/* {doc} */\n{storage} {name}({', '.join(args)})\n{{\n{body}\n}}\n"


class Functions:
    """The ``static`` C functions of one file that the calls of its rule systems become
    (:func:`.passes.outlined`), in the order they were first called.

    :meth:`call` translates the call's jaxpr into a function body of its own (the arguments
    ``in<k>``: an array's pointer, a scalar's value, a constant folded into the body; the results
    ``out<k>`` written through pointers) and writes the call into the caller's body; a body of
    the same text as an earlier one (two rule systems of the same shape) re-uses its function.
    ``storage`` is what precedes a function's name (``static void`` and, in the law's file, the
    macro that keeps the compiler from inlining it). ``texts`` are the functions' C texts,
    ``arrays`` their local arrays (``{C type: elements}``), ``callees`` the functions each calls.
    """

    def __init__(self, part, prefix, statics, helpers, storage="static void"):
        self.part, self.prefix, self.statics, self.helpers, self.storage = part, prefix, statics, helpers, storage
        self.texts, self.arrays, self.callees = {}, {}, {}
        self._named = {}  # (signature, body lines) -> the name of the function of that text

    def call(self, tr, eqn, inner, ins, needed):
        """The views of the results of the call ``eqn`` (its body ``inner``: ``(jaxpr, consts)``) on
        the input views ``ins``, those not ``needed`` None: the function's call written into the
        translator ``tr``'s body, its results in arrays declared there."""
        params, passed, views = {}, {}, []
        for k, v in enumerate(ins):
            if v.size == 0 or v.value is not None:  # a constant: folded into the body
                views.append(v if v.value is not None else constant_view(np.zeros(v.shape, v.dtype)))
                continue
            v, arg = tr.stored(v), f"in{k}"
            if v.size == 1:
                params[k], passed[k] = f"{v.ctype} {arg}", tr.element(v, [], (0,) * len(v.shape))
                views.append(View(v.dtype, v.shape, arg, 0, (0,) * len(v.shape), scalar=True))
            else:
                v = tr.materialize(v)
                params[k], passed[k] = f"const {v.ctype} *{arg}", _pointer(v)
                views.append(View(v.dtype, v.shape, arg, 0, row_major(v.shape)))
        fn = CFunction(self.part, self.prefix, self.statics, self.helpers, self)
        outs = fn.tr.run(inner[0], inner[1], views, needed)
        results = []  # (k, view) of the results the function writes
        for k, (view, keep) in enumerate(zip(outs, needed)):
            if keep and view.size and view.value is None:
                fn.write(View(view.dtype, view.shape, f"out{k}", 0, row_major(view.shape)), view)
                results.append((k, view))
        out = [None if not keep else view if view.value is not None else
               constant_view(np.zeros(view.shape, view.dtype)) if not view.size else None
               for view, keep in zip(outs, needed)]
        if not results:  # every result needed is a constant: nothing to call
            return out
        lines = fn.lines()
        body = "\n".join(lines)
        used = [k for k in params if re.search(rf"\bin{k}\b", body)]  # an input the body does not read is no argument
        signature = tuple([params[k] for k in used] + [f"{v.ctype} *out{k}" for k, v in results])
        name = self._named.get((signature, tuple(lines)))
        if name is None:
            name = self._define(eqn, signature, fn, lines, [(k, ins[k]) for k in used], results)
            self._named[(signature, tuple(lines))] = name
        args = [passed[k] for k in used]
        for k, view in results:
            out[k] = tr.declare(view.dtype, view.shape)
            args.append(f"&{out[k].base}" if out[k].scalar else out[k].base)
        tr.line(f"{name}({', '.join(args)});")
        tr.callees.add(name)
        return out

    def _define(self, eqn, signature, fn, lines, inputs, results):
        """Add the function of ``fn``'s body, named ``<prefix>_<the call's name>`` (with a number
        where a function of another text has that name already); returns its name."""
        base = f"{self.prefix}_{eqn.params['name']}"
        name, n = base, 1
        while name in self.texts:
            n += 1
            name = f"{base}_{n}"

        def shape(v):
            return "".join(f"[{d}]" for d in v.shape)

        where = source_of(eqn)
        doc = (f"A rule system's evaluation, the jit call {eqn.params['name']} of the jaxpr"
               + (f" ({where})" if where else "") + ", equation by equation: "
               + ", ".join(f"in{k}{shape(v)}" for k, v in inputs) + " -> "
               + ", ".join(f"out{k}{shape(v)}" for k, v in results)
               + " (the call's operands and results, in order; a constant operand is folded into the body).")
        self.texts[name] = fn.text(name, list(signature), doc, self.storage)
        self.arrays[name] = array_elements(lines)
        self.callees[name] = fn.callees
        return name


def _pointer(view):
    """The C pointer to the first element of a contiguous view."""
    return view.base if view.offset in (0, "0") else f"&{view.base}[{view.offset}]"


def array_elements(lines):
    """``{C type: elements}`` of the local arrays declared in ``lines``."""
    out = {}
    for line in lines:
        m = _ARRAY.match(line)
        if m:
            out[m.group(1)] = out.get(m.group(1), 0) + int(m.group(3))
    return out


def c_function(name, closed, inputs, outputs, *, part, prefix, statics, helpers, doc):
    """The C text of ``static void name(inputs..., outputs...)`` computing the closed jaxpr
    ``closed`` (flat inputs and outputs: ``(C name, dtype, size)`` each, passed as pointers),
    and ``{C type: elements}`` of its local arrays. Constant tables go to ``statics``, helpers
    used to ``helpers``."""
    args, ins = [], []
    for cname, dtype, size in inputs:
        args.append(f"const {ctype_of(dtype)} *{cname}")
        ins.append(View(np.dtype(dtype), (size,), cname, 0, (1,)))
    for cname, dtype, _ in outputs:
        args.append(f"{ctype_of(dtype)} *{cname}")
    fn = CFunction(part, prefix, statics, helpers)
    fn.touch(a.rsplit("*", 1)[1] for a in args)
    views = fn.run(closed, ins)
    fn.comment("the results")
    for (cname, dtype, size), view in zip(outputs, views):
        if size:
            fn.write(View(np.dtype(dtype), view.shape, cname, 0, row_major(view.shape)), view)
    lines = fn.lines()
    return fn.text(name, args, doc), array_elements(lines)
