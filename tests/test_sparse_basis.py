"""Sparse and chunked evaluation of the grid basis (fuzzy.GridBasis.firing, RuleVector) against the
dense psi, and the controllers that use them against the dense laws written out in NumPy.

With uniform hat partitions at most two adjacent sets of each input are non-zero, so only the 2^k
rules of one cell fire: ``firing(z)`` must give exactly the dense ``GridBasis(z)`` once scattered
(its weights are the dense expressions, so the reconstruction is bitwise), and ``theta^T psi``
summed over the cell must equal the dense product but for rounding.
"""

import itertools

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import fuzzadapt  # noqa: F401  (float64)
from fuzzadapt.controllers import FuzzyApproximator, KnownDirectionController, Modifications, NussbaumController
from fuzzadapt.controllers.approximator import RuleRate
from fuzzadapt.fuzzy import RULE_CHUNK, GridBasis, RuleVector

# (lo, hi, sets): the paper's two bases, two, three and four sets, mixed counts
BASES = {
    "paper-243": ([-2.0] * 4 + [-25.0], [2.0] * 4 + [25.0], 3),
    "paper-81": ([-2.0] * 4, [2.0] * 4, 3),
    "two-sets": ([-1.0, 0.0, -3.0], [1.0, 2.0, 5.0], 2),
    "four-sets": ([-2.0, -1.0, 0.0], [2.0, 3.0, 1.5], 4),
    "mixed": ([-1.0, 0.0, 2.0, -5.0], [1.0, 3.0, 10.0, 5.0], (2, 3, 4, 5)),
    "one-input": ([-1.0], [1.0], 6),
}


def _basis(name):
    lo, hi, sets = BASES[name]
    return GridBasis(lo=lo, hi=hi, sets=sets)


def _points(basis, seed, count=40):
    """Random points (a third of the entries outside [lo, hi]), and points with every input exactly
    at a set centre, at the interval's ends, beyond them, and halfway between two centres."""
    lo, hi = np.asarray(basis.lo), np.asarray(basis.hi)
    n = np.asarray(basis.sets)
    width = (hi - lo) / (n - 1)
    rng = np.random.default_rng(seed)
    points = list(lo + (hi - lo) * rng.uniform(-0.5, 1.5, size=(count, basis.n_inputs)))
    special = [lo - width, lo, lo + 0.5 * width, hi - 0.5 * width, hi, hi + 3.0 * width]
    for k in range(int(n.max())):  # the k-th centre of each input (clamped to its last one)
        special.append(lo + np.minimum(k, n - 1) * width)
    points += special
    for a, b in itertools.product(special[:4], repeat=2):  # mixtures: one input at an edge, the others elsewhere
        points.append(np.where(np.arange(basis.n_inputs) % 2 == 0, a, b))
    return [np.asarray(p, dtype=float) for p in points]


def _scatter(basis, indices, weights):
    psi = np.zeros(basis.size)
    psi[np.asarray(indices)] = np.asarray(weights)
    return psi


@pytest.mark.parametrize("name", sorted(BASES))
def test_firing_scattered_is_the_dense_psi(name):
    basis = _basis(name)
    for z in _points(basis, seed=len(name)):
        indices, weights = basis.firing(z)
        assert np.shape(indices) == np.shape(weights) == (2 ** basis.n_inputs,)
        idx = np.asarray(indices)
        assert np.all(np.diff(idx) > 0) and idx[0] >= 0 and idx[-1] < basis.size  # distinct, ascending, in range
        dense = np.asarray(basis(z))
        sparse = _scatter(basis, indices, weights)
        np.testing.assert_allclose(sparse, dense, rtol=0, atol=1e-15, err_msg=f"z = {z.tolist()}")
        assert np.array_equal(sparse, dense)  # the same expressions: bitwise
        assert np.array_equal(np.asarray(basis.expand((indices, weights))), dense)
        assert not dense[np.setdiff1d(np.arange(basis.size), idx)].any()  # nothing fires outside the cell
        assert abs(float(np.sum(np.asarray(weights))) - 1.0) < 1e-14


