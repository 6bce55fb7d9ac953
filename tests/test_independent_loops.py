"""The closed loops of Examples 1 and 2 written again in plain NumPy, against ``simulate``.

Nothing of the library's mathematics is imported here: the plants (77) and (81), the dead-zone
(79), the fuzzy basis (Section 4: three uniform sets, product inference), the Nussbaum function
N3, the filtered error (5), the laws (38)-(41) and (63)-(68) and the delay history are written
from the paper, the readings of ``docs/paper-notes.md`` and the sampled-data semantics of
``docs/semantics.md`` ("Sampled-data semantics", "Delayed states"):

* ``t_k = k dt``; at ``t_k`` the controller reads ``x_k`` and ``y_d = sin t`` with its derivative;
* ``v_p, ..., v_1`` in that order (eq. 32): ``v_2`` first, then ``v_1`` with ``v_2`` as a fuzzy input;
* the dead-zone maps ``v_k`` to ``u_k``; the plant is integrated over ``[t_k, t_(k+1)]`` by
  classical RK4 with ``u_k`` held; the controller state takes one forward Euler step;
* Example 2: ``x_i(t - tau_i(t))`` is read at each RK4 stage time ``t_k + c dt`` (c = 0, 1/2, 1;
  the two midpoint stages share one read) from the stored steps by cubic Hermite interpolation
  (``x_j``, the right slope at ``t_j`` = the first RK4 stage of step j, the left slope at
  ``t_(j+1)`` = its last stage); a time at or after ``t_k`` (a delay shorter than the stage offset)
  is extrapolated from ``x_k`` with the step's first stage, stage 1 with slope 0; before 0 the
  constant initial function x(0).

Only the scenarios are read through the library (``load_scenario``: their values, so that a change
of a shipped value changes both sides) and ``simulate`` runs the library's side.

Agreement, on the 1 ms record over 0.5 s at dt = 1e-4 (5000 steps): the state to 1e-12 absolute
(|x| stays below 2), v and the recorded adaptive signals (zeta, k0, k2, |theta|, |W|) to 1e-12
relative to the largest magnitude of each signal (floor 1; |v| reaches 26 in Example 1, 44 in
Example 2). Measured: x within 3e-15, v within 2.5e-15 of its largest magnitude, the others within
1e-15. Leaving out any single term of the laws moves x by 0.06 or more; leaving out a slope term
of the history interpolation moves it by 1.6e-7 (short delays) to 1.4e-3 (sub-step delays).
"""

import math

import numpy as np
import pytest

import fuzzadapt  # noqa: F401  (float64)
from fuzzadapt.config import build, load_scenario, merge_tables, parse_scenario, scenario_data
from fuzzadapt.simulation import simulate

T_FINAL, DT, RECORD_DT = 0.5, 1.0e-4, 1.0e-3
TOL = 1e-12


def vec(value, p=2):
    """A scenario value (a number or a list) as a float vector of length p."""
    return np.broadcast_to(np.asarray(value, dtype=float), (p,)).copy()


# --- the paper's pieces in plain NumPy ------------------------------------------------------------

def memberships(z, lo, hi):
    """Rows: the three sets of each input on [lo, hi] (Section 4): left shoulder (1 up to lo, 0 from
    the midpoint), triangle (feet lo and hi), right shoulder; the input saturated to [lo, hi]."""
    z = np.clip(z, lo, hi)
    c, w = 0.5 * (lo + hi), 0.5 * (hi - lo)
    left = np.where(z < c, (c - z) / w, 0.0)
    middle = np.where(z < c, (z - lo) / w, (hi - z) / w)
    right = np.where(z > c, (z - c) / w, 0.0)
    return np.stack([left, middle, right], axis=1)


def fuzzy_basis(z, lo, hi):
    """psi(z): products of one set per input, first input slowest (rule order of the theta vector);
    the sets of each input sum to one, so the centre-average denominator is 1."""
    mu = memberships(z, lo, hi)
    psi = mu[0]
    for row in mu[1:]:
        psi = np.outer(psi, row).ravel()
    return psi


