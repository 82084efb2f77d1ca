"""Actuator and joint limits as hard constraints at the acceleration level."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from wbc.errors import FormulationError, ParameterError
from wbc.expression import RowBlock
from wbc.state import ModelState
from wbc.task import Constraint

from ._select import joint_selection, vector

if TYPE_CHECKING:  # pragma: no cover
    from wbc.formulation import Stack


class TorqueLimits(Constraint):
    """−τ_max ≤ τ ≤ τ_max, from the model's effort limits unless given.

    The torques follow from the equations of motion, so these rows are the
    actuated dynamics rows [M_a, −J_aᵀ] with their bounds shifted by h_a.
    """

    inequality = True
    blocks = ("tau",)
    constant_rows = True

    def __init__(self, limits=None, name: str = "torque_limits") -> None:
        self.name = name
        self._limits = limits

    def bind(self, stack: "Stack") -> None:
        if not stack.has_torques:
            raise FormulationError(f"{self.name}: the stack has no torques (dynamics=False)")
        robot = stack.robot
        limits = robot.effort_limit if self._limits is None else vector(self._limits, robot.na, self.name)
        if np.any(limits <= 0):
            raise ParameterError(f"{self.name}: torque limits must be positive, got {limits}")
        self.limits = limits
        self.row_names = list(robot.joint_names)

    def setup(self, rows: RowBlock) -> None:
        np.fill_diagonal(rows.A["tau"], 1.0)
        rows.lower[:] = -self.limits
        rows.upper[:] = self.limits

    def write(self, state: ModelState, rows: RowBlock) -> None:
        """Constant rows: the compiled layout substitutes the torques each step."""


class _JointBounds(Constraint):
    """Bounds on the actuated joints' accelerations derived from a limit."""

    inequality = True

    def bind(self, stack: "Stack") -> None:
        robot = stack.robot
        self.joints, self.q_idx, self.v_idx = joint_selection(robot, None, self.name)
        self.row_names = list(self.joints)
        self.q_min = robot.model.lowerPositionLimit[self.q_idx]
        self.q_max = robot.model.upperPositionLimit[self.q_idx]
        self.v_max = robot.model.velocityLimit[self.v_idx]

    def setup(self, rows: RowBlock) -> None:
        rows.A["qdd"][np.arange(len(self.joints)), self.v_idx] = 1.0


class JointPositionLimits(_JointBounds):
    """q_min ≤ q + q̇ T + ½ q̈ T² ≤ q_max over a horizon T [s].

    A horizon of a few control periods keeps the bound from demanding huge
    decelerations close to a limit.
    """

    def __init__(self, horizon: float = 0.02, name: str = "joint_position_limits") -> None:
        if not (np.isfinite(horizon) and horizon > 0):
            raise ParameterError(f"{name}: horizon must be positive, got {horizon}")
        self.name = name
        self.horizon = float(horizon)

    def write(self, state: ModelState, rows: RowBlock) -> None:
        T = self.horizon
        reach = state.q[self.q_idx] + state.v[self.v_idx] * T
        np.multiply(self.q_min - reach, 2.0 / T**2, out=rows.lower)
        np.multiply(self.q_max - reach, 2.0 / T**2, out=rows.upper)


class JointVelocityLimits(_JointBounds):
    """−v_max ≤ q̇ + q̈ dt ≤ v_max over one step dt [s]."""

    def __init__(self, dt: float = 0.001, name: str = "joint_velocity_limits") -> None:
        if not (np.isfinite(dt) and dt > 0):
            raise ParameterError(f"{name}: dt must be positive, got {dt}")
        self.name = name
        self.dt = float(dt)

    def write(self, state: ModelState, rows: RowBlock) -> None:
        v = state.v[self.v_idx]
        np.multiply(-self.v_max - v, 1.0 / self.dt, out=rows.lower)
        np.multiply(self.v_max - v, 1.0 / self.dt, out=rows.upper)
