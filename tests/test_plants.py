"""Plants of the class (1)-(2): the two-link robot (77) against an independent numpy model, and
FunctionPlant's integrator chains."""

import math

import jax
import jax.numpy as jnp
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp

import fuzzadapt  # noqa: F401  (float64)
from fuzzadapt.decomposition import control_direction, decompose
from fuzzadapt.errors import ConfigError
from fuzzadapt.plants import FunctionPlant, TwoLinkRobot

SETTINGS = settings(deadline=None, max_examples=40)

PHYSICAL = (1.0, 2.0, 1.0, 0.5, 0.6, 0.12, 0.25, 30.0)  # m1, me, l1, lc1, lce, I1, Ie, delta_e (Section 4.1)


@pytest.fixture(scope="module")
def robot():
    return TwoLinkRobot.from_physical(*PHYSICAL)


@pytest.fixture(scope="module")
def reversed_robot():
    return TwoLinkRobot.from_physical(*PHYSICAL, direction_sign=-1)


def test_inertial_parameters(robot):
    assert float(robot.a1) == pytest.approx(3.34, abs=5e-4)
    assert float(robot.a2) == pytest.approx(0.97, abs=5e-4)
    assert float(robot.a3) == pytest.approx(1.0392, abs=5e-4)
    assert float(robot.a4) == pytest.approx(0.6, abs=5e-4)
    assert round(float(robot.a3), 4) == 1.0392
    assert robot.relative_degrees == (2, 2)
    assert robot.p == 2 and robot.n_states == 4


# --- the same robot, written independently from eq. (77) ----------------------------------------

def _a_params():
    m1, me, l1, lc1, lce, I1, Ie, de = PHYSICAL
    d = math.radians(de)
    return (I1 + m1 * lc1**2 + Ie + me * lce**2 + me * l1**2, Ie + me * lce**2,
            me * l1 * lce * math.cos(d), me * l1 * lce * math.sin(d))


def _M(q2):
    a1, a2, a3, a4 = _a_params()
    m11 = a1 + 2 * a3 * np.cos(q2) + 2 * a4 * np.sin(q2)
    m12 = a2 + a3 * np.cos(q2) + a4 * np.sin(q2)
    return np.array([[m11, m12], [m12, a2]])


def _C(x):
    a1, a2, a3, a4 = _a_params()
    q2, dq1, dq2 = x[2], x[1], x[3]
    h = a3 * np.sin(q2) - a4 * np.cos(q2)
    return np.array([[-h * dq2, -h * (dq1 + dq2)], [h * dq1, 0.0]])


def _reference_rhs(t, x, u):
    dq = np.array([x[1], x[3]])
    ddq = np.linalg.solve(_M(x[2]), u - _C(x) @ dq)
    return np.array([x[1], ddq[0], x[3], ddq[1]])


states = st.lists(st.floats(-3.0, 3.0, allow_nan=False), min_size=4, max_size=4)


