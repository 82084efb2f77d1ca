"""Any equality task as a hard constraint (e.g. hold a posture exactly)."""

from __future__ import annotations

from typing import TYPE_CHECKING

from wbc.errors import FormulationError
from wbc.expression import RowBlock
from wbc.state import ModelState
from wbc.task import Constraint, Task

if TYPE_CHECKING:  # pragma: no cover
    from wbc.formulation import Stack


class AsConstraint(Constraint):
    """Enforce ``task``'s rows exactly (plus a constant ``offset`` on the target)."""

    def __init__(self, task: Task, offset: float = 0.0, name: str | None = None) -> None:
        if task.inequality:
            raise FormulationError(f"{name or task.name}: only equality tasks can become hard constraints")
        self.task = task
        self.offset = float(offset)
        self.name = name or task.name

    def bind(self, stack: "Stack") -> None:
        self.task.bind(stack)
        self.blocks = tuple(self.task.blocks)
        self.row_names = list(self.task.row_names)

    def setup(self, rows: RowBlock) -> None:
        self.task.setup(rows)

    def write(self, state: ModelState, rows: RowBlock) -> None:
        self.task.write(state, rows)
        rows.target += self.offset