class Fuzzy:
    """A fuzzy system's inputs (``x<k>``, ``v<j>``) and intervals, from the scenario."""

    def __init__(self, spec):
        assert spec.sets == 3 or spec.sets == [3] * len(spec.inputs)  # Section 4: three sets each
        self.inputs = [(name[0], int(name[1:]) - 1) for name in spec.inputs]
        self.lo = np.array([a for a, _ in spec.intervals])
        self.hi = np.array([b for _, b in spec.intervals])
        self.size = 3 ** len(self.inputs)

    def __call__(self, x, v):
        z = np.array([x[j] if kind == "x" else v[j] for kind, j in self.inputs])
        return fuzzy_basis(z, self.lo, self.hi)


def nussbaum_n3(zeta):
    """N(zeta) = cos(pi zeta / 2) exp(zeta^2) (Section 2.3)."""
    return math.cos(0.5 * math.pi * zeta) * math.exp(zeta * zeta)


def dead_zone(v, b_r, b_l, m_r, m_l):
    """Eq. (79), channel by channel."""
    return np.where(v >= b_r, m_r * (v - b_r), np.where(v <= b_l, m_l * (v - b_l), 0.0))


def filtered_error(x, t, ref, lam):
    """S_i = lambda_i e_i + e_i' (eq. 5 with r_i = 2), e = y_d - y, y_d = offset + A sin(w t + phase)."""
    arg = ref["omega"] * t + ref["phase"]
    yd = ref["offset"] + ref["amplitude"] * np.sin(arg)
    yd_dot = ref["amplitude"] * ref["omega"] * np.cos(arg)
    e = yd - x[[0, 2]]
    e_dot = yd_dot - x[[1, 3]]
    return lam * e + e_dot


def robot_rhs(x, u, a, direction):
    """Eq. (77): q'' = M(q2)^-1 (u - C(q, q') q'), state [q1, q1', q2, q2'] (G -> direction * G)."""
    a1, a2, a3, a4 = a
    dq1, q2, dq2 = x[1], x[2], x[3]
    cq, sq = math.cos(q2), math.sin(q2)
    m11 = a1 + 2.0 * a3 * cq + 2.0 * a4 * sq
    m12 = a2 + a3 * cq + a4 * sq
    m22 = a2
    h = a3 * sq - a4 * cq
    r1 = direction * u[0] - (-h * dq2 * dq1 - h * (dq1 + dq2) * dq2)
    r2 = direction * u[1] - h * dq1 * dq1
    det = m11 * m22 - m12 * m12
    return np.array([dq1, (m22 * r1 - m12 * r2) / det, dq2, (-m12 * r1 + m11 * r2) / det])


def academic_rhs(x, u, x_tau, direction):
    """Eq. (81); x_tau = [x11(t - tau1), x12(t - tau1), x21(t - tau2), x22(t - tau2)]."""
    x11, x12, x21, x22 = x
    g = direction
    return np.array([
        x12,
        x21 - 0.3 * math.sin(x11 * x12) + x12**2 + g * (2.0 + math.cos(x11)) * u[0] + g * (1.0 + x21**2) * u[1]
        + 0.2 * x_tau[0] * math.sin(x_tau[0]),
        x22,
        x22**2 + x11 + x12**2 - g * u[0] + g * (1.0 + x21**2) * u[1] + 0.3 * x_tau[2],
    ])


class History:
    """Every completed step j: x_j, its right slope at t_j and its left slope at t_(j+1)."""

    def __init__(self, n_steps, n, phi, dt):
        self.x = np.empty((n_steps + 1, n))
        self.right = np.empty((n_steps + 1, n))
        self.left = np.empty((n_steps + 1, n))
        self.phi, self.dt = phi, dt

    def store(self, j, x, right, left):
        self.x[j], self.right[j], self.left[j] = x, right, left

    def at(self, position, k, x_k, slope_k):
        """The state at t = position * dt, while stepping from t_k (position in steps)."""
        if position < 0:
            return self.phi
        j = math.floor(position)
        if j >= k:  # at or after t_k: ahead of what is stored
            return x_k + (position - k) * self.dt * slope_k
        s = position - j
        x_next = x_k if j + 1 == k else self.x[j + 1]
        h00, h10 = 2 * s**3 - 3 * s**2 + 1, s**3 - 2 * s**2 + s
        h01, h11 = -2 * s**3 + 3 * s**2, s**3 - s**2
        return (h00 * self.x[j] + h10 * self.dt * self.right[j] + h01 * x_next + h11 * self.dt * self.left[j])


