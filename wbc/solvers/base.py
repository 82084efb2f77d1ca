"""What every solver returns, and the failure policy shared by all of them."""

from __future__ import annotations

import logging
import time
from abc import ABC, abstractmethod
from dataclasses import dataclass, field

import numpy as np

from ..errors import InfeasibleError, ParameterError, SolverError
from ..expression import VariableLayout
from ..formulation import Problem

log = logging.getLogger("wbc.solvers")

FAILURE_POLICIES = ("raise", "previous")


@dataclass
class Solution:
    """A solved control step.

    Attributes:
        x: the decision vector; ``qdd``, ``tau`` and :meth:`force` view its blocks.
        ok: False when this is a fallback after a failed solve (see ``error``).
        status: back-end status per level.
        iterations: back-end iterations per level.
        solve_time: wall time of the solve [s].
        unsolved_priority: the first priority level whose QP failed while the levels
            above it had been solved (:class:`HierarchicalQP` then returns their
            optimum); None when every level was solved.
    """

    x: np.ndarray
    layout: VariableLayout
    problem: Problem
    ok: bool = True
    status: list[str] = field(default_factory=list)
    iterations: list[int] = field(default_factory=list)
    solve_time: float = 0.0
    error: Exception | None = None
    unsolved_priority: int | None = None

    @property
    def qdd(self) -> np.ndarray:
        return self.x[self.layout.slice("qdd")]

    @property
    def tau(self) -> np.ndarray:
        return self.x[self.layout.slice("tau")]

    def force(self, contact: str) -> np.ndarray:
        """Contact-point forces of a contact, one row per point (k x 3), world axes."""
        return self.x[self.layout.slice(f"f:{contact}")].reshape(-1, 3)

    def residuals(self) -> dict[str, float]:
        """Residual norm of each task at this solution."""
        return self.problem.residuals(self.x)

    def violations(self, tol: float = 1e-6) -> list[tuple[str, float]]:
        """Hard-constraint rows this solution violates by more than ``tol``."""
        return self.problem.violations(self.x, tol)


class Solver(ABC):
    """Base of the solvers: timing and the failure policy.

    ``on_failure="raise"`` (default) raises :class:`InfeasibleError` or
    :class:`SolverError`. ``on_failure="previous"`` is the control-loop
    fallback: it logs the error on the ``wbc.solvers`` logger and returns the
    last successful solution's decision vector with ``ok=False`` and the error
    attached; it still raises if no solve ever succeeded. ``failures`` counts
    the failed solves.
    """

    def __init__(self, on_failure: str = "raise", tolerance: float = 1e-6) -> None:
        if on_failure not in FAILURE_POLICIES:
            raise ParameterError(f"on_failure must be one of {FAILURE_POLICIES}, got {on_failure!r}")
        self.on_failure = on_failure
        self.tolerance = tolerance
        self.failures = 0
        self._last: Solution | None = None

    def solve(self, problem: Problem) -> Solution:
        start = time.perf_counter()
        try:
            solution = self._solve(problem)
        except (InfeasibleError, SolverError) as exc:
            self.failures += 1
            if self.on_failure == "raise" or self._last is None or self._last.layout is not problem.layout:
                raise
            log.warning("QP failed, holding the previous solution: %s", exc)
            solution = Solution(self._last.x.copy(), problem.layout, problem, ok=False, error=exc)
        else:
            self._last = solution
        solution.solve_time = time.perf_counter() - start
        return solution

    @abstractmethod
    def _solve(self, problem: Problem) -> Solution: ...

    def _check_hard(self, problem: Problem, x: np.ndarray, status: list[str], level: int,
                    inequalities: bool = True) -> None:
        tol = self.tolerance * (1.0 + float(np.max(np.abs(x), initial=0.0)))
        violated = problem.violations(x, tol, inequalities)
        if violated:
            raise InfeasibleError(violated, level, ",".join(status))
