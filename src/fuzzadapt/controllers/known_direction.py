"""The known-direction form of controller 1 (Remark 4, eqs. 49-51).

    v        = D [ theta^T psi(z) + K0 Sign(S) + K1 S ]                                 (49)
    theta_i' = -sigma_i gamma1_i |S_i| theta_i + gamma1_i S_i psi_i(z_i)                 (50)
    k0_i'    = gamma0_i |S_i|                                                           (51)

(the paper writes gamma_2i in (51); it plays the role of gamma_0i in (41)). D is the control
direction of Lemma 1, e.g. from :func:`fuzzadapt.decomposition.control_direction`. It is
controller 1's law (:meth:`~.base.ControllerMixin.sequential`) with the gain D in place of the
search's -N(zeta): no zeta, no search.
"""

from .. import _jax  # noqa: F401  (float64)
import jax.numpy as jnp
import numpy as np

from .._pytree import field, pytree_dataclass
from .._validate import require, vector
from .base import ControllerMixin, gain, modifications_field, relative_degrees_field
from .modifications import Modifications
from .robust import RobustTerm

__all__ = ["KnownDirectionController"]


@pytree_dataclass
class KnownDirectionController(ControllerMixin):
    """Remark 4's controller; ``direction`` is the diagonal of D (entries +1 or -1)."""

    family = 1  # controller 1's assumptions (Section 3.1), D known instead of searched

    lam: jnp.ndarray = gain()
    k1: jnp.ndarray = gain()
    gamma1: jnp.ndarray = gain()
    gamma0: jnp.ndarray = gain()
    sigma: jnp.ndarray = gain("nonnegative")
    approximators: tuple
    direction: jnp.ndarray = field(converter=vector(lambda owner: owner.p))
    relative_degrees: tuple = relative_degrees_field()
    robust: RobustTerm = RobustTerm()
    modifications: Modifications = modifications_field()

    def __check_init__(self):
        d = np.asarray(self.direction)
        require(np.isin(d, (-1.0, 1.0)), f"`direction` entries must be +1 or -1, got {d.tolist()}")

    def known_direction(self):
        """``direction``, the D of (49)."""
        return self.direction

    def initial_state(self):
        return {"theta": tuple(a.zeros(self.rule_chunk) for a in self.approximators), "k0": jnp.zeros(self.p),
                **self.command_state()}

    def __call__(self, x, xd, state):
        """``(v, update)``: (49) and the rates of (50), (51)."""
        state = self.held(state)
        S = self.filtered_error(x, xd)
        law = self.sequential(x, S, state, self.direction, state["k0"], self.k1)
        return law.v, law.update()