def settings(spec):
    """Values shared by both examples, read from the parsed scenario."""
    c, a, r = spec.controller, spec.actuator, spec.reference
    assert c.nussbaum == "N3" and c.robust == "sign"
    mods = c.modifications.model_dump()
    # the reference implements the paper's laws only: every modification at its default (off), and
    # those that it would otherwise have to implement named
    assert mods == type(c.modifications)().model_dump(), "the reference implements the paper's laws only"
    assert {k: mods[k] for k in ("deadzone", "leak_k0", "leak_k2", "leak_zeta", "zeta_gain", "zeta_deadzone",
                                 "theta_bound", "zeta_limit", "k0_bound", "limit_aware", "limit",
                                 "direction_search")} == dict(
        deadzone=0.0, leak_k0=0.0, leak_k2=0.0, leak_zeta=0.0, zeta_gain=1.0, zeta_deadzone=0.0,
        theta_bound=math.inf, zeta_limit=math.inf, k0_bound=math.inf, limit_aware=False, limit=None,
        direction_search="nussbaum")
    assert a.kind == "dead-zone"
    return dict(
        lam=vec(c.lam), k1=vec(c.k1), gamma1=vec(c.gamma1), gamma0=vec(c.gamma0), sigma=vec(c.sigma),
        zeta0=float(c.zeta0), fuzzy=[Fuzzy(f) for f in c.fuzzy],
        dz=dict(b_r=vec(a.b_r), b_l=vec(a.b_l), m_r=vec(a.m_r), m_l=vec(a.m_l)),
        ref={k: vec(getattr(r, k)) for k in ("amplitude", "omega", "phase", "offset")},
        x0=np.array(spec.plant.x0, dtype=float), direction=float(spec.plant.direction),
    )


def _record(rec, t, x, v, zeta, k0, k2, theta, W):
    rec["t"].append(t)
    rec["x"].append(x.copy())
    rec["v"].append(v.copy())
    rec["zeta"].append(zeta)
    rec["k0"].append(k0.copy())
    rec["k2"].append(k2.copy())
    rec["theta_norm"].append([np.linalg.norm(th) for th in theta])
    rec["W_norm"].append([np.linalg.norm(w) for w in W])


# --- Example 1: robot (77), dead-zone (79), controller 1 (38)-(41) ----------------------------------

def example_1(spec, t_final=T_FINAL, dt=DT, record_every=10):
    P = settings(spec)
    pl = spec.plant
    assert spec.controller.kind == "nussbaum" and pl.kind == "two-link-robot"
    d = math.radians(pl.delta_e_deg)
    a = (pl.I1 + pl.m1 * pl.lc1**2 + pl.Ie + pl.me * pl.lce**2 + pl.me * pl.l1**2,  # Section 4.1
         pl.Ie + pl.me * pl.lce**2, pl.me * pl.l1 * pl.lce * math.cos(d), pl.me * pl.l1 * pl.lce * math.sin(d))
    lam, k1, g1, g0, sig = P["lam"], P["k1"], P["gamma1"], P["gamma0"], P["sigma"]
    fz = P["fuzzy"]

    x = P["x0"].copy()
    theta = [np.zeros(f.size) for f in fz]
    k0, zeta = np.zeros(2), P["zeta0"]
    rec = {n: [] for n in ("t", "x", "v", "zeta", "k0", "k2", "theta_norm", "W_norm")}
    n_steps = int(round(t_final / dt))
    for k in range(n_steps + 1):
        t = k * dt
        S = filtered_error(x, t, P["ref"], lam)
        N = nussbaum_n3(zeta)
        v, bracket, psi = np.zeros(2), np.zeros(2), [None, None]
        for i in (1, 0):  # v_2 first (eq. 32)
            psi[i] = fz[i](x, v)
            bracket[i] = theta[i] @ psi[i] + k0[i] * np.sign(S[i]) + k1[i] * S[i]
            v[i] = N * -bracket[i]  # (38)
        u = dead_zone(v, **P["dz"])
        if k % record_every == 0:
            _record(rec, t, x, v, zeta, k0, np.zeros(0), theta, [])
        if k == n_steps:
            break
        dzeta = float(np.sum(bracket * S))  # (39)
        dtheta = [-sig[i] * g1[i] * abs(S[i]) * theta[i] + g1[i] * S[i] * psi[i] for i in range(2)]  # (40)
        dk0 = g0 * np.abs(S)  # (41)

        def f(y):
            return robot_rhs(y, u, a, P["direction"])

        s1 = f(x)
        s2 = f(x + 0.5 * dt * s1)
        s3 = f(x + 0.5 * dt * s2)
        s4 = f(x + dt * s3)
        x = x + (dt / 6.0) * (s1 + 2 * s2 + 2 * s3 + s4)
        theta = [theta[i] + dt * dtheta[i] for i in range(2)]
        k0 = k0 + dt * dk0
        zeta = zeta + dt * dzeta
    return {n: np.array(val) for n, val in rec.items()}


