"""What ``fuzzadapt design`` reads: the options (``--dt``, ``--budget``), the plant file, the
parameter ranges it gives and the start of the design (the plant's tables with a preset resolved).

Every check here runs before anything is computed or written; a bad option or file is a
:class:`~fuzzadapt.errors.ConfigError` naming it (the command's exit 2).
"""

import dataclasses
import math
import re

from ..errors import ConfigError

__all__ = ["parse_budget", "check_dt", "parse_directions", "PlantFile", "read_plant_file", "param_ranges",
           "preset_for", "design_directions", "DEFAULT_DT", "DEFAULT_BUDGET_S"]

DEFAULT_DT = 1.0e-3
DEFAULT_BUDGET_S = 180.0

_BUDGET = re.compile(r"^\s*([0-9]+(?:\.[0-9]*)?|\.[0-9]+)\s*(s|m|min|h)?\s*$")


def parse_budget(text):
    """``"3m"``, ``"90s"``, ``"180"`` (seconds), ``"0.5h"`` -> seconds (a ConfigError names ``--budget``)."""
    if isinstance(text, (int, float)) and not isinstance(text, bool):
        seconds = float(text)
    else:
        m = _BUDGET.match(str(text))
        if not m:
            raise ConfigError(f"--budget: expected a duration such as 3m, 90s or 180 (seconds), got {text!r}")
        seconds = float(m.group(1)) * {None: 1, "s": 1, "m": 60, "min": 60, "h": 3600}[m.group(2)]
    if not (math.isfinite(seconds) and seconds > 0):
        raise ConfigError(f"--budget: must be a positive duration, got {text!r}")
    return seconds


#: what a design of controller 2 lacks (issue 34: the refusal names it)
DELAY_MISSING = ("has no preset scaled to a plant (its W_i, k2_i laws and the delay bounds of Assumptions 7-8 "
                 "would need one) nor a tuned starting point beyond the paper's Example 2: start from the shipped "
                 "`delay-deadzone-robust` (or `-robust-1khz`) and tune it with `fuzzadapt tune`")

_SIGN = re.compile(r"^\s*([+-]?)1\s*$")


def parse_directions(texts, p):
    """``--directions`` (repeatable) -> the sign patterns of Lemma 1's D to design for, or None
    (none given: every pattern the controller represents, :func:`design_directions`). Each text is
    one sign for every channel (``+1``, ``-1``, ``1``: an int) or ``p`` signs, one per channel
    (``+1,-1``: a list); a repeated pattern is given once."""
    out = []
    for text in texts:
        parts = str(text).split(",")
        matches = [_SIGN.match(part) for part in parts]
        if not all(matches):
            raise ConfigError(f"--directions: expected +1, -1 or one sign per channel such as +1,-1, got {text!r}")
        signs = [-1 if m.group(1) == "-" else 1 for m in matches]
        if len(signs) not in (1, p):
            raise ConfigError(f"--directions: {text!r} has {len(signs)} signs; the plant has {p} input"
                              f"{'s' if p > 1 else ''} (give one sign for every channel, or {p})")
        pattern = signs[0] if len(signs) == 1 else signs
        if pattern not in out:
            out.append(pattern)
    return tuple(out) or None


def check_dt(dt):
    """``--dt``: a positive finite sample period in seconds, at most 0.1 s."""
    if isinstance(dt, bool) or not isinstance(dt, (int, float)) or not (math.isfinite(dt) and 0 < dt <= 0.1):
        raise ConfigError(f"--dt: must be a sample period in seconds, 0 < dt <= 0.1, got {dt!r}")
    return float(dt)


def preset_for(dt, tables):
    """The preset a design starts from at sample period ``dt`` on the plant file's ``tables``
    (issue 34): ``robust`` for 10 kHz and faster (dt <= 3e-4 s: docs/robustness.md), else the 1 kHz
    recommendation for what the file says of the rig: ``rig-1khz`` where ``[measurement] measure =
    "outputs"`` (positions only), ``smooth-1khz`` (the law gentle on the actuator, limit-aware at
    the limit) where ``[conditions] u_max`` bounds the actuator, ``recommended-1khz`` otherwise.
    Each of the three searches every sign pattern of D (hysteresis switching per channel)."""
    if dt <= 3e-4:
        return "robust"
    measurement = tables.get("measurement") or {}
    if measurement.get("measure") == "outputs":
        return "rig-1khz"
    if (tables.get("conditions") or {}).get("u_max") is not None:
        return "smooth-1khz"
    return "recommended-1khz"


@dataclasses.dataclass(frozen=True)
class PlantFile:
    """The plant file of a design: its label, its merged tables without a controller (``tables``),
    the controller keys the file itself gives (kept as they are: explicit values win), the preset
    it names (or None), the parameter ranges (``{path: (low, high)}``) and the direction its own
    ``[plant]`` writes (one sign or a list, else None). That direction is the simulated plant's, as
    any simulation file must give one: it is not knowledge the controller has (the direction is the
    unknown of the paper), so it does not restrict the design; ``--directions`` does
    (:func:`parse_directions`).
    """

    label: str
    tables: dict
    explicit_controller: dict
    preset: str | None
    ranges: dict
    file_direction: int | list | None


