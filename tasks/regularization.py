"""Regularisation tasks on contact forces and torques (usually at the lowest priority)."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from wbc.errors import FormulationError, ParameterError
from wbc.expression import RowBlock
from wbc.state import ModelState
from wbc.task import Task

from ._select import vector

if TYPE_CHECKING:  # pragma: no cover
    from wbc.formulation import Stack
    from wbc.solvers import Solution


class ForceRegularizationTask(Task):
    """A contact's point forces → f_ref (default zero: minimal forces, spread evenly).

    The rows are the contact's ``force_components()``: the point force itself
    for a point contact, and for a sole the least-norm corner forces of its
    wrench, so that the cost is the corner formulation's ‖f‖² (it spreads the
    load over the sole instead of drawing the CoP to the sole frame's origin).
    Removed with its contact.

    ``rate`` > 0 also keeps the forces near the last solution's: the cost (per unit
    of the stack weight) is ‖f − f_ref‖² + rate ‖f − f_prev‖², written as one set of
    rows √(1 + rate) (f − (f_ref + rate f_prev)/(1 + rate)), the same cost but for a
    constant. The equations of motion fix only the feet's net wrench; how it is
    shared between them (and squeezed) is left to this task, and without the rate
    term the QP returns a distribution that can switch from one control step to the
    next. :meth:`follow` gives it each solution's forces (until then f_prev = f_ref).
    """

    def __init__(self, contact: str, reference=None, rate: float = 0.0, name: str | None = None) -> None:
        self.contact = contact
        self.name = name or f"force_reg:{contact}"
        if not (np.isfinite(rate) and rate >= 0):
            raise ParameterError(f"{self.name}: rate must be a finite number >= 0, got {rate}")
        self.rate = float(rate)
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
        self.previous = self.reference.copy()
        self._scale = np.sqrt(1.0 + self.rate)

    def setup(self, rows: RowBlock) -> None:
        np.multiply(self._map, self._scale, out=rows.A[self.blocks[0]])

    def write(self, state: ModelState, rows: RowBlock) -> None:
        np.multiply(self.previous, self.rate, out=rows.target)
        rows.target += self.reference
        rows.target /= self._scale

    def follow(self, solution: "Solution") -> None:
        """Take f_prev from a solution (a solution without this contact leaves it as it was; without
        a rate there is nothing to take)."""
        if self.rate and self.blocks[0] in solution.layout:
            np.matmul(self._map, solution.force(self.contact), out=self.previous)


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