def test_cell_at_the_edges():
    basis = GridBasis(lo=[-2.0, 0.0], hi=[2.0, 3.0], sets=(3, 4))
    # right edge: the pair is (n - 2, n - 1) with memberships (0, 1); beyond it, saturated the same
    for z1 in (2.0, 7.0):
        left, weights = basis.cell(np.array([z1, 3.0]))
        assert np.asarray(left).tolist() == [1, 2]
        assert np.asarray(weights).tolist() == [0.0, 0.0, 0.0, 1.0]
    # left edge and below: the lowest pair, memberships (1, 0)
    left, weights = basis.cell(np.array([-2.0, -1.0]))
    assert np.asarray(left).tolist() == [0, 0]
    assert np.asarray(weights).tolist() == [1.0, 0.0, 0.0, 0.0]
    # an inner centre: the pair starts there (floor), the upper set at 0
    left, weights = basis.cell(np.array([0.0, 1.0]))
    assert np.asarray(left).tolist() == [1, 1]
    assert np.asarray(weights).tolist() == [1.0, 0.0, 0.0, 0.0]
    indices, _ = basis.firing(np.array([0.0, 1.0]))
    assert np.asarray(indices).tolist() == [1 * 4 + 1, 1 * 4 + 2, 2 * 4 + 1, 2 * 4 + 2]  # first input slowest


@pytest.mark.parametrize("name", sorted(BASES))
def test_sparse_dot_is_the_dense_dot(name):
    basis = _basis(name)
    rng = np.random.default_rng(7)
    for z in _points(basis, seed=3):
        theta = rng.normal(scale=10.0, size=basis.size)
        dense = float(theta @ np.asarray(basis(z)))
        sparse = float(basis.dot(jnp.asarray(theta), basis.firing(z)))
        assert abs(sparse - dense) <= 1e-14 * max(1.0, np.abs(theta).max()), (z.tolist(), sparse - dense)


@pytest.mark.parametrize("name", sorted(BASES))
def test_chunks_and_their_psi(name):
    basis = _basis(name)
    lead, count, length = basis.chunking()
    assert count * length == basis.size and (length <= RULE_CHUNK or count == 1)
    assert basis.chunking(None) == (0, 1, basis.size)
    rng = np.random.default_rng(11)
    theta = rng.normal(size=basis.size)
    held = basis.split(theta)
    assert isinstance(held, RuleVector) and len(held.chunks) == count
    assert all(np.shape(c) == (length,) for c in held.chunks)
    assert np.array_equal(np.asarray(held), theta) and held.shape == (basis.size,) and len(held) == basis.size
    assert np.array_equal(np.asarray(held.vector()), theta)
    assert basis.split(held) is held
    assert np.array_equal(np.asarray(basis.split(held, None)), theta) and len(basis.split(held, None).chunks) == 1
    assert abs(float(held.norm()) - np.linalg.norm(theta)) <= 1e-14 * np.linalg.norm(theta)
    approx = FuzzyApproximator(basis, tuple(f"x{j + 1}" for j in range(basis.n_inputs)))
    for z in _points(basis, seed=5, count=10):
        pieces = basis.strengths_by_chunk(z)
        assert np.array_equal(np.concatenate([np.asarray(p) for p in pieces]), np.asarray(basis(z)))  # bitwise
        for limit in (RULE_CHUNK, None):
            value = approx.evaluate(jnp.asarray(z), None, None, limit)
            got = float(value.dot(basis.split(theta, limit)))
            assert abs(got - theta @ np.asarray(basis(z))) <= 1e-14 * max(1.0, np.abs(theta).max())


