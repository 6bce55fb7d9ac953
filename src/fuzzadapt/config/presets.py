"""Controller presets that belong to no plant: ``[controller] preset = "robust-1khz"`` (issue 21).

A preset is the set of modifications and gain rules docs/robustness.md found, written as a function
of the plant's own scales (:class:`Scales`), not as another plant's numbers:

- **fuzzy domains** from the reference and the expected state ranges: state ``x_(i,j)`` (the j-th
  derivative of output i) on ``c +- DOMAIN_FACTOR * h``, where ``[c - h, c + h]`` is the range of
  ``y_di^(j)`` over the reference's horizon, widened to hold ``x0``; the inputs ``v_j`` of the
  earlier channels (eq. 32) on ``+- V_FACTOR * v_scale_j``, where ``v_scale_j = (max |u_dj| +
  d_j*) / b_j`` is the control the reference needs at rest (``u_d = G(x_d)^-1 (y_d^(r) - F(x_d))``
  along the reference) through the actuator's decomposition (21);
- **gains from the input-gain bounds**: ``kappa = b * sqrt(sigma_min sigma_max)``, the geometric
  middle of the singular values of ``b G(x)`` over the fuzzy domain (the bounds of Lemma 1's
  region that ``fuzzadapt check`` samples), so that ``k1 = K1_RATE / kappa`` (and gamma1, gamma0
  alike) give the same loop rates on every plant; each is capped so that one sample of the loop
  stays inside what forward Euler tolerates (``k1 b sigma_max dt <= K1_DT_CAP``, ``gamma1 b
  sigma_max dt <= GAMMA1_DT_CAP``);
- **lambda from the reference's bandwidth**: ``lambda_i = LAMBDA_RATE * omega_i`` with ``omega_i =
  max |y_di'| / h_i`` (1 rad/s for ``sin t``; 1 rad/s when the reference is constant);
- **robust widths and adaptation dead-zones from the sample rate and the noise level**, in units
  of ``S_scale_i = h`` of ``y_di^(r_i - 1)`` (the half-range of the highest derivative the
  filtered error S_i carries, widened to hold x0; an offset of the reference needs no wider S; the
  output's own range, or 1, when the reference is constant): ``width = w * S_scale *
  (dt / dt0)^0.30`` and ``deadzone = d * S_scale * (dt / dt0)^0.70`` (the exponents are those of
  the two measured designs, -robust at 1e-4 s and -robust-1khz at 1e-3 s: the width doubled and the
  dead-zone grew fivefold), each at least ``NOISE_FACTOR`` times the standard deviation that the
  ``[conditions] noise_std`` puts on S_i, and at least a fixed share of the step S_i takes in one
  sample of a held input, ``b_i sigma_max v_scale_i dt`` (``STEP_DEADZONE``, ``STEP_WIDTH``; not
  for ``paper``).

The constants of each preset are the robot's recommended values divided by the robot's scales
(robot-deadzone: kappa = 2.158, S_scale = 1, omega = 1, v_scale_2 = 4.503, dt0 of the preset), so a
preset resolved on robot-deadzone gives back the shipped configuration to the rounding of the
sampled bounds (docs/design.md gives the comparison). Presets:

``paper``
    The paper's laws as written (Sign robust term, no modifications; lambda = 2, k1 = 2, gamma1 =
    400, gamma0 = 5, sigma = 0.05 on the robot) with the gains and domains scaled to the plant.
``robust``
    ``robot-deadzone-robust`` (10 kHz): tanh of width 0.1, lambda 5, k1 8, gamma1 150, adaptation
    dead-zone 0.01, zeta gain 0.01, zeta limit 1.5, zeta dead-zone 0.2 (docs/robustness.md).
``robust-1khz``
    ``robot-deadzone-robust-1khz``: as ``robust`` with width 0.2, lambda 8, gamma1 100 and
    dead-zone 0.05 at dt0 = 1e-3.

``recommended-1khz``
    ``robot-deadzone-recommended-1khz``: ``robust-1khz`` with lambda 16, adaptation dead-zone 0.03,
    the robust gain bounded (k0_bound 8) and the direction searched by hysteresis switching per
    channel (every sign pattern of D).
``smooth-1khz``
    ``robot-deadzone-smooth-1khz``, the law gentle on the actuator (issue 30, docs/compare.md): the
    recommendation with lambda 12, a command filter of ``COMMAND_TAU_SAMPLES`` sample periods
    (``modifications.command_tau``, 10 ms at 1 kHz), k0 decreasing inside a layer twice the
    adaptation dead-zone (``k0_layer``), and, where the plant file gives ``[conditions] u_max``,
    limit-aware adaptation at the command that reaches it through the actuator's decomposition
    (21), ``v_limit = (u_max + d*) / b`` (the robot: (30 + 6) / 2 = 18); without u_max no limit.
``rig-1khz``
    The recommendation on a rig that measures the positions only (issue 34, docs/measurement.md):
    ``[measurement] measure = "outputs"`` and a filtered derivative (``[estimator] kind =
    "filtered-derivative"``) where the file gives neither, the k0 layer and the limit-aware law of
    ``smooth-1khz`` without its command filter (on a rig the filter's delay adds to the
    estimator's: robot-deadzone-encoders-smooth-1khz). Lambda and the filter's time constant come
    from the position's noise ``sigma_y`` (the sensor noise and the quantisation step q, ``sqrt(
    noise_std^2 + q^2 / 12)``): the filter lags by ``T = RIG_LAG / lambda_i`` (lambda T = 0.32:
    measured on the robot's 4096-count rig, 30 s, every pattern of D, the limits reached at most
    0.8 % of the late window at lambda T = 0.32 and up to 30 % at 0.64), and lambda_i is the
    preset's or less, so that the noise the estimate puts on S_i, ``sigma_y (lambda_i +
    1 / T)^(r_i - 1)``, stays within the adaptation dead-zone (the robot's rig: sigma_y = 4.5e-4
    rad, lambda 16, T = 0.02 s; T = 0.01 s put 1.75 dead-zones of noise on S and 11-15 % of the
    late window at the limit).

Explicit values override a preset: the file that names the preset (and every file or ``--set``
above it) keeps its own controller keys; the keys of deeper ``base`` files are replaced by the
preset's (:func:`strip_managed`, called by the ``base`` merge), so a file with ``base =
"robot-deadzone"`` does not inherit the robot's domains and gains. A preset is resolved once, on
the tables as the file writes them: a sweep or a draw of a plant value afterwards leaves the
controller as resolved (a controller does not know the drawn plant).
"""

