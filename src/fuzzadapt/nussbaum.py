"""Nussbaum functions (Section 2.3) and a numerical check of their two defining limits.

A function N is of Nussbaum type if ``limsup_{s->inf} (1/s) int_0^s N = +inf`` and
``liminf_{s->inf} (1/s) int_0^s N = -inf``. The paper lists N1 = zeta^2 cos(zeta),
N2 = zeta cos(sqrt|zeta|) and N3 = cos(pi zeta / 2) exp(zeta^2) (its choice, used in (38) and (63)),
and notes that sine may replace cosine. Lemma 3 needs an *even* N: N1 and N3 are even; N2 and the
sine forms are not (they are offered for comparison, e.g. in ``fuzzadapt study``).
"""

import math

from . import _jax  # noqa: F401  (float64)
import jax.numpy as jnp
import numpy as np

from .errors import ConfigError

__all__ = ["NUSSBAUM_FUNCTIONS", "nussbaum", "running_average", "check_nussbaum"]


def _n1(z):
    return z**2 * jnp.cos(z)


def _n2(z):
    return z * jnp.cos(jnp.sqrt(jnp.abs(z)))


def _n3(z):
    return jnp.cos(0.5 * jnp.pi * z) * jnp.exp(z**2)


def _n1_sin(z):
    return z**2 * jnp.sin(z)


def _n2_sin(z):
    return z * jnp.sin(jnp.sqrt(jnp.abs(z)))


def _n3_sin(z):
    return jnp.sin(0.5 * jnp.pi * z) * jnp.exp(z**2)


NUSSBAUM_FUNCTIONS = {
    "N1": _n1,
    "N2": _n2,
    "N3": _n3,
    "N1-sin": _n1_sin,
    "N2-sin": _n2_sin,
    "N3-sin": _n3_sin,
}
"""Name -> function. ``"N3"`` is the paper's choice and the default everywhere."""

EVEN = frozenset({"N1", "N3"})


def nussbaum(name):
    """The Nussbaum function called ``name`` (one of :data:`NUSSBAUM_FUNCTIONS`)."""
    try:
        return NUSSBAUM_FUNCTIONS[name]
    except KeyError:
        raise ConfigError(f"unknown Nussbaum function `{name}`; expected one of {sorted(NUSSBAUM_FUNCTIONS)}") from None


def running_average(name, s):
    """``(1/s) int_0^s N(zeta) dzeta`` for each ``s > 0`` (adaptive quadrature, piecewise)."""
    from scipy import integrate  # here, not at import: SciPy's integrate costs a run 0.7 s (issue 32)

    fn = nussbaum(name)
    f = lambda z: float(fn(z))  # noqa: E731
    s = np.atleast_1d(np.asarray(s, dtype=float))
    out = np.empty_like(s)
    order = np.argsort(s)
    acc, prev = 0.0, 0.0
    for idx in order:
        acc += integrate.quad(f, prev, s[idx], limit=400)[0]
        prev = s[idx]
        out[idx] = acc / s[idx]
    return out


def check_nussbaum(name, s_max=None, samples=4000):
    """Evidence for the two Nussbaum limits over ``(0, s_max]``.

    Returns the running average on a grid split into two halves, the max and min of each half.
    For a Nussbaum function the later half reaches further both ways: ``max2 > max1 > 0`` and
    ``min2 < min1 < 0``. ``s_max`` defaults to a range where the function's growth shows and
    stays finite in float64 (N3's ``exp(zeta^2)`` overflows near 26).
    """
    nussbaum(name)
    if s_max is None:
        s_max = {"N1": 400.0, "N1-sin": 400.0, "N2": 4.0e4, "N2-sin": 4.0e4, "N3": 20.0, "N3-sin": 20.0}[name]
    s = np.linspace(s_max / samples, s_max, samples)
    avg = running_average(name, s)
    half = samples // 2
    first, second = avg[:half], avg[half:]
    return {
        "max_first": float(first.max()),
        "max_second": float(second.max()),
        "min_first": float(first.min()),
        "min_second": float(second.min()),
        "s_max": float(s_max),
        "grows_both_ways": bool(second.max() > first.max() > 0 and second.min() < first.min() < 0),
    }


def overflow_bound(name):
    """The |zeta| beyond which N(zeta) overflows float64 (inf for the polynomial-growth forms)."""
    if name.startswith("N3"):
        return math.sqrt(math.log(np.finfo(float).max)) - 0.5
    return math.inf
