"""Swing-leg joint references by inverse kinematics (thesis Sec. 7.1.3: θ_r from the swing-foot
and CoM references, tracked by Eq. 71's joint term), with PlaCo's ``KinematicsSolver`` on the
robot's own URDF (the same Pinocchio 3.8 model, the same joint order).

The IK is whole-body with a free floating base: the stance sole is a hard task held where it
is, the swing sole a soft task on its reference, the CoM (x, y) and the trunk's orientation soft
tasks on theirs, joint limits on. Each control step warm-starts from the previous solution and
takes ``iterations`` Gauss–Newton steps (two bring a 10 cm target error under 0.1 mm on HURON,
about 16 µs each). θ̇_r and θ̈_r are the solutions' finite differences over the control period,
so the three are consistent by construction.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from robots import Robot
from wbc.errors import ParameterError


class SwingLegIK:
    """θ_r, θ̇_r, θ̈_r of one swing leg's joints from its sole's reference.

    Args:
        robot: the robot (its URDF is loaded into PlaCo).
        dt: control period [s] (the finite differences).
        iterations: IK steps per control step.
        weights: soft-task weights (swing sole, CoM x-y, trunk orientation).
    """

    def __init__(self, robot: Robot, dt: float, iterations: int = 2,
                 weights: tuple[float, float, float] = (1.0, 1e-2, 1e-1)) -> None:
        import placo

        if not dt > 0 or iterations < 1:
            raise ParameterError(f"swing IK needs dt > 0 and iterations >= 1, got {dt}, {iterations}")
        self.placo, self.robot, self.dt, self.iterations, self.weights = placo, robot, dt, iterations, weights
        self.wrapper = placo.RobotWrapper(robot.description.urdf, placo.Flags.ignore_collisions)
        if list(self.wrapper.joint_names()) != list(robot.joint_names):
            raise ParameterError(f"PlaCo orders {robot.name}'s joints differently: {list(self.wrapper.joint_names())}")
        self.swing = self.joints = None
        self._previous: tuple[np.ndarray, np.ndarray] | None = None

    def start(self, q: np.ndarray, swing: str, stance: str) -> None:
        """A new swing from configuration ``q`` (the stance sole held where it is there)."""
        w, placo, robot = self.wrapper, self.placo, self.robot
        w.state.q = np.array(q, float)
        w.state.qd = np.zeros(robot.model.nv)
        w.update_kinematics()
        solver = placo.KinematicsSolver(w)
        solver.mask_fbase(False)
        solver.enable_joint_limits(True)
        solver.enable_velocity_limits(False)
        solver.dt = self.dt
        swing_weight, com_weight, trunk_weight = self.weights
        stance_frame = robot.foot(stance).sole_frame
        self.stance_task = solver.add_frame_task(stance_frame, w.get_T_world_frame(stance_frame))
        self.stance_task.configure("stance", "hard", 1.0)
        self.swing_frame = robot.foot(swing).sole_frame
        self.swing_task = solver.add_frame_task(self.swing_frame, w.get_T_world_frame(self.swing_frame))
        self.swing_task.configure("swing", "soft", swing_weight)
        self.com_task = solver.add_com_task(np.array(w.com_world()))
        self.com_task.mask.set_axises("xy")
        self.com_task.configure("com", "soft", com_weight)
        base = robot.model.names[1]
        self.trunk_task = solver.add_orientation_task(base, w.get_T_world_frame(base)[:3, :3])
        self.trunk_task.configure("trunk", "soft", trunk_weight)
        solver.add_regularization_task(1e-6)
        self.solver, self.swing = solver, swing
        self.joints = robot.leg_joints(swing)
        self._index = [robot.joint_index(j) for j in self.joints]
        self._previous = None

    def reference(self, sole: pin.SE3, com: np.ndarray, trunk: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """θ_r, θ̇_r, θ̈_r of the swing leg's joints for the swing sole at ``sole``, the CoM at ``com``
        (x, y used) and the trunk at the rotation ``trunk``."""
        if self.swing is None:
            raise ParameterError("SwingLegIK.reference before start()")
        self.swing_task.T_world_frame = sole.homogeneous
        self.com_task.target_world = np.asarray(com, float)
        self.trunk_task.R_world_frame = np.asarray(trunk, float)
        for _ in range(self.iterations):
            self.solver.solve(True)
            self.wrapper.update_kinematics()
        theta = np.asarray(self.wrapper.state.q[7:], float)[self._index].copy()
        if self._previous is None:
            rate = acceleration = np.zeros_like(theta)
        else:
            before, before_rate = self._previous
            rate = (theta - before) / self.dt
            acceleration = (rate - before_rate) / self.dt
        self._previous = (theta, rate)
        return theta, rate, acceleration

    def sole_error(self, sole: pin.SE3) -> float:
        """How far [m] the IK's swing sole is from ``sole`` (after the last :meth:`reference`)."""
        return float(np.linalg.norm(self.wrapper.get_T_world_frame(self.swing_frame)[:3, 3] - sole.translation))
