"""A traced function's jaxpr, translated equation by equation into the body of a C99 function.

This is the whole of the export's "one source of truth" (../shared/DESIGN.md, "One law, two
targets"): what JAX traced from the library's own code is what the C computes; no equation of
the paper is written here. :class:`Translator` walks a jaxpr in order and asks
:mod:`.primitives` for the C of each equation; around that it does what a compiler front end does:

- an equation identical to an earlier one (same primitive, parameters and operands) re-uses its
  result, and dead equations (whose results nothing uses) are dropped;
- an equation whose operands are all known here (literals, the jaxpr's constants, their results)
  is evaluated now, by JAX itself, and becomes a constant of the C;
- the calls (``jit``, ``custom_jvp_call``, ``custom_vjp_call``, ``closed_call``, ``checkpoint``) are
  inlined, but for a rule system's evaluation (the ``jit`` call ``rules_<size>`` of
  :meth:`fuzzadapt.fuzzy.GridBasis.evaluate`, :func:`.passes.outlined`) where the translator is given
  the file's functions (:class:`.function.Functions`, the law's): that call becomes a call of a
  ``static`` C function of its own, one per distinct text (two systems of the same shape share
  it), its temporaries in its own frame; ``cond``, ``while`` and ``scan`` become C blocks and
  loops of fixed-size arrays;
- every value is a :class:`~.views.View`: data movement is a new view of the same array, and an
  elementwise result read once is not stored but written into the loop that reads it (fusion);
- an update whose operand nothing reads afterwards (``dynamic_update_slice``, ``scatter``, a
  loop's new carry) is made in the operand's array (:meth:`Translator.donatable`: liveness over
  every jaxpr being translated), as XLA updates buffers in place: the compiled engine's delay
  history and adaptive state are not copied at every step;
- each declaration carries its equation's number in the jaxpr and primitive; a comment above the
  code gives the source line JAX recorded (``eqn.source_info``), and ``/* with ... */`` those of
  the expressions fused into a statement.

A primitive with no translation raises :class:`UnsupportedPrimitiveError`, which names the
primitive, the part being translated (the controller, the plant, ...) and the source line.
"""

import contextlib
import dataclasses
import functools
import re

import numpy as np
from .. import _jax  # noqa: F401  (float64)
from jax.extend.core import DropVar, Literal

from ..errors import ConfigError
from .origin import assigned_name, source_of
from .passes import CALLS, deduplicated, live_equations, outlined, split_reductions
from .views import View, c_constant, constant_view, fresh, index_expr, merged_loops, row_major

__all__ = ["Translator", "UnsupportedPrimitiveError", "FOLD_LIMIT"]

FOLD_LIMIT = 4096  # elements: larger results of constant operands are computed in C, not stored
FUSE_LIMIT = 24  # operations in one fused elementwise expression
# the rules that read their operands only through `Translator.element` (so a fused operand is fine)
FUSING = {"reshape", "squeeze", "expand_dims", "concatenate", "stack", "reduce_sum", "reduce_max", "reduce_min",
          "reduce_prod", "reduce_and", "reduce_or", "dot_general", "select_n"}
# elementwise rules whose C repeats an operand (a fused operand would be computed twice)
REPEATS = {"integer_pow", "square", "abs", "sign", "clamp"}


def _cast(expr, ctype, *args):
    return f"(({ctype}){expr(*args)})"


class UnsupportedPrimitiveError(ConfigError):
    """A part's traced function uses a JAX primitive that has no C translation."""


def _inner_jaxpr(eqn):
    """``(jaxpr, consts)`` of a call-like equation's body."""
    for key in ("jaxpr", "call_jaxpr", "fun_jaxpr"):
        inner = eqn.params.get(key)
        if inner is None:
            continue
        if hasattr(inner, "consts"):
            return inner.jaxpr, list(inner.consts)
        return inner, []
    return None