import dataclasses
import math

import numpy as np

from ..errors import ConfigError

__all__ = ["Preset", "PRESETS", "Scales", "plant_scales", "resolve", "expand", "strip_managed", "preset_names",
           "MANAGED", "DOMAIN_FACTOR", "V_FACTOR", "NOISE_FACTOR", "rig_tables", "RIG_LAG"]

DOMAIN_FACTOR = 2.0     # state domains: c +- 2 h (the robot's [-2, 2] for sin t)
V_FACTOR = 25.0 / 4.5032  # v domains: the robot's [-25, 25] for v2 over its v_scale_2 = (3.006 + 6) / 2
NOISE_FACTOR = 3.0      # a width or a dead-zone at least 3 standard deviations of the noise on S
#: the step of S_i in one sample of a held input, b_i sigma_max v_scale_i dt (robot at 1 kHz: 0.103,
#: 0.069): a dead-zone at least 0.45 of it, a width at least 1.9 of the largest (the robot's 0.05
#: and 0.2 sit just above; a plant with a larger input gain per sample gets wider ones)
STEP_DEADZONE, STEP_WIDTH = 0.45, 1.9
K1_DT_CAP = 0.25        # k1 b sigma_max dt: one sample of linear feedback (robot at 1 kHz: 0.12)
GAMMA1_DT_CAP = 2.0     # gamma1 b sigma_max dt (|psi|^2 <= 1 multiplies it; robot at 1 kHz: 1.5)
WIDTH_EXPONENT = math.log10(0.2 / 0.1)     # width ~ dt^0.30: -robust 0.1 at 1e-4, -robust-1khz 0.2 at 1e-3
DEADZONE_EXPONENT = math.log10(0.05 / 0.01)  # dead-zone ~ dt^0.70: 0.01 at 1e-4, 0.05 at 1e-3

#: the robot's scales the constants are divided by (robot-deadzone, by :func:`plant_scales`)
ROBOT_KAPPA = 2.1580  # 2 * sqrt(0.15199 * 7.6603)

