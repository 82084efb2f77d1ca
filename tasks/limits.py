"""Actuator and joint limits as hard constraints at the acceleration level."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from wbc.errors import FormulationError, ParameterError
from wbc.expression import Inequality
from wbc.state import ModelState
from wbc.task import Constraint

from ._select import joint_selection, vector

if TYPE_CHECKING:  # pragma: no cover
    from wbc.formulation import Stack


class TorqueLimits(Constraint):
    """−τ_max ≤ τ ≤ τ_max, from the model's effort limits unless given."""

    def __init__(self, limits=None, name: str = "torque_limits") -> None:
        self.name = name
        self._limits = limits

    def bind(self, stack: "Stack") -> None:
        if "tau" not in stack.layout:
            raise FormulationError(f"{self.name}: the stack has no torques (dynamics=False)")
        robot = stack.robot
        limits = robot.effort_limit if self._limits is None else vector(self._limits, robot.na, self.name)
        if np.any(limits <= 0):
            raise ParameterError(f"{self.name}: torque limits must be positive, got {limits}")
        self.limits = limits
        self._eye = np.eye(robot.na)
        self.row_names = list(robot.joint_names)

    def compute(self, state: ModelState) -> Inequality:
        return Inequality({"tau": self._eye}, -self.limits, self.limits, self.row_names)


class _JointBounds(Constraint):
    """Bounds on the actuated joints' accelerations derived from a limit."""

    def bind(self, stack: "Stack") -> None:
        robot = stack.robot
        self.joints, self.q_idx, self.v_idx = joint_selection(robot, None, self.name)
        k = len(self.joints)
        self._select = np.zeros((k, robot.nv))
        self._select[np.arange(k), self.v_idx] = 1.0
        self.row_names = list(self.joints)
        self.q_min = robot.model.lowerPositionLimit[self.q_idx]
        self.q_max = robot.model.upperPositionLimit[self.q_idx]
        self.v_max = robot.model.velocityLimit[self.v_idx]


class JointPositionLimits(_JointBounds):
    """q_min ≤ q + q̇ T + ½ q̈ T² ≤ q_max over a horizon T [s].

    A horizon of a few control periods keeps the bound from demanding huge
    decelerations close to a limit.
    """

    def __init__(self, horizon: float = 0.02, name: str = "joint_position_limits") -> None:
        if not horizon > 0:
            raise ParameterError(f"{name}: horizon must be positive, got {horizon}")
        self.name = name
        self.horizon = float(horizon)

    def compute(self, state: ModelState) -> Inequality:
        T = self.horizon
        q, v = state.q[self.q_idx], state.v[self.v_idx]
        lower = 2.0 * (self.q_min - q - v * T) / T**2
        upper = 2.0 * (self.q_max - q - v * T) / T**2
        return Inequality({"qdd": self._select}, lower, upper, self.row_names)


class JointVelocityLimits(_JointBounds):
    """−v_max ≤ q̇ + q̈ dt ≤ v_max over one step dt [s]."""

    def __init__(self, dt: float = 0.001, name: str = "joint_velocity_limits") -> None:
        if not dt > 0:
            raise ParameterError(f"{name}: dt must be positive, got {dt}")
        self.name = name
        self.dt = float(dt)

    def compute(self, state: ModelState) -> Inequality:
        v = state.v[self.v_idx]
        return Inequality({"qdd": self._select}, (-self.v_max - v) / self.dt, (self.v_max - v) / self.dt, self.row_names)