class Translator:
    """Writes the C statements of jaxprs into one function body.

    Parameters
    ----------
    part : str
        What is translated ("controller", "plant", ...), named in errors.
    statics : dict
        The file-scope ``static const`` tables, shared by the functions of one C file:
        ``bytes key -> (name, declaration)``; the translator adds to it.
    prefix : str
        The prefix of the generated file's names (tables are ``<prefix>_k<n>``).
    helpers : set
        The names of :data:`.primitives.HELPERS` the code uses; the translator adds to it.
    functions : .function.Functions, optional
        The file's C functions that the rule systems' calls (:func:`.passes.outlined`) become;
        None inlines every call.
    """

    def __init__(self, part, statics, prefix, helpers, functions=None):
        self.part = part
        self.statics = statics
        self.prefix = prefix
        self.helpers = helpers  # names of the static helper functions used
        self.functions = functions
        self.callees = set()  # the names of the file's functions that the body calls
        self.lines = []
        self.depth = 1
        self.loop_depth = 0
        self.counter = 0
        self.scopes = [{}]  # CSE: key -> output views, one dict per C block
        self.where = None
        self.last_source = None
        self.pending = None  # the source line of the equation being translated, written before its code
        self.current = None  # "number primitive" of the equation whose results are declared now
        self.outer = None  # the source line of the call being inlined
        self.fused = []  # the source lines of the fused expressions written into the statement being made
        self.declared = set()  # the arrays declared here (writable in place; not the inputs, not the tables)
        self.frames = []  # per jaxpr being translated (innermost last): (env, uses still to come)
        self.protected = []  # arrays no update may write: what a loop body reads again at every pass
        self.pyname = None  # the Python variable the equation being translated assigns, if any

    # --- text -----------------------------------------------------------------------------------

    def line(self, text):
        if self.pending is not None:
            pending, self.pending = self.pending, None
            if pending != self.last_source:
                self.last_source = pending
                self.comment(pending)
        self.lines.append("    " * self.depth + text)

    def comment(self, text):
        self.lines.append("    " * self.depth + f"/* {text} */")

    def name(self, hint="v"):
        """A fresh C name: ``hint`` and a number; a result's (hint ``v``) is named after the Python
        variable its source line assigns, where there is one (``S_12``, ``theta_40``)."""
        self.counter += 1
        if hint == "v" and self.pyname:
            return f"{self.pyname}_{self.counter}"
        return f"{hint}{self.counter}"

    @contextlib.contextmanager
    def block(self, head=None):
        """A C block ``head { ... }`` (a new scope for common subexpressions)."""
        self.line(f"{head} {{" if head else "{")
        self.depth += 1
        self.scopes.append({})
        try:
            yield
        finally:
            self.scopes.pop()
            self.depth -= 1
            self.line("}")

    @contextlib.contextmanager
    def loops(self, sizes):
        """Nested ``for`` loops over ``sizes``; yields the loop variables (``"0"`` for a size of
        one: no loop of one trip is written)."""
        names, opened = [], 0
        for n in sizes:
            if int(n) == 1:
                names.append("0")
                continue
            v = f"i{self.loop_depth}"
            self.loop_depth += 1
            opened += 1
            names.append(v)
            self.line(f"for (int {v} = 0; {v} < {n}; ++{v}) {{")
            self.depth += 1
        try:
            yield names
        finally:
            for _ in range(opened):
                self.depth -= 1
                self.loop_depth -= 1
                self.line("}")

    def fail(self, what, more=""):
        where = f" (at {self.where})" if self.where else ""
        raise UnsupportedPrimitiveError(f"cannot translate the {self.part} to C: {what}{where}{more}")

    def helper(self, name):
        self.helpers.add(name)
        return name

    def pruned_lines(self):
        """The lines with the declarations of scalars nothing reads removed (an index that a
        size-1 dimension made unnecessary, say), repeatedly: the C has no unused variable."""
        lines = list(self.lines)
        decl = re.compile(r"^\s*[a-z_0-9]+ ([A-Za-z_][A-Za-z0-9_]*[0-9]) = [^;]*;(\s*/\*.*\*/)?$")
        while True:
            text = "\n".join(lines)
            counts = {}
            for tok in re.findall(r"\b[A-Za-z_][A-Za-z0-9_]*[0-9]\b", text):
                counts[tok] = counts.get(tok, 0) + 1
            keep = [ln for ln in lines if not ((m := decl.match(ln)) and counts.get(m.group(1), 0) == 1)]
            if len(keep) == len(lines):
                return keep
            lines = keep

    # --- storage --------------------------------------------------------------------------------

    def declare(self, dtype, shape, hint="v", init=None):
        """A fresh array (or scalar) declared now; ``init`` the C text of a scalar's first value."""
        view = fresh(self.name(hint), dtype, shape)
        if view.size == 0:
            return View(np.dtype(dtype), tuple(shape), None, 0, row_major(shape), value=np.zeros(shape, dtype))
        ctype = view.ctype
        if ctype is None:
            self.fail(f"the dtype {np.dtype(dtype).name} has no C type")
        note = f"  /* {self.current} */" if self.current else ""
        if view.scalar:
            self.line(f"{ctype} {view.base} = {'0' if init is None else init};{note}")
        else:
            self.line(f"{ctype} {view.base}[{view.size}];{note}")
            self.declared.add(view.base)
        return view

    def donatable(self, view, rescue=True):
        """Whether ``view``'s array may be written in place now: an array declared here, read by
        no value still to be read in any jaxpr being translated (liveness: each jaxpr's remaining
        uses, the enclosing ones' as of the call or loop being translated). With ``rescue``, small
        values of the innermost jaxpr that still read the array (a row sliced out of a history
        before the history is updated) are copied out first, as XLA copies them, when they hold
        at most a quarter of its size."""
        if view.lazy is not None or view.value is not None or view.text is not None or view.scalar \
                or view.base not in self.declared or any(view.base in p for p in self.protected):
            return False
        blockers = []
        for depth, (env, remaining) in enumerate(self.frames):
            for var, count in remaining.items():
                if count > 0 and var in env and view.base in env[var].bases():
                    if depth != len(self.frames) - 1 or not rescue:
                        return False
                    blockers.append(var)
        if not blockers:
            return True
        env = self.frames[-1][0]
        if 4 * sum(env[v].size for v in blockers) > view.size:
            return False
        for v in blockers:
            old = env[v]
            env[v] = self.compute(old.dtype, old.shape, [old], lambda a: a, hint="r")
        return True

    @contextlib.contextmanager
    def protecting(self, views):
        """No update in place of the arrays ``views`` read while translating a loop's body: the
        loop's constants (and a scan's xs), read again at every pass."""
        self.protected.append(set().union(*[v.bases() for v in views]) if views else set())
        try:
            yield
        finally:
            self.protected.pop()

    def in_place(self, view):
        """``view`` as the result of an update in place of its array (a new version)."""
        self.counter += 1
        return dataclasses.replace(view, version=self.counter)

    def table(self, value):
        """The name of a ``static const`` table holding a constant array."""
        a = np.ascontiguousarray(value)
        key = (a.dtype.str, a.shape, a.tobytes())
        found = self.statics.get(key)
        if found is not None:
            return found[0]
        name = f"{self.prefix}_k{len(self.statics)}"
        from .views import ctype_of

        ctype = ctype_of(a.dtype)
        if ctype is None:
            self.fail(f"the dtype {a.dtype.name} has no C type")
        items = [c_constant(v, a.dtype) for v in a.reshape(-1)]
        rows = [", ".join(items[i:i + 8]) for i in range(0, len(items), 8)]
        body = ",\n    ".join(rows)
        self.statics[key] = (name, f"static const {ctype} {name}[{a.size}] = {{\n    {body}\n}};")
        return name

    def addressable(self, view):
        """``view`` readable at run-time indices: a constant array becomes a ``static const`` table."""
        if view.value is None or view.text is not None:
            return view
        return View(view.dtype, view.shape, self.table(view.value), 0, row_major(view.shape))

    def _flat(self, view, flat):
        """The C text of ``view``'s element at the row-major flat index ``flat`` (C text), for a
        view that is a fused expression's source (contiguous, a constant, or one element)."""
        if view.lazy is not None:
            expr, sources = view.lazy[:2]
            origin = view.lazy[4]
            if origin is not None and origin not in self.fused:
                self.fused.append(origin)
            return expr(*[self._flat(s, flat) for s in sources])
        if view.size == 1 or view.scalar or view.text is not None:
            return self.element(view, [], (0,) * len(view.shape))
        if view.value is not None:
            return self.element(view, [flat], (1,))
        return f"{view.base}[{index_expr(view.offset, (1,), [flat])}]"

    def element(self, view, loop_vars, strides):
        """The C text of one element of ``view``, at loop variables with the view's ``strides``."""
        if view.lazy is not None:
            return self._flat(view, index_expr(0, strides, loop_vars))
        if view.text is not None:
            return view.text
        if view.value is not None:
            a = np.asarray(view.value)
            flat = a.reshape(-1)
            if flat.size and (np.all(flat == flat[0]) or np.all(np.isnan(flat.astype(float, copy=False))
                                                                   if flat.dtype.kind == "f" else False)):
                return c_constant(flat[0], a.dtype)
            base = self.table(a)
            return f"{base}[{index_expr(0, strides, loop_vars)}]"
        if view.scalar:
            return view.base
        return f"{view.base}[{index_expr(view.offset, strides, loop_vars)}]"

    @staticmethod
    def strides_for(view, shape):
        """The view's strides over ``shape`` (its own shape broadcast: size-1 dims step 0, and a
        view of lower rank aligned to the last dims, as NumPy broadcasts)."""
        if view.text is not None or view.scalar or view.size == 1:
            return (0,) * len(shape)
        if view.value is not None:
            a = np.asarray(view.value)
            if a.size == 1:
                return (0,) * len(shape)
            strides = row_major(a.shape)
            own = a.shape
        else:
            strides, own = view.strides, view.shape
        if len(own) < len(shape):
            pad = len(shape) - len(own)
            own, strides = (1,) * pad + tuple(own), (0,) * pad + tuple(strides)
        return tuple(0 if o == 1 and n != 1 else s for s, o, n in zip(strides, own, shape))

    def emit_map(self, dest, sources, expr):
        """``dest[i] = expr(sources[i]...)`` for every element of ``dest``'s shape (the sources
        broadcast to it: equal dims, or size 1)."""
        shape = dest.shape
        if dest.size == 0:
            return
        stride_sets = [self.strides_for(dest, shape)] + [self.strides_for(s, shape) for s in sources]
        sizes, strides = merged_loops(shape, stride_sets)
        self.line("")  # the source comment, if one is due, goes before the loops
        start = len(self.lines) - 1
        self.fused = []
        with self.loops(sizes) as ivars:
            args = [self.element(s, ivars, st) for s, st in zip(sources, strides[1:])]
            value = expr(*args)
            if dest.scalar:
                self.line(f"{dest.base} = {value};")
            else:
                self.line(f"{dest.base}[{index_expr(dest.offset, strides[0], ivars)}] = {value};")
        self._note_fused(start)

    def compute(self, dtype, shape, sources, expr, hint="v", fuse=False):
        """A fresh value ``expr(sources...)`` elementwise; a scalar is declared with its value.

        ``fuse``: the result may stay a fused expression (:attr:`View.lazy`) when every source
        is read at the result's own flat index (same shape and contiguous, or one element).
        """
        shape = tuple(int(d) for d in shape)
        size = int(np.prod(shape, dtype=np.int64))
        if size == 1:
            self.fused = []
            args = [self.element(s, [], (0,) * len(shape)) for s in sources]
            out = self.declare(dtype, shape, hint, init=expr(*args))
            self._note_fused(len(self.lines) - 1)
            return out
        if fuse and size > 1:
            ops = 1 + sum(s.lazy[2] for s in sources if s.lazy is not None)
            if ops <= FUSE_LIMIT and all(s.size == 1 or (tuple(s.shape) == shape and s.contiguous())
                                         for s in sources):
                wrap = expr
                if np.issubdtype(dtype, np.integer) or dtype == np.bool_:  # C would compute them as int
                    ctype = View(np.dtype(dtype), shape).ctype
                    wrap = functools.partial(_cast, expr, ctype)
                return View(np.dtype(dtype), shape, self.name("f"), 0, row_major(shape),
                            lazy=(wrap, tuple(sources), ops, self.current, self.where))
        out = self.declare(dtype, shape, hint)
        self.emit_map(out, sources, expr)
        return out

    def _note_fused(self, at):
        """Name, in a comment at line ``at``, the source lines of the fused expressions that the
        statement there computes (other than its own); an empty placeholder line is removed."""
        others = [f for f in self.fused if f != self.last_source]
        self.fused = []
        if self.lines[at].strip() == "":
            if others:
                self.lines[at] = self.lines[at] + f"/* with {'; '.join(others)} */"
            else:
                del self.lines[at]
        elif others:
            indent = self.lines[at][: len(self.lines[at]) - len(self.lines[at].lstrip())]
            self.lines.insert(at, f"{indent}/* with {'; '.join(others)} */")

    def materialize(self, view):
        """``view`` as a fresh contiguous array (a copy), unless it already is one."""
        if view.lazy is None and (view.value is not None or view.contiguous()):
            return view
        return self.compute(view.dtype, view.shape, [view], lambda a: a)

    def stored(self, view):
        """``view`` with storage: a fused expression written into an array now (its declaration
        names the equation that made it)."""
        if view.lazy is None:
            return view
        current, self.current = self.current, view.lazy[3]
        try:
            return self.materialize(view)
        finally:
            self.current = current

    def copy_into(self, dest, view):
        """Write ``view`` into the region ``dest`` (same shape)."""
        self.emit_map(dest, [view], lambda a: a)

    # --- jaxprs ---------------------------------------------------------------------------------

    @staticmethod
    def literal_or_view(env, atom):
        if isinstance(atom, Literal):
            return constant_view(np.asarray(atom.val, dtype=atom.aval.dtype))
        return env[atom]

    def run(self, jaxpr, consts, in_views, needed=None, label=""):
        """Translate ``jaxpr`` (a ``jax.extend.core.Jaxpr``) with its ``consts`` and the views of
        its inputs; returns the views of its outputs (those not ``needed`` may be None)."""
        needed = [True] * len(jaxpr.outvars) if needed is None else list(needed)
        env = {}
        for v, c in zip(jaxpr.constvars, consts):
            env[v] = constant_view(np.asarray(c))
        for v, view in zip(jaxpr.invars, in_views):
            env[v] = view
        eqns, outvars = deduplicated(jaxpr)
        live = live_equations(eqns, outvars, needed)
        uses = {}
        for (_, eqn, invars), keep in zip(eqns, live):
            if keep:
                for a in invars:
                    if not isinstance(a, Literal):
                        uses[a] = uses.get(a, 0) + 1
        for v, keep in zip(outvars, needed):
            if keep and not isinstance(v, Literal):
                uses[v] = uses.get(v, 0) + 1
        for v in jaxpr.invars:  # a fused input read more than once is computed once, here
            if env[v].lazy is not None and uses.get(v, 0) != 1:
                env[v] = self.stored(env[v])
        remaining = dict(uses)
        skipped, split = split_reductions(eqns, live, uses)
        self.frames.append((env, remaining))
        try:
            for k, (index, eqn, invars) in enumerate(eqns):
                if not live[k]:
                    continue
                for a in invars:  # what is still to be read once this equation has read its operands
                    if not isinstance(a, Literal):
                        remaining[a] -= 1
                if k in skipped:
                    continue
                if k in split:
                    self._split_reduction(env, eqn, *split[k], f"{label}{index}")
                    continue
                self._equation(env, eqn, invars, f"{label}{index}")
                for v in eqn.outvars:
                    if not isinstance(v, DropVar) and env[v].lazy is not None and uses.get(v, 0) != 1:
                        env[v] = self.stored(env[v])
        finally:
            self.frames.pop()
        outs = []
        for v, keep in zip(outvars, needed):
            outs.append(self.literal_or_view(env, v) if keep else None)
        return outs

    def _split_reduction(self, env, eqn, f, parts, number):
        """The reduction ``eqn`` of ``f`` over the concatenation of ``parts``, part by part."""
        from . import primitives

        self.where = self.pending = source_of(eqn) or self.outer
        self.pyname = assigned_name(eqn)
        views = [self.literal_or_view(env, a) for a in parts]
        self.current = f"{number} {eqn.primitive.name} (of {f.primitive.name} of the concatenation, part by part)"
        (env[eqn.outvars[0]],) = primitives.reduce_parts(self, eqn, f, views)
        self.current = None

    def _equation(self, env, eqn, invars, number):
        from . import primitives

        name = eqn.primitive.name
        source = source_of(eqn) or self.outer  # inside a library call: where the call is
        self.where = source
        self.pending = source
        self.pyname = assigned_name(eqn)
        ins = [self.literal_or_view(env, a) for a in invars]
        if name not in CALLS and name not in FUSING and not (name in primitives.ELEMENTWISE and name not in REPEATS):
            ins = [self.stored(v) for v in ins]
        outs = None
        if name in CALLS and self.functions is not None and outlined(eqn):
            remaining = self.frames[-1][1]
            needed = [not isinstance(v, DropVar) and remaining.get(v, 0) > 0 for v in eqn.outvars]
            self.current = f"{number} {eqn.params['name']}"
            outs = self.functions.call(self, eqn, _inner_jaxpr(eqn), ins, needed)
            self.current = None
        elif name in CALLS:
            inner = _inner_jaxpr(eqn)
            if inner is None:
                self.fail(f"the call `{name}` has no body to inline")
            needed = [not isinstance(v, DropVar) for v in eqn.outvars]
            outer, self.outer = self.outer, source
            try:
                outs = self.run(inner[0], inner[1], ins, needed, label=f"{number}.")
            finally:
                self.outer = outer
        elif name in primitives.CONTROL:
            outs = primitives.CONTROL[name](self, eqn, ins, number)
        else:
            rule = primitives.RULES.get(name)
            if rule is None:
                self.fail(f"the primitive `{name}` has no C translation",
                          f"; {len(set(primitives.RULES) | set(primitives.CONTROL) | set(CALLS))} primitives have "
                          "one (docs/export.md, \"How the C is made\")")
            outs = self._folded(eqn, ins)
            if outs is None:
                key = self._cse_key(eqn, ins)
                if key is not None:
                    for scope in reversed(self.scopes):
                        if key in scope:
                            outs = scope[key]
                            break
                if outs is None:
                    self.current = f"{number} {name}"
                    outs = rule(self, eqn, ins)
                    self.current = None
                    if key is not None:
                        self.scopes[-1][key] = outs
        for v, view in zip(eqn.outvars, outs):
            if not isinstance(v, DropVar):
                env[v] = view

    @staticmethod
    def _cse_key(eqn, ins):
        try:
            params = tuple(sorted((k, repr(v)) for k, v in eqn.params.items()))
            return (eqn.primitive.name, params, tuple(v.key() for v in ins),
                    tuple((tuple(o.aval.shape), str(o.aval.dtype)) for o in eqn.outvars))
        except Exception:  # noqa: BLE001 - an unhashable parameter: no sharing
            return None

    def _folded(self, eqn, ins):
        """The results of an equation of constant operands, evaluated by JAX now (None if not)."""
        if not all(v.value is not None for v in ins) or eqn.effects:
            return None
        if any(int(np.prod(o.aval.shape, dtype=np.int64)) > FOLD_LIMIT for o in eqn.outvars):
            return None
        import jax

        try:
            with jax.ensure_compile_time_eval():
                vals = eqn.primitive.bind(*[np.asarray(v.value) for v in ins], **eqn.params)
        except Exception:  # noqa: BLE001 - not foldable here: translate it
            return None
        if not eqn.primitive.multiple_results:
            vals = [vals]
        return [constant_view(np.asarray(v, dtype=o.aval.dtype)) for v, o in zip(vals, eqn.outvars)]
