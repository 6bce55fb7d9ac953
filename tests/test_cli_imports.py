"""What the command line and ``import fuzzadapt`` load: the CLI's help, ``list``, ``show`` and
``check --help`` import no heavy library (JAX, matplotlib, pandas, SciPy), the package's names are
imported on first use, and JAX is in float64 wherever the package uses it (DEVELOPERS.md, "Layout").

The process checks run in fresh interpreters (this one has every library loaded already), without
``JAX_ENABLE_X64`` in their environment, so the package itself must turn float64 on."""

import ast
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src" / "fuzzadapt"
HEAVY = ("jax", "matplotlib", "pandas", "scipy")


def _python(code):
    """Run ``code`` in a fresh interpreter (no ``JAX_ENABLE_X64``); return its last stdout line as JSON."""
    env = {k: v for k, v in os.environ.items() if k != "JAX_ENABLE_X64"}
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=300)
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout.strip().splitlines()[-1])


LIGHT_COMMANDS = """
import contextlib, io, json, sys
import fuzzadapt.cli

HEAVY = {heavy!r}
loaded = {{"import fuzzadapt.cli": [m for m in HEAVY if m in sys.modules]}}
for args in (["--help"], ["check", "--help"], ["run", "--help"], ["list"], ["show", "robot-deadzone"]):
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        try:
            fuzzadapt.cli.main(args)
            code = 0
        except SystemExit as exc:
            code = exc.code
    assert code == 0 and out.getvalue(), (args, code)
    loaded["fuzzadapt " + " ".join(args)] = [m for m in HEAVY if m in sys.modules]
print(json.dumps(loaded))
"""


def test_help_list_show_and_check_help_import_nothing_heavy():
    loaded = _python(LIGHT_COMMANDS.format(heavy=HEAVY))
    assert loaded == {step: [] for step in loaded}, f"heavy modules loaded by each step: {loaded}"
    assert len(loaded) == 6


def test_import_fuzzadapt_is_light_and_its_names_give_float64():
    """``import fuzzadapt`` loads no JAX; ``fuzzadapt.simulate`` then runs in float64, and so does
    JAX code of the user's after ``import fuzzadapt``."""
    result = _python("""
import json, sys
import fuzzadapt as fa
light = [m for m in ("jax", "matplotlib", "pandas", "scipy", "numpy") if m in sys.modules]
import jax.numpy as jnp

loop = fa.ClosedLoop(fa.FunctionPlant(lambda x: -x, lambda x: jnp.eye(1), (1,)), fa.IdealActuator(1),
                     fa.OpenLoop([1.0], (1,)), fa.Sinusoid(0.0, 0.0, 0.0, 0.0, size=1))
r = fa.simulate(loop, [0.0], t_final=0.01, dt=1e-3)
print(json.dumps({"light": light, "x": str(r.x.dtype), "u": str(r.u.dtype), "t": str(r.t.dtype),
                  "user": str(jnp.ones(1).dtype), "x_end": float(r.x[-1, 0])}))
""")
    assert result["light"] == []
    assert (result["x"], result["u"], result["t"], result["user"]) == ("float64",) * 4
    assert result["x_end"] == pytest.approx(1.0 - 0.99004983374916805, rel=1e-9)  # x' = -x + 1 from 0, t = 0.01


def test_jax_loaded_before_fuzzadapt_is_switched_to_float64():
    result = _python("""
import json
import jax
before = bool(jax.config.jax_enable_x64)
import fuzzadapt
print(json.dumps({"before": before, "after": bool(jax.config.jax_enable_x64),
                  "dtype": str(jax.numpy.zeros(1).dtype)}))
""")
    assert result == {"before": False, "after": True, "dtype": "float64"}


def test_the_lazy_names_are_the_public_names():
    import fuzzadapt

    names = set(fuzzadapt.__all__) - {"__version__"}
    assert names == set(fuzzadapt._SOURCE_OF)
    for name in sorted(names):
        assert getattr(fuzzadapt, name).__name__ == name
    with pytest.raises(AttributeError, match="no attribute 'not_a_name'"):
        fuzzadapt.not_a_name  # noqa: B018


SCOPES = (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)


def _own_nodes(scope):
    """The nodes of ``scope`` (a module, function or class) outside its nested functions and classes."""
    stack = list(ast.iter_child_nodes(scope))
    while stack:
        node = stack.pop()
        if not isinstance(node, SCOPES):
            yield node
            stack.extend(ast.iter_child_nodes(node))


def _jax_imports(scope):
    """``(line, is_jax)`` of each import of ``scope`` itself, in order: ``is_jax`` True for
    ``import jax...`` or ``from jax... import``, False for an import of ``_jax``."""
    found = []
    for node in _own_nodes(scope):
        if isinstance(node, ast.Import):
            if any(a.name == "jax" or a.name.startswith("jax.") for a in node.names):
                found.append((node.lineno, True))
        elif isinstance(node, ast.ImportFrom):
            if node.level == 0 and node.module and (node.module == "jax" or node.module.startswith("jax.")):
                found.append((node.lineno, True))
            elif node.level and (node.module == "_jax" or any(a.name == "_jax" for a in node.names)):
                found.append((node.lineno, False))
    return sorted(found)


def _scopes(scope, enclosing=()):
    """``scope`` and every function or class in it, each with the scopes that enclose it."""
    yield scope, enclosing
    stack = list(ast.iter_child_nodes(scope))
    while stack:
        node = stack.pop()
        if isinstance(node, SCOPES):
            yield from _scopes(node, enclosing + (scope,))
        else:
            stack.extend(ast.iter_child_nodes(node))


@pytest.mark.parametrize("path", sorted(SRC.rglob("*.py")), ids=lambda p: str(p.relative_to(SRC)))
def test_every_jax_import_follows_an_import_of_the_float64_module(path):
    """Each scope that imports JAX imports :mod:`fuzzadapt._jax` first (or sits in a scope that
    did), so JAX is in float64 whichever way the module is reached."""
    if path == SRC / "_jax.py":
        return
    for scope, enclosing in _scopes(ast.parse(path.read_text())):
        covered = any(not is_jax for outer in enclosing for _, is_jax in _jax_imports(outer))
        for line, is_jax in _jax_imports(scope):
            if not is_jax:
                covered = True
            elif not covered:
                pytest.fail(f"{path.relative_to(SRC)}:{line} imports JAX before `from .. import _jax` (float64)")


def test_the_command_line_turns_jax_s_persistent_cache_on_unless_told_not_to(tmp_path, monkeypatch):
    from fuzzadapt.cli import use_jax_cache

    monkeypatch.setenv("HOME", str(tmp_path))
    env = {}
    assert use_jax_cache(env) == str(tmp_path / ".cache" / "fuzzadapt" / "jax") == env["JAX_COMPILATION_CACHE_DIR"]
    assert use_jax_cache({"JAX_COMPILATION_CACHE_DIR": "/elsewhere"}) == "/elsewhere"  # the user's is kept
    assert env["JAX_PERSISTENT_CACHE_MIN_COMPILE_TIME_SECS"] == "0"  # the small eager programs are kept too
    mine = {"JAX_PERSISTENT_CACHE_MIN_COMPILE_TIME_SECS": "2"}
    use_jax_cache(mine)
    assert mine["JAX_PERSISTENT_CACHE_MIN_COMPILE_TIME_SECS"] == "2"
    off = {"FUZZADAPT_JAX_CACHE": "0"}
    assert use_jax_cache(off) is None and "JAX_COMPILATION_CACHE_DIR" not in off
    assert "JAX_PERSISTENT_CACHE_MIN_COMPILE_TIME_SECS" not in off
