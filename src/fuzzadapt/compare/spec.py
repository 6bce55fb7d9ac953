"""A comparison spec: controllers judged on the same held-out conditions, each first tuned with the
same budget if asked.

::

    name = "compare-robot-1khz"       # optional: names the docs regions (default: the file's stem)
    base = "robot-deadzone-robust-1khz"   # the scenario of a controller that names no `base`
    horizon = 60.0                    # every held-out run (overrides simulation.t_final)
    dt = 1.0e-3                       # every run, held-out and training
    window = [50.0, 60.0]             # the judging window of the late metrics (max |e|, chattering)
    reference = ["paper"]             # optional: the controllers the others are paired against
                                      # (default: the first one)
    lost_above = 1.0                  # optional: a bounded run whose late max |e| exceeds it is lost
                                      # (not tracking); default: every bounded run is kept

    [set]                             # optional: set in every controller's scenario (the conditions)
    "conditions.noise_std" = [1e-3, 1e-2, 1e-3, 1e-2]
    "conditions.u_max" = [30.0, 30.0]

    [grid]                            # the held-out conditions: a sweep's [grid] and [random]
    "plant.direction" = [1, -1]
    [random]
    samples = 32
    seed = 2027
    "plant.me" = { uniform = [1.0, 3.0] }

    [[controllers]]                   # at least two, each a scenario with its own values
    name = "paper"                    # letters, digits, - and _ (a column value and a study name)
    label = "the paper's law (38)-(41), published gains"
    base = "robot-deadzone"           # optional: the spec's base otherwise
    set = { "controller.robust" = "tanh" }   # optional: this controller's fixed values
    variants = [{ "controller.k1" = [4.0, 4.0] }, { "controller.k1" = [16.0, 16.0] }]
                                      # optional: a hand family (points `paper-v1`, `paper-v2`),
                                      # each variant's values added to the controller's own

    [tune]                            # optional: tune the controllers named in [tune.params] first
    trials = 48                       # the SAME budget for each: trials, CMA-ES population, sigma,
    population = 8                    # seed, training conditions and objective
    horizon = 20.0                    # training horizon (default: the spec's)
    window = [10.0, 20.0]
    grid = { "plant.direction" = [1, -1] }                 # the training conditions
    random = { samples = 4, seed = 0, "plant.me" = { uniform = [1.0, 3.0] } }
    objective = { cost = "ise + 1e-3 * tv", aggregate = "mean" }
    # or, instead of objective.cost, 2..8 weightings: each tuned controller tuned once per weighting
    # (points `pid-w1`, `pid-w2`, ..., its own values kept as the point `pid`, shipped)
    # weightings = ["ise", "ise + 1e-5 * energy + 1e-3 * tv"]
    constraints = { bounded = true, max_v = 200.0 }
    [tune.params.pid]                 # per controller: path = { low, high, log }
    "controller.kp" = { low = 1.0, high = 1000.0, log = true }

The file is a :class:`CompareFile` (:class:`~fuzzadapt.campaign.spec_model.SpecFile`,
:class:`~fuzzadapt.campaign.spec_model.Conditions`, the controllers as
:class:`~fuzzadapt.campaign.spec_model.CaseTable` entries); ``[tune]`` is a tuning spec's parts
(:mod:`fuzzadapt.tune.spec`: ``ParamRange``, ``Objective``, ``Constraints``) with one range table per
controller. The held-out judgement is one campaign (:func:`held_out_data`): the controllers are its
``[[cases]]``, each with the common ``[set]``, its own ``set`` and its tuned values as fixed values,
so every controller runs on the same draws (common random numbers), and a run is computed exactly
as ``fuzzadapt sweep`` computes it. Each tuning is a tuning spec (:func:`tuning_data`) over the
controller's scenario with the common and its own values set.

*Points* (:class:`Point`): the held-out cases. Without ``weightings`` and ``variants`` a controller
is one point of its own name, as it always was. With ``tune.weightings`` each tuned controller is
one point per weighting (``pid-w1``, ...: tuned at that cost, with the same budget, seed and
training conditions) and its own values as the point ``pid`` (``shipped``); with ``variants`` a
controller is one point per variant (``pid-v1``, ...); the other controllers stay one point. Such a
spec judges fronts (:mod:`.front`).
"""

