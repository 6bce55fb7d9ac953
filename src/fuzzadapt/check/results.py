"""A check's result, the verdicts, and the text and JSON forms of a list of results."""

import dataclasses
import json
import math

import numpy as np

__all__ = ["CheckResult", "PASS", "FAIL", "NA", "WARN", "failures", "summary", "format_text", "to_json"]

PASS, FAIL, NA, WARN = "PASS", "FAIL", "N/A", "WARN"


@dataclasses.dataclass(frozen=True)
class CheckResult:
    """One check: its name, the assumption it tests, the verdict, a one-line message and the
    evidence (a JSON-ready dict)."""

    check: str
    assumption: str
    verdict: str
    message: str
    evidence: dict

    @property
    def failed(self):
        return self.verdict == FAIL

    def to_dict(self):
        return {"check": self.check, "assumption": self.assumption, "verdict": self.verdict,
                "message": self.message, "evidence": self.evidence}


def num(value):
    """A float for JSON (non-finite values as the strings "nan", "inf", "-inf")."""
    v = float(value)
    return v if math.isfinite(v) else str(v)


def nums(values):
    """:func:`num` of each entry, flattened."""
    return [num(v) for v in np.asarray(values, dtype=float).ravel()]


def vec(values, fmt=".3g"):
    """A short text form of a vector: ``[0.5, -1.23, 2]`` (each entry as ``fmt``)."""
    return "[" + ", ".join(format(float(v), fmt) for v in np.asarray(values, dtype=float).ravel()) + "]"


def failures(results):
    return [r for r in results if r.failed]


def summary(results):
    """The last line: which checks failed, or that all hold."""
    failed = failures(results)
    if failed:
        return "FAIL: " + "; ".join(f"{r.check} ({r.assumption})" for r in failed)
    counts = {v: sum(r.verdict == v for r in results) for v in (NA, WARN)}
    extra = ", ".join(f"{n} {v}" for v, n in counts.items() if n)
    return "all checks hold" + (f" ({extra})" if extra else "")


def format_text(results, title=None):
    """One line per check: verdict, name, assumption, message; then the summary line."""
    lines = [title] if title else []
    width = max(len(r.check) for r in results)
    for r in results:
        lines.append(f"{r.verdict:<4} {r.check:<{width}}  {r.assumption}: {r.message}")
    lines.append(summary(results))
    return "\n".join(lines)


def to_json(results):
    """The list of dicts ``{check, assumption, verdict, message, evidence}`` as JSON text."""
    return json.dumps([r.to_dict() for r in results], indent=2, allow_nan=False)