# --- Example 2: academic plant (81), delays, dead-zone, controller 2 (63)-(68) ----------------------

def example_2(spec, t_final=T_FINAL, dt=DT, record_every=10):
    P = settings(spec)
    c, dl = spec.controller, spec.delay
    assert c.kind == "delay" and spec.plant.kind == "academic-delay" and dl.kind == "sinusoidal"
    lam, k1, g1, g0, sig = P["lam"], P["k1"], P["gamma1"], P["gamma0"], P["sigma"]
    g2, g3, delta = vec(c.gamma2), vec(c.gamma3), vec(c.delta)
    fz, rho = P["fuzzy"], [Fuzzy(f) for f in c.rho_fuzzy]
    tau_mean, tau_amp, tau_omega, tau_phase = (vec(getattr(dl, n)) for n in ("mean", "amplitude", "omega", "phase"))

    def tau(s):
        return tau_mean + tau_amp * np.sin(tau_omega * s + tau_phase)

    n_steps = int(round(t_final / dt))
    x = P["x0"].copy()
    hist = History(n_steps, 4, P["x0"].copy(), dt)  # constant initial function phi = x(0)
    theta = [np.zeros(f.size) for f in fz]
    W = [np.zeros(f.size) for f in rho]
    k0, k2, zeta = np.zeros(2), np.zeros(2), P["zeta0"]
    rec = {n: [] for n in ("t", "x", "v", "zeta", "k0", "k2", "theta_norm", "W_norm")}

    def delayed(k, t, c, slope):
        """[x_1(s_1), x_2(s_2)] with s_i = t_k + c dt - tau_i(t_k + c dt), in steps."""
        positions = k + c - tau(t + c * dt) / dt
        first = hist.at(positions[0], k, x, slope)
        second = hist.at(positions[1], k, x, slope)
        return np.concatenate([first[0:2], second[2:4]])

    for k in range(n_steps + 1):
        t = k * dt
        S = filtered_error(x, t, P["ref"], lam)
        N = nussbaum_n3(zeta)
        phi = [f(x, None) for f in rho]
        rho_hat = np.array([W[i] @ phi[i] for i in range(2)])
        v, bracket, psi = np.zeros(2), np.zeros(2), [None, None]
        for i in (1, 0):
            psi[i] = fz[i](x, v)
            bracket[i] = (theta[i] @ psi[i] + (k0[i] + rho_hat[i]) * np.sign(S[i]) + (k1[i] + k2[i]) * S[i])
            v[i] = N * -bracket[i]  # (63)
        u = dead_zone(v, **P["dz"])
        if k % record_every == 0:
            _record(rec, t, x, v, zeta, k0, k2, theta, W)
        if k == n_steps:
            break
        dzeta = float(np.sum(bracket * S))  # (64)
        dtheta = [-sig[i] * g1[i] * abs(S[i]) * theta[i] + g1[i] * S[i] * psi[i] for i in range(2)]  # (65)
        dW = [-delta[i] * g3[i] * abs(S[i]) * W[i] + g3[i] * abs(S[i]) * phi[i] for i in range(2)]  # (66)
        dk0 = g0 * np.abs(S)  # (67)
        dk2 = g2 * S**2  # (68), read with gamma_2i (docs/paper-notes.md, Law 68)

        def f(y, y_tau):
            return academic_rhs(y, u, y_tau, P["direction"])

        s1 = f(x, delayed(k, t, 0.0, np.zeros(4)))
        mid = delayed(k, t, 0.5, s1)
        s2 = f(x + 0.5 * dt * s1, mid)
        s3 = f(x + 0.5 * dt * s2, mid)
        s4 = f(x + dt * s3, delayed(k, t, 1.0, s1))
        hist.store(k, x, s1, s4)
        x = x + (dt / 6.0) * (s1 + 2 * s2 + 2 * s3 + s4)
        theta = [theta[i] + dt * dtheta[i] for i in range(2)]
        W = [W[i] + dt * dW[i] for i in range(2)]
        k0, k2 = k0 + dt * dk0, k2 + dt * dk2
        zeta = zeta + dt * dzeta
    return {n: np.array(val) for n, val in rec.items()}


