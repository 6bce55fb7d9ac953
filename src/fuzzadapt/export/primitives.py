"""The C translation of each JAX primitive, with XLA's semantics (its operation semantics:
https://openxla.org/xla/operation_semantics).

- elementwise arithmetic, comparisons, logic, <math.h> functions, ``igamma``/``igammac`` (the
  regularised incomplete gamma functions, as XLA's Cephes form), ``select_n``, ``clamp`` and
  ``convert_element_type`` (float to integer as XLA converts: NaN to 0, saturated);
  ``max``/``min`` propagate NaN as XLA's do;
- data movement as views of the same storage, no copy: ``reshape``, ``squeeze``,
  ``broadcast_in_dim``, ``slice``, ``transpose``, ``rev``, ``split``, ``dynamic_slice`` (start
  indices clamped as XLA clamps them);
- new arrays: ``concatenate``, ``stack``, ``pad``, ``tile``, ``iota``, ``dynamic_update_slice``,
  ``gather`` and ``scatter``/``scatter-add``/``-mul``/``-min``/``-max`` (XLA's general form,
  the index modes included), ``dot_general``, the reductions, ``argmax``/``argmin`` (the first
  index of the extreme, NaN counted largest), the cumulative reductions;
- control flow (:data:`CONTROL`): ``cond`` (branch index clamped), ``while`` and ``scan`` as C
  loops over fixed-size arrays.

Each rule is ``rule(translator, eqn, operand views) -> result views``.
"""

import numpy as np

from .views import View, c_constant, constant_view, ctype_of, index_expr, merged_loops, row_major

__all__ = ["RULES", "CONTROL", "HELPERS", "ELEMENTWISE"]

RULES = {}
CONTROL = {}

# static helper functions of the generated C, written only when used
HELPERS = {
    "fa_max": "static inline fa_real fa_max(fa_real a, fa_real b) { return (a != a || a > b) ? a : b; }",
    "fa_min": "static inline fa_real fa_min(fa_real a, fa_real b) { return (a != a || a < b) ? a : b; }",
    "fa_maxf": "static inline float fa_maxf(float a, float b) { return (a != a || a > b) ? a : b; }",
    "fa_minf": "static inline float fa_minf(float a, float b) { return (a != a || a < b) ? a : b; }",
    "fa_sign": "static inline fa_real fa_sign(fa_real a) { return a > 0 ? FA_C(1.0) : a < 0 ? FA_C(-1.0) : a; }",
    "fa_signf": "static inline float fa_signf(float a) { return a > 0 ? 1.0f : a < 0 ? -1.0f : a; }",
    "fa_to_i64": ("static inline int64_t fa_to_i64(double x)\n{\n"
                  "    return x != x ? 0 : x >= 9223372036854775807.0 ? INT64_MAX\n"
                  "         : x <= -9223372036854775808.0 ? INT64_MIN : (int64_t)x;\n}"),
    "fa_to_i32": ("static inline int32_t fa_to_i32(double x)\n{\n"
                  "    return x != x ? 0 : x >= 2147483647.0 ? INT32_MAX\n"
                  "         : x <= -2147483648.0 ? INT32_MIN : (int32_t)x;\n}"),
    # P(a, x) (upper = 0) or Q(a, x) = 1 - P (upper = 1), the regularised incomplete gamma functions, as
    # XLA computes them (Cephes' igam, igamc): the power series for x <= max(1, a), else the continued fraction
    "fa_igamma": (
        "static fa_real fa_igamma(fa_real a, fa_real x, int upper)\n{\n"
        "    const fa_real eps = FA_C(1.1102230246251565e-16), big = FA_C(4503599627370496.0);\n"
        "    fa_real ax, ans, c, r, y, z, pk, pkm1, pkm2, qk, qkm1, qkm2, t;\n"
        "    int n;\n"
        "    if (x != x || a != a || x < 0 || a <= 0)\n        return NAN;\n"
        "    if (x == 0)\n        return upper ? FA_C(1.0) : FA_C(0.0);\n"
        "    if (isinf(x))\n        return upper ? FA_C(0.0) : FA_C(1.0);\n"
        "    ax = a * FA_M(log)(x) - x - FA_M(lgamma)(a);\n"
        "    if (ax < FA_C(-709.78271289338397))\n"
        "        return (x < a) != (upper != 0) ? FA_C(0.0) : FA_C(1.0);\n"
        "    ax = FA_M(exp)(ax);\n"
        "    if (x <= FA_C(1.0) || x <= a) {\n"
        "        r = a; c = FA_C(1.0); ans = FA_C(1.0);\n"
        "        for (n = 0; n < 2000; ++n) {\n"
        "            r += FA_C(1.0); c *= x / r; ans += c;\n"
        "            if (c <= ans * eps)\n                break;\n"
        "        }\n"
        "        return upper ? FA_C(1.0) - ans * ax / a : ans * ax / a;\n"
        "    }\n"
        "    y = FA_C(1.0) - a; z = x + y + FA_C(1.0); c = FA_C(0.0);\n"
        "    pkm2 = FA_C(1.0); qkm2 = x; pkm1 = x + FA_C(1.0); qkm1 = z * x; ans = pkm1 / qkm1;\n"
        "    for (n = 0; n < 2000; ++n) {\n"
        "        c += FA_C(1.0); y += FA_C(1.0); z += FA_C(2.0);\n"
        "        pk = pkm1 * z - pkm2 * (y * c); qk = qkm1 * z - qkm2 * (y * c);\n"
        "        if (qk != 0) { r = pk / qk; t = FA_M(fabs)((ans - r) / r); ans = r; } else { t = FA_C(1.0); }\n"
        "        pkm2 = pkm1; pkm1 = pk; qkm2 = qkm1; qkm1 = qk;\n"
        "        if (FA_M(fabs)(pk) > big) { pkm2 *= eps; pkm1 *= eps; qkm2 *= eps; qkm1 *= eps; }\n"
        "        if (t <= eps)\n            break;\n"
        "    }\n"
        "    return upper ? ans * ax : FA_C(1.0) - ans * ax;\n}"),
    "fa_idiv": ("static inline int64_t fa_idiv(int64_t a, int64_t b)\n{\n"
                "    return b == 0 ? -1 : (a == INT64_MIN && b == -1) ? INT64_MIN : a / b;\n}"),
    "fa_irem": ("static inline int64_t fa_irem(int64_t a, int64_t b)\n{\n"
                "    return b == 0 ? a : (a == INT64_MIN && b == -1) ? 0 : a % b;\n}"),
}


