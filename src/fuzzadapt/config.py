"""Scenario files (TOML) -> validated, frozen objects.

A scenario is the unit a user copies and edits: plant, actuator, reference, controller and run
settings, each value with the equation it comes from. Unknown keys and out-of-range values are
errors that name the key (:class:`~fuzzadapt.errors.ConfigError`, a ``ValueError``).

A file may start from another scenario with ``base = "<name or path>"`` and override keys
(tables are merged key by key; a table with another ``kind`` replaces the base's whole), which is
how the variants are written.
"""

import importlib
import importlib.resources
import math
import tomllib
from pathlib import Path
from typing import Annotated, Literal, Union

from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from .errors import ConfigError

__all__ = [
    "Scenario",
    "load_scenario",
    "scenario_data",
    "merge_tables",
    "scenario_names",
    "build",
    "parse_scenario",
]

Vector = Union[float, list[float]]


class _Model(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class Simulation(_Model):
    t_final: float = Field(10.0, gt=0)
    dt: float = Field(1.0e-4, gt=0)
    record_dt: float | None = Field(None, gt=0)


class TwoLinkRobotPlant(_Model):
    kind: Literal["two-link-robot"]
    m1: float = Field(gt=0)
    me: float = Field(gt=0)
    l1: float = Field(gt=0)
    lc1: float = Field(gt=0)
    lce: float = Field(gt=0)
    I1: float = Field(gt=0)
    Ie: float = Field(gt=0)
    delta_e_deg: float
    direction: Literal[1, -1] = 1
    x0: list[float]


class AcademicDelayPlant(_Model):
    kind: Literal["academic-delay"]
    direction: Literal[1, -1] = 1
    x0: list[float]


class PythonPlant(_Model):
    kind: Literal["python"]
    factory: str = Field(description="module:function returning a plant object")
    direction: Literal[1, -1] = 1
    x0: list[float]


Plant = Annotated[Union[TwoLinkRobotPlant, AcademicDelayPlant, PythonPlant], Field(discriminator="kind")]


class DeadZoneActuator(_Model):
    kind: Literal["dead-zone"]
    b_r: Vector
    b_l: Vector
    m_r: Vector
    m_l: Vector


class BacklashActuator(_Model):
    kind: Literal["backlash"]
    a: Vector
    c: Vector
    h: Vector
    u0: Vector = 0.0


Actuator = Annotated[Union[DeadZoneActuator, BacklashActuator], Field(discriminator="kind")]


class SinusoidReference(_Model):
    kind: Literal["sinusoid"]
    amplitude: Vector = 1.0
    omega: Vector = 1.0
    phase: Vector = 0.0
    offset: Vector = 0.0


class SinusoidalDelaySpec(_Model):
    kind: Literal["sinusoidal"]
    mean: Vector
    amplitude: Vector = 0.0
    omega: Vector = 1.0
    phase: Vector = 0.0


class Fuzzy(_Model):
    inputs: list[str] = Field(min_length=1)
    intervals: list[tuple[float, float]]
    sets: int | list[int] = 3

    @model_validator(mode="after")
    def _lengths(self):
        if len(self.intervals) != len(self.inputs):
            raise ValueError(f"`intervals` needs one [lo, hi] per input ({len(self.inputs)}), got {len(self.intervals)}")
        return self


class ModificationsSpec(_Model):
    deadzone: Vector = 0.0
    leak_k0: Vector = 0.0
    leak_k2: Vector = 0.0
    leak_zeta: float = Field(0.0, ge=0)
    zeta_gain: float = Field(1.0, gt=0)
    zeta_deadzone: float = Field(0.0, ge=0)
    theta_bound: float = Field(math.inf, gt=0)
    zeta_limit: float = Field(math.inf, gt=0)


class Controller(_Model):
    kind: Literal["nussbaum", "known-direction", "delay"]
    nussbaum: str = "N3"
    lam: Vector = Field(alias="lambda")
    k1: Vector
    gamma1: Vector
    gamma0: Vector
    sigma: Vector
    gamma2: Vector | None = None
    gamma3: Vector | None = None
    delta: Vector | None = None
    direction: Vector | None = None
    zeta0: float = 0.0
    robust: Literal["sign", "tanh", "arctan"] = "sign"
    robust_width: float = Field(0.01, gt=0)
    fuzzy: list[Fuzzy]
    rho_fuzzy: list[Fuzzy] | None = None
    modifications: ModificationsSpec = ModificationsSpec()

    model_config = ConfigDict(extra="forbid", frozen=True, populate_by_name=True)

    @model_validator(mode="after")
    def _kind_fields(self):
        if self.kind == "delay":
            for name in ("gamma2", "gamma3", "delta", "rho_fuzzy"):
                if getattr(self, name) is None:
                    raise ValueError(f"controller kind 'delay' (eqs. 63-68) needs `{name}`")
        else:
            for name in ("gamma2", "gamma3", "delta", "rho_fuzzy"):
                if getattr(self, name) is not None:
                    raise ValueError(f"`{name}` belongs to controller kind 'delay' only")
        if self.kind == "known-direction" and self.direction is None:
            raise ValueError("controller kind 'known-direction' (Remark 4) needs `direction` (diagonal of D)")
        if self.kind != "known-direction" and self.direction is not None:
            raise ValueError("`direction` belongs to controller kind 'known-direction' only")
        return self


class Scenario(_Model):
    name: str = Field(pattern=r"^[A-Za-z0-9_.-]+$")
    title: str = ""
    figure: int | None = None
    paper: bool = False
    simulation: Simulation = Simulation()
    plant: Plant
    actuator: Actuator
    reference: SinusoidReference = SinusoidReference(kind="sinusoid")
    delay: SinusoidalDelaySpec | None = None
    controller: Controller
    source: str = Field("", exclude=True, description="where it was read from, for messages")


# --- loading -------------------------------------------------------------------------------------

def _scenario_dir():
    return importlib.resources.files("fuzzadapt") / "scenarios"


def scenario_names():
    """Names of the shipped scenarios, sorted."""
    return sorted(p.name[:-5] for p in _scenario_dir().iterdir() if p.name.endswith(".toml"))


def _read_toml(source):
    """``(dict, label)`` from a shipped name or a file path."""
    shipped = _scenario_dir() / f"{source}.toml"
    if shipped.is_file():
        text, label = shipped.read_text(), f"{source}.toml"
    else:
        path = Path(source)
        if not path.is_file():
            raise ConfigError(
                f"unknown scenario `{source}`: neither a shipped scenario ({', '.join(scenario_names())}) nor a file"
            )
        try:
            text = path.read_text()
        except (OSError, UnicodeDecodeError) as exc:
            raise ConfigError(f"{source}: cannot read the file ({exc})") from None
        label = str(path)
    try:
        return tomllib.loads(text), label
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{label}: not valid TOML ({exc})") from None


def _merge(base, override):
    out = dict(base)
    for key, value in override.items():
        same_kind = not (isinstance(value, dict) and "kind" in value and value["kind"] != out.get(key, {}).get("kind"))
        if isinstance(value, dict) and isinstance(out.get(key), dict) and same_kind:
            out[key] = _merge(out[key], value)
        else:
            out[key] = value
    return out


def _identity(source):
    """A name for loop detection: the shipped name, or the resolved file path."""
    if (_scenario_dir() / f"{source}.toml").is_file():
        return f"shipped:{source}"
    return str(Path(source).resolve())


def _resolve(source, seen=()):
    data, label = _read_toml(source)
    seen = seen + (_identity(source),)
    if "base" in data:
        base = data.pop("base")
        if not isinstance(base, str):
            raise ConfigError(f"{label}: `base` must be the name or path of a scenario")
        if not (_scenario_dir() / f"{base}.toml").is_file() and Path(source).is_file():
            base = str(Path(source).parent / base)
        if _identity(base) in seen:
            raise ConfigError(f"{label}: the `base` chain loops back to `{base}`")
        base_data, _ = _resolve(base, seen)
        base_data.pop("paper", None)
        data = _merge(base_data, data)
    return data, label


def _format_errors(label, exc):
    parts, seen = [], set()
    for err in exc.errors():
        loc = ""
        for part in err["loc"]:
            if isinstance(part, int):
                loc += f"[{part}]"
            elif part not in _TAGS:
                loc += f".{part}" if loc else str(part)
        msg = err["msg"]
        if err["type"] == "extra_forbidden":
            msg = "unknown key"
        elif err["type"] == "missing":
            msg = "missing key"
        msg = msg.removeprefix("Value error, ")
        if "float" in err["loc"] or "list[float]" in err["loc"]:
            msg = f"expected a number or a list of numbers, got {err['input']!r}"
        text = f"{loc}: {msg}" if loc else msg
        if text not in seen:
            seen.add(text)
            parts.append(text)
    return f"{label}: " + "; ".join(parts)


_TAGS = {"two-link-robot", "academic-delay", "python", "dead-zone", "backlash", "float", "list[float]"}


def parse_scenario(data, label="scenario"):
    """Validate a scenario given as a dict (``label`` names it in error messages)."""
    try:
        return Scenario.model_validate(data | {"source": label})
    except ValidationError as exc:
        raise ConfigError(_format_errors(label, exc)) from None


def scenario_data(source):
    """``(dict, label)``: a scenario's raw tables with its ``base`` chain merged in, for variants
    made in code (edit the dict, then :func:`parse_scenario`)."""
    return _resolve(str(source))


def merge_tables(base, override):
    """``override`` merged into ``base`` as a ``base =`` file is (a new ``kind`` replaces a table)."""
    return _merge(base, override)


def load_scenario(source):
    """Load a shipped scenario by name, or a TOML file by path."""
    data, label = scenario_data(source)
    return parse_scenario(data, label)


# --- building objects ----------------------------------------------------------------------------

def _plant(spec):
    from .plants import TwoLinkRobot

    if spec.kind == "two-link-robot":
        return TwoLinkRobot.from_physical(
            spec.m1, spec.me, spec.l1, spec.lc1, spec.lce, spec.I1, spec.Ie, spec.delta_e_deg, spec.direction
        )
    if spec.kind == "academic-delay":
        from .plants import AcademicDelayPlant

        return AcademicDelayPlant(direction_sign=float(spec.direction))
    module_name, _, attr = spec.factory.partition(":")
    try:
        factory = getattr(importlib.import_module(module_name), attr)
    except (ImportError, AttributeError, ValueError) as exc:
        raise ConfigError(f"plant.factory: cannot import `{spec.factory}` ({exc})") from None
    return factory(direction=spec.direction)


def _approximators(specs, key):
    from .controllers import FuzzyApproximator
    from .fuzzy import GridBasis

    out = []
    for i, spec in enumerate(specs):
        try:
            basis = GridBasis(lo=[a for a, _ in spec.intervals], hi=[b for _, b in spec.intervals], sets=spec.sets)
            out.append(FuzzyApproximator(basis, tuple(spec.inputs)))
        except ConfigError as exc:
            raise ConfigError(f"controller.{key}[{i}]: {exc}") from None
    return tuple(out)


def _controller(spec, relative_degrees):
    from .controllers import DelayController, KnownDirectionController, Modifications, NussbaumController, RobustTerm

    p = len(relative_degrees)
    mods = spec.modifications
    common = dict(
        lam=spec.lam, k1=spec.k1, gamma1=spec.gamma1, gamma0=spec.gamma0, sigma=spec.sigma,
        approximators=_approximators(spec.fuzzy, "fuzzy"), relative_degrees=tuple(relative_degrees),
        robust=RobustTerm(spec.robust, spec.robust_width),
        modifications=Modifications.build(p, mods.deadzone, mods.leak_k0, mods.leak_k2, mods.leak_zeta, mods.zeta_gain,
                                           mods.theta_bound, mods.zeta_limit, mods.zeta_deadzone),
    )
    if spec.kind == "nussbaum":
        return NussbaumController(**common, nussbaum=spec.nussbaum, zeta0=spec.zeta0)
    if spec.kind == "known-direction":
        return KnownDirectionController(**common, direction=spec.direction)
    return DelayController(
        **common, gamma2=spec.gamma2, gamma3=spec.gamma3, delta=spec.delta,
        rho_approximators=_approximators(spec.rho_fuzzy, "rho_fuzzy"), nussbaum=spec.nussbaum, zeta0=spec.zeta0,
    )


def build(scenario):
    """``(ClosedLoop, x0)`` for a validated scenario; errors name the section."""
    from .actuators import BacklashLikeHysteresis, DeadZone
    from .delays import ConstantHistory, SinusoidalDelay
    from .reference import Sinusoid
    from .simulation import ClosedLoop

    where = scenario.source or scenario.name

    def section(name, make):
        try:
            return make()
        except ConfigError as exc:
            raise ConfigError(f"{where}: {name}: {exc}") from None

    plant = section("plant", lambda: _plant(scenario.plant))
    p = plant.p
    a = scenario.actuator
    if a.kind == "dead-zone":
        actuator = section("actuator", lambda: DeadZone(a.b_r, a.b_l, a.m_r, a.m_l, size=p))
    else:
        actuator = section("actuator", lambda: BacklashLikeHysteresis(a.a, a.c, a.h, a.u0, size=p))
    r = scenario.reference
    reference = section("reference", lambda: Sinusoid(r.amplitude, r.omega, r.phase, r.offset, size=p))
    controller = section("controller", lambda: _controller(scenario.controller, plant.relative_degrees))
    x0 = scenario.plant.x0
    if len(x0) != plant.n_states:
        raise ConfigError(f"{where}: plant.x0: needs {plant.n_states} entries (the plant state), got {len(x0)}")
    delay = initial = None
    if scenario.delay is not None:
        d = scenario.delay
        delay = section("delay", lambda: SinusoidalDelay(d.mean, d.amplitude, d.omega, d.phase, size=p))
        initial = ConstantHistory(x0)
    return section("scenario", lambda: ClosedLoop(plant, actuator, controller, reference, delay, initial)), x0
