"""Pieces shared by the controllers: the sequential control law (eq. 32) and input checks."""

from .. import _jax  # noqa: F401  (float64)
import jax.numpy as jnp

from ..fuzzy import RULE_CHUNK

__all__ = ["sequential_control", "check_approximators"]


def check_approximators(approximators, n_states, p, label="fuzzy"):
    """One approximator per channel, each with admissible inputs (eq. 32)."""
    from ..errors import ConfigError

    if len(approximators) != p:
        raise ConfigError(f"`{label}` needs one fuzzy system per output ({p}), got {len(approximators)}")
    for i, approx in enumerate(approximators):
        approx.check(i, n_states, p)


def sequential_control(approximators, theta, x, S, gain, robust_gain, feedback_gain, robust, limit=RULE_CHUNK,
                       command_limit=None, delivered=None):
    """Compute ``v_i = gain_i * b_i`` in the order ``i = p, ..., 1`` (eq. 32), where

    ``b_i = theta_i^T psi_i(z_i) + robust_gain_i rho(S_i) + feedback_gain_i S_i``

    and ``z_i`` may contain ``v_j`` for ``j > i``. ``theta`` are :class:`~fuzzadapt.fuzzy.RuleVector`
    held in the chunks of ``limit``. ``command_limit`` (p,), optional: each ``v_i`` is clipped to
    ``+-command_limit_i`` as it is computed, so the lower channels' z_i read the command the
    actuator gets (limit-aware adaptation, :mod:`.modifications`); the unclipped command is
    ``gain * b``. ``delivered`` (p,), optional: the command the actuator receives where it is not
    ``v`` (a command filter's state, :mod:`.modifications` ``command_tau``), which the z_i then read
    in place of the v_j. Returns ``(v, b, psi, rho)``; ``psi`` are the basis values
    (:class:`~.approximator.BasisValue`), ``rho = robust(S)``.
    """
    p = len(approximators)
    rho = robust(S)
    v, b, psi = [None] * p, [None] * p, [None] * p
    read = v if delivered is None else [delivered[j] for j in range(p)]
    for i in reversed(range(p)):
        psi[i] = approximators[i].evaluate(x, S, read, limit)
        b[i] = psi[i].dot(theta[i]) + robust_gain[i] * rho[i] + feedback_gain[i] * S[i]
        v[i] = gain[i] * b[i]
        if command_limit is not None:
            v[i] = jnp.clip(v[i], -command_limit[i], command_limit[i])
    return jnp.stack(v), jnp.stack(b), psi, rho