def test_rule_vectors_under_vmap():
    basis = _basis("paper-243")
    thetas = np.random.default_rng(2).normal(size=(3, basis.size))
    held = basis.split(thetas)  # a batch axis in front
    assert held.shape == (3, basis.size) and np.array_equal(np.asarray(held), thetas)
    z = np.array([0.3, -1.2, 2.5, 0.0, 7.0])
    dots = jax.vmap(lambda rv: basis.split(rv).vector() @ basis(z))(held)
    np.testing.assert_allclose(np.asarray(dots), thetas @ np.asarray(basis(z)), rtol=1e-14)
    norms = jax.vmap(lambda rv: rv.norm())(held)
    np.testing.assert_allclose(np.asarray(norms), np.linalg.norm(thetas, axis=1), rtol=1e-14)


@pytest.mark.parametrize("name", sorted(BASES))
def test_a_whole_vector_s_law_steps_over_the_firing_rules_as_the_dense_law(name):
    """The law of a vector held whole (:class:`RuleRate`: the firing rules only, never a dense psi)
    against the dense law ``theta + dt active (decay theta + gain psi)`` with psi from the dense
    basis, at random states, set centres, the domain's edges and beyond it: equal to 1e-13."""
    basis = _basis(name)
    approx = FuzzyApproximator(basis, tuple(f"x{j + 1}" for j in range(basis.n_inputs)))
    rng = np.random.default_rng(13)
    for z in _points(basis, seed=9, count=20):
        value = approx.evaluate(jnp.asarray(z), None, None, None)
        assert value.pieces == () and value.firing is not None  # no dense psi is formed
        theta = rng.normal(scale=5.0, size=basis.size)
        start = rng.normal(scale=5.0, size=basis.size)
        decay, gain, active, dt = -rng.uniform(0.0, 50.0), rng.normal(scale=100.0), float(rng.integers(0, 2)), 1e-3
        rate = value.law(basis.split(theta, None), decay, gain, active)
        assert isinstance(rate, RuleRate)
        psi = np.asarray(basis(z))
        dense_rate = active * (decay * theta + gain * psi)
        np.testing.assert_allclose(np.asarray(rate), dense_rate, rtol=1e-13, atol=1e-13)
        stepped = rate.step(basis.split(start, None), dt)
        assert isinstance(stepped, RuleVector) and len(stepped.chunks) == 1
        np.testing.assert_allclose(np.asarray(stepped), start + dt * dense_rate, rtol=1e-13, atol=1e-13)


# --- the controllers on the paper's bases, against the dense laws ----------------------------------

ON_X_V2 = GridBasis(lo=[-2.0] * 4 + [-25.0], hi=[2.0] * 4 + [25.0], sets=3)  # 243 rules
ON_X = GridBasis(lo=[-2.0] * 4, hi=[2.0] * 4, sets=3)                          # 81 rules
GAINS = dict(lam=[2.0, 3.0], k1=[2.0, 1.5], gamma1=[400.0, 150.0], gamma0=[5.0, 2.0], sigma=[0.05, 0.02])
APPROX = (FuzzyApproximator(ON_X_V2, ("x1", "x2", "x3", "x4", "v2")), FuzzyApproximator(ON_X, ("x1", "x2", "x3", "x4")))


def _dense_controller1(x, xd, theta, k0, zeta, deadzone=0.0):
    """(38)-(41) written out with the dense psi (NumPy): v, dtheta, dk0, dzeta."""
    g = {k: np.asarray(v) for k, v in GAINS.items()}
    e = xd - x
    S = np.array([g["lam"][0] * e[0] + e[1], g["lam"][1] * e[2] + e[3]])
    N = np.cos(np.pi * zeta / 2) * np.exp(zeta**2)
    psi2 = np.asarray(ON_X(x))
    b2 = theta[1] @ psi2 + k0[1] * np.sign(S[1]) + g["k1"][1] * S[1]
    v2 = -N * b2
    psi1 = np.asarray(ON_X_V2(np.append(x, v2)))
    b1 = theta[0] @ psi1 + k0[0] * np.sign(S[0]) + g["k1"][0] * S[0]
    v1 = -N * b1
    active = (np.abs(S) > deadzone).astype(float)
    psi = (psi1, psi2)
    dtheta = [active[i] * (-g["sigma"][i] * g["gamma1"][i] * abs(S[i]) * theta[i] + g["gamma1"][i] * S[i] * psi[i])
              for i in range(2)]
    return np.array([v1, v2]), dtheta, active * g["gamma0"] * np.abs(S), np.sum(active * np.array([b1, b2]) * S)


