"""The delay history inside the sampled-data loop against independent truths.

- x'(t) = -x(t - 1), phi = 1: exact solution by the method of steps (piecewise polynomials with
  rational coefficients), values at t = 2, 3, 5, 10 and the observed order of convergence.
- x'(t) = -2 x + sin(x(t - tau(t))) + cos t with tau = 1 + 0.5 sin t: agreement with jitcdde.
"""

import warnings
from fractions import Fraction

import jax.numpy as jnp
import numpy as np
import pytest

import fuzzadapt  # noqa: F401  (float64)
from fuzzadapt.actuators import IdealActuator
from fuzzadapt.controllers import OpenLoop
from fuzzadapt.delays import (ConstantHistory, DelayWarning, FunctionDelay, FunctionHistory, SinusoidalDelay,
                              check_delays)
from fuzzadapt.errors import ConfigError
from fuzzadapt.plants import FunctionPlant
from fuzzadapt.reference import Sinusoid
from fuzzadapt.simulation import ClosedLoop, simulate
from fuzzadapt.simulation import history


def _zero_F(x):
    return jnp.zeros(1)


def _zero_G(x):
    return jnp.zeros((1, 1))


def _minus_delayed(x_tau):
    return -x_tau[:1]


def _unit_delay(t):
    return jnp.ones(1)


def _scalar_loop(H, delay, phi_value=1.0, history_fn=None):
    plant = FunctionPlant(_zero_F, _zero_G, (1,), H_fn=H)
    phi = ConstantHistory([phi_value]) if history_fn is None else FunctionHistory(history_fn)
    return ClosedLoop(plant, IdealActuator(1), OpenLoop([0.0], (1,)), Sinusoid(0.0, 0.0, 0.0, 0.0, size=1),
                      delay, phi)


def _poly_eval(coeffs, t):
    return sum(c * t**k for k, c in enumerate(coeffs))


def _poly_integrate(coeffs):
    return [Fraction(0)] + [c / (k + 1) for k, c in enumerate(coeffs)]


def _poly_shift(coeffs, a):
    """Coefficients of p(t - a)."""
    out = [Fraction(0)] * len(coeffs)
    from math import comb
    for k, c in enumerate(coeffs):
        for j in range(k + 1):
            out[j] += c * comb(k, j) * (-a) ** (k - j)
    return out


def exact_unit_delay(T):
    """x(T) for x' = -x(t - 1), x = 1 on [-1, 0], by the method of steps, exactly."""
    piece = [Fraction(1)]  # x on [-1, 0]
    x_at = Fraction(1)
    k = 0
    while True:
        # on [k, k+1]: x(t) = x(k) - int_k^t x_prev(s - 1) ds
        integrand = _poly_shift(piece, 1)
        prim = _poly_integrate(integrand)
        new = [-c for c in prim]
        new[0] += x_at + _poly_eval(prim, k)
        piece = new
        if T <= k + 1:
            return _poly_eval(piece, Fraction(T))
        x_at = _poly_eval(piece, k + 1)
        k += 1


def test_exact_solution_helper_matches_known_values():
    assert exact_unit_delay(2) == Fraction(-1, 2)
    assert exact_unit_delay(3) == Fraction(-1, 6)
    assert exact_unit_delay(5) == Fraction(19, 120)
    assert abs(float(exact_unit_delay(10)) - 0.0202411265) < 1e-10


def _value_at(result, T):
    k = int(np.argmin(np.abs(result.t - T)))
    assert abs(result.t[k] - T) < 1e-12
    return float(result.x[k, 0])


def test_unit_delay_exact_values_at_dt_1e3():
    loop = _scalar_loop(_minus_delayed, FunctionDelay(_unit_delay))
    r = simulate(loop, [1.0], t_final=10.0, dt=1e-3, record_dt=1e-3)
    assert r.success
    for T in (2, 3, 5, 10):
        assert abs(_value_at(r, T) - float(exact_unit_delay(T))) <= 1e-6


def test_unit_delay_order_of_convergence():
    loop = _scalar_loop(_minus_delayed, FunctionDelay(_unit_delay))
    exact = float(exact_unit_delay(10))
    errors = []
    for dt in (1e-2, 5e-3, 2.5e-3):
        r = simulate(loop, [1.0], t_final=10.0, dt=dt, record_dt=dt)
        errors.append(abs(_value_at(r, 10.0) - exact))
        # on [1, 3] the solution is a polynomial of degree <= 3: RK4 + cubic Hermite are exact
        assert abs(_value_at(r, 2.0) + 0.5) < 1e-13
        assert abs(_value_at(r, 3.0) + 1.0 / 6.0) < 1e-13
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all(orders >= 3.0), (errors, orders)


