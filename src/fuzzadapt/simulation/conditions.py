"""Real-world conditions the paper leaves out, all off by default: sensor noise, a disturbance
torque, actuator saturation and a one-sample computation delay (docs/semantics.md, "Conditions").

- ``noise_std`` (n,): Gaussian white noise on the state the controller reads,
  ``x_meas,k = x_k + noise_std * z_k`` with ``z_k ~ N(0, I)`` drawn from ``(seed, k)`` alone, so a
  run is reproducible bit for bit and the plant integrates the true state;
- ``disturbance``: ``d(t)`` (p,), added to the actuator output before the plant, evaluated at each
  RK4 stage's time; ``d(t, params)`` when ``disturbance_param_names`` names its params, whose
  values are the leaf ``disturbance_params`` (a ``[conditions] params`` table: a new value
  re-uses the compiled loop);
- ``u_max`` (p,): saturation of the actuator output, ``u = clip(N(v), -u_max, u_max)``, after the
  dead-zone or backlash;
- ``compute_delay = 1``: the control applied over ``[t_k, t_(k+1)]`` is the one computed from the
  measurement at ``t_(k-1)`` (zero over the first step);
- ``rate_max`` (p,): a rate limit on the actuator's input, ``|v_k - v_(k-1)| <= rate_max dt`` (the
  previous input kept in the loop's carry, 0 before the first step; issue 18).

The compiled C engine (:mod:`fuzzadapt.export.engine`) does not draw: it hands the loop the draws
of the samples it runs as :class:`NoiseDraws` (:func:`normal_draws`, computed by ``jax.random``
itself on the same keys, so bit for bit the z_k the JAX loop draws), and :meth:`Conditions.measure`
reads z_k from them (``Conditions.draws``; None, the default, draws in the loop).
"""

import functools

from .. import _jax  # noqa: F401  (float64)
import jax
import jax.numpy as jnp

from .._pytree import evolve, field, pytree_dataclass, static
from .._validate import vector
from ..errors import ConfigError
from ..expressions.names import param_names_field

__all__ = ["Conditions", "NoiseDraws", "normal_draws"]


def _optional_vector(check=None):
    convert = vector(check=check)

    def optional(value, *, name, owner):
        return None if value is None else convert(value, name=name, owner=owner)
    return optional


def _delay(value, *, name, owner):
    if value not in (0, 1):
        raise ConfigError(f"`compute_delay` must be 0 or 1 (samples), got {value!r}")
    return int(value)


@pytree_dataclass
class NoiseDraws:
    """The standard normal draws ``z_k`` of the samples ``k = first, first + 1, ...``: ``z`` (m, size),
    row ``k - first`` for sample ``k`` (what :meth:`Conditions.measure` reads instead of drawing)."""

    first: jnp.ndarray
    z: jnp.ndarray


@functools.partial(jax.jit, static_argnums=(2, 3))
def _draws(seed, first, count, size):
    key = jax.random.key(seed)
    ks = first + jnp.arange(count, dtype=first.dtype)
    return jax.vmap(lambda k: jax.random.normal(jax.random.fold_in(key, k), (size,), dtype=float))(ks)


def normal_draws(seed, first, count, size):
    """:class:`NoiseDraws` of samples ``first .. first + count - 1``, ``size`` entries each: row j is
    ``jax.random.normal(fold_in(key(seed), first + j), (size,))``, the z_k of
    :meth:`Conditions.measure` bit for bit (the same generator on the same keys, batched)."""
    first = jnp.asarray(first, dtype=jnp.result_type(int))
    return NoiseDraws(first, _draws(jnp.asarray(seed, dtype=jnp.uint32), first, int(count), int(size)))


@pytree_dataclass
class Conditions:
    """Noise, disturbance, saturation and computation delay of a run (module docstring)."""

    noise_std: jnp.ndarray | None = field(default=None, converter=_optional_vector("nonnegative"))
    seed: jnp.ndarray = field(default=0, converter=lambda value, *, name, owner: jnp.asarray(int(value), dtype=jnp.uint32))
    u_max: jnp.ndarray | None = field(default=None, converter=_optional_vector("positive"))
    disturbance: object = static(default=None)
    compute_delay: int = static(default=0, converter=_delay)
    disturbance_param_names: tuple = static(default=(), converter=param_names_field)
    disturbance_params: jnp.ndarray = field(default=(), converter=vector(
        lambda owner: len(owner.disturbance_param_names), label="disturbance_params"))
    rate_max: jnp.ndarray | None = field(default=None, converter=_optional_vector("positive"))
    draws: NoiseDraws | None = None

    def measure(self, x, k):
        """The state the controller reads at sample ``k``: ``x + noise_std * z_k``, z_k drawn from
        ``(seed, k)``, or read from :attr:`draws` (row ``k - draws.first``) where they are given."""
        if self.noise_std is None:
            return x
        if self.draws is None:
            z = jax.random.normal(jax.random.fold_in(jax.random.key(self.seed), k), x.shape, dtype=x.dtype)
        else:
            z = jax.lax.dynamic_index_in_dim(self.draws.z, k - self.draws.first, 0, keepdims=False)
        return x + self.noise_std * z

    def with_draws(self, draws):
        """These conditions reading their noise from ``draws`` (:class:`NoiseDraws`): a copy built
        without the converters, so it works on traced leaves."""
        return evolve(self, draws=draws)

    def saturate(self, u):
        """The actuator output after the saturation."""
        return u if self.u_max is None else jnp.clip(u, -self.u_max, self.u_max)

    def torque(self, t):
        """``d(t)`` (or ``None`` without a disturbance)."""
        if self.disturbance is None:
            return None
        names, params = self.disturbance_param_names, self.disturbance_params
        return jnp.asarray(self.disturbance(t, params) if names else self.disturbance(t), dtype=float)

    def check(self, n, p):
        """Sizes against the plant: ``noise_std`` one per state, ``u_max`` one per input."""
        if self.noise_std is not None and self.noise_std.shape != (n,):
            raise ConfigError(f"`noise_std` needs {n} entries (one per state), got {self.noise_std.shape[0]}")
        if self.u_max is not None and self.u_max.shape != (p,):
            raise ConfigError(f"`u_max` needs {p} entries (one per input), got {self.u_max.shape[0]}")

    def rate_limit(self, v, v_prev, dt):
        """The actuator's input under the rate limit ``|v_k - v_(k-1)| <= rate_max dt`` (issue 18):
        ``v_prev + clip(v - v_prev, -rate_max dt, rate_max dt)``; ``v`` itself without a limit."""
        if self.rate_max is None:
            return v
        step = self.rate_max * dt
        return v_prev + jnp.clip(v - v_prev, -step, step)

    def check_rate(self, p):
        """``rate_max`` one per input."""
        if self.rate_max is not None and self.rate_max.shape != (p,):
            raise ConfigError(f"`rate_max` needs {p} entries (one per input), got {self.rate_max.shape[0]}")
