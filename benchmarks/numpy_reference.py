"""A plain NumPy loop of the closed loop of the shipped scenario ``robot-deadzone``.

This is the baseline of ``bench_simulate.py`` and an independent cross-check of the package: it
imports nothing from ``fuzzadapt`` and is written from the paper (Section 3.1, eqs. (38)-(41);
Section 4.1, eqs. (77), (79)), the readings of ``docs/paper-notes.md`` and the sampled-data semantics
of ``docs/semantics.md``:

* at ``t_k = k dt`` (computed, never accumulated) the controller reads ``x_k`` and
  ``y_d = sin t`` (derivatives ``cos t``, ``-sin t``);
* ``S_i = lambda e_i + e_i'`` with ``e = y_d - y``;
* ``v_2`` first (fuzzy system on ``x``, 81 rules), then ``v_1`` (fuzzy system on ``[x, v_2]``,
  243 rules), each ``v_i = N(zeta) (-(theta_i . psi_i + k0_i sign S_i + k1 S_i))`` (eq. 38) with
  ``N(zeta) = cos(pi zeta / 2) exp(zeta^2)``;
* the dead-zone (79) maps ``v_k`` to ``u_k``;
* the robot (77) is integrated over ``[t_k, t_k + dt]`` by classical RK4 with ``u_k`` held;
* the controller state (theta_i, k0_i, zeta; eqs. (39)-(41)) takes one forward Euler step.

It is deliberately a readable pure-Python loop, vectorised only within a step.
"""

import math
import time

import numpy as np

__all__ = ["PARAMS", "simulate"]

# --- scenario robot-deadzone (Section 4.1 with the readings of docs/paper-notes.md) ---------------
_m1, _me, _l1, _lc1, _lce, _I1, _Ie, _delta = 1.0, 2.0, 1.0, 0.5, 0.6, 0.12, 0.25, math.radians(30.0)
PARAMS = {
    "a1": _I1 + _m1 * _lc1**2 + _Ie + _me * _lce**2 + _me * _l1**2,  # 3.34
    "a2": _Ie + _me * _lce**2,                                       # 0.97
    "a3": _me * _l1 * _lce * math.cos(_delta),                       # 1.0392
    "a4": _me * _l1 * _lce * math.sin(_delta),                       # 0.6
    "b_r": 3.0, "b_l": -2.25, "m": 2.0,                              # dead-zone (79)
    "lam": 2.0, "k1": 2.0, "gamma1": 400.0, "gamma0": 5.0, "sigma": 0.05,
    "x0": (0.5, 0.0, 0.5, 0.0),
    "x_interval": (-2.0, 2.0),
    "v2_interval": (-25.0, 25.0),
}


# --- building blocks ------------------------------------------------------------------------------
def memberships(z, lo, hi):
    """Three uniform sets on [lo, hi] (left shoulder, triangle, right shoulder), z clipped."""
    zc = min(max(z, lo), hi)
    w = 0.5 * (hi - lo)
    centres = np.array([lo, lo + w, hi])
    return np.maximum(0.0, 1.0 - np.abs(zc - centres) / w)


def basis(z, intervals):
    """Product-of-memberships fuzzy basis, first input slowest (C order); sums to 1."""
    psi = np.ones(1)
    for zj, (lo, hi) in zip(z, intervals):
        psi = np.outer(psi, memberships(zj, lo, hi)).ravel()
    return psi


def nussbaum(zeta):
    return math.cos(0.5 * math.pi * zeta) * math.exp(zeta * zeta)


def dead_zone(v, b_r, b_l, m):
    """Eq. (79) with m_r = m_l = m, elementwise."""
    return np.where(v >= b_r, m * (v - b_r), np.where(v <= b_l, m * (v - b_l), 0.0))


def robot_derivative(x, u, a1, a2, a3, a4):
    """Eq. (77): x = [q1, q1', q2, q2'], q'' = M(q2)^-1 (u - C(q, q') q')."""
    q1d, q2, q2d = x[1], x[2], x[3]
    c, s = math.cos(q2), math.sin(q2)
    m11 = a1 + 2.0 * a3 * c + 2.0 * a4 * s
    m12 = a2 + a3 * c + a4 * s
    m22 = a2
    h = a3 * s - a4 * c
    # r = u - C q'
    r1 = u[0] - (-h * q2d * q1d - h * (q1d + q2d) * q2d)
    r2 = u[1] - (h * q1d * q1d)
    det = m11 * m22 - m12 * m12
    q1dd = (m22 * r1 - m12 * r2) / det
    q2dd = (-m12 * r1 + m11 * r2) / det
    return np.array([q1d, q1dd, q2d, q2dd])


