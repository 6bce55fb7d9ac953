"""The tables of a scenario file as pydantic models: one model per section and per ``kind``.

Each model forbids unknown keys and checks ranges, so an error names the key. Which model serves
which ``kind`` is said in :mod:`.registry`; the whole file is :class:`~.scenario.Scenario`.

The models are strict about types: a number is not taken for a flag (``paper = 1``), a string not
for a number (``sets = "3"``), a flag not for a number or a direction (``direction = true``); a
whole number is taken where a float is meant (``dt = 1``), as TOML writes it.
"""

import math
import re
from typing import Annotated, Literal, Union

from pydantic import BaseModel, BeforeValidator, ConfigDict, Field, Strict, model_validator

__all__ = [
    "Model", "Vector", "Simulation",
    "TwoLinkRobotPlant", "AcademicDelayPlant", "EquationsPlantSpec", "PythonPlant",
    "ExpressionReference", "ExpressionDelaySpec", "ExpressionHistorySpec",
    "DeadZoneActuator", "BacklashActuator",
    "SinusoidReference", "SinusoidalDelaySpec", "ConstantHistorySpec", "ConditionsSpec",
    "Fuzzy", "ModificationsSpec", "NussbaumControllerSpec", "KnownDirectionControllerSpec", "DelayControllerSpec",
]

Vector = Union[float, list[float]]


def _exactly(*allowed):
    """A before-validator: the value must be one of the ints ``allowed`` and an int (``Literal``
    alone takes ``true`` for 1 and ``1.0`` for 1)."""
    def check(value):
        if type(value) is not int or value not in allowed:
            raise ValueError(f"must be {' or '.join(map(str, allowed))} (a whole number), got {value!r}")
        return value
    return check


def _signs(value):
    """A before-validator: ``1``, ``-1`` or a non-empty list of them (whole numbers)."""
    entries = value if isinstance(value, list) else [value]
    if not entries or any(type(v) is not int or v not in (1, -1) for v in entries):
        raise ValueError(f"must be 1, -1 or a list of signs 1/-1, one per input of G (a whole number each), "
                         f"got {value!r}")
    return value


#: a plant's control direction: one sign for every input, or a list of one sign per input (Lemma
#: 1's D of the signed plant is D diag(d): :func:`fuzzadapt.plants.base.direction_field`).
Signs = Annotated[Union[int, list[int]], BeforeValidator(_signs)]

#: ``[lo, hi]``: TOML writes an array, which a strict tuple would refuse.
Interval = Annotated[tuple[float, float], Strict(False)]

def _ranged_params(table):
    """A before-validator of a ``params`` table: an entry may be ``{ value = v, range = [lo, hi] }``
    (the value the scenario runs with, and the range ``fuzzadapt design`` draws it from: issue 21),
    taken as its value once the range is checked to be numbers, ``lo < hi``, holding the value."""
    if not isinstance(table, dict):
        return table

    def number(x):
        return type(x) in (int, float) and math.isfinite(x)

    out = {}
    for name, entry in table.items():
        if isinstance(entry, dict):
            if set(entry) != {"value", "range"}:
                raise ValueError(f"`{name}`: a param with a range is {{ value = ..., range = [low, high] }}, got the "
                                 f"keys {sorted(entry)}")
            value, rng = entry["value"], entry["range"]
            if not number(value):
                raise ValueError(f"`{name}.value`: must be a finite number, got {value!r}")
            if not (isinstance(rng, list) and len(rng) == 2 and all(number(r) for r in rng) and rng[0] < rng[1]):
                raise ValueError(f"`{name}.range`: must be [low, high], two numbers with low < high, got {rng!r}")
            if not rng[0] <= value <= rng[1]:
                raise ValueError(f"`{name}.range` = [{rng[0]:g}, {rng[1]:g}] excludes its value {value:g}")
            entry = float(value)
        out[name] = entry
    return out


#: ``params = { a = 0.5, m = { value = 1.39, range = [1.2, 1.6] } }``: named numbers the expressions of
#: a table use (the name rules of :mod:`fuzzadapt.expressions.names`); an entry with a range runs with
#: its value (:func:`_ranged_params`). Their values are pytree leaves, so a sweep, a draw or a tuning of
#: ``<section>.params.<name>`` re-uses the compiled loop.
Params = Annotated[dict[str, float], BeforeValidator(_ranged_params)]

