"""Fuzzy basis functions (the FBF vector psi_i of eq. 34).

Membership functions follow MATLAB / scikit-fuzzy semantics. A uniform partition of ``n`` sets on
``[lo, hi]`` is a left shoulder, ``n - 2`` triangles and a right shoulder (n = 3 is the paper's
"one triangular and two trapezoidal, uniformly distributed" sets, Section 4). Inputs are saturated
to ``[lo, hi]``, so the shoulders stay at 1 outside the interval and the sets sum to one everywhere.

The grid basis uses product inference and centre-average defuzzification: for inputs
``z = (z_1, ..., z_k)`` with ``n_j`` sets each, rule ``l = (l_1, ..., l_k)`` has firing strength
``prod_j mu_{j, l_j}(z_j)`` and ``psi_l = strength_l / sum(strengths)``; ``len(psi) = prod n_j``
(the first input varies slowest).

Sparse evaluation: with uniform hat partitions at most two adjacent sets of each input are
non-zero, so at most ``2^k`` of the ``prod n_j`` rules fire. :meth:`GridBasis.firing` gives their
indices and strengths (bitwise the dense psi's entries: the same expressions in the same order).

Chunked parameter vectors: a vector over the rules (theta_i, W_i) can be held as a
:class:`RuleVector`, equal chunks of at most :data:`RULE_CHUNK` entries along the rule grid
(:meth:`GridBasis.chunking`), with :meth:`GridBasis.strengths_by_chunk` giving psi in the same
pieces. This is for speed in a compiled loop on XLA's CPU backend, see :data:`RULE_CHUNK`.

One rule system's evaluation: :meth:`GridBasis.evaluate` (psi in the chunks of the parameters and,
for a vector held whole, the firing rules) runs as one ``jax.jit`` call named ``rules_<size>``
(:data:`RULES_PREFIX`). XLA inlines the call, so a simulation computes what it computes without
it; the call marks where the rule system is in a traced law, and the C export writes it as a C
function of its own, one per distinct structure (docs/export.md).
"""

import functools
import itertools
import math

from . import _jax  # noqa: F401  (float64)
import jax
import jax.numpy as jnp
import numpy as np

from ._pytree import field, pytree_dataclass, static
from ._validate import require, vector
from .errors import ConfigError, limit

__all__ = ["trimf", "trapmf", "uniform_partition", "partition_from_shapes", "GridBasis", "RuleVector",
           "RULE_CHUNK", "RULES_PREFIX"]

#: Largest chunk of a :class:`RuleVector`, in float64 entries (512 bytes). XLA's CPU runtime runs
#: the kernels of a loop body one after the other, at a few tens of ns each, when no buffer they
#: touch exceeds 512 bytes; otherwise through its concurrent executor, whose bookkeeping costs
#: about 0.1 us per kernel. (XLA's ``ThunkExecutor``, ``execute_sequential_buffer_threshold``:
#: hard-coded, not a setting.) Measured on Example 1: the compiled step alone (controller with
#: 243 + 81 rules, RK4 robot) takes ~1.5 us with theta in chunks of 27 against ~3.8 us with
#: vectors of 243 and 81.
RULE_CHUNK = 64

#: The name of the jit call of one rule system's evaluation (:meth:`GridBasis.evaluate`) is this
#: prefix and the number of rules: ``rules_243``.
RULES_PREFIX = "rules_"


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
    return jnp.maximum(0.0, 1.0 - jnp.abs(position[..., None] - jnp.arange(n, dtype=position.dtype)))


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


def _count(n):
    """A whole number for a message: exact up to 15 digits, then rounded (a huge int has no str)."""
    if n < 10**15:
        return str(n)
    return f"{float(n):.3g}" if n.bit_length() < 1000 else f"about 1e{n.bit_length() * math.log10(2):.0f}"


