"""The equations of motion as a hard constraint of the formulation."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from .expression import Affine
from .state import ModelState
from .task import Constraint

if TYPE_CHECKING:  # pragma: no cover
    from .formulation import Stack

BASE_ROWS = ("base_vx", "base_vy", "base_vz", "base_wx", "base_wy", "base_wz")


class DynamicsConstraint(Constraint):
    """Floating-base equations of motion ``M qdd + h = Sᵀ τ + Σ_c J_cᵀ f_c``.

    The contact-consistent inverse dynamics that the thesis writes, for its
    fixed-base planar model, as ``τ = M q̈ + C q̇ + G`` (Eq. 55–58) and, for the
    floating base, as the dynamic constraint of Eq. 65. S selects the actuated
    joints; each f_c stacks the world-frame forces of contact c's points and
    J_c their linear Jacobians. Rows are named after the velocity coordinates.
    """

    name = "dynamics"

    def bind(self, stack: "Stack") -> None:
        robot = stack.robot
        self._contacts = list(stack.contacts.values())
        self._minus_St = -np.vstack([np.zeros((robot.n_base, robot.na)), np.eye(robot.na)])
        self._names = list(BASE_ROWS[: robot.n_base]) + list(robot.joint_names)

    def compute(self, state: ModelState) -> Affine:
        terms = {"qdd": state.M, "tau": self._minus_St}
        for contact in self._contacts:
            terms[contact.block] = -contact.force_jacobian(state).T
        return Affine(terms, -state.h, self._names)
