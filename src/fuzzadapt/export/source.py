"""The generated C: a header and a source file for one controller (docs/export.md).

:func:`generate` translates the law's jaxprs (:mod:`.law`, :mod:`.translate`) and wraps them in
the C interface:

- ``<prefix>_params`` (the constants: gains, fuzzy domains, the reference, ``dt``) and
  ``<prefix>_state`` (the adaptive state: theta, W, k0, k2, zeta, ...): structs of one flat
  array per dtype, in the order and layout of :class:`~fuzzadapt.online.OnlineController`'s
  packing, with a macro giving the offset of each entry;
- ``<prefix>_params_default`` and ``<prefix>_init``: the scenario's values and initial state;
- ``<prefix>_step`` (``t``, ``x``; the reference gives the desired state) and
  ``<prefix>_step_yd`` (``x``, ``xd``): one sample, returning ``<PREFIX>_OK`` or the divergence
  judge's cause; the state and ``v`` are written only on ``<PREFIX>_OK``, as
  ``OnlineController.step`` keeps its state when it refuses a sample; ``..._verdict`` forms
  also give the verdict's signal, entry and value.

The law functions are ``static``; no global is mutable (the constant tables are ``static const``);
nothing is allocated; arrays are fixed-size locals; only <math.h>, <stdint.h> and <string.h>.
"""

import dataclasses
import hashlib

import numpy as np

from ..simulation.divergence import Cause
from .law import c_identifier, group_name
from .primitives import HELPERS
from .translate import Translator
from .views import View, c_constant, ctype_of, row_major

__all__ = ["CSource", "generate"]

_MESSAGES = {
    Cause.NONE: "the sample passed: v and the new state were written",
    Cause.STATE: "the measured state x is not finite or beyond the state bound",
    Cause.CONTROL: "the control v is not finite or beyond the control bound",
    Cause.SIGNAL: "a health signal of the controller (zeta) is not finite or beyond its bound",
    Cause.CONTROLLER: "an entry of the new controller state is not finite",
}


@dataclasses.dataclass(frozen=True)
class CSource:
    """The generated files: ``header`` (``<prefix>.h``) and ``source`` (``<prefix>.c``), and what
    identifies the code apart from its data (``structure``: controllers whose C differs only in
    the parameter and initial values share it)."""

    prefix: str
    header: str
    source: str
    structure: str
    stack_bytes: int

    def files(self):
        return {f"{self.prefix}.h": self.header, f"{self.prefix}.c": self.source}


def _ctype_member(dtype):
    return ctype_of(dtype)


def c_function(name, closed, inputs, outputs, *, part, prefix, statics, helpers, doc):
    """The C text of ``static void name(inputs..., outputs...)`` computing the closed jaxpr
    ``closed`` (flat inputs and outputs: ``(C name, dtype, size)`` each, passed as pointers),
    and its bytes of local arrays. Constant tables go to ``statics``, helpers used to ``helpers``."""
    args, ins = [], []
    for cname, dtype, size in inputs:
        args.append(f"const {ctype_of(dtype)} *{cname}")
        ins.append(View(np.dtype(dtype), (size,), cname, 0, (1,)))
    for cname, dtype, _ in outputs:
        args.append(f"{ctype_of(dtype)} *{cname}")
    tr = Translator(part, statics, prefix, helpers)
    for a in args:
        tr.line(f"(void){a.rsplit('*', 1)[1]};")
    views = tr.run(closed.jaxpr, closed.consts, ins)
    tr.pending = None
    tr.comment("the results")
    renames = {}
    for (cname, dtype, size), view in zip(outputs, views):
        if not size:
            continue
        local = _forwardable(tr, view, size)
        if local is not None and local not in renames:
            renames[local] = cname  # the array is the output buffer itself: no copy
        else:
            tr.copy_into(View(np.dtype(dtype), view.shape, cname, 0, row_major(view.shape)), view)
    lines = tr.pruned_lines()
    if renames:
        lines = _renamed(lines, renames)
    text = f"/* {doc} */\nstatic void {name}({', '.join(args)})\n{{\n" + "\n".join(lines) + "\n}\n"
    return text, _stack_bytes(lines)


