"""Any equality task as a hard constraint (e.g. hold a posture exactly)."""

from __future__ import annotations

from typing import TYPE_CHECKING

from wbc.errors import FormulationError
from wbc.expression import Affine
from wbc.state import ModelState
from wbc.task import Constraint, Task

if TYPE_CHECKING:  # pragma: no cover
    from wbc.formulation import Stack


class AsConstraint(Constraint):
    """Enforce ``task``'s rows exactly (plus a constant ``offset`` on the target)."""

    def __init__(self, task: Task, offset: float = 0.0, name: str | None = None) -> None:
        self.task = task
        self.offset = float(offset)
        self.name = name or task.name

    def bind(self, stack: "Stack") -> None:
        self.task.bind(stack)

    def compute(self, state: ModelState) -> Affine:
        expr = self.task.compute(state)
        if not isinstance(expr, Affine):
            raise FormulationError(f"{self.name}: only equality tasks can become hard constraints")
        return Affine(expr.terms, expr.target + self.offset, expr.names)