import dataclasses
import re
from pathlib import Path
from typing import Annotated

from pydantic import Field, model_validator

from ..campaign.spec_model import (CaseTable, Conditions, Horizon, PathKey, Spec, SpecFile, Values, canonical, pairs,
                                   read_spec, shipped_specs)
from ..config.validation import did_you_mean, validate
from ..errors import ConfigError
from ..tune.spec import Constraints, Objective, ParamRange

__all__ = ["CompareFile", "CompareSpec", "Controller", "Point", "TuneSettings", "DEFAULT_TV_UNITS",
           "parse_compare_spec", "load_compare_spec",
           "compare_spec_names", "held_out_data", "tuning_data", "PREFIX"]

#: shipped comparison specs are ``specs/compare-*.toml``
PREFIX = "compare-"

Name = Annotated[str, Field(min_length=1, max_length=64, pattern=r"^[A-Za-z0-9_-]+$")]
Cost = Annotated[str, Field(min_length=1, max_length=2000)]

#: the chattering's units where the scenarios' ``[units] inputs`` give none
DEFAULT_TV_UNITS = "units of v / s"


class ControllerTable(CaseTable):
    """One ``[[controllers]]`` entry: a :class:`~fuzzadapt.campaign.spec_model.CaseTable` (name,
    ``base``, ``set``, ``labels``) with a ``label`` for tables and figures."""

    name: Name
    label: str = Field("", max_length=200)
    variants: list[Values] | None = Field(None, min_length=1, max_length=16)


class TuneTable(Horizon, Conditions):
    """``[tune]``: the budget every tuned controller gets (trials, CMA-ES population, step and seed),
    the training conditions (its own horizon, window, grid and random), the objective and the
    constraints of :mod:`fuzzadapt.tune.spec`, and per controller the ranges of its tuned values."""

    trials: int = Field(32, ge=1)
    seed: int = Field(0, ge=0)
    population: int | None = Field(None, ge=2)
    sigma: float = Field(0.2, gt=0)
    objective: Objective = Objective()
    weightings: list[Cost] | None = Field(None, min_length=2, max_length=8)
    constraints: Constraints = Constraints()
    params: dict[str, dict[PathKey, ParamRange]] = Field(min_length=1)