def _rule(*names):
    def register(fn):
        for n in names:
            RULES[n] = fn
        return fn
    return register


def _control(name):
    def register(fn):
        CONTROL[name] = fn
        return fn
    return register


def _aval(eqn, k=0):
    a = eqn.outvars[k].aval
    return np.dtype(a.dtype), tuple(int(d) for d in a.shape)


def _is_float(dtype):
    return np.issubdtype(dtype, np.floating)


def _is_bool(dtype):
    return np.dtype(dtype) == np.bool_


def _math(fn, dtype):
    """The <math.h> function ``fn`` for ``dtype``: ``FA_M(fn)`` (double, or its float form in a
    float build) for float64, ``fnf`` for float32."""
    return f"FA_M({fn})" if np.dtype(dtype) == np.float64 else f"{fn}f"


# --- elementwise ---------------------------------------------------------------------------------

_UNARY_MATH = {
    "exp": "exp", "exp2": "exp2", "log": "log", "log1p": "log1p", "expm1": "expm1", "tanh": "tanh",
    "sin": "sin", "cos": "cos", "tan": "tan", "asin": "asin", "acos": "acos", "atan": "atan", "sinh": "sinh",
    "cosh": "cosh", "asinh": "asinh", "acosh": "acosh", "atanh": "atanh", "sqrt": "sqrt", "cbrt": "cbrt",
    "floor": "floor", "ceil": "ceil", "erf": "erf", "erfc": "erfc", "lgamma": "lgamma",
}


def _unary_expr(tr, name, params, dtype, out_dtype):
    f = _is_float(dtype)
    if name in _UNARY_MATH:
        if not f:
            return None
        fn = _math(_UNARY_MATH[name], dtype)
        return lambda a: f"{fn}({a})"
    if name == "neg":
        return lambda a: f"(-{a})"
    if name == "abs":
        if f:
            fn = _math("fabs", dtype)
            return lambda a: f"{fn}({a})"
        return lambda a: f"({a} < 0 ? -{a} : {a})"
    if name == "sign":
        if f:
            h = tr.helper("fa_sign" if dtype == np.float64 else "fa_signf")
            return lambda a: f"{h}({a})"
        return lambda a: f"(({a} > 0) - ({a} < 0))"
    if name == "is_finite":
        return lambda a: f"(isfinite({a}) != 0)"
    if name == "not":
        return (lambda a: f"(!{a})") if _is_bool(dtype) else (lambda a: f"(~{a})")
    if name == "square":
        return lambda a: f"({a} * {a})"
    if name == "rsqrt" and f:
        fn, one = _math("sqrt", dtype), c_constant(1.0, dtype)
        return lambda a: f"({one} / {fn}({a}))"
    if name == "logistic" and f:
        fn, one = _math("exp", dtype), c_constant(1.0, dtype)
        return lambda a: f"({one} / ({one} + {fn}(-{a})))"
    if name == "round" and f:
        method = int(getattr(params.get("rounding_method", 0), "value", params.get("rounding_method", 0)))
        fn = _math("round" if method == 0 else "rint", dtype)
        return lambda a: f"{fn}({a})"
    if name == "integer_pow":
        return _integer_pow(int(params["y"]), dtype)
    if name == "reduce_precision" and f:
        bits = (int(params["exponent_bits"]), int(params["mantissa_bits"]))
        if bits == (11, 52) or (bits == (8, 23) and dtype == np.float32):
            return lambda a: a
        if bits == (8, 23):
            return lambda a: f"(({ctype_of(dtype)})(float){a})"
        return None
    if name == "convert_element_type":
        return _convert(tr, dtype, out_dtype)
    return None


