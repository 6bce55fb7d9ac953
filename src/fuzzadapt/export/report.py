"""``fuzzadapt export SCENARIO --report``: what a reviewer of the exported C asks first, read from
the generated files: their sizes, the law's function and those of its rule systems (lines, calls),
the structs' and the state blob's bytes, the step's worst-case stack (the estimate the header
states and, where gcc is found, ``-fcallgraph-info=su``'s measure), and which rules of a
MISRA-C:2012-style list the code breaks, where and why: dynamic memory (21.3), recursion (17.2),
goto (15.1), a single point of exit (15.5), explicit casts (10.x, 11.x), lines over 120
characters."""

import re
import subprocess
import tempfile
from pathlib import Path

from .build import FLAGS, CompilerNotFoundError, find_compiler

__all__ = ["report_text", "functions", "measured_stack"]

_DEF = re.compile(r"^(?:static\s+)?(?:inline\s+)?(?:const\s+)?[A-Za-z_][\w\s\*]*?\b([A-Za-z_]\w*)\(([^;{}]*)\)\s*$")


def functions(source):
    """``{name: body}`` of the functions defined in a C source (K&R layout: ``{`` on its own line; a
    long head continued on lines indented by eight spaces, as export/wrap.py breaks it)."""
    lines = source.split("\n")
    out, k = {}, 0
    while k < len(lines):
        head, j = lines[k], k + 1
        if head[:1].isalpha():
            while j < len(lines) and lines[j].startswith(" " * 8):
                head, j = f"{head} {lines[j].strip()}", j + 1
        m = _DEF.match(head)
        if m and j < len(lines) and lines[j] == "{":
            end = lines.index("}", j)
            out[m.group(1)] = "\n".join(lines[j + 1:end])
            k = end
        else:
            one = re.match(r"^(?:static\s+)?(?:inline\s+)?[\w\s\*]*?\b([A-Za-z_]\w*)\([^;{}]*\)\s*\{(.*)\}\s*$",
                           lines[k])
            if one:
                out[one.group(1)] = one.group(2)
        k += 1
    return out


def _cycle(calls):
    """A call cycle (a list of names) of the graph ``{caller: callees}``, or None."""
    state = {}

    def visit(fn, path):
        state[fn] = 1
        for g in calls.get(fn, ()):
            if state.get(g) == 1:
                return path + [g]
            if g not in state:
                found = visit(g, path + [g])
                if found:
                    return found
        state[fn] = 2
        return None

    for fn in calls:
        if fn not in state:
            found = visit(fn, [fn])
            if found:
                return found
    return None


def measured_stack(csource):
    """``{"double": bytes, "float": bytes}`` of ``<prefix>_step``'s deepest call path as gcc
    -O2 -fcallgraph-info=su measures it, or None without gcc."""
    try:
        cc = find_compiler()
    except CompilerNotFoundError:
        return None
    out = {}
    with tempfile.TemporaryDirectory() as tmp:
        for name, text in csource.files().items():
            Path(tmp, name).write_text(text)
        for build, extra in (("double", []), ("float", ["-DFA_REAL_FLOAT"])):
            r = subprocess.run(cc + list(FLAGS) + extra + ["-c", "-fcallgraph-info=su", "-o", f"{build}.o",
                                                           f"{csource.prefix}.c"], cwd=tmp, capture_output=True,
                               text=True)
            if r.returncode != 0:
                return None
            out[build] = deepest(Path(tmp, f"{build}.ci").read_text(), f"{csource.prefix}_step")
    return out


def deepest(ci_text, root):
    """The deepest stack path from ``root`` in a -fcallgraph-info=su graph (bytes)."""
    frames = {m.group(1): int(m.group(2)) for m in
              re.finditer(r'node: \{ title: "([^"]+)" label: "[^"]*?\\n[^"]*?\\n(\d+) bytes', ci_text)}
    calls = {}
    for m in re.finditer(r'edge: \{ sourcename: "([^"]+)" targetname: "([^"]+)"', ci_text):
        calls.setdefault(m.group(1), set()).add(m.group(2))

    def walk(fn):
        return frames.get(fn, 0) + max([walk(g) for g in calls.get(fn, ())] or [0])

    return walk(root)