class CompareFile(SpecFile, Conditions):
    """A comparison spec file (module docstring): the shared parts, a common ``[set]``, two or more
    controllers, the controllers others are paired against, and an optional ``[tune]``."""

    fixed: Values = Field({}, alias="set")
    controllers: list[ControllerTable] = Field(min_length=2)
    reference: Name | list[Name] | None = None
    lost_above: float | None = Field(None, gt=0)
    tune: TuneTable | None = None

    @model_validator(mode="after")
    def _roles(self):
        names, varied = [c.name for c in self.controllers], set(self.varied())
        if not varied:
            raise ValueError("no held-out conditions: give a [grid] or a [random] table")
        for i, name in enumerate(names):
            if name in names[:i]:
                raise ValueError(f"controllers[{i}]: the name `{name}` is used twice")
        common = {p for p, _ in pairs(self.fixed)}
        clash = next((p for p in common if p in varied), None)
        if clash:
            raise ValueError(f"set: `{clash}` is also varied by the grid or the draws")
        for i, c in enumerate(self.controllers):
            own = {p for p, _ in pairs(c.fixed)}
            clash = next((p for p in own if p in varied), None) or next((p for p in own if p in common), None)
            if clash:
                where = "varied by the grid or the draws" if clash in varied else "set by the common [set]"
                raise ValueError(f"controllers[{i}].set: `{clash}` is also {where}")
            for j, variant in enumerate(c.variants or ()):
                paths = {p for p, _ in pairs(variant)}
                clash = next((p for p in paths if p in varied), None) or next((p for p in paths if p in common), None)
                if clash:
                    where = "varied by the grid or the draws" if clash in varied else "set by the common [set]"
                    raise ValueError(f"controllers[{i}].variants[{j}]: `{clash}` is also {where}")
                if self.tune is not None and c.name in self.tune.params:
                    raise ValueError(f"controllers[{i}].variants: `{c.name}` is tuned ([tune.params.{c.name}]): its "
                                     "points are its tunings; give the variants to an untuned controller")
        points = self.point_names()
        for i, c in enumerate(self.controllers):
            for other in points:
                if other[1] != c.name and other[0] == c.name:
                    raise ValueError(f"controllers[{i}]: the name `{c.name}` is also a point of `{other[1]}` "
                                     "(its weightings or variants); rename one")
        for name in self.references():
            if name in names and not self._has_own_point(name):
                own = [p for p, c in points if c == name]
                raise ValueError(f"reference: `{name}` is a family of variants ({', '.join(own)}): name one of its "
                                 "points")
            if name not in names and name not in (p for p, _ in points):
                raise ValueError(f"reference: no controller is named `{name}`{did_you_mean(name, names)}")
        if self.tune is not None:
            if self.tune.weightings is not None and "cost" in self.tune.objective.model_fields_set:
                raise ValueError("tune.objective.cost: not allowed with `tune.weightings` (each weighting is the cost "
                                 "of its own tuning); drop one of the two")
            for name, ranges in self.tune.params.items():
                if name not in names:
                    raise ValueError(f"tune.params.{name}: no controller is named `{name}`{did_you_mean(name, names)}")
                if len(ranges) < 2:
                    raise ValueError(f"tune.params.{name}: CMA-ES needs at least 2 tuned values, got {len(ranges)}")
                for path in map(canonical, ranges):
                    if path in varied:
                        raise ValueError(f"tune.params.{name}: `{path}` is tuned and also varied by the held-out "
                                         "grid or draws")
        return self

    def _has_own_point(self, name):
        """Whether controller ``name`` has a point of its own name (every one but a family of variants)."""
        return not next(c for c in self.controllers if c.name == name).variants

    def point_names(self):
        """``((point, controller), ...)``: the held-out cases (module docstring), in the spec's order."""
        tune = self.tune
        plan = _point_plan(self.controllers, (tune.weightings or ()) if tune is not None else (),
                           tune.params if tune is not None else ())
        return tuple((name, controller.name) for name, controller, _, _ in plan)

    def references(self):
        """The names others are paired against: ``reference`` as a tuple, the first controller by
        default."""
        if self.reference is None:
            return (self.controllers[0].name,)
        return (self.reference,) if isinstance(self.reference, str) else tuple(dict.fromkeys(self.reference))


@dataclasses.dataclass(frozen=True)
class Controller:
    """A compared controller: its name, label, scenario (None: the spec's base), its own fixed values
    and extra label columns."""

    name: str
    label: str
    base: str | None
    fixed: tuple  # ((path, value), ...)
    labels: tuple  # ((column, value), ...)
    variants: tuple = ()  # (((path, value), ...), ...): a hand family (points name-v1, ...)


@dataclasses.dataclass(frozen=True)
class Point:
    """A held-out case (module docstring): its name (the case), label, scenario and fixed values (the
    controller's own, then its variant's), label columns, the controller it is a point of, and its
    kind: ``"own"`` (the controller as it is, or tuned at ``objective.cost``: the only point of a
    controller without weightings or variants), ``"shipped"`` (a controller tuned per weighting,
    judged with its own values), ``"weighting"`` (tuned at ``weighting``, ``(k, cost)``, k from 1)
    or ``"variant"`` (``variant``: ``(j, ((path, value), ...))``, j from 1)."""

    name: str
    label: str
    base: str | None
    fixed: tuple
    labels: tuple
    controller: str
    kind: str = "own"
    weighting: tuple | None = None
    variant: tuple | None = None


@dataclasses.dataclass(frozen=True)
class TuneSettings:
    """The validated ``[tune]`` table: the shared budget and, per tuned controller, its ranges as
    written (``{name: {path: {low, high, log}}}``)."""

    trials: int
    seed: int
    population: int | None
    sigma: float
    horizon: float | None
    window: tuple | None
    conditions: dict  # {"grid": ..., "random": ...} as written
    objective: dict
    constraints: dict
    params: dict
    weightings: tuple = ()  # the cost of each tuning per controller (empty: `objective.cost` alone)


