"""Fuzzy basis functions (the FBF vector psi_i of eq. 34).

Membership functions follow MATLAB / scikit-fuzzy semantics. A uniform partition of ``n`` sets on
``[lo, hi]`` is a left shoulder, ``n - 2`` triangles and a right shoulder (n = 3 is the paper's
"one triangular and two trapezoidal, uniformly distributed" sets, Section 4). Inputs are saturated
to ``[lo, hi]``, so the shoulders stay at 1 outside the interval and the sets sum to one everywhere.

The grid basis uses product inference and centre-average defuzzification: for inputs
``z = (z_1, ..., z_k)`` with ``n_j`` sets each, rule ``l = (l_1, ..., l_k)`` has firing strength
``prod_j mu_{j, l_j}(z_j)`` and ``psi_l = strength_l / sum(strengths)``; ``len(psi) = prod n_j``
(the first input varies slowest).
"""

import jax.numpy as jnp
import numpy as np

from ._pytree import pytree_dataclass, static
from ._validate import as_vector, require

__all__ = ["trimf", "trapmf", "uniform_partition", "partition_from_shapes", "GridBasis"]


def _safe_div(num, den):
    return num / jnp.where(den == 0, 1.0, den)


def trimf(z, a, b, c):
    """Triangular membership with feet ``a``, ``c`` and peak ``b`` (``a <= b <= c``).

    As scikit-fuzzy's ``trimf``: 1 at ``z == b``, linear on ``(a, b)`` and ``(b, c)``, 0 elsewhere;
    ``a == b`` or ``b == c`` gives a one-sided (shoulder) triangle.
    """
    z = jnp.asarray(z, dtype=float)
    left = _safe_div(z - a, b - a)
    right = _safe_div(c - z, c - b)
    y = jnp.where((a < z) & (z < b), left, 0.0)
    y = jnp.where((b < z) & (z < c), right, y)
    return jnp.where(z == b, 1.0, y)


def trapmf(z, a, b, c, d):
    """Trapezoidal membership: 0 below ``a``, rising to 1 at ``b``, 1 on ``[b, c]``, 0 above ``d``.

    As scikit-fuzzy's ``trapmf`` (``a <= b <= c <= d``). ``a == b`` makes a vertical left edge
    (1 from ``a`` on): with the input saturated to ``[a, d]`` that is an open left shoulder;
    ``c == d`` likewise on the right.
    """
    z = jnp.asarray(z, dtype=float)
    y = jnp.where(z <= b, trimf(z, a, b, b), 1.0)
    y = jnp.where(z >= c, trimf(z, c, c, d), y)
    return jnp.where((z < a) | (z > d), 0.0, y)


def uniform_partition(z, lo, hi, n):
    """Memberships of ``z`` in ``n >= 2`` uniformly spread sets on ``[lo, hi]``; shape ``(n,)``.

    Set 0 is the left shoulder ``trapmf(lo, lo, lo, lo + w)``, sets 1..n-2 the triangles
    ``trimf(c_k - w, c_k, c_k + w)`` and set n-1 the right shoulder ``trapmf(hi - w, hi, hi, hi)``,
    with ``w = (hi - lo)/(n - 1)`` and centres ``c_k = lo + k w``; the input is clipped to
    ``[lo, hi]`` first. On the clipped input all n sets are the hat ``max(0, 1 - |z - c_k| / w)``,
    which is how they are computed, in units of w (one vectorised expression; the tests check it against the
    trimf/trapmf form). ``z``, ``lo`` and ``hi`` may be arrays of k inputs: the result is ``(k, n)``.
    """
    z, lo, hi = (jnp.asarray(a, dtype=float) for a in (z, lo, hi))
    position = (jnp.clip(z, lo, hi) - lo) * ((n - 1) / (hi - lo))  # in units of w, in [0, n-1]
    return jnp.maximum(0.0, 1.0 - jnp.abs(position[..., None] - jnp.arange(n)))


def partition_from_shapes(z, lo, hi, n):
    """The same partition built set by set from :func:`trapmf` and :func:`trimf` (for reference)."""
    z = jnp.clip(z, lo, hi)
    w = (hi - lo) / (n - 1)
    sets = [trapmf(z, lo, lo, lo, lo + w)]
    for k in range(1, n - 1):
        c = lo + k * w
        sets.append(trimf(z, c - w, c, c + w))
    sets.append(trapmf(z, hi - w, hi, hi, hi))
    return jnp.stack(sets)


@pytree_dataclass
class GridBasis:
    """Fuzzy basis on a grid of uniform partitions, one per input (eq. 34's psi).

    Parameters
    ----------
    lo, hi : array_like, shape (k,)
        The interval of each input (``lo < hi``).
    sets : tuple of int
        Number of fuzzy sets per input (each >= 2).
    """

    lo: jnp.ndarray
    hi: jnp.ndarray
    sets: tuple = static()

    def __post_init__(self):
        sets = tuple(int(n) for n in np.atleast_1d(self.sets))
        lo = as_vector("lo", self.lo)
        hi = as_vector("hi", self.hi, size=lo.shape[0])
        if len(sets) == 1 and lo.shape[0] > 1:
            sets = sets * lo.shape[0]
        require(len(sets) == lo.shape[0], f"`sets` must have one entry per input ({lo.shape[0]}), got {len(sets)}")
        require(np.all(np.asarray(sets) >= 2), f"`sets` must be at least 2 per input, got {list(sets)}")
        require(np.all(np.asarray(lo) < np.asarray(hi)), f"each interval needs lo < hi, got lo={np.asarray(lo).tolist()}, hi={np.asarray(hi).tolist()}")
        object.__setattr__(self, "lo", lo)
        object.__setattr__(self, "hi", hi)
        object.__setattr__(self, "sets", sets)

    @property
    def n_inputs(self):
        return len(self.sets)

    @property
    def size(self):
        """Number of rules, ``prod(sets)``."""
        return int(np.prod(self.sets))

    def memberships(self, z):
        """Memberships of each input: a tuple of arrays, the j-th of shape ``(sets[j],)``."""
        z = jnp.asarray(z, dtype=float)
        if len(set(self.sets)) == 1:
            mus = uniform_partition(z, self.lo, self.hi, self.sets[0])
            return tuple(mus[j] for j in range(self.n_inputs))
        return tuple(uniform_partition(z[j], self.lo[j], self.hi[j], n) for j, n in enumerate(self.sets))

    def strengths(self, z):
        """Firing strengths of all rules (product inference), shape ``(prod(sets),)``."""
        mus = self.memberships(z)
        strength = mus[0]
        for mu in mus[1:]:
            strength = (strength[:, None] * mu[None, :]).reshape(-1)
        return strength

    def __call__(self, z):
        """The normalised basis vector psi(z) = strengths / sum(strengths), shape ``(prod(sets),)``.

        The sets of each input sum to 1 everywhere (saturated uniform partitions), so the sum of
        the rule strengths is identically 1 (a product of sums of ones) and the centre-average
        denominator is omitted: it would cost a reduction per sample and change nothing but
        rounding. :meth:`normalised` computes the quotient explicitly.
        """
        return self.strengths(z)

    def normalised(self, z):
        """``strengths / sum(strengths)`` computed literally (for checks)."""
        s = self.strengths(z)
        return s / jnp.sum(s)
