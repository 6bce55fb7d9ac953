"""Robust modifications of the adaptive laws, all off by default (the paper's laws exactly).

- ``deadzone``: adaptation dead-zone (Peterson & Narendra 1982; Ioannou & Sun, *Robust Adaptive
  Control*, 1996, Sec. 8.5.4): every law of channel i (theta_i, k0_i, W_i, k2_i and channel i's
  share of zeta') is frozen while ``|S_i| <= deadzone_i``. With 0 nothing changes, since every law
  vanishes at ``S_i = 0``.
- ``zeta_deadzone``: a wider dead-zone for the Nussbaum argument alone: channel i adds to zeta'
  only while ``|S_i| > zeta_deadzone``. The search for the direction is a transient's business;
  in steady operation the sampled loop leaves a residual S whose product with the bracket is
  positive on average, and this stops the slow drift of zeta it would cause.
- ``leak_k0``, ``leak_k2``, ``leak_zeta``: sigma-modification (Ioannou & Kokotovic 1983; Ioannou &
  Sun Sec. 8.5.2) on the gains that the paper's laws (41), (67), (68) and (39) let only grow:
  ``k0' = ... - leak_k0 k0`` and so on.
- ``zeta_gain``: an adaptation gain gamma_zeta on the Nussbaum argument, ``zeta' = gamma_zeta *
  (39)`` (as in Ge & Wang, IEEE TNN 2004, and most Nussbaum designs since Nussbaum 1983). It
  leaves the proof intact: (47) becomes ``V <= c0 + (1/gamma_zeta) int (g N + 1) zeta'``, still of
  the form of Lemma 3. 1 is the paper's law.
- ``zeta_limit``: projection of the Nussbaum argument onto ``|zeta| <= zeta_limit``: a bounded
  search. It caps the gain |N(zeta)| (N3's exp(zeta^2) otherwise outgrows any sample rate) at the
  price of the Nussbaum property beyond the limit: the search then only covers the gains the
  interval holds, so the limit must leave a lobe of each sign (for N3, > 1). ``inf`` disables it.
- ``theta_bound``: parameter projection of each theta_i and W_i onto the ball of that radius
  (Ioannou & Sun Sec. 8.5.5, the smooth-free "radial" projection applied after each update by the
  simulator's Euler step); ``inf`` disables it.
"""

import jax.numpy as jnp
import numpy as np

from .._pytree import pytree_dataclass, static
from .._validate import as_vector, require
from ..fuzzy import RuleVector

__all__ = ["Modifications"]


@pytree_dataclass
class Modifications:
    """Per-channel options (vectors of length p; a scalar is broadcast)."""

    deadzone: jnp.ndarray
    leak_k0: jnp.ndarray
    leak_k2: jnp.ndarray
    leak_zeta: jnp.ndarray
    zeta_gain: jnp.ndarray
    zeta_deadzone: jnp.ndarray
    theta_bound: float = static(default=float("inf"))
    zeta_limit: float = static(default=float("inf"))

    @classmethod
    def none(cls, p):
        """The paper's laws as written."""
        return cls.build(p)

    @classmethod
    def build(cls, p, deadzone=0.0, leak_k0=0.0, leak_k2=0.0, leak_zeta=0.0, zeta_gain=1.0, theta_bound=np.inf,
              zeta_limit=np.inf, zeta_deadzone=0.0):
        values = dict(deadzone=deadzone, leak_k0=leak_k0, leak_k2=leak_k2)
        arrays = {}
        for name, value in values.items():
            arrays[name] = as_vector(name, value, p)
            require(arrays[name] >= 0, f"`{name}` must be >= 0, got {np.asarray(arrays[name]).tolist()}")
        require(float(leak_zeta) >= 0, f"`leak_zeta` must be >= 0, got {leak_zeta}")
        require(float(zeta_gain) > 0, f"`zeta_gain` must be > 0, got {zeta_gain}")
        require(float(theta_bound) > 0, f"`theta_bound` must be > 0, got {theta_bound}")
        require(float(zeta_limit) > 0, f"`zeta_limit` must be > 0, got {zeta_limit}")
        require(float(zeta_deadzone) >= 0, f"`zeta_deadzone` must be >= 0, got {zeta_deadzone}")
        return cls(leak_zeta=jnp.asarray(float(leak_zeta)), zeta_gain=jnp.asarray(float(zeta_gain)),
                   zeta_deadzone=jnp.asarray(float(zeta_deadzone)),
                   theta_bound=float(theta_bound), zeta_limit=float(zeta_limit), **arrays)

    def nonsmooth_terms(self):
        """The dead-zones that are on (``deadzone``, ``zeta_deadzone`` > 0), as texts for
        :meth:`~fuzzadapt.protocols.Controller.nonsmooth_terms`: the laws switch on and off where
        ``|S_i|`` crosses them, so a cost's local derivative says nothing of its trend there."""
        terms = []
        for name in ("deadzone", "zeta_deadzone"):
            value = np.asarray(getattr(self, name))
            if np.any(value > 0):
                terms.append(f"modifications.{name} = {value.tolist()} (adaptation switched on and off at a "
                             f"threshold: set it to 0)")
        return tuple(terms)

    def zeta_rate(self, active, b, S, zeta):
        """The Nussbaum argument's rate: ``gamma_zeta * sum_i a_i b_i S_i - leak_zeta * zeta`` where
        ``a_i`` is ``active_i`` and also requires ``|S_i| > zeta_deadzone``."""
        searching = active * (jnp.abs(S) > self.zeta_deadzone).astype(active.dtype)
        return self.zeta_gain * jnp.sum(searching * b * S) - self.leak_zeta * zeta

    def limit_zeta(self, zeta):
        """Projection onto ``|zeta| <= zeta_limit`` (the identity when the limit is inf)."""
        if self.zeta_limit == float("inf"):
            return zeta
        return jnp.clip(zeta, -self.zeta_limit, self.zeta_limit)

    def active(self, S):
        """1 where channel i adapts (``|S_i| > deadzone_i``), else 0."""
        return (jnp.abs(S) > self.deadzone).astype(float)

    def project(self, theta):
        """Radial projection onto ``||theta|| <= theta_bound`` (the identity when the bound is inf).
        ``theta`` a vector or a :class:`~fuzzadapt.fuzzy.RuleVector` (projected as the vector it holds)."""
        if self.theta_bound == float("inf"):
            return theta
        if isinstance(theta, RuleVector):
            factor = jnp.minimum(1.0, self.theta_bound / jnp.maximum(theta.norm(), 1e-300))
            return RuleVector(tuple(c * factor for c in theta.chunks))
        norm = jnp.linalg.norm(theta)
        return theta * jnp.minimum(1.0, self.theta_bound / jnp.maximum(norm, 1e-300))
