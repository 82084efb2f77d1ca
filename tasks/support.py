"""The ground reaction of a foot welded to the world, as hard constraints.

A fixed-base model whose root link stands on the ground (the thesis's
sagittal 3-link HURON) has no contact-force variables: the ground reaction is
whatever holds the root, and it follows from the accelerations through the
centroidal momentum. With ``g`` the gravity vector, ``c`` the CoM and
``L̇ = A_L q̈ + ȧ_L``, ``Ḣ = A_H q̈ + ȧ_H`` the centroidal momentum rates,

    F = L̇ − m g,    M_O = Ḣ + c × L̇ − c × m g    (about the world origin).

The CoP on the sole plane z = z_s is p_x = (z_s F_x − M_O,y) / F_z. The rows
keep x_min ≤ p_x ≤ x_max, F_z ≥ f_min and |F_x| ≤ μ F_z, all linear in q̈.
This is the planar counterpart of the corner forces ≥ 0 and friction pyramids
of a floating-base contact: without it a welded foot can exert any torque,
so a controller could ask for a CoP a real foot cannot produce.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from wbc.errors import FormulationError, ParameterError
from wbc.expression import RowBlock
from wbc.state import ModelState
from wbc.task import Constraint

if TYPE_CHECKING:  # pragma: no cover
    from wbc.formulation import Stack


class WeldedFootLimits(Constraint):
    """CoP inside the sole, unilateral normal force and Coulomb friction for a
    fixed-base model standing on foot ``side`` (sagittal x–z plane).

    Args:
        side: the robot's foot (its sole rectangle and frame, world-aligned).
        mu: friction coefficient.
        f_min: minimum normal force [N].
    """

    inequality = True

    def __init__(self, side: str, mu: float = 0.9, f_min: float = 1.0, name: str = "welded_foot") -> None:
        if not mu > 0 or f_min < 0:
            raise ParameterError(f"{name}: need mu > 0 and f_min >= 0, got mu={mu}, f_min={f_min}")
        self.side, self.mu, self.f_min, self.name = side, float(mu), float(f_min), name
        self.row_names = ["cop_front", "cop_back", "normal", "friction+", "friction-"]  # the stack adds the name

    def bind(self, stack: "Stack") -> None:
        robot = stack.robot
        if robot.floating_base:
            raise FormulationError(f"{self.name}: for fixed-base models; a floating base has contact forces")
        foot = robot.foot(self.side)
        self._sole_frame = robot.frame_id(foot.sole_frame)
        self._sole = foot.sole

    def write(self, state: ModelState, rows: RowBlock) -> None:
        sole = state.frame(self._sole_frame).position
        x_min, x_max, z_s = sole[0] - self._sole.back, sole[0] + self._sole.front, sole[2]
        A, d = state.Ag, state.Ag_drift
        m, c, g = state.mass, state.com, state.gravity_vector
        # rows of q̈ and constants: F = A_F q̈ + b_F, M_O,y = A_M q̈ + b_M
        A_fx, b_fx = A[0], d[0] - m * g[0]
        A_fz, b_fz = A[2], d[2] - m * g[2]
        A_my = A[4] + c[2] * A[0] - c[0] * A[2]
        b_my = d[4] + c[2] * d[0] - c[0] * d[2] - m * (c[2] * g[0] - c[0] * g[2])
        A_rows = rows.A["qdd"]
        A_rows[0] = x_max * A_fz - z_s * A_fx + A_my  # p_x ≤ x_max
        A_rows[1] = z_s * A_fx - A_my - x_min * A_fz  # p_x ≥ x_min
        A_rows[2] = A_fz
        A_rows[3] = self.mu * A_fz - A_fx
        A_rows[4] = self.mu * A_fz + A_fx
        constants = np.array([
            x_max * b_fz - z_s * b_fx + b_my,
            z_s * b_fx - b_my - x_min * b_fz,
            b_fz - self.f_min,
            self.mu * b_fz - b_fx,
            self.mu * b_fz + b_fx,
        ])
        np.negative(constants, out=rows.lower)