_FACTORY = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*(\.[A-Za-z_][A-Za-z0-9_]*)*:[A-Za-z_][A-Za-z0-9_]*$")


class Model(BaseModel):
    """Frozen, unknown keys forbidden, strict types (a whole number still counts as a float)."""

    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False, strict=True)


class Simulation(Model):
    t_final: float = Field(10.0, gt=0)
    dt: float = Field(1.0e-4, gt=0)
    record_dt: float | None = Field(None, gt=0)


# --- plants --------------------------------------------------------------------------------------

class PlantSpec(Model):
    direction: Signs = 1
    x0: list[float]


class TwoLinkRobotPlant(PlantSpec):
    """Example 1, eq. (77), from the link masses, lengths and inertias of Section 4.1."""

    kind: Literal["two-link-robot"]
    m1: float = Field(gt=0)
    me: float = Field(gt=0)
    l1: float = Field(gt=0)
    lc1: float = Field(gt=0)
    lce: float = Field(gt=0)
    I1: float = Field(gt=0)
    Ie: float = Field(gt=0)
    delta_e_deg: float


class AcademicDelayPlant(PlantSpec):
    """Example 2, eq. (81)."""

    kind: Literal["academic-delay"]


class EquationsPlantSpec(PlantSpec):
    """A plant written as expressions (:class:`fuzzadapt.plants.EquationsPlant`): one chain of
    state names per output, named params, F (p), G (p x p) and optionally H (p) of the delayed
    states ``<name>_tau``."""

    kind: Literal["equations"]
    states: list[list[str]]
    params: Params = {}
    F: list[Union[str, float]]
    G: list[list[Union[str, float]]]
    H: list[Union[str, float]] | None = None


class PythonPlant(PlantSpec):
    """A plant object made by a Python function ``module:function(direction=...)``."""

    kind: Literal["python"]
    factory: str = Field(pattern=_FACTORY.pattern, max_length=500,
                         description="module:function, a plant factory (see fuzzadapt.plants.plant_factory)")


# --- actuators -----------------------------------------------------------------------------------

class DeadZoneActuator(Model):
    """Eq. (79)."""

    kind: Literal["dead-zone"]
    b_r: Vector
    b_l: Vector
    m_r: Vector
    m_l: Vector


class BacklashActuator(Model):
    """Eq. (80)."""

    kind: Literal["backlash"]
    a: Vector
    c: Vector
    h: Vector
    u0: Vector = 0.0


# --- references, delays, initial functions ------------------------------------------------------

class SinusoidReference(Model):
    kind: Literal["sinusoid"]
    amplitude: Vector = 1.0
    omega: Vector = 1.0
    phase: Vector = 0.0
    offset: Vector = 0.0


class ExpressionReference(Model):
    """``y = ["sin(t)", ...]``: one expression of ``t`` and the ``params`` per output; derivatives
    by autodiff."""

    kind: Literal["expression"]
    params: Params = {}
    y: list[Union[str, float]]


class ExpressionDelaySpec(Model):
    """``tau = ["1 + a * sin(t)", ...]``: one expression of ``t`` and the ``params`` per output.
    ``tau_max``, optional: an upper bound on every tau_i(t) (Assumption 8's tau_i*) that sizes the
    delay history, so that runs varying the params share one compiled loop; a delay above it is
    refused."""

    kind: Literal["expression"]
    params: Params = {}
    tau: list[Union[str, float]]
    tau_max: float | None = Field(None, ge=0)


class ExpressionHistorySpec(Model):
    """``phi = [...]``: phi(t) for t <= t0, one expression of ``t`` and the ``params`` per state."""

    kind: Literal["expression"]
    params: Params = {}
    phi: list[Union[str, float]]


class SinusoidalDelaySpec(Model):
    kind: Literal["sinusoidal"]
    mean: Vector
    amplitude: Vector = 0.0
    omega: Vector = 1.0
    phase: Vector = 0.0


class ConstantHistorySpec(Model):
    """phi(t) = x0 before t0 (the default)."""

    kind: Literal["constant"]


# --- real-world conditions (all optional) -------------------------------------------------------

