"""The generated C: a header and a source file for one controller (docs/export.md).

:func:`generate` translates the law's jaxprs (:mod:`.law`) and wraps them in the C interface
(:mod:`.interface`):

- ``<prefix>_params``: each parameter a member of its own name in the build's real type
  (gains, fuzzy domains, the reference, ``dt``), then the limits (the divergence judge's bounds and
  the output saturation, :mod:`.params`), then ``derived``: the constants that depend on the
  parameters alone, computed once by ``<prefix>_params_update`` (:mod:`.hoist`), which first runs
  ``<prefix>_params_check`` (the offending entry named); a step on parameters not updated is
  refused with ``<PREFIX>_PARAMS``;
- ``<prefix>_state``: each leaf of the adaptive state (theta, W, k0, k2, zeta, ...), in the order of
  :class:`~fuzzadapt.online.OnlineController`'s packing; ``<prefix>_state_save``/``_load`` write and
  check a blob with a version, the structure's hash and a CRC (:mod:`.blob`);
- ``<prefix>_step(state, params, k, x, v)``: sample ``k`` (an integer sample counter: the sample at
  t = k dt, with t in double, ``fa_time``, in every build, and the reference computed in double),
  returning ``<PREFIX>_OK`` or the divergence judge's cause; the state and ``v`` are written only on
  ``<PREFIX>_OK``, as ``OnlineController.step`` keeps its state when it refuses a sample.

The law functions are ``static``: ``<prefix>_prepare``, ``<prefix>_law`` and one function per
distinct rule system that the law calls (``<prefix>_rules_<size>``, :class:`.function.Functions`;
``FA_NOINLINE``, so that its temporaries live in its own frame, below the law's, as
:func:`stack_estimate` counts them). No global is mutable (the constant tables are
``static const``); nothing is allocated; arrays are fixed-size locals; only <math.h>, <stdint.h>
and <string.h>.
The source refuses to compile with ``-ffast-math`` or ``-ffinite-math-only`` (they remove the
NaN and divergence checks).
"""

import dataclasses
import hashlib
import re

import numpy as np

from .function import CFunction, Functions, array_elements, destination
from .hoist import split
from .interface import header_text, wrapper_text
from .layout import Member, member_name, view_of
from .params import param_members
from .primitives import HELPERS, helper_text
from .views import View
from .wrap import wrap_text

__all__ = ["CSource", "generate", "stack_estimate", "FRAME_BYTES", "CALL_BYTES"]

# what the step's frames cost beyond their arrays (return addresses, saved registers, spilled scalars;
# measured with gcc -O2 -fstack-usage on x86-64: tests/test_export_board.py holds the estimate within 10 %)
FRAME_BYTES = 256
# what a rule system's function (FA_NOINLINE: a frame of its own) adds beyond its arrays, measured likewise
CALL_BYTES = 64


@dataclasses.dataclass(frozen=True)
class CSource:
    """The generated files: ``header`` (``<prefix>.h``) and ``source`` (``<prefix>.c``); what
    identifies the code apart from its data (``structure``: controllers whose C differs only in
    the parameter and initial values share it); the structs' members (``params``, ``derived``,
    ``state``, so that Python can fill them by name); ``stack``, the estimated worst-case stack of
    ``<prefix>_step`` in bytes (``{"double": ..., "float": ...}``); ``arrays``, the local arrays of
    each function (``{function: {C type: elements}}``)."""

    prefix: str
    header: str
    source: str
    structure: str
    params: tuple
    derived: tuple
    state: tuple
    stack: dict
    arrays: dict
    ready: int

    @property
    def stack_bytes(self):
        return self.stack["double"]

    def files(self):
        return {f"{self.prefix}.h": self.header, f"{self.prefix}.c": self.source}


def state_members(parts):
    """The members of ``<prefix>_state``: the state's leaves (``['theta'][0].chunks[1]`` ->
    ``theta_0_chunks_1``)."""
    return [Member(member_name(e.name), e.name.replace("'", ""), np.dtype(np.float64), tuple(e.shape))
            for e in parts.state_entries()]


