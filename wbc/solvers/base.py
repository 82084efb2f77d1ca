"""What every solver returns, and the failure policy shared by all of them."""

from __future__ import annotations

import logging
import time
from abc import ABC, abstractmethod
from dataclasses import dataclass, field

import numpy as np

from ..cop import cop_from_wrenches
from ..errors import InfeasibleError, ParameterError, SolverError
from ..expression import VariableLayout
from ..problem import Problem

log = logging.getLogger("wbc.solvers")

FAILURE_POLICIES = ("raise", "previous", "relax", "release")


def failure_policy(value: str) -> str:
    """``value`` if it names one of :data:`FAILURE_POLICIES`, else a :class:`ParameterError`."""
    if value not in FAILURE_POLICIES:
        raise ParameterError(f"on_failure must be one of {FAILURE_POLICIES}, got {value!r}")
    return value


@dataclass(slots=True)
class Solution:
    """A solved control step.

    Attributes:
        x: the decision vector; ``qdd`` and :meth:`force` view its blocks.
        tau: the actuated torques, τ = T x + t from the equations of motion.
        ok: False when this is a fallback after a failed solve (see ``error``).
        relaxed: True for the ``on_failure="relax"`` and ``"release"`` fallbacks: the step's own
            problem solved with some of its hard rows allowed to give (:meth:`violations` says
            which, and by how much).
        status: back-end status per level.
        iterations: back-end iterations per level.
        solve_time: wall time of the solve [s].
        unsolved_priority: the first priority level whose QP failed while the levels
            above it had been solved (:class:`HierarchicalQP` then returns their
            optimum); None when every level was solved.

    ``residuals`` and ``violations`` evaluate the problem's rows as last built:
    call them before the next build.
    """

    x: np.ndarray
    tau: np.ndarray
    layout: VariableLayout
    problem: Problem
    ok: bool = True
    status: list[str] = field(default_factory=list)
    iterations: list[int] = field(default_factory=list)
    solve_time: float = 0.0
    error: Exception | None = None
    unsolved_priority: int | None = None
    relaxed: bool = False

    @property
    def qdd(self) -> np.ndarray:
        return self.x[self.layout.slice("qdd")]

    def force(self, contact: str) -> np.ndarray:
        """A contact's force block: a flat sole's wrench [f, τ] in its sole frame
        (about the sole origin), a point contact's force in its frame's axes."""
        return self.x[self.layout.slice(f"f:{contact}")]

    def point_forces(self, contact: str) -> tuple[np.ndarray, np.ndarray]:
        """World positions (k x 3) and world forces (k x 3) at a contact's points (a sole's corners)."""
        return self.problem.contacts[contact].point_forces(self.problem.state, self.force(contact))

    def contact_resultant(self, ground_height: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
        """The contacts' net force (world, 3) and their centre of pressure on the ground plane
        z = ``ground_height`` (world, 3; :func:`wbc.cop.cop_from_wrenches`, the formula of the
        measured CoP, exact for tilted soles and soles at different heights; NaN when the normal
        forces do not add up to a positive push on the robot)."""
        points, forces, torques = [], [], []
        total = np.zeros(3)
        for name, contact in self.problem.contacts.items():
            point, force, torque = contact.world_wrench(self.problem.state, self.force(name))
            points.append(point)
            forces.append(force)
            torques.append(torque)
            total += force
        if not total[2] > 1e-9:
            return total, np.full(3, np.nan)
        return total, cop_from_wrenches(points, forces, torques, ground_height, min_normal=0.0)

    def momentum_rate(self) -> np.ndarray:
        """The centroidal momentum rate [L̇, Ḣ] (6,) at this solution's q̈: Ag q̈ + Ȧg q̇ at the problem's state."""
        state = self.problem.state
        return state.Ag @ self.qdd + state.Ag_drift

    def normal_force(self, contact: str) -> float:
        """The normal force of a contact [N]."""
        return self.problem.contacts[contact].normal_force(self.force(contact))

    def residuals(self) -> dict[str, float]:
        """Residual norm of each task at this solution."""
        return self.problem.residuals(self.x)

    def violations(self, tol: float = 1e-6) -> list[tuple[str, float]]:
        """Hard-constraint rows this solution violates by more than ``tol``."""
        return self.problem.violations(self.x, tol)

    def held(self, problem: Problem, error: Exception) -> "Solution":
        """This solution carried over to ``problem`` (whose layout may differ): the same
        torques, and the blocks both layouts share; new blocks are zero."""
        if problem.layout is self.layout:
            x = self.x.copy()
        else:
            x = np.zeros(problem.n)
            for name, s in problem.layout.slices.items():
                if name in self.layout:
                    x[s] = self.x[self.layout.slice(name)]
        return Solution(x, self.tau.copy(), problem.layout, problem, ok=False, error=error)


class Solver(ABC):
    """Base of the solvers: timing, checks and the failure policy.

    ``on_failure="raise"`` (default) raises :class:`InfeasibleError` or
    :class:`SolverError`. ``on_failure="previous"`` is the control-loop
    fallback: it logs the error on the ``wbc.solvers`` logger and returns the
    last successful solution's torques (and, where the layouts share them, its
    accelerations and forces) with ``ok=False`` and the error attached, also
    across a change of contacts; it still raises if no solve ever succeeded.
    ``on_failure="relax"`` (the QP solvers) logs the error and solves the same
    step again with the hard inequalities (friction pyramid, CoP bounds, torque
    and joint limits) as rows that may give, their violation weighted far above
    every task, the equalities (equations of motion, contacts) still hard: the
    torques fit the state of this step, where held ones fit a state up to
    tens of milliseconds old. The result has ``ok=False`` and ``relaxed=True``;
    if the relaxed QP fails too, the previous solution is held as above (the last one solved
    without a fallback). ``on_failure="release"`` (the QP solvers) gives up the contacts' motion
    rows instead (a rigid contact's J_c q̈ + J̇_c q̇, its hold included), but for a floor under
    each point a contact touches the ground with (it may lift or tip, not sink), and keeps every
    inequality and the equations of motion: the contact forces stay in their cones, where the
    relaxed ones may pull on the ground, and a sole that cannot be held (tipping onto an edge,
    lifted by an impact) moves.
    ``failures`` counts the failed solves. ``verify=True`` re-checks every hard
    row after each solve (a debugging aid: the back ends report their status).
    """

    def __init__(self, on_failure: str = "raise", tolerance: float = 1e-6, verify: bool = False) -> None:
        failure_policy(on_failure)
        fallback = f"_{on_failure}"
        if hasattr(Solver, fallback) and getattr(type(self), fallback) is getattr(Solver, fallback):  # none of its own
            raise ParameterError(f"{type(self).__name__} has no {on_failure!r} fallback: on_failure={on_failure!r} "
                                 "needs a QP solver")
        self.on_failure = on_failure
        self.tolerance = tolerance
        self.verify = verify
        self.failures = 0
        self._last: Solution | None = None

    def solve(self, problem: Problem) -> Solution:
        start = time.perf_counter()
        try:
            solution = self._solve(problem)
            if self.verify:
                self._check_hard(problem, solution.x, solution.status, 0)
        except (InfeasibleError, SolverError) as exc:
            self.failures += 1
            solution = (self._relax(problem, exc) if self.on_failure == "relax"
                        else self._release(problem, exc) if self.on_failure == "release" else None)
            if solution is None:
                if self.on_failure == "raise" or self._last is None:
                    raise
                log.warning("QP failed, holding the previous solution: %s", exc)
                solution = self._last.held(problem, exc)
        else:
            self._last = solution
        solution.solve_time = time.perf_counter() - start
        return solution

    @property
    def last(self) -> Solution | None:
        """The last successful solution (what ``on_failure="previous"`` holds), or None."""
        return self._last

    def hold_from(self, solution: Solution | None) -> None:
        """Fall back on ``solution`` (e.g. another controller's last one when this solver takes over)
        until a solve of its own succeeds."""
        if solution is not None:
            self._last = solution

    @abstractmethod
    def _solve(self, problem: Problem) -> Solution: ...

    def _relax(self, problem: Problem, error: Exception) -> Solution | None:
        """The ``"relax"`` fallback's solution, or None if it cannot be had (see the QP solvers)."""
        return None

    def _release(self, problem: Problem, error: Exception) -> Solution | None:
        """The ``"release"`` fallback's solution, or None if it cannot be had (see the QP solvers)."""
        return None

    def _check_hard(self, problem: Problem, x: np.ndarray, status: list[str], level: int,
                    inequalities: bool = True) -> None:
        tol = self.tolerance * (1.0 + float(np.max(np.abs(x), initial=0.0)))
        violated = problem.violations(x, tol, inequalities)
        if violated:
            raise InfeasibleError(violated, level, ",".join(status))