def rk4(f, x, dt):
    k1 = f(x)
    k2 = f(x + 0.5 * dt * k1)
    k3 = f(x + 0.5 * dt * k2)
    k4 = f(x + dt * k3)
    return x + (dt / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)


# --- the closed loop ------------------------------------------------------------------------------
def simulate(t_final, dt=1e-4, record_every=10, params=PARAMS):
    """Run the sampled-data loop from t = 0 to ``t_final``.

    Returns a dict of arrays recorded at steps k = 0, record_every, 2 record_every, ... <= n_steps:
    ``t`` (K,), ``x`` (K, 4) the state x_k, ``v`` and ``u`` (K, 2) computed at step k,
    ``zeta`` (K,) the Nussbaum argument at step k.
    """
    P = params
    lam, k1, g1, g0, sig = P["lam"], P["k1"], P["gamma1"], P["gamma0"], P["sigma"]
    a = (P["a1"], P["a2"], P["a3"], P["a4"])
    xi = P["x_interval"]
    iv1 = [xi, xi, xi, xi, P["v2_interval"]]
    iv2 = [xi, xi, xi, xi]

    n_steps = int(round(t_final / dt))
    x = np.array(P["x0"], dtype=float)
    theta1 = np.zeros(3**5)
    theta2 = np.zeros(3**4)
    k0 = np.zeros(2)
    zeta = 0.0

    rec = {"t": [], "x": [], "v": [], "u": [], "zeta": []}
    for k in range(n_steps + 1):
        t = k * dt
        # reference and filtered errors (y = [q1, q2])
        yd, yd_dot = math.sin(t), math.cos(t)
        e = np.array([yd - x[0], yd - x[2]])
        e_dot = np.array([yd_dot - x[1], yd_dot - x[3]])
        S = lam * e + e_dot
        sgn = np.sign(S)
        N = nussbaum(zeta)

        # v2 first (upper-triangular structure (32)), then v1 with v2 as a fuzzy input
        psi2 = basis(x, iv2)
        w2 = theta2 @ psi2 + k0[1] * sgn[1] + k1 * S[1]
        v2 = N * (-w2)
        psi1 = basis(np.append(x, v2), iv1)
        w1 = theta1 @ psi1 + k0[0] * sgn[0] + k1 * S[0]
        v1 = N * (-w1)
        v = np.array([v1, v2])

        u = dead_zone(v, P["b_r"], P["b_l"], P["m"])

        if k % record_every == 0:
            rec["t"].append(t)
            rec["x"].append(x.copy())
            rec["v"].append(v)
            rec["u"].append(u)
            rec["zeta"].append(zeta)
        if k == n_steps:
            break

        # controller state derivative, eqs. (39)-(41)
        dtheta1 = -sig * g1 * abs(S[0]) * theta1 + g1 * S[0] * psi1
        dtheta2 = -sig * g1 * abs(S[1]) * theta2 + g1 * S[1] * psi2
        dk0 = g0 * np.abs(S)
        dzeta = w1 * S[0] + w2 * S[1]

        # plant over [t_k, t_k + dt], u held; then forward Euler on the controller
        x = rk4(lambda y: robot_derivative(y, u, *a), x, dt)
        theta1 = theta1 + dt * dtheta1
        theta2 = theta2 + dt * dtheta2
        k0 = k0 + dt * dk0
        zeta = zeta + dt * dzeta

    return {name: np.array(values) for name, values in rec.items()}


if __name__ == "__main__":
    t_final, dt = 1.0, 1e-4
    start = time.perf_counter()
    out = simulate(t_final, dt)
    elapsed = time.perf_counter() - start
    n = int(round(t_final / dt))
    print(f"numpy reference, robot-deadzone, {t_final:g} s at dt = {dt:g}: {elapsed:.3f} s "
          f"({1e6 * elapsed / n:.1f} us per sample)")
    print(f"x({out['t'][-1]:g}) = {out['x'][-1]}, zeta = {out['zeta'][-1]:.6g}")
