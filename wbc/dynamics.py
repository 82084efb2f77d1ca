"""The equations of motion: the floating base's rows as a hard constraint, the actuated rows as the torque map."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from .expression import RowBlock
from .state import ModelState
from .task import Constraint

if TYPE_CHECKING:  # pragma: no cover
    from .formulation import Stack

BASE_ROWS = ("base_vx", "base_vy", "base_vz", "base_wx", "base_wy", "base_wz")


class DynamicsConstraint(Constraint):
    """Floating-base equations of motion ``M q̈ + h = Sᵀ τ + Σ_c J_cᵀ f_c``.

    The contact-consistent inverse dynamics that the thesis writes, for its
    fixed-base planar model, as ``τ = M q̈ + C q̇ + G`` (Eq. 55–58) and, for the
    floating base, as the dynamic constraint of Eq. 65. S selects the actuated
    joints; f_c is contact c's force block and J_c its force Jacobian.

    The six base rows (unactuated) are this constraint's rows. The actuated rows
    define the torques, τ = M_a q̈ + h_a − Σ_c J_c,aᵀ f_c, so τ is not a decision
    variable: this constraint writes T = [M_a, −J_c,aᵀ...] (:attr:`T`) every
    step and the compiled layout substitutes τ = T x + h_a wherever a term uses
    the torques (:mod:`wbc.layout`). Rows are named after the velocity coordinates.
    """

    name = "dynamics"

    def bind(self, stack: "Stack") -> None:
        robot = stack.robot
        self.nb, self.nv = robot.n_base, robot.nv
        self._contacts = list(stack.contacts.values())
        self.blocks = ("qdd",) + tuple(c.block for c in self._contacts)
        self.row_names = list(BASE_ROWS[: self.nb])
        sizes = [robot.nv] + [c.force_dim for c in self._contacts]
        self.T = np.zeros((robot.na, sum(sizes)))
        starts = np.cumsum([0] + sizes)
        self._T_columns = [T_cols for T_cols in (self.T[:, a:b] for a, b in zip(starts[1:-1], starts[2:]))]
        self._rows: RowBlock | None = None

    def write(self, state: ModelState, rows: RowBlock) -> None:
        nb, M = self.nb, state.M
        if rows is not self._rows:  # the views of these rows, resolved once
            self._rows = rows
            self._views = [(c, T_cols, rows.A[c.block]) for c, T_cols in zip(self._contacts, self._T_columns)]
            self._T_qdd, self._base_qdd = self.T[:, : self.nv], rows.A["qdd"]
        np.copyto(self._T_qdd, M[nb:])
        if nb:
            np.copyto(self._base_qdd, M[:nb])
            np.negative(state.h[:nb], out=rows.target)
        for contact, T_cols, base in self._views:
            Jt = contact.force_jacobian(state).T
            np.negative(Jt[nb:], out=T_cols)
            if nb:
                np.negative(Jt[:nb], out=base)
