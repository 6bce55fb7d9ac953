"""The parameters of an exported law as C: the members of ``<prefix>_params`` and what
``<prefix>_params_check`` requires of each.

The members are the controller's, the reference's and the estimator's leaves (the online
controller's parameters, ``dt`` last), then the limits: the divergence judge's bounds
(``limits.state``, ``limits.control``, ``limits.<signal>``: inputs of the traced law) and the
output saturation ``limits.v_max`` (the step writes ``clip(v, -v_max, v_max)``; infinite by
default, so that the C writes what the simulator computes). ``dt`` and the reference's parameters
are ``fa_time`` (double) in every build: the sample time ``k dt`` and the reference are computed
in double, so that a float build's reference neither stair-steps nor drifts over hours.

:data:`RULES` says what each parameter must be, by the end of its name, as the paper and the
library's parameter objects require it (``fuzzadapt.controllers``, ``fuzzadapt.estimators``:
gains positive, leakages non-negative, ...); every entry must be finite (the limits may be
infinite); a fuzzy basis' intervals must be non-empty (``lo < hi``). :func:`check_function` writes
the C check, which names the first offending entry and the rule it breaks.
"""

import re

import numpy as np

from .layout import Member, member_name

__all__ = ["RULES", "param_members", "param_values", "check_function", "limit_members"]

# (pattern of the entry's name, C test of one element `a`, what it says); the first that matches
POSITIVE, NONNEGATIVE = ("{a} > FA_C(0.0)", "> 0"), ("{a} >= FA_C(0.0)", ">= 0")
RULES = (
    (r"dt", POSITIVE, "the sample period"),
    (r"controller\.(lam|k1)", POSITIVE, "the filtered error's and the robust term's gains, eqs. (9), (38)"),
    (r"controller\.gamma[0-3]", POSITIVE, "an adaptation gain, eqs. (40), (41), (65)-(68)"),
    (r"controller\.(sigma|delta)", NONNEGATIVE, "a leakage of the adaptive laws, eqs. (40), (66)"),
    (r"controller\.robust\.width", POSITIVE, "the width of the smooth robust term, Remark 3"),
    (r"controller\.modifications\.(deadzone|leak_k0|leak_k2|leak_zeta|zeta_deadzone)", NONNEGATIVE,
     "a dead band or leakage (Ioannou & Sun 8.5)"),
    (r"controller\.modifications\.(zeta_gain|limit|search\.gain|search\.floor|command_tau|command_rate|k0_layer)",
     POSITIVE,
     "a gain or limit of the modifications"),
    (r"controller\.modifications\.(theta_bound|k0_bound|zeta_limit)", POSITIVE,
     "a projection bound of the adaptive laws (Ioannou & Sun 8.5.5)"),
    (r"controller\.modifications\.search\.ratio", ("{a} > FA_C(1.0)", "> 1"), "the direction search's ratio"),
    (r"controller\.modifications\.search\.growth", ("{a} >= FA_C(1.0)", ">= 1"), "the direction search's growth"),
    (r"controller\.modifications\.search\.dwell", NONNEGATIVE, "the direction search's dwell time"),
    (r"controller\.kp", POSITIVE, "the PD's proportional gain"),
    (r"controller\.kd", NONNEGATIVE, "the PD's derivative gain"),
    (r"reference\.omega", NONNEGATIVE, "the reference's angular frequency"),
    (r"estimator\.T", POSITIVE, "the estimator's time constant"),
    (r"limits\..*", POSITIVE, "a limit (it may be infinite)"),
)


def limit_members(parts):
    """The members of the limits: the judge's bounds (in the traced law) and ``limits.v_max``."""
    bounds = [Member(member_name(name), name, np.dtype(np.float64), (), f"bound of the divergence judge (default "
                     f"{value:g})") for name, value in parts.limit_entries()]
    return bounds + [Member("limits_v_max", "limits.v_max", np.dtype(np.float64), (parts.p,),
                            "the output saturation: v_i is written as clip(v_i, -v_max_i, v_max_i)")]


def param_members(parts):
    """The members of ``<prefix>_params`` before ``derived``: the law's leaves, then the limits."""
    members = [Member(member_name(e.name), e.name, np.dtype(np.float64), tuple(e.shape), _rule_text(e.name),
                      time=e.name == "dt" or e.name.startswith("reference."))
               for e in parts.param_entries()]
    return members + limit_members(parts)


def param_values(parts):
    """The scenario's value of each member of :func:`param_members` (NumPy arrays)."""
    limits = [np.asarray(v) for _, v in parts.limit_entries()] + [np.full(parts.p, np.inf)]
    return [np.asarray(a) for a in parts.param_leaves()] + limits


def _rule(label):
    for pattern, test, why in RULES:
        if re.fullmatch(pattern, label):
            return test, why
    return None


def _rule_text(label):
    found = _rule(label)
    return f"must be {found[0][1]} ({found[1]})" if found else ""


def _intervals(members):
    """``(lo, hi)`` member pairs of the fuzzy bases (``... .basis.lo`` and ``... .basis.hi``)."""
    by_label = {m.label: m for m in members}
    return [(m, by_label[m.label[:-2] + "hi"]) for m in members
            if m.label.endswith(".basis.lo") and m.label[:-2] + "hi" in by_label]


def check_function(prefix, members):
    """The C text of ``const char *<prefix>_params_check(const <prefix>_params *params)``: NULL
    when every member passes, else the first failure, naming the entry and the rule (one exit)."""
    lines = [f"const char *{prefix}_params_check(const {prefix}_params *params)", "{",
             "    const char *why = NULL;", "    int i;"]
    for m in members:
        found = _rule(m.label)
        limit = m.label.startswith("limits.")
        test = "!isnan({a})" if limit else "isfinite({a})"
        if found:
            test += " && " + found[0][0]
        words = (f"must be {found[0][1]} (infinite: no limit)" if limit else
                 f"must be finite{' and ' + found[0][1] if found else ''}{f' ({found[1]})' if found else ''}")
        message = f'why = "{m.label}: {"every entry " if m.shape else ""}{words}";'
        if m.size == 1:
            ref = f"params->{m.name}" + ("" if m.shape == () else "[0]")
            lines += [f"    if (why == NULL && !({test.format(a=ref)}))", f"        {message}"]
        else:
            lines += [f"    for (i = 0; why == NULL && i < {m.size}; ++i)",
                      f"        if (!({test.format(a=f'params->{m.name}[i]')}))", f"            {message}"]
    for lo, hi in _intervals(members):
        lines += [f"    for (i = 0; why == NULL && i < {lo.size}; ++i)",
                  f"        if (!(params->{lo.name}[i] < params->{hi.name}[i]))",
                  f'            why = "{lo.label[:-3]}: every interval must be non-empty, lo < hi (the fuzzy sets, '
                  'eq. (34))";']
    lines += ["    (void)i;", "    return why;", "}"]
    return "\n".join(lines) + "\n"
