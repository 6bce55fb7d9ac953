"""Plants of the class (1)-(2): ``y^(r) = F(x) + G(x) u + H_tau(x_tau)``."""

from .academic import AcademicDelayPlant
from .base import FunctionPlant, chain_derivative, is_plant_factory, plant_factory
from .equations import EquationsPlant
from .robot import TwoLinkRobot

__all__ = ["AcademicDelayPlant", "EquationsPlant", "FunctionPlant", "TwoLinkRobot", "chain_derivative", "plant_factory",
           "is_plant_factory"]