@dataclasses.dataclass(frozen=True)
class CompareSpec(Spec):
    """A validated comparison spec (base, horizon, dt, window, source and data:
    :class:`~fuzzadapt.campaign.spec_model.Spec`)."""

    name: str
    title: str
    fixed: tuple  # ((path, value), ...) of the common [set]
    controllers: tuple  # (Controller, ...)
    reference: tuple  # controller names
    lost_above: float | None  # the late max |e| above which a bounded run is lost (None: none is)
    conditions: dict  # {"grid": ..., "random": ...} as written
    tune: TuneSettings | None
    points: tuple = ()  # (Point, ...): the held-out cases, in the spec's order
    tv_units: str = DEFAULT_TV_UNITS  # the chattering's units ("N m/s"), from the scenarios' [units]

    def controller(self, name):
        return next(c for c in self.controllers if c.name == name)

    def point(self, name):
        return next(p for p in self.points if p.name == name)

    @property
    def fronts(self):
        """Whether the spec judges fronts: it has ``tune.weightings`` or some ``variants``."""
        return bool((self.tune is not None and self.tune.weightings) or any(c.variants for c in self.controllers))

    def tunings(self):
        """``((point, controller, cost or None), ...)``: each tuning, in the spec's order (None: the
        spec's ``objective.cost``)."""
        return tuple((p.name, p.controller, p.weighting[1] if p.weighting else None) for p in self.points
                     if p.kind == "weighting" or (p.kind == "own" and p.controller in self.tuned))

    @property
    def tuned(self):
        """The names of the controllers tuned before the judgement, in the spec's order."""
        if self.tune is None:
            return ()
        return tuple(c.name for c in self.controllers if c.name in self.tune.params)


def _relative(base, source):
    """A controller's ``base`` named relative to the spec file: taken from the spec's folder."""
    if base is None or not Path(str(source)).is_file():
        return base
    beside = Path(str(source)).parent / base
    return str(beside) if beside.is_file() else base


def _point_plan(controllers, weightings, tuned):
    """``((point, controller, kind, k), ...)``: the names of the held-out cases (module docstring) in
    the spec's order, for controllers with ``name`` and ``variants`` (the file's tables or
    :class:`Controller` s): a family of variants is ``name-v1, ...`` (``"variant"``, k its number),
    a controller in ``tuned`` with ``weightings`` is ``name-w1, ...`` (``"weighting"``) and ``name``
    (``"shipped"``), any other is ``name`` (``"own"``); k None for those two."""
    out = []
    for c in controllers:
        if c.variants:
            out += [(f"{c.name}-v{j}", c, "variant", j) for j in range(1, len(c.variants) + 1)]
        elif weightings and c.name in tuned:
            out += [(f"{c.name}-w{k}", c, "weighting", k) for k in range(1, len(weightings) + 1)]
            out.append((c.name, c, "shipped", None))
        else:
            out.append((c.name, c, "own", None))
    return tuple(out)


def _points(spec, controllers):
    """The :class:`Point` s of a validated :class:`CompareFile` (module docstring)."""
    weightings = tuple(spec.tune.weightings or ()) if spec.tune is not None else ()
    tuned = set(spec.tune.params) if spec.tune is not None else set()
    out = []
    for name, c, kind, k in _point_plan(controllers, weightings, tuned):
        if kind == "variant":
            v = c.variants[k - 1]
            out.append(Point(name, f"{c.label}, v{k}", c.base, c.fixed + v, c.labels, c.name, kind, variant=(k, v)))
        elif kind == "weighting":
            out.append(Point(name, f"{c.label}, w{k}", c.base, c.fixed, c.labels, c.name, kind,
                             weighting=(k, weightings[k - 1])))
        elif kind == "shipped":
            out.append(Point(name, f"{c.label}, shipped", c.base, c.fixed, c.labels, c.name, kind))
        else:
            out.append(Point(name, c.label, c.base, c.fixed, c.labels, c.name))
    return tuple(out)