def _law(parts, prefix, members, states, statics, helpers):
    """The law's functions: ``<prefix>_prepare`` (the parameter-only part, writing
    ``params->derived``), those of its rule systems (``<prefix>_rules_<size>``, :class:`.function.Functions`)
    and ``<prefix>_law`` (one sample of input ``[x, xd]``, calling them): ``(texts, derived members,
    {function: {C type: elements}}, {function: the functions it calls})``."""
    closed = parts.leaf_jaxpr()
    known = [m for m in members if m.label != "limits.v_max"]
    prepare, step, _ = split(closed, len(known))
    pviews = [view_of(m, "params") for m in known]
    bases = {v.base for v in pviews} | {name for name, _ in statics.values()}

    prep = CFunction("controller", prefix, statics, helpers)
    residuals = prep.run(prepare, pviews)
    prep.comment("the constants of the step (params->derived)")
    derived, reads, stored = [], [], {}
    for v in residuals:
        if v.value is not None or (v.lazy is None and v.text is None and isinstance(v.offset, int)
                                   and v.base in bases):
            reads.append(v)  # a constant, or a view of a parameter: nothing to keep
            continue
        key = v.key() if v.lazy is None else None
        if key is not None and key in stored:
            reads.append(destination(stored[key], v.dtype, v.shape))
            continue
        m = Member(f"c{len(derived)}", f"derived constant {len(derived)}", np.dtype(v.dtype), tuple(v.shape))
        derived.append(m)
        dest = destination(f"params->derived.{m.name}", m.dtype, m.shape)
        prep.write(dest, v)
        if key is not None:
            stored[key] = dest.base
        reads.append(dest)
    prep_text = prep.text(f"{prefix}_prepare", [f"{prefix}_params *params"],
                          "The parameter-only part of the law, computed once per parameter update (its results in "
                          "params->derived).")

    functions = Functions("controller", prefix, statics, helpers, storage="FA_NOINLINE static void")
    law = CFunction("controller", prefix, statics, helpers, functions)
    law.touch(["params", "state", "inp", "out", "next"])
    inp = View(np.dtype(np.float64), (parts.width("yd"),), "inp", 0, (1,))
    outs = law.run(step, reads + [view_of(m, "state") for m in states] + [inp])
    law.comment("the results")
    law.write(destination("out", np.float64, (parts.out_width(),)), outs[0])
    for m, v in zip(states, outs[1:]):
        law.write(destination(f"next->{m.name}", m.dtype, m.shape), v)
    measured = "y" if parts.has_estimator else "x"
    doc = (f"One sample of the law, input [{measured}, xd], output [v, verdict] and the new state: the jaxpr of\n"
           "   fuzzadapt.online.law.law_function, equation by equation (the numbers are the equations' places in\n"
           "   it, nested calls as outer.inner; the comments above the code name the source lines); each rule\n"
           "   system's evaluation is a call of its function above.")
    args = [f"const {prefix}_params *params", f"const {prefix}_state *state", "const fa_real *inp", "fa_real *out",
            f"{prefix}_state *next"]
    texts = [prep_text, *functions.texts.values(), law.text(f"{prefix}_law", args, doc)]
    arrays = {f"{prefix}_prepare": array_elements(prep.lines()), **functions.arrays,
              f"{prefix}_law": array_elements(law.lines())}
    return texts, derived, arrays, {**functions.callees, f"{prefix}_law": law.callees}


def _in_double(text):
    """A translated function's text computing in ``fa_time`` (double in every build)."""
    text = re.sub(r"\bfa_real\b", "fa_time", text)
    text = re.sub(r"FA_M\((\w+)\)", r"\1", text)
    text = text.replace("FA_C(", "FA_T(")
    return re.sub(r"\bfa_(max|min|sign)\(", r"fa_\1_t(", text)


def _time_helpers(helpers):
    """The ``fa_time`` forms of the helpers a function in double uses."""
    out = []
    for name in sorted(helpers):
        if name in ("fa_max", "fa_min", "fa_sign"):
            out.append(_in_double(HELPERS[name]))
    return out


def _desired(parts, prefix, members, statics):
    """``<prefix>_desired_law``: xd(t) from the parameters (eq. (19)), computed in double."""
    used = set()
    fn = CFunction("reference", prefix, statics, used)
    fn.touch(["params", "inp", "xd"])
    views = [view_of(m, "params") for m in members if m.label != "limits.v_max"][:len(parts.param_leaves())]
    (xd,) = fn.run(parts.desired_leaf_jaxpr(), views + [View(np.dtype(np.float64), (1,), "inp", 0, (1,))])
    fn.comment("the result")
    fn.write(destination("xd", np.float64, (parts.n,)), xd)
    doc = "The desired state xd(t): the reference and its derivatives (fuzzadapt.reference.desired_at), in double."
    text = _in_double(fn.text(f"{prefix}_desired_law", [f"const {prefix}_params *params", "const fa_real *inp",
                                                         "fa_real *xd"], doc))
    return text, used, array_elements(_in_double("\n".join(fn.lines())).split("\n"))


def _bytes(elements, real):
    sizes = {"fa_real": real, "fa_time": 8, "double": 8, "float": 4, "int64_t": 8, "uint64_t": 8, "int32_t": 4,
             "uint32_t": 4, "uint8_t": 1, "int8_t": 1}
    return sum(sizes[c] * n for c, n in elements.items())