def _rules(csource):
    code = re.sub(r"/\*.*?\*/", "", csource.source, flags=re.S)
    code = re.sub(r'"(?:[^"\\]|\\.)*"', '""', code)
    fns = functions(code)
    calls = {f: {g for g in fns if g != f and re.search(rf"\b{g}\(", body)} | ({f} if re.search(
        rf"\b{f}\(", body) else set()) for f, body in fns.items()}
    memory = re.findall(r"\b(malloc|calloc|realloc|free)\s*\(", code)
    cycle = _cycle(calls)
    multiple = sorted(f for f, body in fns.items() if len(re.findall(r"\breturn\b", body)) > 1)
    casts = re.findall(r"\((fa_real|fa_time|double|float|int|int64_t|int32_t|uint8_t|uint32_t|uint64_t)\)", code)
    long_lines = [n for n, line in enumerate(csource.source.split("\n"), 1) if len(line) > 120]
    kinds = {}
    for c in casts:
        kinds[c] = kinds.get(c, 0) + 1
    return [
        ("21.3 dynamic memory", "none" if not memory else f"{len(memory)} calls: {sorted(set(memory))}",
         "every array is a fixed-size local or a member of the caller's structs"),
        ("17.2 recursion", "none" if cycle is None else " -> ".join(cycle),
         "the call graph is a tree: step, its wrappers, the law, its rule systems, the helpers"),
        ("15.1 goto", "none" if not re.search(r"\bgoto\b", code) else "used", "loops and blocks only"),
        ("15.5 one point of exit", "kept" if not multiple else f"broken by {len(multiple)} functions: "
         f"{', '.join(multiple)}",
         "every function has one return" if not multiple else
         "the helpers keep the early exits of the algorithms they reproduce (Cephes' igamma); the step, the "
         "checks and the blob functions have one exit"),
        ("10.x/11.x explicit casts", f"{len(casts)}: " + ", ".join(f"({k}) x{n}" for k, n in sorted(kinds.items())),
         "the verdict's entries leave the law as fa_real and are read back as int; float-to-int conversions are "
         "XLA's (saturating); constants are rounded once to fa_real (FA_C) or kept double (FA_T); the blob's bytes"),
        ("lines over 120 characters", f"{len(long_lines)}" + (f" (first at line {long_lines[0]})" if long_lines else ""),
         "longer statements are broken after a space (export/wrap.py)"),
    ]


def _law_line(csource):
    """The law's function, its lines and the translated functions it calls (the rule systems'),
    with their lines and how often the law calls each."""
    fns = functions(csource.source)
    law = f"{csource.prefix}_law"
    body = fns.get(law, "")
    calls = [(f, len(re.findall(rf"\b{f}\(", body))) for f in csource.arrays if f in fns and f != law]
    called = ", ".join(f"{f} ({fns[f].count(chr(10)) + 1} lines) {n}x" for f, n in calls if n)
    return f"  the law: {law}, {body.count(chr(10)) + 1} lines" + (f"; it calls {called}" if called else "")


def report_text(csource):
    """The report of a :class:`~.source.CSource`, as text."""
    upper = csource.prefix.upper()
    real = {"double": 8, "float": 4}
    state = {b: r * sum(m.size for m in csource.state) for b, r in real.items()}
    blob = re.search(rf"#define {upper}_STATE_BLOB_BYTES (\d+)u", csource.header)
    measured = measured_stack(csource)
    lines = [f"{csource.prefix}: the exported controller", "",
             f"sizes: {csource.prefix}.c {len(csource.source.encode())} bytes ({csource.source.count(chr(10))} lines), "
             f"{csource.prefix}.h {len(csource.header.encode())} bytes",
             _law_line(csource),
             f"  the state: {len(csource.state)} members, {state['double']} bytes ({state['float']} in a float build); "
             f"its blob {blob.group(1) if blob else '?'} bytes",
             f"  the parameters: {len(csource.params)} members; {len(csource.derived)} derived constants "
             f"({sum(m.size for m in csource.derived)} entries) computed once by {csource.prefix}_params_update",
             f"stack of {csource.prefix}_step (bytes): stated {csource.stack['double']} (double), "
             f"{csource.stack['float']} (float)"
             + (f"; measured by gcc -O2 -fcallgraph-info=su: {measured['double']}, {measured['float']}" if measured
                else "; no gcc here to measure it"),
             "  (libm's sin, exp, ... add their own, a few hundred bytes)", "",
             "MISRA-C:2012-style rules (rule: what the code does; why):"]
    for rule, found, why in _rules(csource):
        lines.append(f"  {rule}: {found}; {why}")
    return "\n".join(lines)