#: the controller keys a preset sets (a deeper base's are dropped where a file names a preset)
MANAGED = ("lambda", "k1", "gamma1", "gamma0", "sigma", "robust", "robust_width", "fuzzy", "modifications",
           "nussbaum", "zeta0")


@dataclasses.dataclass(frozen=True)
class Preset:
    """A preset's rules: rates in 1/s (divided by kappa for a gain), widths in units of S_scale at
    the sample period ``dt0``; ``modifications`` False for the paper's laws as written."""

    name: str
    description: str
    robust: str
    lambda_rate: float   # lambda = lambda_rate * omega
    k1_rate: float       # k1 = k1_rate / kappa
    gamma1_rate: float   # gamma1 = gamma1_rate / kappa
    gamma0_rate: float   # gamma0 = gamma0_rate / kappa
    sigma: float         # sigma-modification rate of (40), 1/s: plant-free
    width: float         # robust width in units of S_scale at dt0
    dt0: float
    deadzone: float = 0.0         # adaptation dead-zone in units of S_scale at dt0
    zeta_gain: float = 1.0
    zeta_limit: float = math.inf
    zeta_deadzone: float = 0.0    # in units of S_scale
    modifications: bool = True
    scaled_by_dt: bool = True     # widths and dead-zones follow the sample rate (not the paper's)
    capped: bool = True           # the per-sample caps on k1 and gamma1 (not the paper's laws as written)
    switching: dict | None = None  # a hysteresis-switching direction search (direction_search, switch_*)
    k0_bound_rate: float = math.inf  # k0_bound = k0_bound_rate / kappa, as k1 (inf: no projection)
    gentle: bool = False  # the command filter, the k0 layer and limit-aware adaptation at the plant's u_max
    rig: bool = False     # positions only: the estimator, lambda from the noise, the k0 layer, limit-aware


PRESETS = {
    "paper": Preset(
        "paper", "the paper's laws as written (Example 1's gains, Sign robust term, no modifications)",
        robust="sign", lambda_rate=2.0, k1_rate=2.0 * ROBOT_KAPPA, gamma1_rate=400.0 * ROBOT_KAPPA,
        gamma0_rate=5.0 * ROBOT_KAPPA, sigma=0.05, width=0.01, dt0=1e-4, modifications=False, scaled_by_dt=False,
        capped=False),
    "robust": Preset(
        "robust", "robot-deadzone-robust (10 kHz): the recommended set of docs/robustness.md",
        robust="tanh", lambda_rate=5.0, k1_rate=8.0 * ROBOT_KAPPA, gamma1_rate=150.0 * ROBOT_KAPPA,
        gamma0_rate=5.0 * ROBOT_KAPPA, sigma=0.05, width=0.1, dt0=1e-4, deadzone=0.01, zeta_gain=0.01,
        zeta_limit=1.5, zeta_deadzone=0.2),
    "robust-1khz": Preset(
        "robust-1khz", "robot-deadzone-robust-1khz: the recommended set for 1 kHz sampling",
        robust="tanh", lambda_rate=8.0, k1_rate=8.0 * ROBOT_KAPPA, gamma1_rate=100.0 * ROBOT_KAPPA,
        gamma0_rate=5.0 * ROBOT_KAPPA, sigma=0.05, width=0.2, dt0=1e-3, deadzone=0.05, zeta_gain=0.01,
        zeta_limit=1.5, zeta_deadzone=0.2),
    "recommended-1khz": Preset(
        "recommended-1khz", "robot-deadzone-recommended-1khz: the 1 kHz recommendation, a direction search "
        "switched per channel (every sign pattern of D) and a bounded robust gain",
        robust="tanh", lambda_rate=16.0, k1_rate=8.0 * ROBOT_KAPPA, gamma1_rate=100.0 * ROBOT_KAPPA,
        gamma0_rate=5.0 * ROBOT_KAPPA, sigma=0.05, width=0.2, dt0=1e-3, deadzone=0.03, zeta_gain=0.01,
        zeta_limit=1.5, zeta_deadzone=0.2, k0_bound_rate=8.0 * ROBOT_KAPPA,
        switching={"direction_search": "hysteresis-channels", "switch_gain": 3.0, "switch_dwell": 0.002,
                   "switch_ratio": 2.0, "switch_reset": True}),
}
PRESETS["smooth-1khz"] = dataclasses.replace(
    PRESETS["recommended-1khz"], name="smooth-1khz", lambda_rate=12.0, gentle=True,
    description="robot-deadzone-smooth-1khz: the recommendation gentle on the actuator (lambda 12, a command "
                "filter, a k0 layer, limit-aware at the plant's u_max)")