def _sets(value, k):
    """Sets per input as a tuple of k ints >= 2 (one number is used for every input)."""
    sets = tuple(int(n) for n in np.atleast_1d(value))
    if len(sets) == 1 and k > 1:
        sets = sets * k
    require(len(sets) == k, f"`sets` must have one entry per input ({k}), got {len(sets)}")
    if not all(n >= 2 for n in sets):
        shown = ", ".join(_count(n) if n >= 0 else "-" + _count(-n) for n in sets[:8]) + (", ..." if k > 8 else "")
        raise ConfigError(f"`sets` must be at least 2 per input, got [{shown}]")
    return sets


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

    lo: jnp.ndarray = field(converter=vector())
    hi: jnp.ndarray = field(converter=vector(lambda owner: owner.lo.shape[0]))
    sets: tuple = static(converter=lambda value, *, name, owner: _sets(value, int(np.size(owner.lo))))

    def __check_init__(self):
        require(np.all(np.asarray(self.lo) < np.asarray(self.hi)),
                f"each interval needs lo < hi, got lo={np.asarray(self.lo).tolist()}, hi={np.asarray(self.hi).tolist()}")
        most = limit("FUZZADAPT_MAX_RULES")
        digits = sum(math.log10(n) for n in self.sets)  # not prod(sets) first: 10^6 factors take minutes
        if digits >= 300 or math.prod(self.sets) > most:  # refused before psi or theta exists
            shown = ", ".join(_count(n) for n in self.sets[:8]) + (", ..." if len(self.sets) > 8 else "")
            inputs = f" ({len(self.sets)} inputs)" if len(self.sets) > 8 else ""
            rules = _count(math.prod(self.sets)) if digits < 300 else f"about 1e{digits:.0f}"
            raise ConfigError(f"`sets` [{shown}]{inputs} make {rules} rules (8 bytes each in every vector over the "
                              f"rules), more than the limit of {most} rules per fuzzy system "
                              "(set FUZZADAPT_MAX_RULES to raise it)")

    @property
    def n_inputs(self):
        return len(self.sets)

    @property
    def size(self):
        """Number of rules, ``prod(sets)`` (a Python int: no int64 overflow)."""
        return math.prod(self.sets)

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

    # --- sparse evaluation: the 2^k rules that can fire ---------------------------------------

    def positions(self, z):
        """Each input saturated to ``[lo, hi]``, in units of its set width: shape ``(k,)``, entry j
        in ``[0, sets[j] - 1]``; set l of input j is the hat ``max(0, 1 - |position_j - l|)``."""
        z = jnp.asarray(z, dtype=float)
        scale = (np.asarray(self.sets, dtype=float) - 1.0) / (self.hi - self.lo)
        return (jnp.clip(z, self.lo, self.hi) - self.lo) * scale

    @property
    def strides(self):
        """The rule-index stride of each input (first input slowest): ``prod(sets[j+1:])``."""
        return np.array([math.prod(self.sets[j + 1:]) for j in range(self.n_inputs)], dtype=np.int64)

    @property
    def _corner_bits(self):
        """``(2^k, k)`` bools: row c is corner c of a cell, first input most significant."""
        return np.array(list(itertools.product((False, True), repeat=self.n_inputs)), dtype=bool)

    def cell(self, z):
        """The firing cell at ``z``: ``(left, weights)``.

        ``left`` (k,) int32: for each input the lower of the two adjacent sets that can be non-zero,
        ``clip(floor(position), 0, sets - 2)`` (at the right edge the pair is ``(n - 2, n - 1)``
        with memberships ``(0, 1)``). ``weights`` (2^k,): the strengths of the rules ``left + b``,
        ``b`` in {0, 1}^k, first input slowest; every other rule has strength exactly 0.
        """
        pos = self.positions(z)
        left = jnp.clip(jnp.floor(pos), 0.0, np.asarray(self.sets, dtype=float) - 2.0)
        # the dense memberships' expression (uniform_partition) at the two sets: the same values
        low = jnp.maximum(0.0, 1.0 - jnp.abs(pos - left))
        high = jnp.maximum(0.0, 1.0 - jnp.abs(pos - (left + 1.0)))
        # the product runs over the inputs left to right, as the dense strengths' outer products
        bits = self._corner_bits
        weights = jnp.where(bits[:, 0], high[0], low[0])
        for j in range(1, self.n_inputs):
            weights = weights * jnp.where(bits[:, j], high[j], low[j])
        return left.astype(jnp.int32), weights

    def cell_indices(self, left):
        """The rule indices ``(2^k,)`` int32 of a cell's weights (distinct, ascending)."""
        base = left[0] * np.int32(self.strides[0])
        for j in range(1, self.n_inputs):
            base = base + left[j] * np.int32(self.strides[j])
        return base + (self._corner_bits.astype(np.int64) @ self.strides).astype(np.int32)

    def firing(self, z):
        """``(indices, weights)``, each ``(2^k,)``: the rules that can fire at ``z`` and their
        strengths, so that ``GridBasis(z) == zeros(size).at[indices].set(weights)``; indices
        distinct and ascending, first input slowest as in the dense layout."""
        left, weights = self.cell(z)
        return self.cell_indices(left), weights

    def expand(self, firing):
        """The dense psi from ``firing(z)``: its weights written into zeros, shape ``(size,)``."""
        indices, weights = firing
        return jnp.zeros(self.size, dtype=weights.dtype).at[indices].set(
            weights, unique_indices=True, indices_are_sorted=True, mode="promise_in_bounds")

    def dot(self, theta, firing):
        """``theta^T psi(z)`` from ``firing(z)``: a sum over the 2^k firing rules only, in a fixed
        order (pairwise, input by input)."""
        indices, weights = firing
        terms = theta.at[indices].get(unique_indices=True, indices_are_sorted=True, mode="promise_in_bounds")
        terms = terms * weights
        for _ in range(self.n_inputs):
            terms = terms.reshape(2, -1)
            terms = terms[0] + terms[1]
        return terms[0]

    # --- chunked parameter vectors ----------------------------------------------------------

    def chunking(self, limit=RULE_CHUNK):
        """``(lead, count, length)``: a vector over the rules split into ``count`` chunks of
        ``length <= limit`` entries, one per value of the first ``lead`` inputs (the trailing
        inputs' rules in each). ``lead`` is the least number that fits; ``limit=None`` (or a
        split into more than ``limit`` chunks) gives one chunk, the whole vector."""
        if limit is None or self.size <= limit:
            return 0, 1, self.size
        lead = next(m for m in range(self.n_inputs + 1) if math.prod(self.sets[m:]) <= limit)
        count = math.prod(self.sets[:lead])
        if count > limit:
            return 0, 1, self.size
        return lead, count, math.prod(self.sets[lead:])

    def split(self, theta, limit=RULE_CHUNK):
        """A vector over the rules (``(..., size)``, any leading batch axes) as a :class:`RuleVector`
        chunked by :meth:`chunking`; a RuleVector is re-chunked if it has another chunking."""
        _, count, length = self.chunking(limit)
        if isinstance(theta, RuleVector):
            if len(theta.chunks) == count and all(np.shape(c)[-1] == length for c in theta.chunks):
                return theta
            theta = theta.vector()
        theta = jnp.asarray(theta, dtype=float)
        require(theta.shape[-1] == self.size, f"a rule vector of this basis has {self.size} entries, "
                f"got shape {tuple(theta.shape)}")
        return RuleVector(tuple(theta[..., i * length:(i + 1) * length] for i in range(count)))

    def strengths_by_chunk(self, z, limit=RULE_CHUNK):
        """The rule strengths (psi) in the chunks of :meth:`chunking`: a tuple of ``count`` arrays
        of ``length``, bitwise the pieces of ``GridBasis(z)`` (the same products in the same order)."""
        lead, _, _ = self.chunking(limit)
        mus = self.memberships(z)
        pieces = []
        for index in itertools.product(*(range(n) for n in self.sets[:lead])):
            strength = mus[0] if lead == 0 else mus[0][index[0]]
            for j in range(1, lead):
                strength = strength * mus[j][index[j]]
            for j in range(max(lead, 1), self.n_inputs):
                strength = (jnp.reshape(strength, (-1, 1)) * mus[j][None, :]).reshape(-1)
            pieces.append(jnp.reshape(strength, (-1,)))
        return tuple(pieces)

    def normalised(self, z):
        """``strengths / sum(strengths)`` computed literally (for checks)."""
        s = self.strengths(z)
        return s / jnp.sum(s)

    # --- one rule system's evaluation -------------------------------------------------------

    def evaluate(self, z, limit=RULE_CHUNK):
        """``(pieces, firing)`` at ``z``: ``pieces`` psi in the chunks of :meth:`chunking`
        (:meth:`strengths_by_chunk`) and ``firing`` None; for a vector held whole (one chunk)
        ``pieces`` is ``()`` and ``firing`` :meth:`firing`'s ``(indices, weights)``: the 2^k rules
        that fire, all a law of a whole vector needs (:class:`~fuzzadapt.controllers.approximator.RuleRate`).

        Computed in one ``jax.jit`` call named ``rules_<size>`` (:data:`RULES_PREFIX`), which XLA
        inlines (the values are those of the same expressions without it) and the C export writes
        as a function of its own."""
        psi, firing = _rule_system(self.size)(self, z, limit)  # (the C names its results psi_<n>)
        return psi, firing