def _integer_pow(y, dtype):
    """x**y by repeated squaring, in the order of JAX's lowering (so the rounding is the same)."""
    def expr(a):
        acc, base, n = None, a, abs(y)
        while n > 0:
            if n & 1:
                acc = base if acc is None else f"({acc} * {base})"
            n >>= 1
            if n:
                base = f"({base} * {base})"
        if acc is None:
            return c_constant(1, dtype)
        return f"({c_constant(1, dtype)} / {acc})" if y < 0 else acc
    return expr


def _convert(tr, dtype, out_dtype):
    out_c = ctype_of(out_dtype)
    if _is_bool(out_dtype):
        return lambda a: f"({a} != 0)"
    if _is_float(dtype) and np.issubdtype(out_dtype, np.integer):
        if np.dtype(out_dtype) == np.int64:
            h = tr.helper("fa_to_i64")
            return lambda a: f"{h}({a})"
        if np.dtype(out_dtype) == np.int32:
            h = tr.helper("fa_to_i32")
            return lambda a: f"{h}({a})"
        return None
    return lambda a: f"(({out_c}){a})"


def _binary_expr(tr, name, dtype):
    f = _is_float(dtype)
    ops = {"add": "+", "add_any": "+", "sub": "-", "mul": "*", "eq": "==", "ne": "!=", "lt": "<", "le": "<=",
           "gt": ">", "ge": ">="}
    if name in ops:
        op = ops[name]
        return lambda x, y: f"({x} {op} {y})"
    if name in ("and", "or", "xor"):
        op = {"and": "&", "or": "|", "xor": "^"}[name]  # bools are 0 or 1: no branch, as XLA's
        return lambda x, y: f"({x} {op} {y})"
    if name == "div":
        if f:
            return lambda x, y: f"({x} / {y})"
        h = tr.helper("fa_idiv")
        return lambda x, y: f"{h}({x}, {y})"
    if name == "rem":
        if f:
            fn = _math("fmod", dtype)
            return lambda x, y: f"{fn}({x}, {y})"
        h = tr.helper("fa_irem")
        return lambda x, y: f"{h}({x}, {y})"
    if name in ("max", "min"):
        if f:
            h = tr.helper(("fa_" + name) + ("" if dtype == np.float64 else "f"))
            return lambda x, y: f"{h}({x}, {y})"
        op = ">" if name == "max" else "<"
        return lambda x, y: f"({x} {op} {y} ? {x} : {y})"
    if name in ("igamma", "igammac") and dtype == np.float64:
        h, upper = tr.helper("fa_igamma"), int(name == "igammac")
        return lambda a, x: f"{h}({a}, {x}, {upper})"
    if name in ("pow", "atan2", "nextafter") and f:
        fn = _math(name, dtype)
        return lambda x, y: f"{fn}({x}, {y})"
    return None


_UNARY = set(_UNARY_MATH) | {"neg", "abs", "sign", "is_finite", "not", "square", "rsqrt", "logistic", "round",
                             "integer_pow", "reduce_precision", "convert_element_type"}
_BINARY = {"add", "add_any", "sub", "mul", "div", "rem", "pow", "max", "min", "atan2", "nextafter", "and", "or", "xor",
           "eq", "ne", "lt", "le", "gt", "ge", "igamma", "igammac"}


def _ones(view):
    return view.value is not None and np.all(np.asarray(view.value) == 1)


def _exact_identity(name, params, ins, out_dtype):
    """The operand an equation returns unchanged, bit for bit (x * 1, x ** 1), or None."""
    if name == "mul" and all(v.dtype == out_dtype for v in ins):
        if _ones(ins[1]):
            return ins[0]
        if _ones(ins[0]):
            return ins[1]
    if name == "integer_pow" and int(params["y"]) == 1:
        return ins[0]
    return None


def _broadcast_view(tr, view, shape):
    """``view`` read over ``shape`` (its size-1 dims repeated), with no copy."""
    if view.value is not None:
        return constant_view(np.broadcast_to(np.asarray(view.value), shape))
    if tuple(view.shape) == tuple(shape):
        return view
    view = tr.stored(view)
    return View(view.dtype, tuple(shape), view.base, view.offset, tr.strides_for(view, shape), view.scalar)


