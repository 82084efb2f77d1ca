"""Whole-body control core: per-step model state, affine expressions, the
task/constraint protocols, the compiled formulation, feedback laws and solvers.

Depends on ``robots`` only; ``tasks`` builds on it, ``scenarios`` on both.
"""

from .errors import (DimensionError, FormulationError, FrameNotFoundError, InfeasibleError, ParameterError,
                     RobotDescriptionError, SolverError, StateError, UrdfError, WbcError)
from .expression import Affine, Inequality, RowBlock, VariableLayout
from .feedback import PD, ConstantPower, ConstantRate, SaturatedConstantPower, SlidingMode, VariablePower
from .formulation import Stack
from .problem import Problem
from .solvers import HierarchicalQP, NullspaceSolver, Solution, WeightedQP
from .state import ModelState

__all__ = [
    "DimensionError", "FormulationError", "FrameNotFoundError", "InfeasibleError", "ParameterError",
    "RobotDescriptionError", "SolverError", "StateError", "UrdfError", "WbcError", "Affine", "Inequality",
    "RowBlock", "VariableLayout", "PD", "ConstantPower", "ConstantRate", "SaturatedConstantPower", "SlidingMode",
    "VariablePower", "Problem", "Stack", "HierarchicalQP", "NullspaceSolver", "Solution", "WeightedQP",
    "ModelState",
]
