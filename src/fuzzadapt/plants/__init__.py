"""Plants of the class (1)-(2): ``y^(r) = F(x) + G(x) u + H_tau(x_tau)``."""

from .base import FunctionPlant, chain_derivative
from .robot import TwoLinkRobot

__all__ = ["FunctionPlant", "TwoLinkRobot", "chain_derivative"]