# --- the comparisons -------------------------------------------------------------------------------

def library(spec):
    loop, x0 = build(spec)
    return simulate(loop, x0, t_final=T_FINAL, dt=DT, record_dt=RECORD_DT)


def disagreement(ours, result):
    """Largest |difference| per signal; x absolute, the others relative to the signal's scale."""
    theirs = {"x": result.x, "v": result.v} | {n: result.signals[n] for n in ("zeta", "k0", "k2", "theta_norm", "W_norm")
                                               if n in result.signals}
    out = {}
    for name, b in theirs.items():
        a = ours[name].reshape(b.shape)
        scale = 1.0 if name == "x" else max(1.0, float(np.abs(b).max()))
        out[name] = float(np.abs(a - b).max()) / scale
    return out


def check(ours, result):
    assert result.success, result.message
    np.testing.assert_array_equal(result.t, ours["t"])
    worst = disagreement(ours, result)
    assert set(worst) >= {"x", "v", "zeta", "k0", "theta_norm"}
    assert all(value <= TOL for value in worst.values()), worst
    return worst


def test_example_1_robot_deadzone_controller_1():
    spec = load_scenario("robot-deadzone")
    ours = example_1(spec)
    # the loop does something over these 0.5 s: the errors move, the gains adapt, zeta leaves 0
    assert np.abs(ours["v"]).max() > 5.0 and abs(ours["zeta"][-1]) > 0.05 and np.all(ours["k0"][-1] > 0)
    check(ours, library(spec))


def _delay_variant(tau_mean, tau_amplitude):
    data, label = scenario_data("delay-deadzone")
    data["delay"] = merge_tables(data["delay"], {"mean": tau_mean, "amplitude": tau_amplitude})
    return parse_scenario(data, label)


@pytest.mark.parametrize("variant", ["shipped", "short", "sub-step"])
def test_example_2_delay_deadzone_controller_2(variant):
    """shipped: tau_i >= 1 s, so over 0.5 s every delayed read is the initial function;
    short: tau = 0.1 + 0.05 sin(t + phase_i), read by Hermite interpolation from t = 0.1 s on, and
    the library's ring buffer (1503 rows) wraps three times; sub-step: tau = (0.3 + 0.1 sin) dt,
    shorter than the stage offsets, read ahead of the stored steps."""
    spec = {"shipped": lambda: load_scenario("delay-deadzone"),
            "short": lambda: _delay_variant([0.1, 0.1], [0.05, 0.05]),
            "sub-step": lambda: _delay_variant([0.3 * DT, 0.3 * DT], [0.1 * DT, 0.1 * DT])}[variant]()
    ours = example_2(spec)
    assert np.abs(ours["v"]).max() > 5.0 and abs(ours["zeta"][-1]) > 0.05 and np.all(ours["k2"][-1] > 0)
    assert np.all(ours["W_norm"][-1] > 0)
    check(ours, library(spec))