def _law_function(parts, prefix, statics, helpers):
    """The static law function ``<prefix>_law`` of input ``[x, xd]``."""
    pg, sg = parts.param_groups, parts.state_groups
    inputs = [(f"p_{group_name(g)}", g, size) for g, size in zip(pg, parts.param_sizes)]
    inputs += [(f"s_{group_name(g)}", g, size) for g, size in zip(sg, parts.state_sizes)]
    inputs.append(("inp", np.dtype(np.float64), parts.width("yd")))
    outputs = [("out", np.dtype(np.float64), parts.out_width())]
    outputs += [(f"next_{group_name(g)}", g, size) for g, size in zip(sg, parts.state_sizes)]
    measured = "y" if parts.has_estimator else "x"
    doc = (f"One sample of the law, input [{measured}, xd], output [v, verdict] and the new state: the jaxpr of\n"
           "   fuzzadapt.online.law.law_function, equation by equation (the numbers are the equations' places in\n"
           "   it, nested calls as outer.inner; the comments above the code name the source lines).")
    return c_function(f"{prefix}_law", parts.jaxpr("yd"), inputs, outputs, part="controller", prefix=prefix,
                      statics=statics, helpers=helpers, doc=doc)


def _desired_function(parts, prefix, statics, helpers):
    """The static function of the desired state ``xd(t)`` (eq. 19) from the parameters."""
    pg = parts.param_groups
    inputs = [(f"p_{group_name(g)}", g, size) for g, size in zip(pg, parts.param_sizes)]
    inputs.append(("inp", np.dtype(np.float64), 1))
    outputs = [("xd", np.dtype(np.float64), parts.n)]
    doc = "The desired state xd(t): the reference and its derivatives (fuzzadapt.reference.desired_at)."
    return c_function(f"{prefix}_desired_law", parts.desired_jaxpr(), inputs, outputs, part="reference",
                      prefix=prefix, statics=statics, helpers=helpers, doc=doc)


def _forwardable(tr, view, size):
    """The name of a local array of the function body that ``view`` is entirely (so that the
    output buffer can take its place), or None."""
    import re

    if view.lazy is not None or view.value is not None or view.scalar or view.offset != 0 or view.size != size \
            or not view.contiguous() or not re.fullmatch(r"v[0-9]+", view.base or ""):
        return None
    decl = re.compile(rf"^    [a-z_0-9]+ {view.base}\[{size}\];")
    return view.base if any(decl.match(line) for line in tr.lines) else None


def _renamed(lines, renames):
    """The body with each local array of ``renames`` replaced by its output buffer."""
    import re

    out = []
    for line in lines:
        m = re.match(r"^    [a-z_0-9]+ (v[0-9]+)\[[0-9]+\];", line)
        if m and m.group(1) in renames:
            out.append(line.replace(m.group(0), f"    /* {m.group(1)}: written into {renames[m.group(1)]} */", 1))
            continue
        for old, new in renames.items():
            line = re.sub(rf"\b{old}\[", f"{new}[", line)
        out.append(line)
    return out


def _stack_bytes(lines):
    """An estimate of a law function's local arrays (bytes, doubles counted as 8)."""
    import re

    total = 0
    for line in lines:
        m = re.match(r"^\s*[a-z_0-9]+ [a-z]+[0-9]+\[([0-9]+)\];", line)
        if m:
            total += 8 * int(m.group(1))
    return total


def _entries_macros(upper, kind, entries, groups):
    out = []
    for e in entries:
        size = int(np.prod(e.shape, dtype=np.int64))
        name = f"{upper}_{kind}_{c_identifier(e.name)}"
        out.append(f"#define {name} {e.offset}  /* {group_name(groups[e.group])}[{e.offset}:{e.offset + size}], "
                   f"shape {tuple(e.shape)}: {e.name} */")
    return out


