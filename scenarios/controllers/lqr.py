"""The thesis's Sec. 5.3 comparison controllers that do not control the CoP through
momentum: a joint-space LQR, and Stephens's integral CoP control built on it.

Both act on the linear model of :func:`wbc.linearization.linearize_standing`
(the robot about its home posture, soles held still). The thesis prints
hand-tuned gain matrices for its 3-link model; here the gains are computed by
Riccati for the robot at hand from joint-space weights (Bryson's rule by
default: 0.05 rad, 0.5 rad/s and 10 N m as the acceptable deviations; 20 N m
made Talos oscillate on its former mesh soles in pybullet).

Joint-space LQR (thesis Sec. 5.3, item 4): τ = τ_eq − B_r⁺ K x, x the free
motion's coordinates and velocities. Nothing bounds the CoP: the point of the
comparison.

Stephens's integral CoP control (item 1, as the thesis summarises Stephens
2007; the paper is not in this repository): an unconstrained balance
controller (the LQR plus a CoM PD, k_CMp = 20, k_CMd = 5) decides a desired
CoP, clipped to the sole; a decoupled integral controller sets the ankle-pitch
torques so that the measured CoP tracks it, τ̇_ankle = k_CoP F_z (p − p_d) /
n_feet (k_CoP = 10). The desired CoP is the measured one moved by what the
unconstrained ankle torques would add: p_u = p − (Σ τ_u,ankle − Σ τ_ankle)/F_z
(the ankle torque moves the CoP by −1/F_z per N m). Stephens locked the knee
(a 2-link model); ``locked`` weights the knees as if locked.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from robots import Robot
from wbc import ModelState
from wbc.errors import ParameterError
from wbc.linearization import linearize_standing, lqr_gain

from wbc.controller import Controller, Measurement, StepInfo

from .standing import STANDING_LOG


@dataclass
class LqrGains:
    """joint_weight [1/rad²], velocity_weight [s²/rad²], torque_weight [1/(N m)²] of the cost;
    locked: substrings of joint names weighted ``lock_factor`` times more (Stephens's
    locked knee); com_kp [1/s²], com_kd [1/s], cop_gain [1/s]: Stephens's k_CMp, k_CMd, k_CoP."""

    joint_weight: float = 1.0 / 0.05**2
    velocity_weight: float = 1.0 / 0.5**2
    torque_weight: float = 1.0 / 10.0**2
    locked: tuple[str, ...] = ()
    lock_factor: float = 1e4
    com_kp: float = 20.0
    com_kd: float = 5.0
    cop_gain: float = 10.0

    @classmethod
    def stephens(cls) -> "LqrGains":
        """Stephens's setting as the thesis ran it: knees locked, k_CMp = 20, k_CMd = 5, k_CoP = 10."""
        return cls(locked=("knee",))


def ankle_pitch_joints(robot: Robot, q0: np.ndarray) -> list[int]:
    """Velocity index of each foot's ankle-pitch joint: the first joint up from the
    sole whose axis is the world's y at ``q0`` (the fixed-base model: its first joint)."""
    model = robot.model
    if not robot.floating_base:
        return [model.joints[1].idx_v]
    data = model.createData()
    pin.computeJointJacobians(model, data, q0)
    found = []
    for foot in robot.feet.values():
        joint = model.frames[robot.frame_id(foot.sole_frame)].parentJoint
        while joint > 1:
            idx = model.joints[joint].idx_v
            axis = pin.getJointJacobian(model, data, joint, pin.WORLD)[3:, idx]
            if abs(axis[1]) > 0.99:
                found.append(idx)
                break
            joint = model.parents[joint]
        else:
            raise ParameterError(f"{robot.name}: no pitch joint between the base and {foot.sole_frame}")
    return found


class JointSpaceLQR(Controller):
    """τ = τ_eq − B_r⁺ K x about the home posture, or, with ``cop_control``, Stephens's
    integral CoP control on top of it (module docstring)."""

    def __init__(self, robot: Robot, home: np.ndarray, gains: LqrGains | None = None, cop_control: bool = False,
                 dt: float = 1e-3) -> None:
        self.robot, self.dt, self.cop_control = robot, dt, cop_control
        self.gains = g = gains or LqrGains()
        self.state = ModelState(robot)
        q0 = robot.standing_configuration(home)
        self.model = linearize_standing(robot, q0)
        weight = np.array([g.lock_factor if any(s in name for s in g.locked) else 1.0 for name in robot.joint_names])
        self.K = lqr_gain(self.model, g.joint_weight * weight, g.velocity_weight * weight, g.torque_weight, dt)
        self.torque_map = np.linalg.pinv(self.model.B_r)
        self.ankles = [i - (robot.nv - robot.na) for i in ankle_pitch_joints(robot, q0)]
        self.ankle_torque = self.model.tau_eq[self.ankles].copy()
        self.state.update(q0, np.zeros(robot.nv))
        self.com_reference = self.state.com.copy()
        corners_x = robot.sole_corners(q0)[:, 0]
        self.cop_range = (corners_x.min(), corners_x.max())

    log_names = STANDING_LOG

    def step(self, t: float, q: np.ndarray, v: np.ndarray, measurement: Measurement) -> tuple[np.ndarray, StepInfo]:
        return self.compute(q, v, measurement.cop, measurement.normal_force)

    def _info(self, l_x: float, fz: float) -> StepInfo:
        values = {"h_y_desired": np.nan, "l_x_desired": l_x, "sliding_surface": np.nan, "fz_filtered": fz}
        return StepInfo(None, values, self.com_reference)

    def compute(self, q: np.ndarray, v: np.ndarray, cop: np.ndarray, fz: float) -> tuple[np.ndarray, StepInfo]:
        s = self.state.update(q, v)
        u = -self.K @ self.model.coordinates(q, v, self.robot.model)
        if not self.cop_control:
            return self.model.tau_eq + self.torque_map @ u, self._info(np.nan, fz)
        g = self.gains
        force = np.zeros(3)
        force[:2] = -s.mass * (g.com_kp * (s.com - self.com_reference) + g.com_kd * s.com_velocity)[:2]
        u += (s.J_com @ self.model.N).T @ force
        tau = self.model.tau_eq + self.torque_map @ u
        if fz > 0.0:  # with no normal force there is no CoP to follow: the integral holds
            p = float(cop[0])
            desired = np.clip(p - (tau[self.ankles].sum() - self.ankle_torque.sum()) / fz, *self.cop_range)
            self.ankle_torque += self.dt * g.cop_gain * fz * (p - desired) / len(self.ankles)
        tau[self.ankles] = self.ankle_torque
        return tau, self._info(force[0], fz)
