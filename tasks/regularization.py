"""Regularisation tasks on contact forces and torques (usually at the lowest priority)."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from wbc.errors import FormulationError
from wbc.expression import Affine
from wbc.state import ModelState
from wbc.task import Task

from ._select import vector

if TYPE_CHECKING:  # pragma: no cover
    from wbc.formulation import Stack


class ForceRegularizationTask(Task):
    """f_c → f_ref for one contact (default zero: minimal forces, spread evenly)."""

    def __init__(self, contact: str, reference=None, name: str | None = None) -> None:
        self.contact = contact
        self.name = name or f"force_reg:{contact}"
        self._reference = reference

    def bind(self, stack: "Stack") -> None:
        if self.contact not in stack.contacts:
            raise FormulationError(f"{self.name}: no contact {self.contact!r} in the stack")
        contact = stack.contacts[self.contact]
        self.block = contact.block
        n = contact.force_dim
        self._eye = np.eye(n)
        self.row_names = [f"p{i // 3}.f{'xyz'[i % 3]}" for i in range(n)]
        self.reference = vector(0.0 if self._reference is None else self._reference, n, self.name)

    def compute(self, state: ModelState) -> Affine:
        return Affine({self.block: self._eye}, self.reference, self.row_names)


class TorqueRegularizationTask(Task):
    """τ → 0 (or a given reference) on all actuated joints."""

    def __init__(self, reference=0.0, name: str = "torque_reg") -> None:
        self.name = name
        self._reference = reference

    def bind(self, stack: "Stack") -> None:
        if "tau" not in stack.layout:
            raise FormulationError(f"{self.name}: the stack has no torques (dynamics=False)")
        na = stack.robot.na
        self._eye = np.eye(na)
        self.row_names = list(stack.robot.joint_names)
        self.reference = vector(self._reference, na, self.name)

    def compute(self, state: ModelState) -> Affine:
        return Affine({"tau": self._eye}, self.reference, self.row_names)
