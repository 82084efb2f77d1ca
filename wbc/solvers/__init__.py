"""Three solvers over the same :class:`~wbc.formulation.Problem`.

* :class:`WeightedQP`: one weighted QP (persistent ProxQP workspace).
* :class:`HierarchicalQP`: strict priorities, a cascade of QPs.
* :class:`NullspaceSolver`: the thesis's null-space projection (equalities only).
"""

from .base import Solution, Solver
from .cascade import HierarchicalQP, WeightedQP
from .nullspace import NullspaceSolver
from .qp import ProxQPWorkspace, QpsolversBackend

__all__ = ["Solution", "Solver", "HierarchicalQP", "WeightedQP", "NullspaceSolver", "ProxQPWorkspace", "QpsolversBackend"]
