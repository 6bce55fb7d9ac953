"""The controller's update: what a step of a sampled law says of its state one sample period later,
and the one ``advance`` that applies it (:class:`~fuzzadapt.protocols.Controller`).

A step ``controller(x, xd, state)`` returns the control and an :class:`Update`; the loop holds the
control over the period ``dt`` and calls ``controller.advance(state, update, dt)``, which every
shipped controller inherits from :class:`SampledLaw`. Each entry of the state is moved by one of:

- a *rate* (the adaptive laws (39)-(41), (50)-(51), (64)-(68), the PID's integral): forward Euler,
  ``entry + dt * rate``;
- a rate with a *lag* time constant tau (the PID's derivative filter, ``tau z' = q - z``): the
  exact step of that first-order lag with its input held over the period (step-invariant
  sampling), ``entry + tau (1 - exp(-dt / tau)) * rate``, stable for every dt where Euler is not
  for ``dt > 2 tau``;
- an *exact* value: the entry's new value itself, a decision or a stored sample (the switched
  direction of the hysteresis search, computed torque's desired entries); with a rate too, the
  value the step starts from (computed torque's clock ``h``: 0 at the sample, rate 1, so ``dt``
  at the next one);

A rate may also take its step itself (:class:`SteppedRate`): the rate of a parameter vector held
whole, ``active (decay theta + gain psi)`` with only the firing rules' psi non-zero
(:class:`~.approximator.RuleRate`), steps every entry by its decay and recomputes the firing ones,
so the loop never forms the dense psi.

then the law's projections (:meth:`SampledLaw.project`: theta_bound, k0_bound, zeta_limit), then
the *restarts*: a factor per entry, 1 to keep it and 0 to restart it from zero, for a decision
taken at the sample (a switch of the hysteresis search restarts its dwell clock and, with
``switch_reset``, the adaptive parameters); a factor is a pytree prefix of its entry, so a tuple of
p factors restarts a tuple of p parameter vectors one by one (a per-channel search restarts only
the channels it switches: issue 29).
"""

import abc

from .. import _jax  # noqa: F401  (float64)
import jax
import jax.numpy as jnp

from .._pytree import field, pytree_dataclass
from ..fuzzy import RuleVector

__all__ = ["Update", "SampledLaw", "SteppedRate"]


def _table():
    return field(default_factory=dict)


class SteppedRate(abc.ABC):
    """A rate that takes its own forward Euler step, for an entry (a leaf or a
    :class:`~fuzzadapt.fuzzy.RuleVector`) whose rate is held in a form of its own
    (:class:`~.approximator.RuleRate`). :meth:`SampledLaw.advance` calls :meth:`step`."""

    @abc.abstractmethod
    def step(self, start, length):
        """``start + length * rate``, shaped as ``start``."""

    @abc.abstractmethod
    def vector(self):
        """The rate as the array it stands for (shaped as its entry's vector)."""


def _euler(start, rate, length):
    """``start + length * rate`` entry by entry; a :class:`SteppedRate` steps itself."""
    def one(a, d):
        if isinstance(d, SteppedRate):
            return d.step(a, length)
        return jax.tree_util.tree_map(lambda x, y: x + length * y, a, d)

    return jax.tree_util.tree_map(one, start, rate, is_leaf=lambda node: isinstance(node, RuleVector))


@pytree_dataclass
class Update:
    """How a controller's state moves over one sample period (module docstring): dicts keyed by
    the state's entries, each value shaped like its entry (a pytree of the same structure; a rate
    may be a :class:`SteppedRate` in place of a vector it stands for), a lag and a restart shaped
    like its entry's leaves or broadcast to them.

    - ``rates``: the entry's time derivative (forward Euler, or with ``lags`` the lag's exact step);
    - ``exact``: the entry's new value, or, for an entry that also has a rate, its value at the
      start of the step;
    - ``lags``: the time constant of an entry whose rate is a first-order lag's (it has a rate);
    - ``restarts``: a factor (1 keeps, 0 restarts from zero) applied after the step and the
      projections: a pytree prefix of its entry (one factor, or a tuple of factors for an entry
      that is a tuple), each factor broadcast to the leaves below it.

    Every entry of the state has a rate or an exact value, so the update names the whole state;
    :meth:`check` says so at trace time.
    """

    rates: dict = _table()
    exact: dict = _table()
    lags: dict = _table()
    restarts: dict = _table()

    def join(self, other):
        """The two updates as one; an entry may not be given twice the same way."""
        parts = {}
        for name in ("rates", "exact", "lags", "restarts"):
            mine, theirs = getattr(self, name), getattr(other, name)
            twice = sorted(set(mine) & set(theirs))
            if twice:
                raise ValueError(f"both updates give {name} of {twice}")
            parts[name] = {**mine, **theirs}
        return Update(**parts)

    def check(self, state):
        """A ``TypeError`` unless every entry of ``state`` has a rate or an exact value, and every
        lag and restart is of an entry of the state (the lags of entries with a rate)."""
        keys = set(state)
        named = set(self.rates) | set(self.exact)
        if named != keys:
            raise TypeError(f"the update names {sorted(named)}, the state holds {sorted(keys)}")
        if not set(self.lags) <= set(self.rates):
            raise TypeError(f"lags {sorted(set(self.lags) - set(self.rates))} have no rate")
        if not set(self.restarts) <= keys:
            raise TypeError(f"restarts {sorted(set(self.restarts) - keys)} are not entries of the state")


class SampledLaw:
    """The one :meth:`advance` of every shipped controller, and the two hooks it calls: :meth:`held`
    (the state in the form the law holds it) and :meth:`project` (the law's projections after the
    step), both the identity here."""

    def held(self, state):
        """``state`` in the form the law holds it (the identity here; the fuzzy laws hold their
        parameter vectors in chunks: :meth:`~.base.ControllerMixin.held`)."""
        return state

    def project(self, state):
        """The law's projections after each step (the identity here)."""
        return state

    def advance(self, state, update, dt):
        """The state one sample period ``dt`` later: each entry from its exact value or its old
        one, stepped by its rate (forward Euler, or a lag's exact step), then :meth:`project`, then
        the restarts (the module docstring)."""
        state = self.held(state)
        update.check(state)
        rates = self.held(update.rates)
        new = {}
        for key, old in state.items():
            start = update.exact.get(key, old)
            if key not in rates:
                new[key] = start
                continue
            if key in update.lags:
                tau = update.lags[key]
                length = -jnp.expm1(-dt / tau) * tau
            else:
                length = dt
            new[key] = _euler(start, rates[key], length)
        new = self.project(new)
        for key, factor in update.restarts.items():
            new[key] = jax.tree_util.tree_map(lambda f, part: jax.tree_util.tree_map(lambda a: f * a, part),
                                              factor, new[key])
        return new
