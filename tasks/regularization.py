"""Regularisation tasks on contact forces and torques (usually at the lowest priority)."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from wbc.errors import FormulationError
from wbc.expression import RowBlock
from wbc.state import ModelState
from wbc.task import Task

from ._select import vector

if TYPE_CHECKING:  # pragma: no cover
    from wbc.formulation import Stack


class ForceRegularizationTask(Task):
    """A contact's point forces → f_ref (default zero: minimal forces, spread evenly).

    The rows are the contact's ``force_components()``: the point force itself
    for a point contact, and for a sole the least-norm corner forces of its
    wrench, so that the cost is the corner formulation's ‖f‖² (it spreads the
    load over the sole instead of drawing the CoP to the sole frame's origin).
    Removed with its contact.
    """

    def __init__(self, contact: str, reference=None, name: str | None = None) -> None:
        self.contact = contact
        self.name = name or f"force_reg:{contact}"
        self._reference = reference

    def bind(self, stack: "Stack") -> None:
        if self.contact not in stack.contacts:
            raise FormulationError(f"{self.name}: no contact {self.contact!r} in the stack; "
                                   f"contacts: {sorted(stack.contacts)}")
        contact = stack.contacts[self.contact]
        self.blocks = (contact.block,)
        self._map = contact.force_components()
        self.row_names = list(contact.component_names)
        self.reference = vector(0.0 if self._reference is None else self._reference, self._map.shape[0], self.name)

    def setup(self, rows: RowBlock) -> None:
        rows.A[self.blocks[0]][:] = self._map

    def write(self, state: ModelState, rows: RowBlock) -> None:
        rows.target[:] = self.reference


class TorqueRegularizationTask(Task):
    """τ → 0 (or a given reference) on all actuated joints."""

    blocks = ("tau",)
    constant_rows = True

    def __init__(self, reference=0.0, name: str = "torque_reg") -> None:
        self.name = name
        self._reference = reference

    def bind(self, stack: "Stack") -> None:
        if not stack.has_torques:
            raise FormulationError(f"{self.name}: the stack has no torques (dynamics=False)")
        self.row_names = list(stack.robot.joint_names)
        self.reference = vector(self._reference, stack.robot.na, self.name)

    def setup(self, rows: RowBlock) -> None:
        np.fill_diagonal(rows.A["tau"], 1.0)

    def write(self, state: ModelState, rows: RowBlock) -> None:
        rows.target[:] = self.reference