def _below(fn, arrays, calls, real):
    """The stack of the deepest path of calls from the function ``fn``, below its own frame: each
    callee's arrays and :data:`CALL_BYTES`."""
    return max([CALL_BYTES + _bytes(arrays[g], real) + _below(g, arrays, calls, real) for g in calls.get(fn, ())]
               or [0])


def stack_estimate(parts, arrays, calls, prefix, states):
    """The worst-case stack of ``<prefix>_step`` in bytes, for a double and a float build.

    gcc -O2 inlines the law into ``_step_yd_verdict`` and the small wrappers into ``_step``, so the
    step's frame is the law's local arrays, the wrapper's (``inp``, ``out``, the ``next`` state,
    ``xd``), and :data:`FRAME_BYTES` of return addresses, saved registers and spilled scalars;
    below it the deepest of the rule systems' functions that the law calls (``calls``:
    ``{function: the functions it calls}``; ``FA_NOINLINE``, so each has a frame of its own: its
    arrays and :data:`CALL_BYTES`). The path through the desired state is taken where it is
    deeper."""
    out = {}
    for build, real in (("double", 8), ("float", 4)):
        wrapper = real * (parts.width("yd") + parts.out_width() + parts.n + sum(m.size for m in states))
        law = _bytes(arrays[f"{prefix}_law"], real) + wrapper + _below(f"{prefix}_law", arrays, calls, real)
        desired = _bytes(arrays.get(f"{prefix}_desired_law", {}), real) + 8 * parts.n + real * parts.n
        out[build] = int(FRAME_BYTES + max(law, desired))
    return out


def generate(parts, prefix, *, data=True):
    """The :class:`CSource` of a law (:class:`~.law.LawParts`) with C names ``<prefix>_...``.

    ``data=False`` leaves out the scenario's values (``..._params_default``, ``..._init``, ``DT``):
    the code that controllers of one structure share, their values passed in by the caller.
    """
    upper = prefix.upper()
    statics, helpers = {}, set()
    members = param_members(parts)
    states = state_members(parts)
    law_texts, derived, arrays, calls = _law(parts, prefix, members, states, statics, helpers)
    desired_text, desired_helpers = "", set()
    if parts.has_reference:
        desired_text, desired_helpers, arrays[f"{prefix}_desired_law"] = _desired(parts, prefix, members, statics)
    stack = stack_estimate(parts, arrays, calls, prefix, states)
    ready = int.from_bytes(hashlib.sha256(("\0".join(f"{m.name}{m.shape}" for m in members + derived)).encode())
                           .digest()[:4], "little") | 1
    from .blob import structure_hash

    shash = structure_hash(parts)
    header = header_text(parts, prefix, upper, members, derived, states, stack, ready, shash, data=data)
    c = [f"/* {prefix}.c: the law of {parts.name if data else 'one structure'} translated from its jaxpr "
         "(docs/export.md). */",
         "#include <math.h>", "#include <stdint.h>", "#include <string.h>", "",
         f'#include "{prefix}.h"', "",
         "#if defined(__FAST_MATH__) || (defined(__FINITE_MATH_ONLY__) && __FINITE_MATH_ONLY__)",
         '#error "-ffast-math or -ffinite-math-only would remove the NaN and divergence checks"',
         "/* build this file without them (-fno-fast-math); the rest of a program may use them */",
         "#endif", "",
         "#ifdef FA_REAL_FLOAT", "#define FA_M(fn) fn##f  /* the float form of a <math.h> function */", "#else",
         "#define FA_M(fn) fn", "#endif", "#define FA_C(x) ((fa_real)(x))  /* a constant, rounded once */",
         "#define FA_T(x) ((fa_time)(x))  /* a constant of the time and the reference (double) */",
         "#if defined(__GNUC__)  /* a rule system's function: its temporaries in a frame of its own */",
         "#define FA_NOINLINE __attribute__((noinline))", "#elif defined(_MSC_VER)",
         "#define FA_NOINLINE __declspec(noinline)", "#else", "#define FA_NOINLINE", "#endif", ""]
    helpers |= {h for h in desired_helpers if h not in ("fa_max", "fa_min", "fa_sign")}
    c += helper_text(helpers) + _time_helpers(desired_helpers)
    c += [""] + [decl for _, decl in statics.values()] + [""]
    c += [*law_texts, desired_text]
    c += wrapper_text(parts, prefix, upper, members, derived, states, ready)
    header = wrap_text(header)
    code = wrap_text("\n".join(c))
    structure = hashlib.sha256((header + code).encode()).hexdigest()
    if data:
        from .interface import data_text

        code += wrap_text(data_text(parts, prefix, upper, members, states))
    return CSource(prefix, header, code.rstrip("\n") + "\n", structure, tuple(members), tuple(derived),
                   tuple(states), stack, arrays, ready)