PRESETS["rig-1khz"] = dataclasses.replace(
    PRESETS["recommended-1khz"], name="rig-1khz", rig=True,
    description="the recommendation on positions only: a filtered derivative and lambda from the noise, a k0 "
                "layer, limit-aware at the plant's u_max")

#: rules in all past which a preset reduces the paper's structure, and the systems it reduces: those
#: of more than REDUCED_ABOVE rules (:func:`_fuzzy_tables`; design.md warns past the same count)
PRESET_RULES = 4096
REDUCED_ABOVE = 729
#: the gentle preset's command filter: tau = this many sample periods (10 ms at 1 kHz: 5 ms cut the
#: chattering ~7x, 10 ms ~12x, 20 ms lost the reversed robot's tracking; docs/compare.md)
COMMAND_TAU_SAMPLES = 10
#: the gentle preset's k0 layer over the adaptation dead-zone (a layer must exceed it)
K0_LAYER_RATIO = 2.0
#: the rig preset's estimator lag: lambda_i T_i (the robot's 4096-count rig at 1 kHz, 30 s, every
#: pattern of D: 0.16-0.32 bounded and off the limits; 0.64 at the limits up to 30 % of the late window)
RIG_LAG = 0.32


def preset_names():
    """The presets' names."""
    return tuple(PRESETS)


@dataclasses.dataclass(frozen=True)
class Scales:
    """A plant's scales, what a preset is a function of (every array per output unless said).

    ``centers``/``halves``: per state, the middle and half-range of the desired state over the
    reference's horizon (widened to hold x0); ``omega``: the reference's bandwidth; ``s_scale``:
    the size of S_i; ``v_scale``: the control the reference needs at rest, in v; ``sigma_min``,
    ``sigma_max``: the extreme singular values of G(x) over the state domain; ``b``: the actuator
    slopes of (21); ``kappa``: ``mean(b) sqrt(sigma_min sigma_max)``; ``noise_s``: the standard
    deviation the sensor noise puts on S_i (with the preset's lambda); ``dt``: the sample period;
    ``v_limit``: where the file gives ``[conditions] u_max``, the command at which the actuator's
    output reaches it through the decomposition (21), ``(u_max + d*) / b`` (else None);
    ``output_noise``: per output, the standard deviation of the measured position, the noise and
    the quantisation of ``[measurement] resolution`` q together, ``sqrt(noise^2 + q^2 / 12)``.
    """

    p: int
    relative_degrees: tuple
    centers: tuple
    halves: tuple
    omega: tuple
    s_scale: tuple
    v_scale: tuple
    sigma_min: float
    sigma_max: float
    b: tuple
    kappa: float
    noise_std: tuple  # per state (0 where none)
    dt: float
    horizon: float
    v_limit: tuple | None = None  # per input: the command v at which u reaches [conditions] u_max
    output_noise: tuple = ()  # per output: the position's noise, sqrt(noise_std^2 + q^2 / 12) with q the resolution

    def domain(self, k):
        """The interval ``[lo, hi]`` of state entry ``k`` (0-based)."""
        c, h = self.centers[k], self.halves[k]
        return [c - DOMAIN_FACTOR * h, c + DOMAIN_FACTOR * h]

    def noise_on_s(self, lam):
        """The standard deviation of S_i = sum_j C(r-1, j) lam_i^(r-1-j) e_i^(j) from the noise on x."""
        out, k = [], 0
        for i, r in enumerate(self.relative_degrees):
            var = sum((math.comb(r - 1, j) * lam[i] ** (r - 1 - j) * self.noise_std[k + j]) ** 2 for j in range(r))
            out.append(math.sqrt(var))
            k += r
        return out

    def as_dict(self):
        """The scales as plain numbers (for design.md and the tests)."""
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}


_PLACEHOLDER = {"kind": "nussbaum", "lambda": 1.0, "k1": 1.0, "gamma1": 1.0, "gamma0": 1.0, "sigma": 0.0,
                "fuzzy": [{"inputs": ["x1"], "intervals": [[-1.0, 1.0]]}]}


