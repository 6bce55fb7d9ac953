"""The exported law's rule systems are C functions of their own: each fuzzy approximator's basis
evaluation (the jit call ``rules_<size>`` of ``GridBasis.evaluate``) is one ``static`` function per
distinct structure, which the law calls once per approximator; the jit call that marks it
changes nothing that XLA computes."""

import re
from collections import Counter

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from fuzzadapt.export import law_parts
from fuzzadapt.export.report import functions
from fuzzadapt.export.source import generate
from fuzzadapt.fuzzy import GridBasis

PREFIX = "fa_f"


@pytest.mark.parametrize("name", ["robot-deadzone-recommended-1khz", "delay-deadzone"])
def test_each_rule_system_is_one_function_that_the_law_calls_once_per_approximator(name):
    parts = law_parts(name)
    csource = generate(parts, PREFIX)
    fns = functions(csource.source)
    systems = list(parts.online.controller.fuzzy_systems().values())
    sizes = Counter(a.size for a in systems)  # the shipped systems of one size have one shape
    assert sum(sizes.values()) >= 2
    if name == "delay-deadzone":
        assert max(sizes.values()) >= 2  # approximators of one shape share a function
    rules = {f for f in fns if f.startswith(f"{PREFIX}_rules_")}
    assert rules == {f"{PREFIX}_rules_{n}" for n in sizes}
    law = fns[f"{PREFIX}_law"]
    for n, count in sizes.items():
        assert len(re.findall(rf"\b{PREFIX}_rules_{n}\(", law)) == count
        assert re.search(rf"^FA_NOINLINE static void {PREFIX}_rules_{n}\(", csource.source, re.M)
        assert csource.arrays[f"{PREFIX}_rules_{n}"]  # its temporaries are its own, not the law's
    for f, body in fns.items():  # no other function evaluates a rule system
        assert f == f"{PREFIX}_law" or not re.search(rf"\b{PREFIX}_rules_\d+\(", body), f
    assert "(uniform_partition)" not in law and "(GridBasis.strengths_by_chunk)" not in law
    assert max(len(line) for line in csource.source.split("\n")) <= 120


def test_the_rule_system_s_jit_call_computes_what_its_body_does():
    """XLA inlines the call: psi is bitwise the same expressions' without it (chunked, and held
    whole with the firing rules)."""
    basis = GridBasis(lo=[-1.0, -2.0, 0.0, -1.5, -3.0], hi=[1.0, 2.0, 1.0, 1.5, 3.0], sets=3)
    z = jnp.asarray(np.random.default_rng(0).uniform(-3.5, 3.5, (64, 5)))
    for limit in (27, None):
        def marked(z):
            return basis.evaluate(z, limit)

        def plain(z):
            if basis.chunking(limit)[1] == 1:
                return (), basis.firing(z)
            return basis.strengths_by_chunk(z, limit), None

        closed = jax.make_jaxpr(marked)(z[0])
        assert [e.params["name"] for e in closed.jaxpr.eqns if e.primitive.name in ("jit", "pjit")] == ["rules_243"]
        got, want = jax.jit(jax.vmap(marked))(z), jax.jit(jax.vmap(plain))(z)
        assert all(np.asarray(a).tobytes() == np.asarray(b).tobytes() for a, b in
                   zip(jax.tree_util.tree_leaves(got), jax.tree_util.tree_leaves(want)))