def _struct(name, groups, sizes, what):
    members = [f"    {ctype_of(g)} {group_name(g)}[{max(size, 1)}];" for g, size in zip(groups, sizes)]
    if not members:
        members = ["    fa_real unused[1];"]
    return f"/* {what} */\ntypedef struct {{\n" + "\n".join(members) + f"\n}} {name};\n"


def _values(name, ctype, values):
    items = [c_constant(v, values.dtype) for v in np.ravel(values)] or ["0"]
    rows = [", ".join(items[i:i + 6]) for i in range(0, len(items), 6)]
    return f"static const {ctype} {name}[{max(len(items), 1)}] = {{\n    " + ",\n    ".join(rows) + "\n};"


def generate(parts, prefix, *, data=True):
    """The :class:`CSource` of a law (:class:`~.law.LawParts`) with C names ``<prefix>_...``.

    One law function is translated, the law of input ``[x, xd]`` (``<prefix>_law``), and with a
    reference the desired state ``xd(t)`` (``<prefix>_desired_law``): ``<prefix>_step(t, x)`` is
    the desired state then the law, as the online law of input ``[x, t]`` computes it.
    ``data=False`` leaves out the scenario's values (``..._params_default``, ``..._init``, ``DT``):
    the code that controllers of one structure share, their values passed in by the caller.
    """
    upper = prefix.upper()
    statics, helpers, laws = {}, set(), []
    text, stack = _law_function(parts, prefix, statics, helpers)
    laws.append(text)
    if parts.has_reference:
        text, nbytes = _desired_function(parts, prefix, statics, helpers)
        laws.append(text)
        stack += nbytes
    pg, sg = parts.param_groups, parts.state_groups
    n, p = parts.n, parts.p
    bounds = parts.bounds
    signals = [name for name, _ in bounds.signals]

    # --- header ---
    label = f"`{parts.name}`" if data else "one structure (its values passed in)"
    h = [f"/* {prefix}.h: the fuzzadapt controller of {label} as dependency-free C99.",
         "   Generated by `fuzzadapt export` from the traced law (docs/export.md); export again rather than edit.",
         "",
         (f"   {prefix}_step(state, params, t, x, v): one sample at time t of the measured state x[{n}];"
          if not parts.has_estimator else
          f"   {prefix}_step(state, params, t, y, v): one sample at time t of the measured outputs y[{p}] (the "
          f"law's\n   estimator updates its state with them and the law reads its estimate of x[{n}]);"),
         f"   writes v[{p}] and advances state, or returns a cause and changes nothing. */",
         f"#ifndef {upper}_H", f"#define {upper}_H", "", "#include <stdint.h>", "",
         "#ifndef FA_REAL_DEFINED", "#define FA_REAL_DEFINED",
         "#ifdef FA_REAL_FLOAT", "typedef float fa_real;   /* a float build: -DFA_REAL_FLOAT */", "#else",
         "typedef double fa_real;", "#endif", "#endif", "",
         f"#define {upper}_N_STATES {n}  /* n: entries of x (and of xd), y_i and its derivatives per output */",
         f"#define {upper}_N_INPUTS {p}  /* p: entries of v */",
         f"#define {upper}_N_MEASURED {parts.m}  /* entries of what a step reads: "
         f"{'y, the outputs (an estimator estimates x)' if parts.has_estimator else 'x, the state'} */",
         f"#define {upper}_OUTPUT_OFFSETS {{{', '.join(str(o) for o in parts.offsets())}}}  "
         f"/* where y_i sits in x (an initializer) */",
         f"#define {upper}_STATE_BOUND {float(bounds.state)!r}  /* |x_j| beyond it: {upper}_STATE */",
         f"#define {upper}_CONTROL_BOUND {float(bounds.control)!r}  /* |v_i| beyond it: {upper}_CONTROL */"]
    if data:
        h.append(f"#define {upper}_DT {parts.dt!r}  /* the sample period (s) the adaptive laws' Euler step uses */")
    for k, (name, b) in enumerate(bounds.signals):
        h.append(f"#define {upper}_SIGNAL_{k}_BOUND {float(b)!r}  /* |{name}| beyond it: {upper}_SIGNAL, signal {k} */")
    h.append("")
    h.append("/* The status of a step: the causes of the divergence judge (fuzzadapt.simulation.divergence). */")
    for cause in Cause:
        label = "OK" if cause == Cause.NONE else cause.name
        h.append(f"#define {upper}_{label} {int(cause)}  /* {_MESSAGES[cause]} */")
    h.append("")
    h.append(_struct(f"{prefix}_params", pg, parts.param_sizes,
                     "The constants: gains, fuzzy domains, the reference, dt (OnlineController's parameters, packed)."))
    h.append(_struct(f"{prefix}_state", sg, parts.state_sizes,
                     "The adaptive state, packed as OnlineController packs it (and as its saved .npz holds it)."))
    h.append("/* The verdict of a refused sample: cause, health signal (for SIGNAL), entry and its value. */")
    h.append(f"typedef struct {{\n    int cause;\n    int signal;\n    int64_t index;\n    fa_real value;\n"
             f"    int scalar;\n}} {prefix}_verdict;\n")
    h.append("/* Where each parameter lives in params (offsets within its array). */")
    h += _entries_macros(upper, "P", parts.param_entries(), pg)
    h.append("")
    h.append("/* Where each part of the adaptive state lives in state. */")
    h += _entries_macros(upper, "S", parts.state_entries(), sg)
    h.append("")
    if data:
        h.append(f"void {prefix}_params_default({prefix}_params *params);  /* the scenario's values */")
        h.append(f"void {prefix}_init({prefix}_state *state);  /* the controller's initial state */")
    if parts.has_reference:
        h.append(f"int {prefix}_step({prefix}_state *state, const {prefix}_params *params, fa_real t, "
                 f"const fa_real *x, fa_real *v);")
        h.append(f"int {prefix}_step_verdict({prefix}_state *state, const {prefix}_params *params, fa_real t, "
                 f"const fa_real *x, fa_real *v, {prefix}_verdict *verdict);")
    h.append(f"int {prefix}_step_yd({prefix}_state *state, const {prefix}_params *params, const fa_real *x, "
             f"const fa_real *xd, fa_real *v);  /* the same with the desired state xd given */")
    h.append(f"int {prefix}_step_yd_verdict({prefix}_state *state, const {prefix}_params *params, "
             f"const fa_real *x, const fa_real *xd, fa_real *v, {prefix}_verdict *verdict);")
    if parts.has_reference:
        h.append(f"void {prefix}_desired(const {prefix}_params *params, fa_real t, fa_real *xd);  "
                 f"/* xd(t), stacked as x */")
    h.append(f"const char *{prefix}_status_name(int status);  /* \"ok\", \"state\", ... */")
    h.append(f"const char *{prefix}_signal_name(int signal);  /* the health signals: {', '.join(signals) or 'none'} */")
    h += ["", f"#endif /* {upper}_H */", ""]
    header = "\n".join(h)

    # --- source ---
    c = [f"/* {prefix}.c: the law of {label} translated from its jaxpr (docs/export.md). */",
         "#include <math.h>", "#include <stdint.h>", "#include <string.h>", "",
         f'#include "{prefix}.h"', "",
         "#ifdef FA_REAL_FLOAT", "#define FA_M(fn) fn##f  /* the float form of a <math.h> function */", "#else",
         "#define FA_M(fn) fn", "#endif", "#define FA_C(x) ((fa_real)(x))  /* a constant, rounded once */", ""]
    for name in sorted(helpers):
        c.append(HELPERS[name])
    if helpers:
        c.append("")
    for _, decl in statics.values():
        c.append(decl)
    if statics:
        c.append("")
    c += laws
    c += _wrappers(parts, prefix, upper, signals)
    code = "\n".join(c)
    structure = hashlib.sha256((header + code).encode()).hexdigest()
    if data:
        d = ["", "/* --- the scenario's values --- */"]
        for g, values in zip(pg, parts.param_values()):
            d.append(_values(f"{prefix}_default_{group_name(g)}", ctype_of(g), values))
        for g, values in zip(sg, parts.initial_state()):
            d.append(_values(f"{prefix}_init_{group_name(g)}", ctype_of(g), values))
        d.append(f"\nvoid {prefix}_params_default({prefix}_params *params)\n{{")
        for g, size in zip(pg, parts.param_sizes):
            gn = group_name(g)
            d.append(f"    memcpy(params->{gn}, {prefix}_default_{gn}, sizeof params->{gn});" if size else "")
        d.append("    (void)params;\n}\n")
        d.append(f"void {prefix}_init({prefix}_state *state)\n{{")
        for g, size in zip(sg, parts.state_sizes):
            gn = group_name(g)
            d.append(f"    memcpy(state->{gn}, {prefix}_init_{gn}, sizeof state->{gn});" if size else "")
        d.append("    (void)state;\n}\n")
        code += "\n".join(x for x in d if x != "")
    return CSource(prefix, header, code + "\n", structure, stack)


