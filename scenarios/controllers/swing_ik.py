"""Swing-leg joint references by inverse kinematics (thesis Sec. 7.1.3: θ_r from the swing-foot
reference, tracked by Eq. 71's joint term), with PlaCo's ``KinematicsSolver`` on the robot's own
URDF (the same Pinocchio 3.8 model, the same joint order).

Every control step the IK starts from the measured configuration, the floating base and the stance
leg held there (masked), and moves the swing leg alone, warm-started from its last solution, to
put the swing sole on its reference: ``iterations`` Gauss–Newton steps with joint limits (two
bring a 10 cm error under 0.1 mm on HURON). So θ_r places the sole relative to the real base,
wherever the trunk has pitched. θ̇_r and θ̈_r are θ_r's finite differences over the control
period (zero until there are samples enough), so the three are consistent.
"""

from __future__ import annotations

import logging

import numpy as np
import pinocchio as pin

from robots import Robot
from wbc.errors import ParameterError

log = logging.getLogger(__name__)


class SwingLegIK:
    """θ_r, θ̇_r, θ̈_r of one swing leg's joints from its sole's reference.

    Args:
        robot: the robot (its URDF is loaded into PlaCo).
        dt: control period [s] (the finite differences).
        iterations: IK steps per control step.
    """

    def __init__(self, robot: Robot, dt: float, iterations: int = 2) -> None:
        import placo

        if not dt > 0 or iterations < 1:
            raise ParameterError(f"swing IK needs dt > 0 and iterations >= 1, got {dt}, {iterations}")
        self.placo, self.robot, self.dt, self.iterations = placo, robot, dt, iterations
        self.wrapper = placo.RobotWrapper(robot.description.urdf, placo.Flags.ignore_collisions)
        if list(self.wrapper.joint_names()) != list(robot.joint_names):
            raise ParameterError(f"PlaCo orders {robot.name}'s joints differently: {list(self.wrapper.joint_names())}")
        self.swing = self.joints = None
        self.failures = 0  # IK solves that failed (the previous references were held)

    def start(self, q: np.ndarray, swing: str, stance: str) -> None:
        """A new swing of foot ``swing`` from configuration ``q``."""
        placo, robot, w = self.placo, self.robot, self.wrapper
        w.state.q = np.array(q, float)
        w.state.qd = np.zeros(robot.model.nv)
        w.update_kinematics()
        solver = placo.KinematicsSolver(w)
        solver.mask_fbase(True)
        for joint in robot.leg_joints(stance):
            solver.mask_dof(joint)
        solver.enable_joint_limits(True)
        solver.enable_velocity_limits(False)
        solver.dt = self.dt
        self.swing_frame = robot.foot(swing).sole_frame
        self.swing_task = solver.add_frame_task(self.swing_frame, w.get_T_world_frame(self.swing_frame))
        self.swing_task.configure("swing", "soft", 1.0)
        solver.add_regularization_task(1e-6)
        self.solver, self.swing = solver, swing
        self.joints = robot.leg_joints(swing)
        self._q_index = np.array([7 + robot.joint_index(j) for j in self.joints])
        self._theta = np.asarray(q, float)[self._q_index].copy()
        self._history: list[np.ndarray] = []  # the last θ_r, then with the last θ̇_r

    def reference(self, sole: pin.SE3, q: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """θ_r, θ̇_r, θ̈_r of the swing leg's joints that put its sole at ``sole`` (world), the base and
        the stance leg where the measured configuration ``q`` has them."""
        if self.swing is None:
            raise ParameterError("SwingLegIK.reference before start()")
        seeded = np.array(q, float)
        seeded[self._q_index] = self._theta
        # a measured joint a hair past its limit makes PlaCo's hard limit rows infeasible
        model = self.robot.model
        seeded[7:] = np.clip(seeded[7:], model.lowerPositionLimit[7:], model.upperPositionLimit[7:])
        self.wrapper.state.q = seeded
        self.wrapper.update_kinematics()
        self.swing_task.T_world_frame = sole.homogeneous
        try:
            for _ in range(self.iterations):
                self.solver.solve(True)
                self.wrapper.update_kinematics()
            theta = np.asarray(self.wrapper.state.q, float)[self._q_index].copy()
        except RuntimeError as exc:  # PlaCo's QP failed: keep the last references, and say so
            self.failures += 1
            log.warning("swing IK failed, holding the previous joint references: %s", exc)
            theta = self._theta.copy()
        rate = acceleration = np.zeros_like(theta)
        if self._history:  # θ̇_r from two samples, θ̈_r from two rates (three samples)
            rate = (theta - self._history[0]) / self.dt
            if len(self._history) > 1:
                acceleration = (rate - self._history[1]) / self.dt
        self._history = [theta] if not self._history else [theta, rate]
        self._theta = theta
        return theta, rate, acceleration

    def sole_error(self, sole: pin.SE3) -> float:
        """How far [m] the IK's swing sole is from ``sole`` (after the last :meth:`reference`)."""
        return float(np.linalg.norm(self.wrapper.get_T_world_frame(self.swing_frame)[:3, 3] - sole.translation))
