"""Three solvers over the same :class:`~wbc.problem.Problem`.

* :class:`WeightedQP`: one weighted QP (persistent, warm-started DAQP workspace).
* :class:`HierarchicalQP`: strict priorities, a cascade of QPs.
* :class:`NullspaceSolver`: the thesis's null-space projection (equalities only).
"""

from .base import Solution, Solver
from .cascade import HierarchicalQP, WeightedQP
from .nullspace import NullspaceSolver
from .qp import DaqpBackend, ProxQPWorkspace, QpsolversBackend

__all__ = ["Solution", "Solver", "HierarchicalQP", "WeightedQP", "NullspaceSolver", "DaqpBackend", "ProxQPWorkspace",
           "QpsolversBackend"]