def _elementwise(tr, eqn, ins):
    name = eqn.primitive.name
    out_dtype, shape = _aval(eqn)
    if name == "convert_element_type" and ins[0].dtype == out_dtype:
        return [ins[0].with_layout(shape, ins[0].offset, ins[0].strides) if ins[0].value is None else
                constant_view(np.asarray(ins[0].value).reshape(shape))]
    same = _exact_identity(name, eqn.params, ins, out_dtype)
    if same is not None:
        return [_broadcast_view(tr, same, shape)]
    if name in _UNARY:
        expr = _unary_expr(tr, name, eqn.params, ins[0].dtype, out_dtype)
    else:
        expr = _binary_expr(tr, name, ins[0].dtype)
    if expr is None:
        tr.fail(f"the primitive `{name}` on {ins[0].dtype.name} has no C translation")
    return [tr.compute(out_dtype, shape, ins, expr, fuse=True)]


ELEMENTWISE = _UNARY | _BINARY
for _n in ELEMENTWISE:
    RULES[_n] = _elementwise


@_rule("select_n")
def _select_n(tr, eqn, ins):
    dtype, shape = _aval(eqn)
    which = ins[0]

    def expr(w, *c):
        if len(c) == 1:
            return c[0]
        if _is_bool(which.dtype) or len(c) == 2:
            return f"({w} ? {c[1]} : {c[0]})"
        text = c[-1]
        for k in range(len(c) - 2, -1, -1):
            text = f"({w} == {k} ? {c[k]} : {text})"
        return text

    return [tr.compute(dtype, shape, ins, expr, fuse=True)]


@_rule("clamp")
def _clamp(tr, eqn, ins):
    dtype, shape = _aval(eqn)
    if _is_float(dtype):
        hmax = tr.helper("fa_max" if dtype == np.float64 else "fa_maxf")
        hmin = tr.helper("fa_min" if dtype == np.float64 else "fa_minf")
        return [tr.compute(dtype, shape, ins, lambda lo, x, hi: f"{hmin}({hmax}({x}, {lo}), {hi})")]
    return [tr.compute(dtype, shape, ins, lambda lo, x, hi: f"({x} < {lo} ? {lo} : {x} > {hi} ? {hi} : {x})")]


# --- views ---------------------------------------------------------------------------------------

def _reshaped(tr, view, shape):
    if view.value is not None:
        return constant_view(np.asarray(view.value).reshape(shape))
    if view.size == 1:
        return View(view.dtype, shape, view.base, view.offset, (0,) * len(shape), view.scalar)
    view = tr.materialize(view)
    return view.with_layout(shape, view.offset, row_major(shape))


def _transposed(view, perm):
    if view.value is not None:
        return constant_view(np.transpose(np.asarray(view.value), perm))
    return view.with_layout([view.shape[p] for p in perm], view.offset, [view.strides[p] for p in perm])


@_rule("reshape")
def _reshape(tr, eqn, ins):
    _, shape = _aval(eqn)
    view = ins[0]
    if eqn.params.get("dimensions") is not None:
        view = _transposed(view, eqn.params["dimensions"])
    return [_reshaped(tr, view, shape)]


@_rule("squeeze")
def _squeeze(tr, eqn, ins):
    _, shape = _aval(eqn)
    view = ins[0]
    if view.value is not None:
        return [constant_view(np.asarray(view.value).reshape(shape))]
    drop = {d % len(view.shape) for d in eqn.params["dimensions"]}
    keep = [d for d in range(len(view.shape)) if d not in drop]
    return [view.with_layout(shape, view.offset, [view.strides[d] for d in keep])]


@_rule("expand_dims")
def _expand_dims(tr, eqn, ins):
    _, shape = _aval(eqn)
    return [_reshaped(tr, ins[0], shape)]


@_rule("broadcast_in_dim")
def _broadcast_in_dim(tr, eqn, ins):
    _, shape = _aval(eqn)
    view = ins[0]
    dims = eqn.params["broadcast_dimensions"]
    if view.value is not None:
        a = np.asarray(view.value)
        expanded = [1] * len(shape)
        for k, d in enumerate(dims):
            expanded[d] = a.shape[k]
        return [constant_view(np.broadcast_to(a.reshape(expanded), shape))]
    strides = [0] * len(shape)
    if not view.scalar:
        for k, d in enumerate(dims):
            strides[d] = 0 if view.shape[k] == 1 else view.strides[k]
    return [View(view.dtype, shape, view.base, view.offset, tuple(strides), view.scalar)]


def _offset_plus(offset, extra):
    """An offset (int or C text) plus an int or C text."""
    if isinstance(offset, int) and isinstance(extra, int):
        return offset + extra
    parts = [str(p) for p in (offset, extra) if p not in (0, "0")]
    return " + ".join(parts) if parts else 0


