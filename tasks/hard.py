"""Any equality task as a hard constraint (e.g. hold a posture exactly), and any constraint as a
soft task (e.g. joint limits that may give way rather than make the QP infeasible)."""

from __future__ import annotations

from typing import TYPE_CHECKING

from wbc.errors import FormulationError
from wbc.expression import RowBlock
from wbc.state import ModelState
from wbc.task import Constraint, Task

if TYPE_CHECKING:  # pragma: no cover
    from wbc.formulation import Stack


class _Wrapped:
    """A term whose rows are another term's (``self.inner``), bound, set up and written by it."""

    inner: Constraint | Task

    def bind(self, stack: "Stack") -> None:
        self.inner.bind(stack)
        self.blocks = tuple(self.inner.blocks)
        self.row_names = list(self.inner.row_names)

    def setup(self, rows: RowBlock) -> None:
        self.inner.setup(rows)

    def write(self, state: ModelState, rows: RowBlock) -> None:
        self.inner.write(state, rows)


class AsConstraint(_Wrapped, Constraint):
    """Enforce ``task``'s rows exactly (plus a constant ``offset`` on the target)."""

    def __init__(self, task: Task, offset: float = 0.0, name: str | None = None) -> None:
        if task.inequality:
            raise FormulationError(f"{name or task.name}: only equality tasks can become hard constraints")
        self.task = self.inner = task
        self.offset = float(offset)
        self.name = name or task.name

    def write(self, state: ModelState, rows: RowBlock) -> None:
        self.inner.write(state, rows)
        rows.target += self.offset


class AsTask(_Wrapped, Task):
    """``constraint``'s rows as a task: an inequality's violation is minimised (one slack per row,
    weighted by the task's weight) and an equality is tracked in least squares, at the priority the
    task is added with. For limits that must not make the QP infeasible: a joint position limit
    whose deceleration the torque limits and the contacts cannot give (a swing hip roll reaching
    its stop at speed) then bends instead of failing the whole step."""

    def __init__(self, constraint: Constraint, name: str | None = None) -> None:
        if not isinstance(constraint, Constraint):
            raise FormulationError(f"{constraint!r} is not a Constraint")
        self.constraint = self.inner = constraint
        self.inequality = constraint.inequality
        self.constant_rows = constraint.constant_rows
        self.name = name or constraint.name