def _parts(data, label):
    """The validated scenario (with a placeholder controller) and the plant, actuator and reference
    objects of ``data``'s tables."""
    from .builders import Context
    from .registry import kind_of
    from .scenario import parse_scenario

    tables = {k: v for k, v in data.items() if k != "controller"} | {"controller": dict(_PLACEHOLDER)}
    measurement = tables.get("measurement")
    if isinstance(measurement, dict) and measurement.get("measure") == "outputs" and "estimator" not in tables:
        tables["estimator"] = {"kind": "filtered-derivative", "T": 1.0}  # the rig preset gives the real one
    scenario = parse_scenario(tables, label)
    plant = kind_of("plant", scenario.plant).build(scenario.plant, None)
    ctx = Context(p=plant.p, relative_degrees=tuple(plant.relative_degrees), x0=tuple(scenario.plant.x0),
                  plant_spec=scenario.plant, conditions_spec=scenario.conditions)
    actuator = kind_of("actuator", scenario.actuator).build(scenario.actuator, ctx)
    reference = kind_of("reference", scenario.reference).build(scenario.reference, ctx)
    return scenario, plant, actuator, reference


def plant_scales(data, label="scenario", *, dt=None, samples=2048, seed=0):
    """The :class:`Scales` of a scenario's raw tables (its controller table is not read). ``dt``:
    the sample period (default the file's ``simulation.dt``). The reference is sampled on 2001
    points over ``[0, max(t_final, 20)]`` s; G on ``samples`` seeded uniform states of the domain
    and at x0. A ConfigError names the key of a bad table or the reason the scales are not finite."""
    from .. import _jax  # noqa: F401  (float64)
    import jax
    import jax.numpy as jnp

    from ..reference import derivatives, desired_state
    from ..tracking import offsets

    scenario, plant, actuator, reference = _parts(data, label)
    rd = tuple(int(r) for r in plant.relative_degrees)
    p, n = len(rd), sum(rd)
    dt = float(scenario.simulation.dt if dt is None else dt)
    horizon = max(float(scenario.simulation.t_final), 20.0)
    ts = jnp.linspace(0.0, horizon, 2001)
    order = max(rd)
    R = np.asarray(jax.jit(jax.vmap(lambda t: derivatives(reference, t, order)))(ts))  # (T, order + 1, p)
    if not np.all(np.isfinite(R)):
        raise ConfigError(f"{label}: controller.preset: the reference or its derivatives are not finite")
    x0 = np.asarray(scenario.plant.x0, dtype=float)
    centers, halves, omega, s_scale = [], [], [], []
    k = 0
    for i, r in enumerate(rd):
        lo0, hi0 = R[:, 0, i].min(), R[:, 0, i].max()
        out_half = max((hi0 - lo0) / 2, abs(x0[k] - (hi0 + lo0) / 2))
        for j in range(r):
            lo, hi = R[:, j, i].min(), R[:, j, i].max()
            c = (lo + hi) / 2
            h = max((hi - lo) / 2, abs(x0[k + j] - c))
            if h <= 0:  # a constant reference met by x0: the output's own range, or 1
                h = out_half if out_half > 0 else 1.0
            centers.append(float(c))
            halves.append(float(h))
        h_out = max((hi0 - lo0) / 2, 0.0)
        rate = float(np.abs(R[:, 1, i]).max()) if order >= 1 else 0.0
        omega.append(float(rate / h_out) if h_out > 0 and rate > 0 else 1.0)
        s_scale.append(halves[k + r - 1])  # the half-range of y_di^(r_i - 1): an offset needs no wider S
        k += r
    box_lo = np.array([c - DOMAIN_FACTOR * h for c, h in zip(centers, halves)])
    box_hi = np.array([c + DOMAIN_FACTOR * h for c, h in zip(centers, halves)])
    X = np.random.default_rng(seed).uniform(box_lo, box_hi, size=(samples, n))
    X = np.vstack([x0[None, :], X])
    G = np.asarray(jax.jit(jax.vmap(plant.G))(jnp.asarray(X)))
    if not np.all(np.isfinite(G)):
        raise ConfigError(f"{label}: controller.preset: G(x) is not finite in the fuzzy domain "
                          f"{[[float(a), float(b)] for a, b in zip(box_lo, box_hi)]}")
    sv = np.linalg.svd(G, compute_uv=False)
    s_min, s_max = float(sv.min()), float(sv.max())
    if not s_min > 0:
        raise ConfigError(f"{label}: controller.preset: G(x) is singular in the fuzzy domain (smallest singular "
                          f"value {s_min:.3g}): run `fuzzadapt check`")
    try:
        dec = actuator.decomposition()
    except ConfigError as exc:
        raise ConfigError(f"{label}: controller.preset: the actuator has no decomposition (21): {exc}") from None
    b = np.broadcast_to(np.asarray(dec.b, dtype=float), (p,))
    d_star = np.broadcast_to(np.asarray(dec.d_star, dtype=float), (p,))

    def ideal(t):
        xd, yr = desired_state(derivatives(reference, t, order), rd)
        return jnp.linalg.solve(plant.G(xd), yr - plant.F(xd))

    if plant.has_delay:
        u_max = np.zeros(p)  # the delayed term is not known here: the domain comes from the gains alone
        U = None
    else:
        U = np.asarray(jax.jit(jax.vmap(ideal))(ts))
        u_max = np.abs(U).max(axis=0) if np.all(np.isfinite(U)) else np.zeros(p)
    v_scale = tuple(float((u_max[i] + d_star[i]) / b[i]) if (u_max[i] + d_star[i]) > 0 else 1.0 for i in range(p))
    noise = np.zeros(n)
    cond = scenario.conditions
    if cond is not None and cond.noise_std is not None:
        std = np.atleast_1d(np.asarray(cond.noise_std, dtype=float))
        if std.size == 1:
            noise[:] = std[0]
        elif std.size == n:
            noise[:] = std
        elif std.size == p:  # measured outputs: the noise on the positions (derivatives come filtered)
            k = 0
            for i, r in enumerate(rd):
                noise[k] = std[i]
                k += r
    positions = [noise[k] for k in offsets(rd)]
    resolution = (np.zeros(p) if scenario.measurement is None or scenario.measurement.resolution is None
                  else np.broadcast_to(np.asarray(scenario.measurement.resolution, dtype=float), (p,)))
    output_noise = tuple(float(math.sqrt(a ** 2 + q ** 2 / 12.0)) for a, q in zip(positions, resolution))
    v_limit = None
    if cond is not None and cond.u_max is not None:
        limits = np.broadcast_to(np.asarray(cond.u_max, dtype=float), (p,))
        v_limit = tuple(float((limits[i] + d_star[i]) / b[i]) for i in range(p))
    return Scales(p=p, relative_degrees=rd, centers=tuple(centers), halves=tuple(halves), omega=tuple(omega),
                  s_scale=tuple(s_scale), v_scale=v_scale, sigma_min=s_min, sigma_max=s_max,
                  b=tuple(float(x) for x in b), kappa=float(np.mean(b)) * math.sqrt(s_min * s_max),
                  noise_std=tuple(float(x) for x in noise), dt=dt, horizon=horizon, v_limit=v_limit,
                  output_noise=output_noise)


