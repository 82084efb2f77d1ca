"""``wbc bench``'s problem for outside peers: the JSON problem file, and PlaCo's DynamicsSolver on it.

The problem (``../shared/peers/README.md`` lists its keys): HURON in its
bent-knee stance, both soles in contact with four corners each, the inner
friction pyramid (μ/√2, μ = 0.9), torque limits, a CoM task (kp 40,
critically damped, weight 1, swaying 2 cm at 0.5 Hz) and a posture task
(kp 10, critically damped, weight 1e-2). TSID (its own venv) reads the file
with ``../shared/peers/tsid_bench.py``; PlaCo runs here, in the same process
as wbc, so that both are timed in the same minute.
"""

from __future__ import annotations

import json

import numpy as np

from robots import Robot

from .stacks import DoubleSupport

MU = 0.9


def problem_description(setup: DoubleSupport) -> dict:
    """The bench problem as the peers read it."""
    robot = setup.robot
    q = robot.nominal_configuration()
    feet = robot.feet
    com, posture = setup.com, setup.posture
    return {
        "urdf": robot.description.urdf,
        "q": q.tolist(),
        "joint_names": list(robot.joint_names),
        "com": com.position.tolist(),
        "effort_limit": robot.effort_limit.tolist(),
        "sole_frames": {side: foot.sole_frame for side, foot in feet.items()},
        "corner_frames": {side: robot.corner_frames(side) for side in feet},
        "sole_corners_local": feet["left"].sole.corners().tolist(),
        "mu": MU,
        "mu_facet": MU / np.sqrt(2.0),
        "com_kp": float(com.law.kp),
        "com_kd": float(com.law.kd),
        "posture_kp": float(posture.law.kp),
        "posture_kd": float(posture.law.kd),
        "posture_weight": setup.posture_weight,
        "mass": robot.mass,
    }


def export_problem(setup: DoubleSupport, path: str) -> str:
    """Write the problem file for ``tsid_bench.py`` / ``placo_bench.py``; returns the path."""
    with open(path, "w") as f:
        json.dump(problem_description(setup), f, indent=1)
    return path


class PlacoPeer:
    """PlaCo 0.10.2's ``DynamicsSolver`` on the bench problem: each sole held by a hard 6-D frame
    task, the forces carried by unilateral point contacts at its corners (PlaCo's pyramid with the
    inner μ'), torque limits on, soft CoM and joints tasks with the bench's gains and weights.
    :meth:`step` is the timed span: ``update_kinematics`` and ``solve`` (PlaCo computes M and h
    inside its solve), then the integration, untimed."""

    def __init__(self, robot: Robot, description: dict, dt: float = 1e-3) -> None:
        import placo

        self.placo = placo
        self.robot = placo.RobotWrapper(description["urdf"], placo.Flags.ignore_collisions)
        if list(self.robot.joint_names()) != description["joint_names"]:
            raise RuntimeError(f"PlaCo orders the joints {list(self.robot.joint_names())}")
        self.robot.state.q = np.array(description["q"])
        self.robot.state.qd = np.zeros(self.robot.model.nv)
        self.robot.update_kinematics()
        solver = placo.DynamicsSolver(self.robot)
        solver.dt = dt
        solver.enable_torque_limits(True)
        self._keep = []  # PlaCo's tasks and contacts must outlive their registration
        for side, sole in description["sole_frames"].items():
            frame = solver.add_frame_task(sole, self.robot.get_T_world_frame(sole))
            frame.configure(sole, "hard", 1.0)
            for sub in (frame.position(), frame.orientation()):
                sub.kp, sub.kd = 0.0, 0.0
            self._keep.append(frame)
            for corner in description["corner_frames"][side]:
                point = solver.add_position_task(corner, self.robot.get_T_world_frame(corner)[:3, 3])
                point.kp, point.kd = 0.0, 0.0
                point.configure(corner, "soft", 1e-9)  # only carries the corner's force Jacobian
                contact = solver.add_unilateral_point_contact(point)
                contact.mu = description["mu_facet"]
                self._keep += [point, contact]
        self.home = np.array(self.robot.com_world()).copy()
        self.com = solver.add_com_task(self.home.copy())
        self.com.configure("com", "soft", 1.0)
        self.com.kp, self.com.kd = description["com_kp"], description["com_kd"]
        joints = solver.add_joints_task()
        joints.set_joints({j: float(a) for j, a in zip(description["joint_names"], description["q"][7:])})
        joints.configure("posture", "soft", description["posture_weight"])
        joints.kp, joints.kd = description["posture_kp"], description["posture_kd"]
        self._keep.append(joints)
        self.solver = solver
        self.dt = dt
        self.tau = np.zeros(robot.na)

    def set_com_reference(self, position: np.ndarray, velocity: np.ndarray) -> None:
        self.com.target_world = position
        self.com.dtarget_world = velocity

    def step(self) -> None:
        """One control step (the timed part)."""
        self.robot.update_kinematics()
        result = self.solver.solve(False)
        if not result.success:
            raise RuntimeError("PlaCo's solve failed")
        self._result = result

    def integrate(self) -> None:
        self.robot.state.qdd = self._result.qdd
        self.robot.integrate(self.dt)
        self.tau = np.asarray(self._result.tau[6:])