def _tv_units(scenarios):
    """The chattering's units from the controllers' scenarios (their ``[units]`` tables): ``"N m/s"``
    where every scenario gives every input the same unit, else :data:`DEFAULT_TV_UNITS`."""
    found = set()
    for data in scenarios:
        units = data.get("units") or {}
        inputs = units.get("inputs") or []
        if not inputs or len(set(inputs)) != 1 or not str(inputs[0]).strip():
            return DEFAULT_TV_UNITS
        found.add((str(inputs[0]).strip(), str(units.get("time") or "s")))
    if len(found) != 1:
        return DEFAULT_TV_UNITS
    unit, time = found.pop()
    return f"{unit}/{time}"


def _check_weightings(compare, label):
    """Each weighting an expression of the metric columns, as ``objective.cost`` is checked (the key
    ``tune.weightings[k]``)."""
    from ..config import build, parse_scenario, scenario_data
    from ..expressions import FUNCTIONS, parse
    from ..tune.spec import COST_FUNCTIONS, metric_names

    tuned = [compare.controller(n) for n in compare.tuned]
    if not compare.tune.weightings or not tuned:
        return
    base, _ = scenario_data(tuned[0].base or compare.base)
    loop, _ = build(parse_scenario(base, "base"))
    names = metric_names(loop.plant.p)
    for k, cost in enumerate(compare.tune.weightings):
        parse(cost, key=f"{label}: tune.weightings[{k}]", names=names,
              functions={f: FUNCTIONS[f] for f in COST_FUNCTIONS})


def parse_compare_spec(data, label="compare spec", source=None):
    """Validate a comparison spec given as a dict (:class:`CompareFile`); errors name ``label`` and
    the key. The held-out campaign and each tuning are checked as their own specs, so a bad path,
    a tuned value the base does not have or a cost naming no metric is refused here."""
    spec = validate(CompareFile, data, label)
    default = re.sub(r"[^A-Za-z0-9_-]+", "-", Path(str(label)).stem).strip("-") or "compare"
    controllers = tuple(Controller(c.name, c.label or c.name, _relative(c.base, source), pairs(c.fixed),
                                   tuple(c.labels.items()), tuple(pairs(v) for v in c.variants or ()))
                        for c in spec.controllers)
    tune = None
    if spec.tune is not None:
        t = spec.tune
        table = data.get("tune", {})
        tune = TuneSettings(
            trials=t.trials, seed=t.seed, population=t.population, sigma=t.sigma, horizon=t.horizon,
            window=None if t.window is None else tuple(t.window),
            conditions={k: table[k] for k in ("grid", "random") if k in table},
            objective=table.get("objective", {}), constraints=table.get("constraints", {}),
            params={name: dict(ranges) for name, ranges in table["params"].items()},
            weightings=tuple(t.weightings or ()))
    compare = CompareSpec(
        **spec.shared(data, label), name=spec.name or default, title=spec.title, fixed=pairs(spec.fixed),
        controllers=controllers, reference=spec.references(), lost_above=spec.lost_above,
        conditions={k: data[k] for k in ("grid", "random") if k in data}, tune=tune,
        points=_points(spec, controllers))
    from ..campaign.spec import parse_spec
    from ..config import scenario_data
    from ..tune.spec import parse_tune_spec, with_fixed_values

    scenarios = []
    for i, c in enumerate(controllers):  # each controller's scenario, with the common and its own values
        key = f"controllers[{i}]"
        try:
            base, where = scenario_data(c.base or compare.base)
        except ConfigError as exc:
            raise ConfigError(f"{label}: {key}.base: {exc}" if c.base else f"{label}: base: {exc}") from None
        try:
            scenarios.append(with_fixed_values(base, tuple(_fixed(compare, c).items()), where))
        except ConfigError as exc:
            raise ConfigError(f"{label}: {key}.set (or the common [set]): {exc}") from None
        for j, variant in enumerate(c.variants):
            try:
                with_fixed_values(base, tuple((_fixed(compare, c) | dict(variant)).items()), where)
            except ConfigError as exc:
                raise ConfigError(f"{label}: {key}.variants[{j}]: {exc}") from None
    compare = dataclasses.replace(compare, tv_units=_tv_units(scenarios))
    if tune is not None:
        _check_weightings(compare, label)
    parse_spec(held_out_data(compare), f"{label} (held-out conditions)")
    for point, name, _ in compare.tunings():
        where = f"tune.params.{name}" + (f" ({point})" if point != name else "")
        parse_tune_spec(tuning_data(compare, point), f"{label}: {where}")
    return compare