@functools.cache
def _rule_system(size):
    """:meth:`GridBasis.evaluate`'s body for a basis of ``size`` rules, jitted and named
    ``rules_<size>`` (its call's ``name`` in a jaxpr); the basis' ``sets`` and ``limit`` are static."""
    def evaluation(basis, z, limit):
        if basis.chunking(limit)[1] == 1:
            return (), basis.firing(z)
        return basis.strengths_by_chunk(z, limit), None

    evaluation.__name__ = evaluation.__qualname__ = f"{RULES_PREFIX}{size}"
    return jax.jit(evaluation, static_argnums=2)


@pytree_dataclass
class RuleVector:
    """A vector over the rules of a :class:`GridBasis` held as chunks (the pytree's leaves), first
    rule first: the adaptive parameters theta_i, W_i of the controllers (:meth:`GridBasis.split`).

    It reads as the vector it holds: ``np.asarray(v)`` (or :meth:`vector` inside JAX code) is the
    concatenation, of shape ``(..., size)`` (leading axes where the chunks are batched, e.g. under
    ``vmap``); ``shape``, ``len`` and indexing refer to that vector.
    """

    chunks: tuple

    def vector(self):
        """The vector, ``jnp.concatenate(chunks, axis=-1)`` (a JAX array; traceable)."""
        if len(self.chunks) == 1:
            return jnp.asarray(self.chunks[0])
        return jnp.concatenate([jnp.asarray(c) for c in self.chunks], axis=-1)

    def norm(self):
        """The Euclidean norm of the vector (traceable), without concatenating the chunks: their
        squares summed elementwise, then one sum (``jnp.linalg.norm`` of a single chunk)."""
        if len(self.chunks) == 1:
            return jnp.linalg.norm(self.chunks[0], axis=-1)
        if len({np.shape(c)[-1] for c in self.chunks}) == 1:
            squares = self.chunks[0] * self.chunks[0]
            for c in self.chunks[1:]:
                squares = squares + c * c
            return jnp.sqrt(jnp.sum(squares, axis=-1))
        return jnp.sqrt(sum(jnp.sum(c * c, axis=-1) for c in self.chunks))

    def __array__(self, dtype=None, copy=None):
        out = np.concatenate([np.asarray(c) for c in self.chunks], axis=-1)
        return out if dtype is None else out.astype(dtype)

    @property
    def shape(self):
        first = np.shape(self.chunks[0])
        return tuple(first[:-1]) + (sum(np.shape(c)[-1] for c in self.chunks),)

    @property
    def ndim(self):
        return len(self.shape)

    @property
    def size(self):
        return math.prod(self.shape)

    @property
    def dtype(self):
        return self.chunks[0].dtype

    def __len__(self):
        return self.shape[0]

    def __getitem__(self, index):
        return self.vector()[index]

    def __repr__(self):
        return f"RuleVector(shape={self.shape}, chunks={len(self.chunks)})"
