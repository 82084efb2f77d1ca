"""The thesis's own planar setting: the sagittal 3-link model integrated with its
own dynamics (Pinocchio's ABA), the foot welded to the ground, the push an
external force on the hip link.

The ground reaction is what holds the welded foot: the spatial force the world
transmits through the ankle joint (Pinocchio's RNEA with the push as an
external force). The CoP follows from it; the robot counts as fallen when the
CoP leaves the sole (a real foot would then tip) or the normal force vanishes.
Joint limits are inelastic stops, as in the 3D simulation.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from robots import Robot

from ..controller import FootReading, Measurement
from ..errors import ParameterError, StateError
from ..vec3 import cross
from .pybullet_sim import Push

HIP_LINK = "hip"


class PlanarSim:
    """Semi-implicit Euler integration of a fixed-base robot under joint torques.

    Args:
        robot: the sagittal model (``robots.load("huron_sagittal")``).
        dt: time step [s].
        sole: (back, front) extent of the sole from the ankle [m]; by default
            the robot's one foot's sole rectangle.
    """

    def __init__(self, robot: Robot, dt: float = 1e-3, sole: tuple[float, float] | None = None) -> None:
        if robot.floating_base:
            raise ParameterError("PlanarSim integrates fixed-base models; use PybulletSim for floating-base robots")
        self.robot, self.model, self.dt = robot, robot.model, dt
        self.data = self.model.createData()
        if sole is None:
            if len(robot.feet) != 1:
                raise ParameterError(f"{robot.name}: give the sole extents (the robot has {len(robot.feet)} feet)")
            rectangle = next(iter(robot.feet.values())).sole
            sole = (rectangle.back, rectangle.front)
        self.sole = sole
        self.hip_joint = self.model.frames[robot.frame_id(HIP_LINK)].parentJoint
        self.steps, self.time = 0, 0.0
        self.q = pin.neutral(self.model)
        self.v = np.zeros(self.model.nv)
        self._last_tau = np.zeros(self.model.nv)
        self._last_fext = self._no_force()

    def _no_force(self):
        return [pin.Force.Zero() for _ in range(self.model.njoints)]

    def reset(self, q: np.ndarray, v: np.ndarray | None = None, tau: np.ndarray | None = None) -> None:
        """Set the state; ``tau`` is what the ground reaction is measured for until the
        first step (gravity compensation by default)."""
        self.q = np.asarray(q, float).copy()
        self.v = np.zeros(self.model.nv) if v is None else np.asarray(v, float).copy()
        self.steps, self.time = 0, 0.0
        gravity = pin.computeGeneralizedGravity(self.model, self.data, self.q)
        self._last_tau = (gravity if tau is None else np.asarray(tau, float)).copy()
        self._last_fext = self._no_force()

    def state(self) -> tuple[np.ndarray, np.ndarray]:
        return self.q.copy(), self.v.copy()

    def _push_joint(self, push: Push) -> int:
        """The joint that carries the pushed link (the hip link by default)."""
        if push.body is None:
            return self.hip_joint
        if not self.model.existFrame(push.body):
            raise ParameterError(f"push on {push.body!r}: {self.robot.name} has no such link; links: crus, thigh, hip")
        return self.model.frames[self.model.getFrameId(push.body)].parentJoint

    def check_pushes(self, pushes) -> None:
        """Raise :class:`ParameterError` for a push on a body the model does not have."""
        for push in pushes:
            self._push_joint(push)

    def push_point(self, push: Push) -> np.ndarray:
        """World point of a push: ``point`` in the pushed link's frame; by default on the hip
        link, ``height`` above the hip joint."""
        pin.forwardKinematics(self.model, self.data, self.q)
        return self.data.oMi[self._push_joint(push)].act(push.local_point(0.0))  # the hip link starts at the hip joint

    def _external_forces(self, pushes) -> list:
        fext = self._no_force()
        for push in pushes:
            if not push.active(self.time):
                continue
            force = np.asarray(push.force, float)
            point = self.push_point(push)
            world = pin.Force(force, cross(point, force))  # about the world origin
            joint = self._push_joint(push)
            fext[joint] += self.data.oMi[joint].actInv(world)
        return fext

    def step(self, tau: np.ndarray, pushes: tuple[Push, ...] = ()) -> None:
        tau = np.asarray(tau, float)
        if tau.shape != (self.model.nv,) or not np.all(np.isfinite(tau)):
            raise StateError(f"torques must be {self.model.nv} finite values, got {tau}")
        fext = self._external_forces(pushes)
        a = pin.aba(self.model, self.data, self.q, self.v, tau, fext)
        self.v = self.v + a * self.dt
        self.q = pin.integrate(self.model, self.q, self.v * self.dt)
        self._joint_stops()
        self._last_tau, self._last_fext = tau, fext
        self.steps += 1
        self.time = self.steps * self.dt

    def _joint_stops(self) -> None:
        """Inelastic joint stops at the position limits, as pybullet enforces them in 3D
        (the impact's own torque is not part of the ground wrench)."""
        lo, hi = self.model.lowerPositionLimit, self.model.upperPositionLimit
        below, above = self.q < lo, self.q > hi
        if below.any() or above.any():
            self.q = np.clip(self.q, lo, hi)
            self.v[below & (self.v < 0)] = 0.0
            self.v[above & (self.v > 0)] = 0.0

    def ground_wrench(self) -> tuple[np.ndarray, np.ndarray]:
        """Force and moment (about the world origin, on the sole plane) that the ground
        applies through the welded foot, for the last step's torques and push."""
        a = pin.aba(self.model, self.data, self.q, self.v, self._last_tau, self._last_fext)
        pin.rnea(self.model, self.data, self.q, self.v, a, self._last_fext)
        world = self.data.liMi[1].act(self.data.f[1])  # joint 1 hangs on the world: liMi[1] is its placement
        return np.array(world.linear), np.array(world.angular)

    def measure(self) -> tuple[np.ndarray, float]:
        """CoP (x, y, 0) and normal force from the ground wrench."""
        force, moment = self.ground_wrench()
        if force[2] < 1.0:
            raise StateError(f"normal force {force[2]:.3g} N: the foot would leave the ground")
        return np.array([-moment[1] / force[2], moment[0] / force[2], 0.0]), float(force[2])

    def measurement(self) -> Measurement:
        """The welded foot's ground wrench (about the world origin), always in contact."""
        cop, fz = self.measure()
        force, moment = self.ground_wrench()
        return Measurement(cop, fz, {"welded": FootReading(np.zeros(3), force, moment, True)})

    def reference_cop(self) -> np.ndarray:
        """The same CoP (this model has no separate contact points); NaN without normal force."""
        try:
            return self.measure()[0]
        except StateError:
            return np.full(3, np.nan)

    def feet_on_ground(self) -> list[bool]:
        """The welded foot touches the ground while it carries a normal force."""
        try:
            return [self.measure()[1] > 0]
        except StateError:
            return [False]

    def fallen(self, q: np.ndarray, cop: np.ndarray) -> str | None:
        back, front = self.sole
        if not -back <= cop[0] <= front:
            return f"CoP at {cop[0]:.3f} m left the sole [{-back}, {front}]: the foot tips"
        return None

