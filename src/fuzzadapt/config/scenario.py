"""The whole scenario file as one validated, frozen model (errors worded by :mod:`.validation`)."""

import re

from pydantic import Field, field_validator

from ..errors import ConfigError
from . import registry
from .schema import ConditionsSpec, Model, Simulation, SinusoidReference, UnitsSpec
from .measurement_schema import MeasurementSpec
from .validation import table_keys, validate

__all__ = ["Scenario", "parse_scenario", "schema_allows", "MAX_NAME"]

MAX_NAME = 200  # characters of a scenario name (the stem of the files a run writes)


class Scenario(Model):
    """A validated scenario: plant, actuator, reference, controller, run settings and, for delayed
    plants, the delays and the initial function. Each section's ``kind`` picks its model
    (:mod:`.registry`)."""

    name: str
    title: str = ""
    figure: int | None = None
    paper: bool = False
    simulation: Simulation = Simulation()
    plant: registry.union(registry.PLANTS)
    actuator: registry.union(registry.ACTUATORS)
    reference: registry.union(registry.REFERENCES) = SinusoidReference(kind="sinusoid")
    delay: registry.union(registry.DELAYS) | None = None
    history: registry.union(registry.HISTORIES) | None = None
    controller: registry.union(registry.CONTROLLERS)
    conditions: ConditionsSpec | None = None
    measurement: MeasurementSpec | None = None  # issue 18: what the sensors give (config/measurement_schema.py)
    estimator: registry.union(registry.ESTIMATORS) | None = None
    units: UnitsSpec = UnitsSpec()
    source: str = Field("", exclude=True, description="where it was read from, for messages")

    @field_validator("name")
    @classmethod
    def _plain_file_name(cls, name):
        """The name is the stem of the files ``run`` writes: letters, digits, ``_``, ``-``, ``.``,
        not starting with ``.`` (no hidden files, no ``.`` or ``..``), at most :data:`MAX_NAME`."""
        if not re.fullmatch(r"[A-Za-z0-9_-][A-Za-z0-9_.-]*", name) or len(name) > MAX_NAME:
            shown = repr(name) if len(name) <= 40 else f"{name[:40]!r}... ({len(name)} characters)"
            raise ValueError(f"must be a plain file name (letters, digits, `_`, `-`, `.`, not starting with `.`, "
                             f"at most {MAX_NAME} characters), got {shown}")
        return name


def _model_in(annotation):
    """The pydantic model a field holds (through ``X | None``), or None."""
    import typing

    if isinstance(annotation, type) and issubclass(annotation, Model):
        return annotation
    for arg in typing.get_args(annotation):
        found = _model_in(arg)
        if found is not None:
            return found
    return None


def schema_allows(data):
    """``allows(parts) -> bool`` for :func:`~.paths.set_path`: may a key missing from the raw
    tables ``data`` be created? Yes where the schema has that key (a default the file leaves out,
    or an optional table such as ``[conditions]``), for the section's ``kind`` as ``data`` says."""
    def allows(parts):
        model, node = Scenario, data
        for depth, part in enumerate(parts):
            if isinstance(part, int) or model is None:
                return False
            if part not in set(model.model_fields) | set(table_keys(model)):
                return False
            if depth == len(parts) - 1:
                return True
            table = node.get(part) if isinstance(node, dict) else None
            if model is Scenario and part in registry.SECTIONS:
                kinds = registry.SECTIONS[part]
                kind = table.get("kind") if isinstance(table, dict) else None
                model = kinds[kind].schema if kind in kinds else (next(iter(kinds.values())).schema
                                                                  if len(kinds) == 1 else None)
                if model is None and depth + 2 == len(parts):
                    # an optional section the file leaves out (``[estimator]``): its kind is set with the
                    # key, so a key of any of its kinds may be created (validation then judges the kind)
                    return any(parts[-1] in set(k.schema.model_fields) for k in kinds.values())
            else:
                field = next(f for name, f in model.model_fields.items() if part in (name, f.alias))
                model = _model_in(field.annotation)
            node = table
        return True
    return allows


# location parts that are not keys: pydantic names the member of a union it tried
_NOT_KEYS = {"float", "list[float]", "int", "list[int]", "str", "list[union[str,float]]"}


def parse_scenario(data, label="scenario"):
    """Validate a scenario given as a dict (``label`` names it in error messages)."""
    if not isinstance(data, dict):
        raise ConfigError(f"{label}: a scenario is a table, got {type(data).__name__}")
    from .presets import expand

    data = expand(data, label)  # a preset given by --set or in code (issue 21; files: base.merge_chain)
    return validate(Scenario, data | {"source": label}, label, registry.kind_names() | _NOT_KEYS)
