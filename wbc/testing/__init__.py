"""Unit-test your own tasks, constraints and solutions as the project's tests check its own.

* :func:`random_states`: reproducible configurations within the joint limits, and velocities.
* :func:`check_task` / :func:`check_constraint`: the rows against finite differences of the
  quantity they control (Jacobian and drift), on random states; :class:`CheckFailed` names the
  term, the row, the block, the seed and the worst error beside the tolerance.
* :func:`check_solution`: the equations of motion by Pinocchio's RNEA, each contact's friction
  pyramid, the torque limits, independently of the stack; :func:`constraint_violations`: a
  constraint's rows at a solution, by name.
* :func:`check_priorities`: adding the lower levels never changes a higher level's residual.

Importable without pytest; :mod:`wbc.testing.plugin` adds fixtures to pytest (``wbc_robot``,
parametrised over the built-in robots, and ``random_state``).
"""

from .finite_differences import CheckFailed, check_task, measured_rate
from .physics import SolutionCheckFailed, SolutionReport, check_solution, constraint_violations, corners_can_produce
from .priorities import PriorityDegraded, check_priorities
from .states import random_states


def check_constraint(constraint, robot, quantity=None, order: int = 2, solution=None, states: int = 5,
                     seed: int = 0, rtol: float = 1e-4, atol: float = 1e-6, tol: float = 1e-6) -> int:
    """A constraint's rows: against finite differences of ``quantity`` as :func:`check_task` (an
    equality constraint's target must be −drift; an inequality's Jacobian alone is checked, not
    its bounds), and, given a ``solution`` of a stack holding it, its rows met there
    (:class:`CheckFailed` naming the violated rows). Returns the rows checked."""
    from ..errors import ParameterError
    from .finite_differences import check_rows

    if quantity is None and solution is None:
        raise ParameterError(f"{constraint.name}: give a quantity to differentiate, a solution to check, or both")
    rows = 0
    if quantity is not None:
        rows = check_rows(constraint, robot, quantity, order, None, states, seed, rtol, atol, None)
    if solution is not None:
        violated = constraint_violations(constraint, solution, tol)
        if violated:
            name, amount = violated[0]
            raise CheckFailed(constraint.name, name, "solution", None, None, amount, tol,
                              f"solution violates {len(violated)} row(s) {[n for n, _ in violated]}:")
    return rows


__all__ = ["CheckFailed", "PriorityDegraded", "SolutionCheckFailed", "SolutionReport", "check_constraint",
           "check_priorities", "check_solution", "check_task", "constraint_violations", "corners_can_produce",
           "measured_rate", "random_states"]