def _round(x):
    """``x`` to 4 significant digits (the scales are sampled: the robot's 2 comes out 1.9999987)."""
    return float(f"{float(x):.4g}")


def _fuzzy_tables(scales):
    """The paper's structure of the fuzzy systems (Example 1): theta_i^T psi_i over the whole state
    and the controls v_(i+1), ..., v_p computed before v_i (eq. 32), 3 sets per input.

    A structure that grows as 3^(n + p - 1) is reduced past :data:`PRESET_RULES` rules in all (a
    quadrotor's attitude, n = 6 and p = 3: 6561 + 2187 + 729): each system of more than
    :data:`REDUCED_ABOVE` rules keeps 3 sets on its own channel's states and 2 (the two shoulders:
    a multilinear interpolation) on every other input (576 + 288 + 729 on the quadrotor). The
    shipped two-output plants and the three-output arm-belt (3159) keep the paper's structure."""
    from ..tracking import offsets

    n = sum(scales.relative_degrees)
    tables = []
    for i in range(scales.p):
        inputs = [f"x{k + 1}" for k in range(n)] + [f"v{j + 1}" for j in range(i + 1, scales.p)]
        intervals = [scales.domain(k) for k in range(n)]
        intervals += [[-V_FACTOR * scales.v_scale[j], V_FACTOR * scales.v_scale[j]] for j in range(i + 1, scales.p)]
        tables.append({"inputs": inputs, "intervals": [[_round(a), _round(b)] for a, b in intervals], "sets": 3})
    if sum(3 ** len(t["inputs"]) for t in tables) > PRESET_RULES:
        starts = offsets(scales.relative_degrees)
        for i, table in enumerate(tables):
            if 3 ** len(table["inputs"]) > REDUCED_ABOVE:
                own = {f"x{k + 1}" for k in range(starts[i], starts[i] + scales.relative_degrees[i])}
                table["sets"] = [3 if name in own else 2 for name in table["inputs"]]
    return tables