def _wrappers(parts, prefix, upper, signals):
    n, p, m = parts.n, parts.p, parts.m
    pg, sg = parts.param_groups, parts.state_groups
    call_p = [f"params->{group_name(g)}" for g in pg]
    call = ", ".join(call_p + [f"state->{group_name(g)}" for g in sg] + ["inp", "out"]
                     + [f"next.{group_name(g)}" for g in sg])
    args = f"{prefix}_state *state, const {prefix}_params *params"
    out = [f"""int {prefix}_step_yd_verdict({args}, const fa_real *x, const fa_real *xd, fa_real *v,
                            {prefix}_verdict *verdict)
{{
    fa_real inp[{m + n}];
    fa_real out[{parts.out_width()}];
    {"{prefix}_state next;".format(prefix=prefix) if sg else "(void)state;  /* this law has no state */"}
    int status;
    memcpy(inp, x, {m} * sizeof *inp);  /* {"the measured outputs y" if parts.has_estimator else "the state x"} */
    memcpy(inp + {m}, xd, {n} * sizeof *inp);
    {prefix}_law({call});
    status = (int)out[{p}];
    if (verdict != NULL) {{
        verdict->cause = status;
        verdict->signal = (int)out[{p + 1}];
        verdict->index = (int64_t)out[{p + 2}];
        verdict->value = out[{p + 3}];
        verdict->scalar = (int)out[{p + 4}];
    }}
    if (status != {upper}_OK)
        return status;  /* refused: the state and v as they were */
    memcpy(v, out, {p} * sizeof *v);
    {"*state = next;" if sg else ""}
    return {upper}_OK;
}}

int {prefix}_step_yd({args}, const fa_real *x, const fa_real *xd, fa_real *v)
{{
    return {prefix}_step_yd_verdict(state, params, x, xd, v, NULL);
}}
"""]
    if parts.has_reference:
        desired = ", ".join(call_p + ["inp", "xd"])
        out.append(f"""void {prefix}_desired(const {prefix}_params *params, fa_real t, fa_real *xd)
{{
    fa_real inp[1];
    inp[0] = t;
    {prefix}_desired_law({desired});
}}

int {prefix}_step_verdict({args}, fa_real t, const fa_real *x, fa_real *v, {prefix}_verdict *verdict)
{{
    fa_real xd[{n}];
    {prefix}_desired(params, t, xd);
    return {prefix}_step_yd_verdict(state, params, x, xd, v, verdict);
}}

int {prefix}_step({args}, fa_real t, const fa_real *x, fa_real *v)
{{
    return {prefix}_step_verdict(state, params, t, x, v, NULL);
}}
""")
    names = ", ".join(f'"{("ok" if c == Cause.NONE else c.name.lower())}"' for c in Cause)
    out.append(f"""const char *{prefix}_status_name(int status)
{{
    static const char *const names[] = {{{names}}};
    return status >= 0 && status < {len(Cause)} ? names[status] : "unknown";
}}
""")
    sig = ", ".join(f'"{s}"' for s in signals) or '""'
    out.append(f"""const char *{prefix}_signal_name(int signal)
{{
    static const char *const names[] = {{{sig}}};
    return signal >= 0 && signal < {max(len(signals), 1)} ? names[signal] : "unknown";
}}
""")
    return out