@_rule("slice")
def _slice(tr, eqn, ins):
    _, shape = _aval(eqn)
    view = ins[0]
    start = eqn.params["start_indices"]
    steps = eqn.params["strides"] or (1,) * len(start)
    if view.value is not None:
        a = np.asarray(view.value)
        return [constant_view(a[tuple(slice(s, e, k) for s, e, k in zip(start, eqn.params["limit_indices"], steps))])]
    if view.scalar:
        return [View(view.dtype, shape, view.base, 0, (0,) * len(shape), True)]
    offset = _offset_plus(view.offset, sum(int(s) * st for s, st in zip(start, view.strides)))
    return [view.with_layout(shape, offset, [st * int(k) for st, k in zip(view.strides, steps)])]


@_rule("transpose")
def _transpose(tr, eqn, ins):
    return [_transposed(ins[0], eqn.params["permutation"])]


@_rule("rev")
def _rev(tr, eqn, ins):
    view = ins[0]
    dims = eqn.params["dimensions"]
    if view.value is not None:
        return [constant_view(np.flip(np.asarray(view.value), dims))]
    if view.scalar:
        return [view]
    offset, strides = view.offset, list(view.strides)
    for d in dims:
        offset = _offset_plus(offset, (view.shape[d] - 1) * strides[d])
        strides[d] = -strides[d]
    return [view.with_layout(view.shape, offset, strides)]


@_rule("split")
def _split(tr, eqn, ins):
    view, axis = ins[0], eqn.params["axis"]
    outs, start = [], 0
    for k, size in enumerate(eqn.params["sizes"]):
        size = int(size)
        _, shape = _aval(eqn, k)
        if view.value is not None:
            a = np.asarray(view.value)
            outs.append(constant_view(np.take(a, range(start, start + size), axis=axis)))
        elif view.scalar:
            outs.append(View(view.dtype, shape, view.base, 0, (0,) * len(shape), True))
        else:
            outs.append(view.with_layout(shape, _offset_plus(view.offset, start * view.strides[axis]), view.strides))
        start += size
    return outs


@_rule("copy", "copy_p", "optimization_barrier")
def _identity(tr, eqn, ins):
    return list(ins)


def _index_text(tr, view):
    """A scalar index operand as C text (a constant folded in)."""
    return tr.element(view, [], (0,) * len(view.shape))


def _clamped(tr, view, hi, hint="s"):
    """A scalar index clamped to [0, hi], in a new int64 variable (an int when constant)."""
    if view.value is not None:
        return min(max(int(np.asarray(view.value).reshape(-1)[0]), 0), hi)
    if hi <= 0:
        return 0
    text = _index_text(tr, view)
    name = tr.name(hint)
    tr.line(f"int64_t {name} = {text} < 0 ? 0 : {text} > {hi} ? {hi} : (int64_t){text};")
    return name


@_rule("dynamic_slice")
def _dynamic_slice(tr, eqn, ins):
    _, shape = _aval(eqn)
    view = tr.addressable(ins[0])
    if view.scalar or view.text is not None:
        return [View(view.dtype, shape, view.base, 0, (0,) * len(shape), view.scalar, view.value, view.text)]
    starts = [_clamped(tr, s, view.shape[d] - shape[d]) if view.strides[d] else 0 for d, s in enumerate(ins[1:])]
    offset = view.offset
    for s, st in zip(starts, view.strides):
        if isinstance(s, int):
            offset = _offset_plus(offset, s * st)
        elif st:
            offset = _offset_plus(offset, s if st == 1 else f"{s} * {st}")
    return [view.with_layout(shape, offset, view.strides)]


# --- new arrays ----------------------------------------------------------------------------------

def _region(out, shape, offset, strides):
    return View(out.dtype, tuple(shape), out.base, offset, tuple(strides), out.scalar)


@_rule("concatenate")
def _concatenate(tr, eqn, ins):
    dtype, shape = _aval(eqn)
    axis = eqn.params["dimension"]
    parts = [v for v in ins if v.size]
    if len(parts) == 1:
        return [parts[0]]
    out = tr.declare(dtype, shape)
    pos = 0
    for v in ins:
        if v.size:
            tr.copy_into(_region(out, v.shape, pos * out.strides[axis], out.strides), v)
        pos += v.shape[axis]
    return [out]


@_rule("stack")
def _stack(tr, eqn, ins):
    dtype, shape = _aval(eqn)
    axis = eqn.params["axis"]
    if len(ins) == 1:
        return [_reshaped(tr, ins[0], shape)]
    out = tr.declare(dtype, shape)
    if out.scalar:  # pragma: no cover - a stack of one element has one operand
        return [out]
    inner = [s for d, s in enumerate(out.strides) if d != axis]
    for k, v in enumerate(ins):
        tr.copy_into(_region(out, v.shape, k * out.strides[axis], inner), v)
    return [out]