def resolve(name, scales):
    """The controller keys of preset ``name`` for a plant of :class:`Scales` ``scales`` (a dict in
    a scenario's ``[controller]`` spelling)."""
    if name not in PRESETS:
        from .validation import did_you_mean

        raise ConfigError(f"controller.preset: unknown preset `{name}` (one of {', '.join(PRESETS)})"
                          f"{did_you_mean(name, PRESETS)}")
    pre = PRESETS[name]
    p, kappa, dt = scales.p, scales.kappa, scales.dt
    loop = max(scales.b) * scales.sigma_max * dt  # b sigma_max dt: one sample of the input gain
    lam = [_round(pre.lambda_rate * w) for w in scales.omega]
    if pre.rig:
        lam = [_round(x) for x in _rig_lambda(pre, scales, lam)]
    cap_k1, cap_gamma1 = (K1_DT_CAP / loop, GAMMA1_DT_CAP / loop) if pre.capped else (math.inf, math.inf)
    k1 = _round(min(pre.k1_rate / kappa, cap_k1))
    gamma1 = _round(min(pre.gamma1_rate / kappa, cap_gamma1))
    gamma0 = _round(pre.gamma0_rate / kappa)
    ratio, step = _dt_ratio(pre, scales), _steps(pre, scales)
    noise_s = scales.noise_on_s(lam)
    s_mid = math.exp(sum(math.log(s) for s in scales.s_scale) / p)  # one width for all channels
    width = _round(max(pre.width * s_mid * ratio ** WIDTH_EXPONENT, NOISE_FACTOR * max(noise_s),
                       STEP_WIDTH * max(step)))
    out = {"nussbaum": "N3", "zeta0": 0.0, "lambda": lam, "k1": [k1] * p, "gamma1": [gamma1] * p,
           "gamma0": [gamma0] * p, "sigma": [pre.sigma] * p, "robust": pre.robust, "robust_width": width,
           "fuzzy": _fuzzy_tables(scales)}
    if pre.modifications:
        deadzone = [_round(max(base, NOISE_FACTOR * ns)) for base, ns in zip(_base_deadzone(pre, scales), noise_s)]
        out["modifications"] = {"deadzone": deadzone, "zeta_gain": pre.zeta_gain, "zeta_limit": pre.zeta_limit,
                                "zeta_deadzone": _round(max(pre.zeta_deadzone * s_mid, 2 * NOISE_FACTOR * max(noise_s)))}
        if pre.k0_bound_rate != math.inf:
            out["modifications"]["k0_bound"] = _round(pre.k0_bound_rate / kappa)
        if pre.switching is not None:
            out["modifications"] |= dict(pre.switching)
        if pre.gentle:
            out["modifications"] |= {"command_tau": [_round(COMMAND_TAU_SAMPLES * dt)] * p}
        if pre.gentle or pre.rig:
            out["modifications"] |= {"k0_layer": [_round(K0_LAYER_RATIO * d) for d in deadzone]}
            if scales.v_limit is not None:
                out["modifications"] |= {"limit_aware": True, "limit": [_round(v) for v in scales.v_limit]}
    return out


def _dt_ratio(pre, scales):
    """``dt / dt0``, what the preset's widths and dead-zones are scaled by (1 where they are not)."""
    return scales.dt / pre.dt0 if pre.scaled_by_dt else 1.0


def _steps(pre, scales):
    """Per channel, the step S_i takes in one sample of a held input, ``b_i sigma_max v_scale_i dt``
    (0 for the uncapped ``paper``)."""
    if not pre.capped:
        return [0.0] * scales.p
    return [b * scales.sigma_max * v * scales.dt for b, v in zip(scales.b, scales.v_scale)]