def test_time_varying_delay_agrees_with_jitcdde():
    import symengine  # test extras: jitcdde, symengine (its dependency) and sympy (for generate_lambdas)
    # x' = -2x + sin(x(t - tau(t))) + cos t. The plant class is autonomous, so the forcing cos t
    # comes from two more states s' = c, c' = -s (s = sin t, c = cos t):
    # state [x, s, c], x' = -2x + sin(x_tau) + c.
    from fuzzadapt.plants.base import PlantMixin
    from fuzzadapt._pytree import pytree_dataclass, static

    @pytree_dataclass
    class Forced(PlantMixin):
        relative_degrees: tuple = static(default=(1, 1, 1))
        has_delay = True

        def F(self, x):
            return jnp.stack([-2.0 * x[0] + x[2], x[2], -x[1]])

        def G(self, x):
            return jnp.zeros((3, 3))

        def H(self, x_tau):
            return jnp.stack([jnp.sin(x_tau[0]), 0.0, 0.0])

    def tau(t):
        d = 1.0 + 0.5 * jnp.sin(t)
        return jnp.stack([d, d, d])

    phi0 = 0.5
    loop = ClosedLoop(Forced(), IdealActuator(3), OpenLoop([0.0, 0.0, 0.0], (1, 1, 1)),
                      Sinusoid(0.0, 0.0, 0.0, 0.0, size=3), FunctionDelay(tau),
                      ConstantHistory([phi0, 0.0, 1.0]))
    r = simulate(loop, [phi0, 0.0, 1.0], t_final=10.0, dt=1e-3, record_dt=1e-3)
    assert r.success
    ours = _value_at(r, 10.0)

    from jitcdde import jitcdde as DDE, t, y
    dde = DDE([-2 * y(0) + symengine.sin(y(0, t - 1 - 0.5 * symengine.sin(t))) + symengine.cos(t)],
              max_delay=1.5, verbose=False)
    dde.constant_past([phi0], time=0.0)
    dde.generate_lambdas()
    dde.set_integration_parameters(atol=1e-13, rtol=1e-13, first_step=1e-5, max_step=1e-2)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        # past the first propagated discontinuity, fixed steps. The step sets the reference's error
        # (first order in it, from the discontinuity): measured -0.43523021254 at 1e-5, 1.1e-8 away
        # at 5e-5 (2.8e-9 at 2e-5), two orders below the 1e-6 judged here; 5e-5 costs a fifth of
        # 1e-5's time (160 000 Python-level steps took 8 s)
        dde.integrate_blindly(1.6, 5e-5)
        theirs = float(dde.integrate(10.0)[0])
    assert abs(ours - theirs) <= 1e-6, (ours, theirs)


def _linear_history(t):
    return jnp.stack([1.0 + t])


def test_function_history_is_used_before_t0():
    # x' = -x(t - 1) with phi(t) = 1 + t on [-1, 0]: on [0, 1], x(t) = 1 - int_0^t s ds = 1 - t^2 / 2
    loop = _scalar_loop(_minus_delayed, FunctionDelay(_unit_delay), history_fn=_linear_history)
    r = simulate(loop, [1.0], t_final=1.0, dt=1e-2, record_dt=1e-2)
    assert np.abs(r.x[:, 0] - (1.0 - r.t**2 / 2)).max() < 1e-12


def _tiny_delay(t):
    return jnp.full(1, 3e-4)


def exact_short_delay(t, eps):
    """x' = -x(t - eps), x = 1 on [-eps, 0], for t >= 30 eps (to far below rounding).

    By the Laplace transform, X(s) = (1 - (1 - exp(-s eps)) / s) / (s + exp(-s eps)). Its
    dominant pole is s = -a with a = exp(a eps) (a = 1 + eps + ...), residue 1 / (a (1 - eps a));
    every other pole has real part below -ln(1 / eps) / eps (about -2.7e4 for eps = 3e-4), so
    x(t) = exp(-a t) / (a (1 - eps a)) up to exp(-2.7e4 t).
    """
    from scipy.optimize import brentq

    a = brentq(lambda a: a - np.exp(a * eps), 0.5, 2.0, xtol=1e-15, rtol=1e-15)
    return np.exp(-a * t) / (a * (1.0 - eps * a))


def test_delay_shorter_than_a_step():
    # tau = 0.3 dt: the stages at t_k + dt/2 and t_k + dt read ahead of the last stored step, from
    # x_k and its slope (the first RK4 stage). Measured error 2.2e-8 at dt = 1e-3 (3.3e-9 at
    # 5e-4); extrapolating without the slope gives 9e-5, and exp(-t) (the undelayed equation) is
    # 8e-5 away at t = 2.
    loop = _scalar_loop(_minus_delayed, FunctionDelay(_tiny_delay))
    r = simulate(loop, [1.0], t_final=2.0, dt=1e-3, record_dt=1e-3)
    late = r.t >= 0.01
    assert np.abs(r.x[late, 0] - exact_short_delay(r.t[late], 3e-4)).max() < 1e-7


def test_history_memory_is_bounded_by_the_longest_delay():
    assert history.history_size(1.5, 1e-4) == 15003
    loop = _scalar_loop(_minus_delayed, FunctionDelay(_unit_delay))
    from fuzzadapt.simulation.driver import initial_carry
    carry = initial_carry(loop, jnp.ones(1), 0.0, 1e-3, 100.0)
    assert carry["history"].shape == (1004, 3, 1)  # independent of the 100 s horizon


def test_negative_delay_is_an_error():
    with pytest.raises(ConfigError, match=r"tau_2.*negative"):
        check_delays(SinusoidalDelay([1.0, 0.2], [0.0, 0.5], 1.0, 0.0), 0.0, 10.0, 1e-3)


def test_fast_delay_warns_naming_subsystem_and_time():
    with pytest.warns(DelayWarning, match=r"tau_1\(t\).*derivative.*t = "):
        check_delays(SinusoidalDelay([2.0, 1.0], [1.5, 0.1], [1.0, 1.0], 0.0), 0.0, 10.0, 1e-3)


def test_paper_delays_satisfy_assumption_8():
    with warnings.catch_warnings():
        warnings.simplefilter("error", DelayWarning)
        tau_max = check_delays(SinusoidalDelay([1.0, 1.0], [0.5, 0.5], [1.0, 1.0], [0.0, np.pi / 2]), 0.0, 10.0, 1e-3)
    assert tau_max == pytest.approx(1.5)
