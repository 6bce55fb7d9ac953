"""``OnlineController(..., engine="c")`` (issue 31): the exported C law called through ctypes gives
the JAX engine's controls and state per sample, refuses what it refuses with the same words and
the state kept, takes new gains, and saves and loads the same files (each engine continues the
other's). The speed is ``benchmarks/bench_online_c.py``'s."""

import dataclasses

import jax
import numpy as np
import pytest

from fuzzadapt.errors import DivergenceError
from fuzzadapt.online import OnlineController

SCENARIO = "robot-deadzone-encoders-1khz"  # positions only: the estimator runs in the C law too
RTOL = 1e-12


@pytest.fixture(autouse=True, scope="module")
def c_cache(tmp_path_factory):
    """One C build cache for the test run (the base temporary folder is the session's)."""
    mp = pytest.MonkeyPatch()
    mp.setenv("FUZZADAPT_C_CACHE", str(tmp_path_factory.getbasetemp() / "c-cache"))
    yield
    mp.undo()


@pytest.fixture(scope="module")
def pair():
    """``(c, jax, ts, ys)``: the two engines of one scenario, fresh, and a measured input."""
    c = OnlineController.from_scenario(SCENARIO, engine="c")
    j = OnlineController.from_scenario(SCENARIO)
    ts = np.arange(240) * c.dt
    xs = c.desired_state(ts) + 0.05 * np.sin(3.0 * ts[:, None] + np.arange(c.n_states))
    ys = xs[:, [0, 2]]
    return c, j, ts, ys


def _same(a, b):
    # each leaf to RTOL of its scale: an entry near 0 carries the round-off of the larger ones (issue 29: the
    # rig's switched gain 6.7 amplifies it, 8e-16 on a theta entry of 2e-4 after 240 samples)
    for u, w in zip(jax.tree_util.tree_leaves(a), jax.tree_util.tree_leaves(b)):
        w = np.asarray(w)
        np.testing.assert_allclose(np.asarray(u), w, rtol=RTOL, atol=RTOL * np.max(np.abs(w)) + 1e-300)


@pytest.mark.needs_cc
def test_the_c_engine_steps_as_the_jax_engine_and_their_files_continue_each_other(pair, tmp_path):
    c, j, ts, ys = pair
    c.reset(), j.reset()
    assert c.engine == "c" and "engine='c'" in repr(c)
    vc = np.stack([c.step(t, y) for t, y in zip(ts[:120], ys[:120])])
    vj = np.stack([j.step(t, y) for t, y in zip(ts[:120], ys[:120])])
    np.testing.assert_allclose(vc, vj, rtol=0, atol=RTOL * np.max(np.abs(vj)))
    _same(c.state, j.state)
    c.save(tmp_path / "c.npz")
    j.save(tmp_path / "j.npz")
    back_j = OnlineController.load(tmp_path / "c.npz")  # the C engine's file, continued by JAX
    back_c = OnlineController.load(tmp_path / "j.npz", engine="c")  # and the other way
    assert back_c.engine == "c" and back_c.steps == back_j.steps == 120 and back_c.t == ts[119]
    wc = np.stack([back_c.step(t, y) for t, y in zip(ts[120:], ys[120:])])
    wj = np.stack([back_j.step(t, y) for t, y in zip(ts[120:], ys[120:])])
    np.testing.assert_allclose(wc, wj, rtol=0, atol=RTOL * np.max(np.abs(wj)))
    _same(back_c.state_dict()["state"], back_j.state_dict()["state"])


@pytest.mark.needs_cc
def test_a_refused_sample_raises_the_same_words_and_keeps_the_state(pair):
    c, j, ts, ys = pair
    c.reset(), j.reset()
    for ctrl in (c, j):
        ctrl.step(ts[0], ys[0])
    before = c.state
    far = ys[1] * 0 + 2e6
    with pytest.raises(DivergenceError) as ec:
        c.step(ts[1], far)
    with pytest.raises(DivergenceError) as ej:
        j.step(ts[1], far)
    assert str(ec.value) == str(ej.value)
    _same(c.state, before)
    assert c.steps == 1
    with pytest.raises(ValueError, match="not finite"):
        c.step(ts[1], [np.nan, 0.0])
    np.testing.assert_allclose(c.step(ts[1], ys[1]), j.step(ts[1], ys[1]), rtol=RTOL, atol=1e-300)


@pytest.mark.needs_cc
def test_new_gains_reach_the_c_law(pair):
    c, j, ts, ys = pair
    c.reset(), j.reset()
    for ctrl in (c, j):
        ctrl.controller = dataclasses.replace(ctrl.controller, gamma1=2.0 * np.asarray(ctrl.controller.gamma1))
    vc = np.stack([c.step(t, y) for t, y in zip(ts[:40], ys[:40])])
    vj = np.stack([j.step(t, y) for t, y in zip(ts[:40], ys[:40])])
    np.testing.assert_allclose(vc, vj, rtol=0, atol=RTOL * np.max(np.abs(vj)))


def test_an_unknown_engine_is_named():
    with pytest.raises(ValueError, match="`engine` must be one of jax, c, got 'fortran'"):
        OnlineController.from_scenario("robot-deadzone", engine="fortran")


@pytest.mark.needs_cc
def test_the_c_engine_is_a_step_engine_of_the_table(pair):
    """The engines are a table of ``"module:factory"`` paths, resolved on first use; nothing
    registers itself. CStep keeps the StepEngine contract, and its fast whole-state path (a view
    of the C struct) reads and writes what the member-by-member one does."""
    from fuzzadapt.export.online_c import CStep
    from fuzzadapt.online import engines

    c, _, _, _ = pair
    assert engines.FACTORIES["c"] == "fuzzadapt.export.online_c:CStep" and engines.factory("c") is CStep
    assert not hasattr(engines, "register") and engines.ENGINES == ("jax", "c")
    assert isinstance(c._c, engines.StepEngine) and issubclass(CStep, engines.StepEngine)
    step = engines.make("c", c)  # a new one: its own state
    assert step is not c._c and isinstance(step, CStep) and step._order is not None  # the fast path is in use
    flat = np.random.default_rng(3).normal(size=c._c.state_flats()[0].size)
    step.set_state((flat,))
    assert np.array_equal(step.state_flats()[0], flat) and np.array_equal(step._law.state_flats()[0], flat)
    step._law.set_state((2.0 * flat,))
    assert np.array_equal(step.state_flats()[0], 2.0 * flat)


def test_a_factory_that_makes_no_step_engine_is_refused(monkeypatch):
    from fuzzadapt.online import engines

    monkeypatch.setitem(engines.FACTORIES, "int", "builtins:id")
    with pytest.raises(TypeError, match="made a int, not a StepEngine: it lacks step, control, verdict"):
        engines.make("int", object())
    with pytest.raises(ValueError, match="no step engine 'fortran'"):
        engines.factory("fortran")


def test_the_online_package_imports_the_c_engine_only_when_asked():
    """A fresh process: fuzzadapt.online (and a check of engine="c") imports no fuzzadapt.export
    module; resolving the table's "c" imports its provider."""
    import subprocess
    import sys

    code = ("import sys\nfrom fuzzadapt.online import OnlineController, engines\nengines.check('c')\n"
            "assert not [m for m in sys.modules if m.startswith('fuzzadapt.export')], sys.modules\n"
            "assert engines.factory('c').__module__ == 'fuzzadapt.export.online_c'\n"
            "assert 'fuzzadapt.export.online_c' in sys.modules\n")
    subprocess.run([sys.executable, "-c", code], check=True, timeout=120)