class ConditionsSpec(Model):
    """``[conditions]``: sensor noise, a disturbance torque, saturation, a computation delay.
    ``params`` are the disturbance's: named numbers its expressions of ``t`` use."""

    noise_std: Vector | None = None
    seed: int = Field(0, ge=0, lt=2**32)
    params: Params = {}
    disturbance: list[Union[str, float]] | None = None
    u_max: Vector | None = None
    compute_delay: Annotated[Literal[0, 1], BeforeValidator(_exactly(0, 1))] = 0
    rate_max: Vector | None = None  # issue 18: |v_k - v_(k-1)| <= rate_max dt (config/measurement_schema.py)


# --- units (optional, for figures) ----------------------------------------------------------------

class UnitsSpec(Model):
    """``[units]``: the units figures write on their axes: ``time`` (default s), ``states`` (one
    per state, in the order of x; an output y_i takes its first state's), ``inputs`` (one per
    input v_i, u_i)."""

    time: str = "s"
    states: list[str] | None = None
    inputs: list[str] | None = None


# --- controllers ---------------------------------------------------------------------------------

class Fuzzy(Model):
    inputs: list[str] = Field(min_length=1)
    intervals: list[Interval]
    sets: int | list[int] = 3

    @model_validator(mode="after")
    def _lengths(self):
        if len(self.intervals) != len(self.inputs):
            raise ValueError(f"`intervals` needs one [lo, hi] per input ({len(self.inputs)}), got {len(self.intervals)}")
        return self


#: what an option calls for in ``fuzzadapt cite`` (:func:`fuzzadapt.config.registry.citations`): keys
#: of :data:`fuzzadapt.outputs.citation.REFERENCES`, for any value that turns the option on (a
#: tuple) or for some values (a dict)
_SIGMA = {"cite": ("ioannou1983", "ioannou1996")}
_PROJECTION = {"cite": ("ioannou1996",)}
_LIMIT_AWARE = {"cite": ("astrom1989", "karason1994")}
_COMMAND_FILTER = {"cite": ("farrell2009",)}


class ModificationsSpec(Model):
    deadzone: Vector = Field(0.0, description="adaptation dead-zone on |S_i| (Peterson & Narendra 1982; Ioannou & "
                                              "Sun 1996, Sec. 8.5.4)",
                             json_schema_extra={"cite": ("peterson1982", "ioannou1996")})
    leak_k0: Vector = Field(0.0, description="sigma-modification of k0 (Ioannou & Kokotovic 1983; Ioannou & Sun "
                                             "1996, Sec. 8.5.2)", json_schema_extra=_SIGMA)
    leak_k2: Vector = Field(0.0, description="sigma-modification of k2 (Ioannou & Kokotovic 1983; Ioannou & Sun "
                                             "1996, Sec. 8.5.2)", json_schema_extra=_SIGMA)
    leak_zeta: float = Field(0.0, ge=0, description="sigma-modification of zeta (Ioannou & Kokotovic 1983; Ioannou "
                                                    "& Sun 1996, Sec. 8.5.2)", json_schema_extra=_SIGMA)
    zeta_gain: float = Field(1.0, gt=0)
    zeta_deadzone: float = Field(0.0, ge=0)
    theta_bound: float = Field(math.inf, gt=0, description="projection of theta_i and W_i onto a ball (Ioannou & "
                                                           "Sun 1996, Sec. 8.5.5)", json_schema_extra=_PROJECTION)
    # issue 17: projection of k0 (and k2) onto [0, k0_bound]
    k0_bound: float = Field(math.inf, gt=0, description="projection of k0_i and k2_i onto [0, k0_bound] (Ioannou & "
                                                        "Sun 1996, Sec. 8.5.5)", json_schema_extra=_PROJECTION)
    zeta_limit: float = Field(math.inf, gt=0, description="projection of zeta onto |zeta| <= zeta_limit (Ioannou & "
                                                          "Sun 1996, Sec. 8.5.5)", json_schema_extra=_PROJECTION)
    # issue 18: the law's limit, `limit` or [conditions] u_max (controllers/modifications.py)
    limit_aware: bool = Field(False, description="limit-aware adaptation, conditional integration (Astrom & "
                                                 "Rundqwist 1989; Karason & Annaswamy 1994)",
                              json_schema_extra=_LIMIT_AWARE)
    limit: Vector | None = Field(None, description="the law's limit: limit-aware adaptation (Astrom & Rundqwist "
                                                   "1989; Karason & Annaswamy 1994)", json_schema_extra=_LIMIT_AWARE)
    # issue 30: a law gentle on the actuator (controllers/modifications.py), each off (None) by default
    command_tau: Vector | None = Field(None, description="a command filter the law knows, tau_i vf_i' = v_c_i - "
                                                         "vf_i, its state the command delivered (command-filtered "
                                                         "backstepping: Farrell, Polycarpou, Sharma & Dong 2009)",
                                       json_schema_extra=_COMMAND_FILTER)
    command_rate: Vector | None = Field(None, description="the command filter's rate clipped to +-command_rate, the "
                                                          "adaptation frozen while it is (needs command_tau; "
                                                          "Farrell et al. 2009)", json_schema_extra=_COMMAND_FILTER)
    k0_layer: Vector | None = Field(None, description="k0_i' = gamma0_i |S_i| sign(|S_i| - k0_layer_i) (and k2's "
                                                      "likewise), k0 >= 0: a robust gain that decreases inside the "
                                                      "layer (Plestan, Shtessel, Bregeault & Poznyak 2010)",
                                    json_schema_extra={"cite": ("plestan2010",)})
    # issue 17: the hysteresis-switching direction search instead of N(zeta), one sign for every channel;
    # issue 29: a sign per channel, switched per channel or over the 2^p patterns (controllers/search.py)
    direction_search: Literal["nussbaum", "hysteresis", "hysteresis-channels", "hysteresis-patterns"] = Field(
        "nussbaum", description="the direction search: N(zeta), or hysteresis switching (Middleton et al. 1988; Morse, "
                                "Mayne & Goodwin 1992; Fu & Barmish 1986; Hespanha, Liberzon & Morse 2003) of one "
                                "sign for every channel (hysteresis), of a sign per channel (hysteresis-channels) or "
                                "over the 2^p sign patterns (hysteresis-patterns)",
        json_schema_extra={"cite": {kind: ("middleton1988", "morse1992", "fu1986", "hespanha2003")
                                    for kind in ("hysteresis", "hysteresis-channels", "hysteresis-patterns")}})
    switch_gain: float = Field(1.0, gt=0)
    switch_ratio: float = Field(2.0, gt=1)
    switch_growth: float = Field(2.0, ge=1)
    switch_dwell: float = Field(0.002, ge=0)
    switch_floor: float = Field(0.5, gt=0)
    switch_initial: Signs = 1         # one sign, or one per channel for the per-channel searches
    switch_reset: bool = False