@_rule("pad")
def _pad(tr, eqn, ins):
    dtype, shape = _aval(eqn)
    view, fill = ins
    out = tr.declare(dtype, shape)
    tr.emit_map(out, [fill], lambda a: a)
    src, offset, strides = view, 0, list(out.strides)
    first, count = [], []
    for d, (lo, hi, interior) in enumerate(eqn.params["padding_config"]):
        step = int(interior) + 1
        n = view.shape[d]
        i0 = max(0, -(-(-int(lo)) // step)) if lo < 0 else 0
        i1 = min(n - 1, (shape[d] - 1 - int(lo)) // step)
        first.append(i0)
        count.append(max(0, i1 - i0 + 1))
        offset += (int(lo) + i0 * step) * out.strides[d]
        strides[d] = out.strides[d] * step
    if all(c > 0 for c in count):
        if src.value is not None:
            a = np.asarray(src.value)
            src = constant_view(a[tuple(slice(f, f + c) for f, c in zip(first, count))])
        elif not src.scalar:
            off = _offset_plus(src.offset, sum(f * s for f, s in zip(first, src.strides)))
            src = src.with_layout(count, off, src.strides)
        else:
            src = View(src.dtype, tuple(count), src.base, 0, (0,) * len(count), True)
        tr.copy_into(_region(out, count, offset, strides), src)
    return [out]


@_rule("iota")
def _iota(tr, eqn, ins):
    dtype, shape = _aval(eqn)
    dim = eqn.params["dimension"]
    out = tr.declare(dtype, shape)
    with tr.loops(shape) as iv:
        tr.line(f"{out.base}[{index_expr(0, out.strides, iv)}] = ({ctype_of(dtype)}){iv[dim]};")
    return [out]


@_rule("tile")
def _tile(tr, eqn, ins):
    dtype, shape = _aval(eqn)
    view = tr.addressable(ins[0])
    strides = _read_strides(view)
    out = tr.declare(dtype, shape)
    if out.scalar:
        tr.copy_into(out, view)
        return [out]
    lead = len(shape) - len(view.shape)  # tile may add leading dims
    with tr.loops(shape) as iv:
        terms = []
        for d, n in enumerate(view.shape):
            i = iv[lead + d]
            terms.append(i if shape[lead + d] == n else f"({i} % {n})")
        x = tr.element(view, terms, strides)
        tr.line(f"{out.base}[{index_expr(0, out.strides, iv)}] = {x};")
    return [out]


@_rule("dynamic_update_slice")
def _dynamic_update_slice(tr, eqn, ins):
    dtype, shape = _aval(eqn)
    view, update = ins[0], ins[1]
    if view.contiguous() and update.size and not (update.bases() & {view.base}) and tr.donatable(view):
        out = tr.in_place(view)  # the operand is read by nothing after: its array takes the update
    else:
        out = tr.declare(dtype, shape)
        tr.copy_into(out, view)
    if update.size == 0:
        return [out]
    starts = [_clamped(tr, s, shape[d] - update.shape[d]) for d, s in enumerate(ins[2:])]
    if out.scalar:
        tr.copy_into(out, update)
        return [out]
    offset = out.offset
    for s, st in zip(starts, out.strides):
        offset = _offset_plus(offset, s * st if isinstance(s, int) else (s if st == 1 else f"{s} * {st}"))
    tr.copy_into(_region(out, update.shape, offset, out.strides), update)
    return [out]


def _mode(params):
    mode = params.get("mode")
    return getattr(mode, "name", str(mode))


def _fill_value(params, dtype):
    fill = params.get("fill_value")
    if fill is not None:
        return c_constant(fill, dtype)
    if _is_float(dtype):
        return c_constant(np.nan, dtype)
    if _is_bool(dtype):
        return "1"
    if np.issubdtype(dtype, np.unsignedinteger):
        return c_constant(np.iinfo(dtype).max, dtype)
    return c_constant(np.iinfo(dtype).min, dtype)


def _start_texts(tr, indices, batch_vars, batch_strides, k):
    """The k-th start index of the index vector at the batch position (C text)."""
    sub = indices
    if indices.value is not None and indices.text is None:
        sub = tr.addressable(indices)
    if sub.text is not None:
        return sub.text
    if sub.scalar:
        return sub.base
    last = sub.strides[-1] if sub.strides else 0
    offset = _offset_plus(sub.offset, k * last)
    return f"{sub.base}[{index_expr(offset, batch_strides, batch_vars)}]"


@_rule("gather")
def _gather(tr, eqn, ins):
    dtype, shape = _aval(eqn)
    operand, indices = tr.addressable(ins[0]), ins[1]
    dn = eqn.params["dimension_numbers"]
    sizes = eqn.params["slice_sizes"]
    mode = _mode(eqn.params)
    offset_dims = tuple(dn.offset_dims)
    batch_out = [d for d in range(len(shape)) if d not in offset_dims]
    window = [d for d in range(len(operand.shape)) if d not in dn.collapsed_slice_dims
              and d not in dn.operand_batching_dims]
    out = tr.declare(dtype, shape)
    ind_strides = list(_read_strides(indices))[:-1]
    with tr.loops(shape) as iv:
        bvars = [iv[d] for d in batch_out]
        terms, checks = [], []
        for k, d in enumerate(dn.start_index_map):
            s = _start_texts(tr, indices, bvars, ind_strides, k)
            hi = operand.shape[d] - int(sizes[d])
            if mode == "FILL_OR_DROP":
                checks.append(f"({s} >= 0 && {s} <= {hi})")
                terms.append((f"(int64_t){s}", d))
            else:
                terms.append((f"({s} < 0 ? 0 : {s} > {hi} ? {hi} : (int64_t){s})", d))
        for od, idim in zip(dn.operand_batching_dims, dn.start_indices_batching_dims):
            terms.append((bvars[idim], od))
        for j, d in enumerate(window):
            terms.append((iv[offset_dims[j]], d))
        flat = [f"{t} * {operand.strides[d]}" if operand.strides[d] != 1 else t for t, d in terms
                if not operand.scalar and operand.strides[d] != 0]
        idx = " + ".join([str(operand.offset)] + flat) if flat else str(operand.offset)
        value = operand.text or (operand.base if operand.scalar else f"{operand.base}[{idx}]")
        if checks:
            value = f"({' && '.join(checks)} ? {value} : {_fill_value(eqn.params, dtype)})"
        dest = out.base if out.scalar else f"{out.base}[{index_expr(0, out.strides, iv)}]"
        tr.line(f"{dest} = {value};")
    return [out]


def _read_strides(view):
    """The strides of a view as read (a constant is read from its table, row-major)."""
    if view.value is not None:
        return row_major(view.shape)
    if view.scalar:
        return (0,) * len(view.shape)
    return view.strides


_SCATTER = {"scatter": None, "scatter-add": "+", "scatter_add": "+", "scatter-mul": "*", "scatter_mul": "*",
            "scatter-min": "min", "scatter_min": "min", "scatter-max": "max", "scatter_max": "max"}


def _scatter(tr, eqn, ins):
    dtype, shape = _aval(eqn)
    operand, indices, updates = ins[0], ins[1], ins[2]
    dn = eqn.params["dimension_numbers"]
    mode = _mode(eqn.params)
    combine = _SCATTER[eqn.primitive.name]
    if operand.contiguous() and operand.offset == 0 and not ((updates.bases() | indices.bases()) & {operand.base}) \
            and tr.donatable(operand):
        out = tr.in_place(operand)  # the operand is read by nothing after: its array takes the updates
    else:
        out = tr.declare(dtype, shape)
        tr.copy_into(out, operand)
    if updates.size == 0:
        return [out]
    window_dims = tuple(dn.update_window_dims)
    scatter_dims = [d for d in range(len(updates.shape)) if d not in window_dims]
    window = [d for d in range(len(shape)) if d not in dn.inserted_window_dims and d not in dn.operand_batching_dims]
    wsize = {d: 1 for d in range(len(shape))}
    for j, d in enumerate(window):
        wsize[d] = updates.shape[window_dims[j]]
    ind_strides = list(_read_strides(indices))[:-1]
    upd_strides = _read_strides(updates)
    upd = tr.addressable(updates)
    with tr.loops(updates.shape) as iv:
        bvars = [iv[d] for d in scatter_dims]
        terms, checks = [], []
        for k, d in enumerate(dn.scatter_dims_to_operand_dims):
            s = _start_texts(tr, indices, bvars, ind_strides, k)
            hi = shape[d] - wsize[d]
            if mode == "CLIP":
                terms.append((f"({s} < 0 ? 0 : {s} > {hi} ? {hi} : (int64_t){s})", d))
            else:
                checks.append(f"({s} >= 0 && {s} <= {hi})")
                terms.append((f"(int64_t){s}", d))
        for od, idim in zip(dn.operand_batching_dims, dn.scatter_indices_batching_dims):
            terms.append((bvars[idim], od))
        for j, d in enumerate(window):
            terms.append((iv[window_dims[j]], d))
        flat = [f"{t} * {out.strides[d]}" if out.strides[d] != 1 else t for t, d in terms]
        # a one-element operand is a scalar variable: every in-bounds index is its element
        target = out.base if out.scalar else f"{out.base}[{' + '.join(flat) if flat else '0'}]"
        value = tr.element(upd, iv, upd_strides)
        if combine is None:
            stmt = f"{target} = {value};"
        elif combine in ("+", "*"):
            stmt = f"{target} = {target} {combine} {value};"
        else:
            h = tr.helper(f"fa_{combine}" + ("" if dtype == np.float64 else "f")) if _is_float(dtype) else None
            stmt = (f"{target} = {h}({target}, {value});" if h else
                    f"{target} = {target} {'<' if combine == 'min' else '>'} {value} ? {target} : {value};")
        tr.line(f"if ({' && '.join(checks)}) {stmt}" if checks else stmt)
    return [out]


for _n in _SCATTER:
    RULES[_n] = _scatter


@_rule("dot_general")
def _dot_general(tr, eqn, ins):
    dtype, shape = _aval(eqn)
    lhs, rhs = ins
    (lc, rc), (lb, rb) = eqn.params["dimension_numbers"]
    lfree = [d for d in range(len(lhs.shape)) if d not in lc and d not in lb]
    rfree = [d for d in range(len(rhs.shape)) if d not in rc and d not in rb]
    ls, rs = _read_strides(lhs), _read_strides(rhs)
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
    f, b = _is_float(dtype), _is_bool(dtype)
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
    return kept, red, _read_strides(view)


def _reduce(tr, eqn, ins):
    dtype, shape = _aval(eqn)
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


@_rule("argmax", "argmin")
def _argextreme(tr, eqn, ins):
    dtype, shape = _aval(eqn)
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
            if _is_float(view.dtype):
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


@_rule(*_CUMULATIVE)
def _cumulative(tr, eqn, ins):
    dtype, shape = _aval(eqn)
    view = tr.addressable(ins[0])
    axis, reverse = eqn.params["axis"], eqn.params["reverse"]
    init, combine = _reduce_init_combine(tr, _CUMULATIVE[eqn.primitive.name], dtype)
    strides = _read_strides(view)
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


# --- control flow --------------------------------------------------------------------------------

def _carry(tr, views):
    """Mutable copies of ``views`` (a loop's carry)."""
    out = []
    for v in views:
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


@_control("cond")
def _cond(tr, eqn, ins, number):
    branches = eqn.params["branches"]
    index, args = ins[0], ins[1:]
    tr.comment(f"{number} cond: {len(branches)} branches")
    if index.value is not None:
        k = min(max(int(np.asarray(index.value)), 0), len(branches) - 1)
        return tr.run(branches[k].jaxpr, branches[k].consts, args, label=f"{number}.{k}.")
    outs = [tr.declare(*_aval(eqn, k)) for k in range(len(eqn.outvars))]
    w = _index_text(tr, index)
    last = len(branches) - 1
    for k, br in enumerate(branches):
        head = f"if ({w} <= {k})" if k == 0 else ("else" if k == last else f"else if ({w} <= {k})")
        with tr.block(head):
            res = tr.run(br.jaxpr, br.consts, args, label=f"{number}.{k}.")
            for o, r in zip(outs, res):
                if o.size:
                    tr.copy_into(o, r)
    return outs


@_control("while")
def _while(tr, eqn, ins, number):
    p = eqn.params
    cn, bn = p["cond_nconsts"], p["body_nconsts"]
    cconsts, bconsts, init = ins[:cn], ins[cn:cn + bn], ins[cn + bn:]
    tr.comment(f"{number} while")
    carry = _carry(tr, init)
    with tr.block("for (;;)"), tr.protecting(list(cconsts) + list(bconsts)):
        (pred,) = tr.run(p["cond_jaxpr"].jaxpr, p["cond_jaxpr"].consts, list(cconsts) + carry, label=f"{number}.c.")
        tr.line(f"if (!{_index_text(tr, pred)}) break;")
        new = tr.run(p["body_jaxpr"].jaxpr, p["body_jaxpr"].consts, list(bconsts) + carry, label=f"{number}.b.")
        _update_carry(tr, carry, new)
    return carry


@_control("scan")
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
            dtype, shape = _aval(eqn, ncarry + k)
            ys.append(_reshaped(tr, r, shape))
        return list(res[:ncarry]) + ys
    carry = _carry(tr, init)
    ys = [tr.declare(*_aval(eqn, k), "ys") for k in range(ncarry, len(eqn.outvars))]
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
                off = _offset_plus(x.offset, at if x.strides[0] == 1 else f"{at} * {x.strides[0]}")
                slices.append(x.with_layout(shape, off, x.strides[1:]))
        res = tr.run(p["jaxpr"].jaxpr, p["jaxpr"].consts, list(consts) + carry + slices, label=f"{number}.")
        for y, r in zip(ys, res[ncarry:]):
            if y.scalar:
                tr.copy_into(y, r)
            elif y.size:
                step = y.strides[0]
                tr.copy_into(_region(y, y.shape[1:], at if step == 1 else f"{at} * {step}", y.strides[1:]), r)
        _update_carry(tr, carry, res[:ncarry])
    return carry + ys
