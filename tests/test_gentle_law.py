"""Issue 30, a law gentle on the actuator: the command filter the law knows (``command_tau``), its
rate clip (``command_rate``) and the robust gain that decreases inside a layer (``k0_layer``), all
options of :class:`fuzzadapt.controllers.Modifications`, off by default.

- off: the shipped recommendation runs bit for bit as before the options existed (a digest of its
  record computed on the code of before);
- the delivered command is the filter's state and obeys the filter's exact step sample to sample,
  against a command computed here from the law's parts (eq. 32 with the z_i reading the delivered
  v_j), in the closed loop through OnlineController, which equals ``simulate``;
- the rate clip bounds every step of v, freezes the clipped channels' adaptation and leaves zeta's
  law alone;
- k0 decreases inside the layer and stays >= 0;
- bad values are ConfigErrors naming the key, through the scenario loader;
- the exported C law equals the JAX law with every option on (controllers 1 and 2).
"""

import hashlib

import jax.numpy as jnp
import numpy as np
import pytest

import fuzzadapt  # noqa: F401  (float64)
from fuzzadapt.config import build, load_scenario
from fuzzadapt.errors import ConfigError
from fuzzadapt.reference import desired_at
from fuzzadapt.simulation import simulate

from test_export import first_parting, jax_reference  # the C = JAX comparison of tests/test_export.py
from test_online import Hardware, drive  # the robot integrated outside the online controller

RECOMMENDED = "robot-deadzone-recommended-1khz"
MODS = "controller.modifications."
# sha256 of t, x, v, u, e of 0.5 s of RECOMMENDED at 1 kHz, computed on the code before issue 30
OFF_DIGEST = "36ce89c66d72ae4b34ac0d7300b72b5b1ead7bf0f7c1a687b845cd8bc3894eaa"


def _with(name, **mods):
    overrides = [f"{MODS}{k}={v}" for k, v in mods.items()]
    return build(load_scenario(name, overrides))


def _perturbed(ctrl, reference, t, amplitude):
    j = jnp.arange(ctrl.n_states, dtype=jnp.float64)
    xd = desired_at(reference, ctrl.relative_degrees, t)
    return xd + amplitude * jnp.sin(3.0 * t + j) + 0.5 * amplitude * jnp.cos(17.0 * t * (1.0 + j)), xd


def _command(ctrl, x, xd, state):
    """The law's command v_c at a sample, computed from the parts: eq. (32) with the search's gain,
    v_c_i = -gain_i (theta_i^T psi_i(z_i) + k0_i rho(S_i) + k1_i S_i), the z_i reading the delivered vf."""
    state = ctrl.held(state)
    S = ctrl.filtered_error(x, xd)
    rho = ctrl.robust(S)
    gain = -np.asarray(ctrl.direction_search().gain_of(state)) * np.ones(ctrl.p)
    vf = [state["vf"][j] for j in range(ctrl.p)]
    vc = np.zeros(ctrl.p)
    for i in reversed(range(ctrl.p)):
        psi = ctrl.approximators[i].evaluate(x, S, vf, ctrl.rule_chunk)
        b = psi.dot(state["theta"][i]) + state["k0"][i] * rho[i] + ctrl.k1[i] * S[i]
        vc[i] = gain[i] * float(b)
    return vc


def test_off_is_the_law_of_before_bit_for_bit():
    system, x0 = build(load_scenario(RECOMMENDED))
    mods = system.controller.modifications
    assert mods.command_tau is None and mods.command_rate is None and mods.k0_layer is None
    assert "vf" not in system.controller.initial_state()
    res = simulate(system, x0, t_final=0.5, dt=1e-3, record_dt=1e-3, progress=False)
    h = hashlib.sha256()
    for a in (res.t, res.x, res.v, res.u, res.e):
        h.update(np.asarray(a).tobytes())
    assert h.hexdigest() == OFF_DIGEST