class ControllerSpec(Model):
    """What the three controllers share."""

    model_config = ConfigDict(extra="forbid", frozen=True, populate_by_name=True, allow_inf_nan=False, strict=True)

    lam: Vector = Field(alias="lambda")
    k1: Vector
    gamma1: Vector
    gamma0: Vector
    sigma: Vector
    robust: Literal["sign", "tanh", "arctan"] = Field(
        "sign", description="the robust term: Sign (eq. 38), tanh (Polycarpou & Ioannou 1996) or arctan",
        json_schema_extra={"cite": {"tanh": ("polycarpou1996",)}})
    robust_width: float = Field(0.01, gt=0)
    fuzzy: list[Fuzzy]
    modifications: ModificationsSpec = ModificationsSpec()
    #: ``preset = "robust-1khz"``: resolved before validation (:mod:`.presets`, issue 21); the key is
    #: here so that ``--set controller.preset=...`` may name it
    preset: str | None = None


class NussbaumControllerSpec(ControllerSpec):
    """Controller 1, eqs. (38)-(41)."""

    kind: Literal["nussbaum"]
    nussbaum: str = Field("N3", description="the Nussbaum function N(zeta) (Nussbaum 1983)",
                          json_schema_extra={"cite": ("nussbaum1983",)})
    zeta0: float = 0.0


class KnownDirectionControllerSpec(ControllerSpec):
    """Remark 4, eqs. (49)-(51): ``direction`` is the diagonal of D."""

    kind: Literal["known-direction"]
    direction: Vector


class DelayControllerSpec(ControllerSpec):
    """Controller 2, eqs. (63)-(68)."""

    kind: Literal["delay"]
    nussbaum: str = Field("N3", description="the Nussbaum function N(zeta) (Nussbaum 1983)",
                          json_schema_extra={"cite": ("nussbaum1983",)})
    zeta0: float = 0.0
    gamma2: Vector
    gamma3: Vector
    delta: Vector
    rho_fuzzy: list[Fuzzy]