@pytest.mark.parametrize("deadzone", [0.0, 0.5])
def test_controller1_chunked_matches_the_dense_laws(deadzone):
    ctrl = NussbaumController(**GAINS, approximators=APPROX, relative_degrees=(2, 2),
                              modifications=Modifications.build(2, deadzone=deadzone))
    rng = np.random.default_rng(3)
    state0 = ctrl.initial_state()
    assert [type(t) for t in state0["theta"]] == [RuleVector, RuleVector]
    assert [np.shape(t) for t in state0["theta"]] == [(243,), (81,)]
    assert [len(t.chunks) for t in state0["theta"]] == [9, 3]  # chunks of 27 <= RULE_CHUNK
    for trial in range(6):
        x = rng.normal(scale=1.2, size=4)
        xd = x + rng.normal(scale=0.6, size=4)
        theta = [rng.normal(scale=3.0, size=243), rng.normal(scale=3.0, size=81)]
        k0, zeta = rng.uniform(0.0, 2.0, size=2), 0.3 * trial - 0.6
        plain = {"theta": tuple(jnp.asarray(t) for t in theta), "k0": jnp.asarray(k0), "zeta": jnp.asarray(zeta)}
        v, d = ctrl(jnp.asarray(x), jnp.asarray(xd), plain)  # a state of plain vectors is accepted
        v_ref, dtheta_ref, dk0_ref, dzeta_ref = _dense_controller1(x, xd, theta, k0, zeta, deadzone)
        np.testing.assert_allclose(np.asarray(v), v_ref, rtol=1e-13, atol=1e-12)
        for i in range(2):
            np.testing.assert_allclose(np.asarray(d.rates["theta"][i]), dtheta_ref[i], rtol=1e-13, atol=1e-11)
        np.testing.assert_allclose(np.asarray(d.rates["k0"]), dk0_ref, rtol=1e-13)
        np.testing.assert_allclose(float(d.rates["zeta"]), dzeta_ref, rtol=1e-12, atol=1e-12)
        new = ctrl.advance(plain, d, 1e-4)
        for i in range(2):
            assert isinstance(new["theta"][i], RuleVector)
            np.testing.assert_allclose(np.asarray(new["theta"][i]), theta[i] + 1e-4 * dtheta_ref[i],
                                       rtol=1e-14, atol=1e-14)
        info = ctrl.observe(jnp.asarray(x), jnp.asarray(xd), new)
        np.testing.assert_allclose(np.asarray(info["theta_norm"]),
                                   [np.linalg.norm(np.asarray(t)) for t in new["theta"]], rtol=1e-14)


def test_projection_on_chunks_is_the_radial_projection():
    bound = 5.0
    ctrl = KnownDirectionController(**GAINS, approximators=APPROX, direction=[1.0, -1.0], relative_degrees=(2, 2),
                                    modifications=Modifications.build(2, theta_bound=bound))
    rng = np.random.default_rng(4)
    theta = [rng.normal(scale=2.0, size=243), rng.normal(scale=0.01, size=81)]  # outside / inside the ball
    state = ctrl.held({"theta": tuple(jnp.asarray(t) for t in theta), "k0": jnp.zeros(2)})
    x, xd = jnp.asarray([0.4, -0.2, 1.1, 0.3]), jnp.asarray([0.0, 0.5, 0.2, -0.4])
    _, d = ctrl(x, xd, state)
    new = ctrl.advance(state, d, 1e-4)
    for i in range(2):
        euler = theta[i] + 1e-4 * np.asarray(d.rates["theta"][i])
        want = euler * min(1.0, bound / np.linalg.norm(euler))
        np.testing.assert_allclose(np.asarray(new["theta"][i]), want, rtol=1e-14, atol=1e-15)
    assert float(np.linalg.norm(np.asarray(new["theta"][0]))) == pytest.approx(bound, rel=1e-14)