@SETTINGS
@given(states)
def test_gain_is_inverse_inertia_and_positive_definite(x):
    x = np.array(x)
    plant = TwoLinkRobot.from_physical(*PHYSICAL)
    G = np.asarray(plant.G(jnp.asarray(x)))
    np.testing.assert_allclose(G @ _M(x[2]), np.eye(2), rtol=0, atol=1e-12)
    np.testing.assert_allclose(G, G.T, rtol=0, atol=1e-15)
    assert np.all(np.linalg.eigvalsh(G) > 0)
    np.testing.assert_array_equal(np.asarray(control_direction(G)), [1.0, 1.0])
    rev = TwoLinkRobot.from_physical(*PHYSICAL, direction_sign=-1)
    Gr = np.asarray(rev.G(jnp.asarray(x)))
    np.testing.assert_allclose(Gr, -G, rtol=0, atol=0)
    assert np.all(np.linalg.eigvalsh(Gr) < 0)
    np.testing.assert_array_equal(np.asarray(decompose(Gr)[1]), -np.eye(2))
    # F = -M^-1 C q'
    F = np.asarray(plant.F(jnp.asarray(x)))
    np.testing.assert_allclose(F, -np.linalg.solve(_M(x[2]), _C(x) @ x[[1, 3]]), rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(np.asarray(plant.inertia(jnp.asarray(x))), _M(x[2]), rtol=1e-14, atol=1e-14)
    np.testing.assert_allclose(np.asarray(plant.coriolis(jnp.asarray(x))), _C(x), rtol=1e-14, atol=1e-14)


@SETTINGS
@given(states, st.lists(st.floats(-10.0, 10.0, allow_nan=False), min_size=2, max_size=2),
       st.sampled_from([1.0, -1.0]))
def test_highest_derivative_is_F_plus_G_u(x, u, sign):
    plant = TwoLinkRobot.from_physical(*PHYSICAL, direction_sign=sign)
    x, u = jnp.asarray(x), jnp.asarray(u)
    want = np.asarray(plant.F(x)) + np.asarray(plant.G(x)) @ np.asarray(u)
    np.testing.assert_allclose(np.asarray(plant.highest_derivative(x, u)), want, rtol=1e-12, atol=1e-12)
    dx = np.asarray(plant.derivative(x, u))
    np.testing.assert_allclose(dx[[0, 2]], np.asarray(x)[[1, 3]], rtol=0, atol=0)
    np.testing.assert_allclose(dx[[1, 3]], want, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(dx, _reference_rhs(0.0, np.asarray(x), sign * np.asarray(u)), rtol=1e-11, atol=1e-11)
    np.testing.assert_allclose(np.asarray(plant.outputs(x)), np.asarray(x)[[0, 2]])


def test_open_loop_response_matches_independent_model(robot):
    u = np.array([0.5, -0.3])
    x0 = np.array([0.5, 0.0, 0.5, 0.0])
    t_eval = np.linspace(0.0, 2.0, 41)
    rhs = jax.jit(lambda x: robot.derivative(x, jnp.asarray(u)))
    sol = solve_ivp(lambda t, x: np.asarray(rhs(jnp.asarray(x))), (0.0, 2.0), x0, method="DOP853",
                    rtol=1e-11, atol=1e-11, t_eval=t_eval)
    ref = solve_ivp(_reference_rhs, (0.0, 2.0), x0, args=(u,), method="DOP853",
                    rtol=1e-11, atol=1e-11, t_eval=t_eval)
    assert sol.success and ref.success
    np.testing.assert_allclose(sol.y, ref.y, rtol=0, atol=1e-8)
    # the arm actually moves (the comparison is not of two constants)
    assert np.max(np.abs(ref.y[:, -1] - x0)) > 0.1


def test_physical_parameters_validated():
    with pytest.raises(ConfigError, match="`m1`"):
        TwoLinkRobot.from_physical(0.0, *PHYSICAL[1:])
    with pytest.raises(ConfigError, match="`Ie`"):
        TwoLinkRobot.from_physical(*PHYSICAL[:6], -0.25, 30.0)
    with pytest.raises(ConfigError, match="`direction_sign`"):
        TwoLinkRobot.from_physical(*PHYSICAL, direction_sign=2)


# --- FunctionPlant -------------------------------------------------------------------------------

def _F3(x):
    return jnp.array([x[0] * x[1], jnp.sin(x[2]), x[3] + x[5] ** 2])


def _G3(x):
    return jnp.array([[1.0 + x[0] ** 2, 0.5, 0.0], [0.0, 2.0, x[4]], [0.1, 0.0, 3.0]])


def _H3(x_tau):
    return jnp.array([x_tau[0], 2.0 * x_tau[2], -x_tau[5]])


def test_function_plant_stacks_integrator_chains():
    plant = FunctionPlant(_F3, _G3, (1, 2, 3))
    assert plant.p == 3 and plant.n_states == 6 and not plant.has_delay
    x = np.array([0.3, -1.2, 0.7, 2.0, -0.4, 1.1])
    u = np.array([1.0, -2.0, 0.5])
    F = np.array([0.3 * -1.2, np.sin(0.7), 2.0 + 1.1**2])
    G = np.array([[1.0 + 0.09, 0.5, 0.0], [0.0, 2.0, -0.4], [0.1, 0.0, 3.0]])
    y_r = F + G @ u
    # x = [y1 | y2, y2' | y3, y3', y3'']
    want = np.array([y_r[0], x[2], y_r[1], x[4], x[5], y_r[2]])
    np.testing.assert_allclose(np.asarray(plant.derivative(jnp.asarray(x), jnp.asarray(u))), want, rtol=1e-14, atol=1e-14)
    np.testing.assert_allclose(np.asarray(plant.outputs(jnp.asarray(x))), [0.3, -1.2, 2.0])

    rev = FunctionPlant(_F3, _G3, (1, 2, 3), direction_sign=-1.0)
    y_rev = F - G @ u
    want_rev = np.array([y_rev[0], x[2], y_rev[1], x[4], x[5], y_rev[2]])
    np.testing.assert_allclose(np.asarray(rev.derivative(jnp.asarray(x), jnp.asarray(u))), want_rev, rtol=1e-14, atol=1e-14)


def test_function_plant_with_delay_term():
    plant = FunctionPlant(_F3, _G3, (1, 2, 3), H_fn=_H3)
    assert plant.has_delay
    x = np.array([0.3, -1.2, 0.7, 2.0, -0.4, 1.1])
    x_tau = np.array([1.0, 2.0, 3.0, 4.0, 5.0, 6.0])
    u = np.zeros(3)
    F = np.array([0.3 * -1.2, np.sin(0.7), 2.0 + 1.1**2])
    Hv = np.array([1.0, 6.0, -6.0])
    y_r = F + Hv
    want = np.array([y_r[0], x[2], y_r[1], x[4], x[5], y_r[2]])
    got = plant.derivative(jnp.asarray(x), jnp.asarray(u), jnp.asarray(x_tau))
    np.testing.assert_allclose(np.asarray(got), want, rtol=1e-14, atol=1e-14)


@pytest.mark.parametrize("rds", [(0, 2), (2, -1), (1, 0, 3)])
def test_function_plant_invalid_relative_degree(rds):
    with pytest.raises(ConfigError, match="relative_degrees"):
        FunctionPlant(_F3, _G3, rds)