def test_the_delivered_command_is_the_filter_state_in_the_closed_loop():
    from fuzzadapt.online import OnlineController

    tau = np.array([0.005, 0.01])
    scenario = load_scenario(RECOMMENDED, [f"{MODS}command_tau={tau.tolist()}"])
    system, x0 = build(scenario)
    # 150 samples (0.15 s, 15 and 30 of the filters' time constants), each judged on its own in
    # eager JAX (~30 ms a sample for the two loops below): the check is per sample, not on the length
    dt, n = scenario.simulation.dt, 150
    ctrl = OnlineController.from_scenario(scenario)
    law = ctrl.controller
    a = np.exp(-dt / tau)
    hw = Hardware(system, x0, dt)
    vs, states, xs = [], [], []
    for k in range(n):
        x = hw.read()
        states.append(dict(ctrl.state))
        xs.append(x)
        v = ctrl.step(k * dt, x)
        vs.append(v)
        hw.write(v)
    vs = np.array(vs)
    assert np.all(vs[0] == 0.0)  # vf(t0) = 0: the actuator at rest, where the unfiltered law's first v is not
    unfiltered, x0u = build(load_scenario(RECOMMENDED))
    first = unfiltered.controller(jnp.asarray(x0u), desired_at(unfiltered.reference, law.relative_degrees, 0.0),
                                  unfiltered.controller.initial_state())[0]
    assert np.all(np.abs(np.asarray(first)) > 1e-3)
    worst = 0.0
    for k in range(n - 1):
        assert np.array_equal(vs[k], np.asarray(states[k]["vf"]))  # v_k is the filter's state at sample k
        xd = desired_at(system.reference, law.relative_degrees, k * dt)
        vc = _command(law, jnp.asarray(xs[k]), xd, states[k])
        want = a * vs[k] + (1.0 - a) * vc  # the lag's exact step with v_c held over the period
        worst = max(worst, float(np.max(np.abs(vs[k + 1] - want) / np.maximum(np.abs(vc), 1.0))))
    assert worst <= 1e-12
    result = simulate(system, x0, t_final=n * dt, dt=dt, record_dt=dt, progress=False)  # the loop's v is the same
    assert result.success and np.abs(result.v[:n] - vs).max() <= 1e-12


def test_the_rate_clip_bounds_every_step_and_freezes_the_clipped_channels():
    rate = np.array([400.0, 150.0])
    system, x0 = _with("robot-deadzone-robust-1khz", command_tau=0.005, command_rate=rate.tolist())
    free, _ = _with("robot-deadzone-robust-1khz", command_tau=0.005)
    dt = 1e-3
    result = simulate(system, x0, t_final=1.0, dt=dt, record_dt=dt, progress=False)
    v = np.vstack([np.zeros((1, 2)), np.asarray(result.v)])  # from the filter's vf(t0) = 0
    assert np.all(np.abs(np.diff(v, axis=0)) <= rate * dt)
    assert np.any(np.abs(np.diff(v, axis=0)) > 0.8 * rate * dt)  # the clip acted

    ctrl, cfree = system.controller, free.controller
    state = ctrl.initial_state()
    clipped_seen, free_seen = 0, 0
    # 150 samples, each judged on its own (eager JAX, ~15 ms a sample): measured 155 clipped and 145
    # free channel-samples over them (390 and 410 over 400), seven times the 20 asked of each below
    for k in range(150):
        x, xd = _perturbed(ctrl, system.reference, k * dt, 0.3)
        _, upd = ctrl(x, xd, state)
        _, ufree = cfree(x, xd, state)  # the same law and state, the rate not clipped
        unclipped = np.asarray(ufree.rates["vf"])
        clipped = np.abs(unclipped) > rate
        assert np.array_equal(np.asarray(upd.rates["vf"]), np.clip(unclipped, -rate, rate))
        assert float(upd.rates["zeta"]) == float(ufree.rates["zeta"])  # the Nussbaum search goes on unchanged
        new = ctrl.advance(state, upd, dt)
        for i in range(ctrl.p):
            theta_old, theta_new = np.asarray(state["theta"][i].vector()), np.asarray(new["theta"][i].vector())
            if clipped[i]:
                clipped_seen += 1
                assert float(upd.rates["k0"][i]) == 0.0 and np.array_equal(theta_old, theta_new)
            else:
                free_seen += 1
                assert float(upd.rates["k0"][i]) == float(ufree.rates["k0"][i])
        state = new
    assert clipped_seen > 20 and free_seen > 20
    assert float(state["zeta"]) != 0.0


def test_k0_decreases_inside_the_layer_and_stays_nonnegative():
    layer = 0.08
    system, x0 = _with(RECOMMENDED, k0_layer=layer)
    dt = 1e-3
    result = simulate(system, x0, t_final=3.0, dt=dt, record_dt=dt, progress=False)
    assert result.success
    k0, S = np.asarray(result.signals["k0"]), np.asarray(result.S)
    assert np.all(k0 >= 0.0)
    deadzone = np.asarray(system.controller.modifications.deadzone)
    inside = (np.abs(S[:-1]) > deadzone) & (np.abs(S[:-1]) < layer) & (k0[:-1] > 0)
    assert inside.sum() > 50
    assert np.all(k0[1:][inside] < k0[:-1][inside])
    # without the layer k0 only grows (41): the same samples never decrease there
    plain, x0p = build(load_scenario(RECOMMENDED))
    k0p = np.asarray(simulate(plain, x0p, t_final=3.0, dt=dt, record_dt=dt, progress=False).signals["k0"])
    assert k0p[-1].sum() > k0[-1].sum()

    # the projection keeps k0 >= 0 where a step would go below (no k0_bound on this law)
    ctrl = _with("robot-deadzone-robust-1khz", k0_layer=0.5)[0].controller
    state = ctrl.initial_state()
    x, xd = _perturbed(ctrl, system.reference, 0.0, 0.02)
    S = np.asarray(ctrl.filtered_error(x, xd))
    assert np.all((np.abs(S) > 0.05) & (np.abs(S) < 0.5))  # inside the layer, outside the dead-zone
    _, upd = ctrl(x, xd, state)
    assert np.all(np.asarray(upd.rates["k0"]) < 0)
    assert np.all(np.asarray(ctrl.advance(state, upd, 1e-3)["k0"]) == 0.0)


