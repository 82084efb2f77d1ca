"""Strict priorities: adding the lower levels never changes a higher level's residual."""

from __future__ import annotations

from ..formulation import Stack
from ..solvers import HierarchicalQP


class PriorityDegraded(AssertionError):
    """A level whose residual changed when the levels below it were added."""


def check_priorities(stack: Stack, state, solver_factory=None, tol: float = 1e-6,
                     at_most: bool = False) -> dict[int, dict[str, float]]:
    """Solve ``stack`` at ``state`` whole, then for each level k once with only the levels ≤ k (the
    same contacts and constraints): every task of the levels ≤ k must have the same residual, to
    ``tol`` (relative and absolute). ``solver_factory()`` makes a fresh solver (default: the cascade
    with every level solved). With ``at_most``, a residual with the lower levels may be smaller than
    alone, never larger (a solver that pins a level's met targets exactly removes the bias its
    regularisation has alone). Returns the residuals alone, per level; raises
    :class:`PriorityDegraded` naming the task and both residuals."""
    solver_factory = solver_factory or (lambda: HierarchicalQP(shortcut=False))
    solver = solver_factory()
    for _ in range(2):  # a second solve, for solvers that decide from the last step (the shortcut)
        whole = solver.solve(stack.build(state)).residuals()
    tasks = stack.tasks
    levels = sorted({priority for _, priority, _ in tasks})
    out = {}
    for k in levels[:-1]:
        partial = Stack(stack.robot, list(stack.contacts.values()), dynamics=stack.dynamics is not None)
        for constraint in stack._constraints:
            partial.add_constraint(constraint)
        for task, priority, weight in tasks:
            if priority <= k:
                partial.add(task, priority, weight)
        alone = solver_factory().solve(partial.build(state)).residuals()
        out[k] = alone
        for task, priority, _ in tasks:
            if priority > k:
                continue
            change = whole[task.name] - alone[task.name]
            if not (change if at_most else abs(change)) <= tol * (1.0 + abs(alone[task.name])):  # NaN fails
                raise PriorityDegraded(f"{task.name} (priority {priority}): residual {whole[task.name]:.6g} with the "
                                       f"levels below {k + 1} and after, {alone[task.name]:.6g} without them")
    return out