def param_ranges(data, label):
    """``{"<section>.params.<name>": (low, high)}`` of every ``params`` entry written ``{ value = v,
    range = [low, high] }`` (the checks of :func:`fuzzadapt.config.schema._ranged_params`: a range
    that excludes its value is a ConfigError naming it)."""
    from ..config.schema import _ranged_params

    out = {}
    for section, table in data.items():
        if not isinstance(table, dict) or not isinstance(table.get("params"), dict):
            continue
        try:
            _ranged_params(table["params"])
        except ValueError as exc:
            raise ConfigError(f"{label}: {section}.params: {exc}") from None
        for name, entry in table["params"].items():
            if isinstance(entry, dict):
                out[f"{section}.params.{name}"] = (float(entry["range"][0]), float(entry["range"][1]))
    return out


def _as_values(data):
    """``data`` with every ranged param replaced by its value (what the runs and designed.toml use)."""
    out = {}
    for section, table in data.items():
        if isinstance(table, dict) and isinstance(table.get("params"), dict):
            params = {k: (float(v["value"]) if isinstance(v, dict) else v) for k, v in table["params"].items()}
            table = dict(table) | {"params": params}
        out[section] = table
    return out


def read_plant_file(source):
    """The :class:`PlantFile` of ``source`` (a scenario file or a shipped name; its ``[controller]``
    may be left out). The controller of a deeper ``base`` is not the design's: only the keys the file
    itself writes are kept."""
    from ..config.base import base_chain, merge_chain

    chain = base_chain(str(source))
    label = chain[0].label
    own = chain[0].tables.get("controller", {})
    if not isinstance(own, dict):
        raise ConfigError(f"{label}: controller: must be a table")
    own = dict(own)
    preset = own.pop("preset", None)
    if preset is not None and not isinstance(preset, str):
        raise ConfigError(f"{label}: controller.preset: a preset is named by a string, got {preset!r}")
    kind = own.pop("kind", "nussbaum")
    if kind == "delay":
        raise ConfigError(f"{label}: controller.kind: fuzzadapt design designs controller 1 (kind = \"nussbaum\", "
                          f"delay-free plants); controller 2 (kind = \"delay\", eqs. (63)-(68)) {DELAY_MISSING}")
    if kind != "nussbaum":
        raise ConfigError(f"{label}: controller.kind: fuzzadapt design designs controller 1 (kind = \"nussbaum\"), "
                          f"the file has kind = \"{kind}\"")
    stripped = [link._replace(tables={k: v for k, v in link.tables.items() if k != "controller"})
                for link in chain]
    merged = merge_chain(stripped)
    if "plant" not in merged:
        raise ConfigError(f"{label}: plant: the file has no [plant] table")
    for key in ("actuator",):
        if key not in merged:
            raise ConfigError(f"{label}: {key}: the file has no [{key}] table (the actuator is part of the plant)")
    if "delay" in merged:
        raise ConfigError(f"{label}: delay: the plant has state delays, and fuzzadapt design designs controller 1, "
                          f"which does not compensate them; controller 2 (kind = \"delay\", eqs. (63)-(68)) "
                          f"{DELAY_MISSING}")
    ranges = param_ranges(merged, label)
    own_plant = chain[0].tables.get("plant", {})
    fixed = own_plant.get("direction") if isinstance(own_plant, dict) else None
    return PlantFile(label=label, tables=_as_values(merged), explicit_controller=own, preset=preset,
                     ranges=ranges, file_direction=fixed)


def design_directions(start, label, p):
    """The control directions a design trains and validates over unless ``--directions`` gives them: every
    sign pattern of Lemma 1's D (2^p, :func:`~fuzzadapt.outputs.directions.sign_patterns`) where
    the start's direction search represents every one (a sign per channel: ``"hysteresis-channels"``,
    ``"hysteresis-patterns"``), else D = I and D = -I (``1``, ``-1``: one N(zeta) for every channel,
    as the paper's (38)/(63) with Assumption 3(a)). Returns ``(directions, words)``."""
    from ..config import build, parse_scenario
    from ..outputs.directions import sign_patterns

    loop, _ = build(parse_scenario(start, label))
    if p > 1 and loop.controller.direction_search().patterns(p) == 2**p:
        return tuple(sign_patterns(p)), f"all {2**p} sign patterns of D (its direction search has a sign per channel)"
    return (1, -1), ("D = I and D = -I" + ("" if p == 1 else f" (its direction search has one gain for every "
                                           f"channel: {2**p - 2} mixed patterns of D are not designed for)"))