def load_compare_spec(source):
    """A comparison spec from a shipped name (``specs/compare-*.toml``), a TOML file or a dict."""
    if isinstance(source, dict):
        return parse_compare_spec(source)
    data, label = read_spec(source, what="comparison spec")
    return parse_compare_spec(data, label, source=source)


def compare_spec_names():
    """The comparison specs shipped in the package (``specs/compare-*.toml``)."""
    return shipped_specs(PREFIX)


def _fixed(spec, controller, tuned=()):
    """A controller's fixed values: the common ``[set]``, its own ``set``, then its tuned values."""
    return dict(spec.fixed) | dict(controller.fixed) | dict(tuned)


def held_out_data(spec, tuned=None):
    """The held-out judgement as a campaign spec (a dict for
    :func:`fuzzadapt.campaign.spec.parse_spec`): one case per controller, its fixed values the common
    ``[set]``, its own and its tuned values (``tuned``: ``{name: ((path, value), ...)}``); labels
    ``label`` and ``tuned`` as columns. The cases are the points (:class:`Point`): with weightings or
    variants, also labelled ``controller`` and ``point`` (its kind)."""
    tuned = tuned or {}
    cases = []
    for c in spec.points:
        case = {"name": c.name, "set": _fixed(spec, c, tuned.get(c.name, ())),
                "labels": dict(c.labels) | {"label": c.label, "tuned": c.name in tuned}}
        if spec.fronts:  # which controller each point is of, and what kind of point
            case["labels"] |= {"controller": c.controller, "point": c.kind}
        if c.base is not None:
            case["base"] = c.base
        cases.append(case)
    data = {"base": spec.base, "cases": cases} | spec.conditions
    for key in ("horizon", "dt"):
        if getattr(spec, key) is not None:
            data[key] = getattr(spec, key)
    if spec.window is not None:
        data["window"] = list(spec.window)
    if "band" in spec.data:  # the settling band of the transient metrics, as written
        data["band"] = spec.data["band"]
    return data


def tuning_data(spec, name):
    """The tuning of point ``name`` (a tuned controller's own point, or ``pid-w2``: tuned at the
    second weighting) as a tuning spec (a dict for :func:`fuzzadapt.tune.spec.parse_tune_spec`): its
    controller's scenario with the common and its own values set, the shared budget, training
    conditions and objective (the weighting as its cost), and its ranges; the study is named after
    the point."""
    t = spec.tune
    point = next((p for p in spec.points if p.name == name and p.kind in ("own", "weighting")), None)
    if t is None or point is None or point.controller not in t.params:
        raise ConfigError(f"{spec.source}: controller `{name}` is not tuned (no [tune.params.{name}])")
    c = spec.controller(point.controller)
    objective = dict(t.objective) | ({"cost": point.weighting[1]} if point.weighting else {})
    data = {"base": c.base or spec.base, "name": name, "trials": t.trials, "seed": t.seed, "sigma": t.sigma,
            "set": _fixed(spec, c), "params": t.params[c.name], "objective": objective,
            "constraints": t.constraints, "train": t.conditions}
    if t.population is not None:
        data["population"] = t.population
    horizon = t.horizon if t.horizon is not None else spec.horizon
    if horizon is not None:
        data["horizon"] = horizon
    if spec.dt is not None:
        data["dt"] = spec.dt
    if t.window is not None:
        data["window"] = list(t.window)
    band = spec.data.get("tune", {}).get("band", spec.data.get("band"))
    if band is not None:
        data["band"] = band
    return data