@pytest.mark.parametrize("overrides, key", [
    ({"command_tau": 0.0}, "command_tau"),
    ({"command_tau": -0.01}, "command_tau"),
    ({"command_tau": [0.01]}, "command_tau"),
    ({"command_tau": [0.01, 0.01, 0.01]}, "command_tau"),
    ({"command_tau": "true"}, "command_tau"),
    ({"command_rate": 100.0}, "command_rate"),  # no filter to clip: a value the law would not use
    ({"command_tau": 0.01, "command_rate": 0.0}, "command_rate"),
    ({"command_tau": 0.01, "command_rate": [100.0]}, "command_rate"),
    ({"k0_layer": 0.0}, "k0_layer"),
    ({"k0_layer": [0.1, 0.1, 0.1]}, "k0_layer"),
    ({"k0_layer": 0.02}, "k0_layer"),  # inside the dead-zone (0.03): k0 would never decrease
])
def test_bad_values_are_refused_naming_the_key(overrides, key):
    with pytest.raises(ConfigError, match=rf"modifications\.{key}"):
        _with(RECOMMENDED, **overrides)


@pytest.mark.parametrize("name, mods", [
    (RECOMMENDED, {"command_tau": [0.005, 0.01], "command_rate": [300.0, 100.0], "k0_layer": 0.06,
                   "limit_aware": "true"}),
    ("delay-deadzone-robust", {"command_tau": 0.002, "command_rate": 150.0, "k0_layer": 0.1}),
])
def test_the_exported_c_law_equals_the_jax_law_with_the_options(name, mods, tmp_path_factory):
    from fuzzadapt.export import CompilerNotFoundError, law_parts, load_law

    overrides = [f"{MODS}{k}={v}" for k, v in mods.items()]
    if "limit_aware" in mods:
        overrides.append("conditions.u_max=[60.0, 60.0]")
    parts = law_parts(name, overrides)
    try:
        law = load_law(parts, directory=tmp_path_factory.getbasetemp() / "c-cache")
    except CompilerNotFoundError as exc:
        pytest.skip(str(exc))
    law.set_params(parts.param_values())
    law.set_state(parts.initial_state())
    samples = 3000
    t, x, out, final = jax_reference(parts, samples)(parts)
    p = parts.p
    assert not np.any(out[:, p])
    steps = np.abs(np.diff(out[:, :p], axis=0))
    rate = np.broadcast_to(np.asarray(mods["command_rate"], dtype=float), (p,))
    assert np.all(steps <= rate * parts.dt) and np.any(steps > 0.7 * rate * parts.dt)  # clipped
    v, k = law.run(t, x)
    assert k == samples
    assert first_parting(v, out[:, :p]) is None
    for c, j in zip(law.state_flats(), final):
        assert np.max(np.abs(c - j)) <= 1e-12 * max(np.max(np.abs(j)), 1e-300)


@pytest.mark.parametrize("name", ["robot-deadzone-smooth-1khz", "pendulums-deadzone-smooth-1khz-reversed"])
def test_the_shipped_gentle_laws_keep_the_amplifiers_limit_and_filter_the_command(name):
    """The shipped gentle configurations (issue 30): every command within the law's limit (the
    amplifier's, on v), the delivered command the filter's state (it moves by at most the share
    1 - exp(-dt/tau) of the gap to the clipped command, so by at most 2 * limit * that share), and
    the run bounded. 2 s at 1 kHz, as shipped."""
    scenario = load_scenario(name, ["simulation.t_final=2.0", "simulation.record_dt=1e-3"])
    system, x0 = build(scenario)
    mods = system.controller.modifications
    assert mods.limit is not None and mods.command_tau is not None and mods.k0_layer is not None
    res = simulate(system, x0, t_final=2.0, dt=1e-3, record_dt=1e-3, progress=False)
    assert res.success, res.message
    v, limit = np.asarray(res.v), np.asarray(mods.limit)
    assert np.all(np.abs(v) <= limit + 1e-12)
    share = -np.expm1(-1e-3 / np.asarray(mods.command_tau))
    assert np.all(np.abs(np.diff(v, axis=0)) <= 2 * limit * share + 1e-12)
    assert np.abs(v[0]).max() == 0.0  # the actuator starts at rest (vf(t0) = 0)