def _base_deadzone(pre, scales):
    """The adaptation dead-zone of each channel before the noise floor (in S_i's units): the
    preset's at its dt0 scaled to dt, at least :data:`STEP_DEADZONE` of one sample's step of S_i."""
    ratio = _dt_ratio(pre, scales)
    return [max(pre.deadzone * s * ratio ** DEADZONE_EXPONENT, STEP_DEADZONE * st)
            for s, st in zip(scales.s_scale, _steps(pre, scales))]


def _rig_lambda(pre, scales, lam):
    """The rig preset's lambda_i: the preset's ``lam`` or less, so that ``sigma_y (lambda_i + 1 /
    T_i)^(r_i - 1)`` with ``T_i = RIG_LAG / lambda_i`` (the noise the filtered derivative puts on
    S_i) is within the dead-zone (module docstring); an output of relative degree 1 needs no
    estimate and keeps the preset's."""
    out = []
    for i, (r, sigma, dz) in enumerate(zip(scales.relative_degrees, scales.output_noise, _base_deadzone(pre, scales))):
        if r == 1 or sigma <= 0.0:
            out.append(lam[i])
            continue
        out.append(min(lam[i], (dz / sigma) ** (1.0 / (r - 1)) / (1.0 + 1.0 / RIG_LAG)))
    return out


def rig_tables(name, scales, controller):
    """The tables besides ``[controller]`` that preset ``name`` sets: for ``rig-1khz``, ``measurement.measure
    = "outputs"`` and a filtered derivative of time constant ``T_i = RIG_LAG / lambda_i`` (the
    resolved ``controller``'s lambda; 1 for an output of relative degree 1, which it does not
    differentiate); for any other preset nothing."""
    if not PRESETS[name].rig:
        return {}
    T = [_round(RIG_LAG / lam) if r > 1 else 1.0 for lam, r in zip(controller["lambda"], scales.relative_degrees)]
    return {"measurement": {"measure": "outputs"}, "estimator": {"kind": "filtered-derivative", "T": T}}


def _fill(explicit, resolved):
    """``resolved`` with every key of ``explicit`` kept (tables merged key by key)."""
    out = dict(resolved)
    for key, value in explicit.items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = _fill(value, out[key])
        else:
            out[key] = value
    return out


def strip_managed(controller):
    """A deeper base's ``[controller]`` table without the keys a preset sets (what the ``base`` merge
    keeps below a file that names a preset: its kind and any key no preset sets)."""
    return {k: v for k, v in controller.items() if k not in MANAGED}


def expand(data, label="scenario", *, dt=None, scales=None):
    """The tables ``data`` with ``[controller] preset`` resolved: the preset's keys filled in where
    the controller table has none (explicit values win), ``preset`` removed. Tables without a
    preset are returned as they are. ``scales``: the plant's :class:`Scales` when already computed
    (default: :func:`plant_scales` of ``data``). Errors name ``controller.preset``."""
    controller = data.get("controller")
    if not isinstance(controller, dict) or "preset" not in controller:
        return data
    name = controller["preset"]
    if not isinstance(name, str):
        raise ConfigError(f"{label}: controller.preset: a preset is named by a string (one of "
                          f"{', '.join(PRESETS)}), got {name!r}")
    kind = controller.get("kind", "nussbaum")
    if kind != "nussbaum":
        raise ConfigError(f"{label}: controller.preset: presets are for controller 1 (kind = \"nussbaum\"), "
                          f"not kind = \"{kind}\"")
    if name not in PRESETS:
        try:
            resolve(name, None)
        except ConfigError as exc:
            raise ConfigError(f"{label}: {exc}") from None
    scales = plant_scales(data, label, dt=dt) if scales is None else scales
    explicit = {k: v for k, v in controller.items() if k != "preset"}
    resolved = _fill(explicit, {"kind": "nussbaum"} | resolve(name, scales))
    out = dict(data) | {"controller": resolved}
    for key, table in rig_tables(name, scales, resolved).items():  # the file's own keys win here too
        own = data.get(key)
        if key == "estimator" and (isinstance(own, dict) or out["measurement"].get("measure") != "outputs"):
            continue  # an estimator the file chose is kept whole (its kind decides its keys); none for the state
        out[key] = _fill(own if isinstance(own, dict) else {}, table)
    return out
