"""pybullet simulation of a robot under joint-torque control.

DIRECT mode by default (GUI optional), 1 kHz, every actuated joint torque
controlled (pybullet's default velocity motors switched off), the same URDF as
the Pinocchio model (less its massless frame links, which only Pinocchio
needs). Ankle force/torque sensors are pybullet's joint force/torque sensors
on each foot's parent joint; external pushes are applied at a point of a named
body; fall detection looks at base tilt, base height and contacts other than
the soles. The soles' contacts are friction-anchored (pybullet's ``frictionAnchor``):
without it a standing robot's feet creep, 0.67 mm sideways in 30 s under a plain stiff
joint PD and no whole-body controller at all; with it, 0.000 mm (they still slide when
friction is exceeded).
"""

from __future__ import annotations

import os
import tempfile
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from robots import Robot
from robots.urdf_tools import strip_massless_fixed_links

from ..controller import FootReading, Measurement
from ..cop import ground_wrench
from ..errors import ParameterError, StateError
from .bridge import from_pinocchio, quaternion_matrix
from .faults import Faults, in_window


GRAVITY = (0.0, 0.0, -9.81)


@dataclass(frozen=True)
class Push:
    """An external force [N, world axes] on ``body`` from ``start`` for ``duration`` [s].

    ``point`` is the application point in the body's frame [m]; ``None`` on the
    base means the pelvis midline ``height`` above the hip-pitch axis (the
    thesis's pushes: 0.1 or 0.2 m above the hip joint).
    """

    force: tuple[float, float, float]
    start: float
    duration: float
    body: str | None = None
    point: tuple[float, float, float] | None = None
    height: float = 0.1

    def __post_init__(self) -> None:
        def finite(name, value, size=None):
            try:
                array = np.asarray(value, float)
            except (TypeError, ValueError):
                raise ParameterError(f"push {name} must be numbers, got {value!r}") from None
            if (size is not None and array.shape != (size,)) or (size is None and array.shape != ()) \
                    or not np.all(np.isfinite(array)):
                raise ParameterError(f"push {name} must be {size or 1} finite number{'s' if size else ''}, got {value!r}")
            return array

        start, duration = float(finite("start", self.start)), float(finite("duration", self.duration))
        if duration <= 0 or start < 0:
            raise ParameterError(f"push needs start >= 0 and duration > 0, got {self.start}, {self.duration}")
        finite("force", self.force, 3)
        finite("height", self.height)
        if self.point is not None:
            finite("point", self.point, 3)
        if self.body is not None and not isinstance(self.body, str):
            raise ParameterError(f"push body must be a link name, got {self.body!r}")

    def active(self, t: float) -> bool:
        """Whether the push acts at the simulator's time t (:func:`~wbc.sim.faults.in_window`)."""
        return in_window(t, self.start, self.duration)

    def local_point(self, hip_height: float) -> np.ndarray:
        """Application point in the pushed body's frame: ``point``, or by default the base's
        midline ``height`` above a hip axis at ``hip_height`` (a named body: its origin)."""
        if self.point is not None:
            return np.asarray(self.point, float)
        return np.array([0.0, 0.0, hip_height + self.height if self.body is None else 0.0])


@dataclass
class SensorWrench:
    """What an ankle force/torque sensor reads: the wrench the foot (and the
    ground under it) applies to the leg, at the sensor, in world axes."""

    position: np.ndarray
    force: np.ndarray
    torque: np.ndarray


def hip_height(robot: Robot) -> float:
    """Height of the hip-pitch axis in the base frame, at the neutral configuration [m]."""
    name = robot.description.hip_pitch_joint
    if name is None:
        return 0.0
    model = robot.model
    data = model.createData()
    pin.forwardKinematics(model, data, pin.neutral(model))
    return float(data.oMi[model.getJointId(name)].translation[2])


class PybulletSim:
    """A robot standing on a plane in pybullet.

    Args:
        robot: the robot (its URDF is loaded).
        dt: time step [s].
        mu: foot and ground friction coefficient.
        gui: open pybullet's GUI instead of DIRECT mode.
        ft_noise: standard deviations (force [N], torque [N m]) of Gaussian
            noise added to the force/torque sensors.
        solver_iterations: pybullet contact solver iterations.
        seed: noise seed.
        faults: what the simulated robot does differently from the model (:class:`.Faults`:
            masses and centres of mass, ground friction, joint losses, torque saturation,
            sensor dropout; the delays are the scenario loop's).
    """

    def __init__(self, robot: Robot, dt: float = 1e-3, mu: float = 0.9, gui: bool = False,
                 ft_noise: tuple[float, float] = (0.0, 0.0), solver_iterations: int = 30, seed: int = 0,
                 faults: Faults | None = None) -> None:
        import pybullet
        import pybullet_data

        if not robot.floating_base:
            raise ParameterError("PybulletSim simulates floating-base robots; use the planar simulator for the sagittal model")
        self.p = pybullet
        self.robot = robot
        self.dt = dt
        self.steps, self.time = 0, 0.0  # the time is steps · dt, not a running sum of dt
        self._points: list | None = None  # this step's contact points, read on demand
        self.ft_noise = ft_noise
        self.faults = faults = faults or Faults()
        unknown = sorted({d.foot for d in faults.dropout} - set(robot.feet))
        if unknown:
            raise ParameterError(f"faults: dropout of feet {unknown} that {robot.name} does not have; feet: {sorted(robot.feet)}")
        self.rng = np.random.default_rng(seed)
        self.client = pybullet.connect(pybullet.GUI if gui else pybullet.DIRECT)
        p, c = pybullet, self.client
        p.setGravity(0, 0, -9.81, physicsClientId=c)
        p.setTimeStep(dt, physicsClientId=c)
        p.setPhysicsEngineParameter(numSolverIterations=solver_iterations, physicsClientId=c)
        self.plane = p.loadURDF(os.path.join(pybullet_data.getDataPath(), "plane.urdf"), physicsClientId=c)
        self.body = p.loadURDF(self._sim_urdf(), [0, 0, 1], flags=p.URDF_USE_INERTIA_FROM_FILE, physicsClientId=c)
        joints = {}
        self.link_index = {p.getBodyInfo(self.body, physicsClientId=c)[0].decode(): -1}
        for i in range(p.getNumJoints(self.body, physicsClientId=c)):
            info = p.getJointInfo(self.body, i, physicsClientId=c)
            joints[info[1].decode()] = i
            self.link_index[info[12].decode()] = i
        missing = [j for j in robot.joint_names if j not in joints]
        if missing:
            raise StateError(f"pybullet model lacks joints {missing}")
        self.joint_ids = [joints[j] for j in robot.joint_names]
        self.inertial = p.getDynamicsInfo(self.body, -1, physicsClientId=c)[3:5]
        # the link frame's orientation in the inertial frame, x y z w: world_link = world_inertial * it
        ix, iy, iz, iw = self.inertial[1]
        self._link_in_inertial = (-ix, -iy, -iz, iw)
        self._q = np.zeros(robot.nq)
        self._last_cop = np.zeros(3)
        self._v = np.zeros(robot.nv)
        for link in [-1] + list(range(p.getNumJoints(self.body, physicsClientId=c))):
            p.changeDynamics(self.body, link, linearDamping=0.0, angularDamping=0.0, physicsClientId=c)
        mu = faults.ground_mu if faults.ground_mu is not None else mu
        p.changeDynamics(self.plane, -1, lateralFriction=mu, physicsClientId=c)
        self.feet = {}
        # the foot's mass and centre of mass (in its link frame) from the controller's model, not the
        # simulator's: the sensors' foot-weight correction is the estimator's, and must not see a fault
        self._foot_mass: dict[str, float] = {}
        self._foot_lever: dict[str, np.ndarray] = {}
        for side, foot in robot.feet.items():
            link = self._foot_link(foot.sole_frame)
            self.feet[side] = link
            inertia = robot.model.inertias[robot.model.frames[robot.frame_id(foot.sole_frame)].parentJoint]
            self._foot_mass[side] = float(inertia.mass)
            self._foot_lever[side] = np.array(inertia.lever)
            p.changeDynamics(self.body, link, lateralFriction=mu, frictionAnchor=1, physicsClientId=c)
            p.enableJointForceTorqueSensor(self.body, link, True, physicsClientId=c)
        p.setJointMotorControlArray(self.body, self.joint_ids, p.VELOCITY_CONTROL,
                                    forces=[0.0] * len(self.joint_ids), physicsClientId=c)
        self._foot_ids = set(self.feet.values())
        self._foot_links = list(self.feet.values())
        self.min_height = 0.0
        self.hip_height = hip_height(robot)
        self.effort_limit = robot.effort_limit
        self._held: dict[str, SensorWrench] = {}  # a dropped-out sensor's last reading
        self._link_masses: np.ndarray | None = None

    def _sim_urdf(self) -> str:
        with open(self.robot.description.urdf) as f:
            text = self.faults.apply_to_urdf(strip_massless_fixed_links(f.read()))
        path = os.path.join(tempfile.mkdtemp(prefix="wbc-sim-"), f"{self.robot.name}.urdf")
        with open(path, "w") as f:
            f.write(text)
        return path

    def _foot_link(self, sole_frame: str) -> int:
        """pybullet link index of the body that carries a sole frame."""
        model = self.robot.model
        joint = model.frames[self.robot.frame_id(sole_frame)].parentJoint
        return self.link_index[self._child_link_of_joint(model.names[joint])]

    def _child_link_of_joint(self, joint: str) -> str:
        p = self.p
        for i in range(p.getNumJoints(self.body, physicsClientId=self.client)):
            info = p.getJointInfo(self.body, i, physicsClientId=self.client)
            if info[1].decode() == joint:
                return info[12].decode()
        raise StateError(f"pybullet model has no joint {joint!r}")

    def reset(self, q: np.ndarray, v: np.ndarray | None = None) -> None:
        """Put the robot at Pinocchio (q, v)."""
        self._points = None
        v = np.zeros(self.robot.nv) if v is None else v
        s = from_pinocchio(q, v, *self.inertial)
        p, c = self.p, self.client
        p.resetBasePositionAndOrientation(self.body, s["com_position"], s["com_xyzw"], physicsClientId=c)
        p.resetBaseVelocity(self.body, s["linear_velocity"], s["angular_velocity"], physicsClientId=c)
        for jid, qj, vj in zip(self.joint_ids, s["joint_positions"], s["joint_velocities"]):
            p.resetJointState(self.body, jid, qj, vj, physicsClientId=c)
        self.steps, self.time = 0, 0.0
        self.min_height = 0.6 * float(q[2])

    def state(self) -> tuple[np.ndarray, np.ndarray]:
        """Pinocchio (q, v) of the simulated robot (new arrays).

        The same conversion as :func:`~.bridge.to_pinocchio`, on floats: the base
        link pose from pybullet's inertial-frame pose, its world twist moved to the
        link origin and expressed in the link frame.
        """
        p, c = self.p, self.client
        com_position, com_orientation = p.getBasePositionAndOrientation(self.body, physicsClientId=c)
        (vx, vy, vz), omega = p.getBaseVelocity(self.body, physicsClientId=c)
        ax, ay, az, aw = com_orientation
        bx, by, bz, bw = self._link_in_inertial
        xyzw = (aw * bx + ax * bw + ay * bz - az * by, aw * by - ax * bz + ay * bw + az * bx,
                aw * bz + ax * by - ay * bx + az * bw, aw * bw - ax * bx - ay * by - az * bz)
        r = p.getMatrixFromQuaternion(xyzw)  # the link's rotation, row-major
        px, py, pz = self.inertial[0]  # the inertial origin in the link frame
        ox, oy, oz = (r[0] * px + r[1] * py + r[2] * pz, r[3] * px + r[4] * py + r[5] * pz,
                      r[6] * px + r[7] * py + r[8] * pz)  # link origin → inertial origin, world axes
        position = (com_position[0] - ox, com_position[1] - oy, com_position[2] - oz)
        wx, wy, wz = omega
        lx, ly, lz = vx - (wy * oz - wz * oy), vy - (wz * ox - wx * oz), vz - (wx * oy - wy * ox)
        q, v = self._q, self._v
        q[:3] = position
        q[3:7] = xyzw
        v[:6] = (r[0] * lx + r[3] * ly + r[6] * lz, r[1] * lx + r[4] * ly + r[7] * lz, r[2] * lx + r[5] * ly + r[8] * lz,
                 r[0] * wx + r[3] * wy + r[6] * wz, r[1] * wx + r[4] * wy + r[7] * wz, r[2] * wx + r[5] * wy + r[8] * wz)
        states = p.getJointStates(self.body, self.joint_ids, physicsClientId=c)
        q[7:] = [s[0] for s in states]
        v[6:] = [s[1] for s in states]
        return q.copy(), v.copy()

    def step(self, tau: np.ndarray, pushes: tuple[Push, ...] = ()) -> None:
        """Apply joint torques (and any active push) for one time step."""
        tau = np.asarray(tau, dtype=float)
        if tau.shape != (len(self.joint_ids),) or not np.all(np.isfinite(tau)):
            raise StateError(f"torques must be {len(self.joint_ids)} finite values, got {tau}")
        p, c = self.p, self.client
        faults = self.faults
        if faults.saturate:
            tau = np.clip(tau, -self.effort_limit, self.effort_limit)
        if faults.joint_damping or faults.joint_friction:
            velocity = np.array([s[1] for s in p.getJointStates(self.body, self.joint_ids, physicsClientId=c)])
            tau = tau - faults.joint_losses(velocity)
        p.setJointMotorControlArray(self.body, self.joint_ids, p.TORQUE_CONTROL, forces=tau, physicsClientId=c)
        for push in pushes:
            if push.active(self.time):
                p.applyExternalForce(self.body, self.link_index[push.body] if push.body else -1, push.force,
                                     self.push_point(push), p.WORLD_FRAME, physicsClientId=c)
        p.stepSimulation(physicsClientId=c)
        self._points = None
        self.steps += 1
        self.time = self.steps * self.dt

    def check_pushes(self, pushes) -> None:
        """Raise :class:`ParameterError` for a push on a body the robot does not have."""
        for push in pushes:
            if push.body is not None and push.body not in self.link_index:
                raise ParameterError(f"push on {push.body!r}: {self.robot.name} has no such link; "
                                     f"links: {sorted(self.link_index)}")

    def push_point(self, push: Push) -> np.ndarray:
        """World position where a push acts now."""
        p, c = self.p, self.client
        local = push.local_point(self.hip_height)
        if push.body is None or self.link_index[push.body] == -1:  # the base
            q, _ = self.state()
            return q[:3] + quaternion_matrix(q[3:7]) @ local
        state = p.getLinkState(self.body, self.link_index[push.body], computeForwardKinematics=True, physicsClientId=c)
        return np.asarray(state[4]) + quaternion_matrix(state[5]) @ local

    def ft_sensors(self) -> dict[str, SensorWrench]:
        """Each foot's ankle sensor: position and wrench (world axes), with noise if set.

        pybullet fills the joint reactions during a step: right after :meth:`reset`
        they are zero until the first :meth:`step`.
        """
        return self._read_feet()[0]

    def _read_feet(self) -> tuple[dict[str, SensorWrench], dict[str, tuple[float, np.ndarray]]]:
        """The ankle sensors and each foot's (mass, world CoM), from one batched query each."""
        p, c = self.p, self.client
        links = self._foot_links
        joints = p.getJointStates(self.body, links, physicsClientId=c)
        states = p.getLinkStates(self.body, links, computeForwardKinematics=True, physicsClientId=c)
        sensors, inertia = {}, {}
        for side, joint, state in zip(self.feet, joints, states):
            # pybullet reports the wrench of the parent on the child (the foot) about the
            # child's centre of mass, in its principal-axes (inertial) frame. The sensor
            # reads the opposite, the foot's action on the leg, about the joint.
            fx, fy, fz, tx, ty, tz = joint[2]
            r = p.getMatrixFromQuaternion(state[1])  # inertial frame → world, row-major
            com, origin = state[0], state[4]  # the simulated foot's centre of mass, the joint
            force = (-(r[0] * fx + r[1] * fy + r[2] * fz), -(r[3] * fx + r[4] * fy + r[5] * fz),
                     -(r[6] * fx + r[7] * fy + r[8] * fz))
            ax, ay, az = com[0] - origin[0], com[1] - origin[1], com[2] - origin[2]
            torque = np.array([-(r[0] * tx + r[1] * ty + r[2] * tz) + ay * force[2] - az * force[1],
                               -(r[3] * tx + r[4] * ty + r[5] * tz) + az * force[0] - ax * force[2],
                               -(r[6] * tx + r[7] * ty + r[8] * tz) + ax * force[1] - ay * force[0]])
            force = np.array(force)
            if self.ft_noise[0] > 0:
                force = force + self.rng.normal(0.0, self.ft_noise[0], 3)
            if self.ft_noise[1] > 0:
                torque = torque + self.rng.normal(0.0, self.ft_noise[1], 3)
            sensors[side] = SensorWrench(origin, force, torque)
            for dropout in self.faults.dropout:
                if dropout.foot == side and dropout.active(self.time):
                    sensors[side] = (self._held.setdefault(side, sensors[side]) if dropout.mode == "freeze"
                                     else SensorWrench(origin, np.zeros(3), np.zeros(3)))
                    break
            else:
                self._held.pop(side, None)
            inertia[side] = (self._foot_mass[side], self._model_com(side, state))
        return sensors, inertia

    def com(self) -> np.ndarray:
        """The simulated robot's centre of mass (world), from pybullet's own links: under model-error
        faults, not the controller model's."""
        p, c = self.p, self.client
        if self._link_masses is None:
            links = range(p.getNumJoints(self.body, physicsClientId=c))
            self._link_masses = np.array([p.getDynamicsInfo(self.body, i, physicsClientId=c)[0] for i in [-1, *links]])
        base = p.getBasePositionAndOrientation(self.body, physicsClientId=c)[0]
        states = p.getLinkStates(self.body, list(range(len(self._link_masses) - 1)), computeForwardKinematics=True,
                                 physicsClientId=c)  # without it, the links' last cached poses beside the base's present one
        positions = np.array([base, *[state[0] for state in states]])
        return self._link_masses @ positions / self._link_masses.sum()

    def foot_inertia(self, side: str) -> tuple[float, np.ndarray]:
        """Mass [kg] and world CoM [m] of the body under an ankle sensor (the foot), by the model."""
        state = self.p.getLinkState(self.body, self.feet[side], computeForwardKinematics=True,
                                    physicsClientId=self.client)
        return self._foot_mass[side], self._model_com(side, state)

    def _model_com(self, side: str, state) -> np.ndarray:
        """The model's foot centre of mass (world) at the simulated foot's link pose (``getLinkState``)."""
        r = self.p.getMatrixFromQuaternion(state[5])  # the link frame → world, row-major
        x, y, z = self._foot_lever[side]
        return np.array([state[4][0] + r[0] * x + r[1] * y + r[2] * z, state[4][1] + r[3] * x + r[4] * y + r[5] * z,
                         state[4][2] + r[6] * x + r[7] * y + r[8] * z])

    def contact_points(self) -> list[tuple[int, tuple[float, float, float], float]]:
        """(link, world position on the ground, normal force) of every robot–ground contact (read once
        per simulator step: the reference CoP, the feet on the ground and the fall check share it)."""
        if self._points is None:
            points = self.p.getContactPoints(self.body, self.plane, physicsClientId=self.client)
            self._points = [(cp[3], cp[6], cp[9]) for cp in points]
        return self._points

    def measurement(self, contact_threshold: float = 10.0) -> Measurement:
        """Each foot's ground wrench from its ankle sensor (foot weight removed), whether it is in
        contact (normal force above ``contact_threshold`` [N]), and the CoP and total normal force of
        the feet in contact. With no foot in contact (a bounce at touchdown, or a fall) the normal
        force is 0 and the CoP the last one measured."""
        sensors, inertia = self._read_feet()
        feet = {}
        for side, reading in sensors.items():
            mass, com = inertia[side]
            force, torque = ground_wrench(reading.position, reading.force, reading.torque, mass, com, GRAVITY)
            raw = np.concatenate((reading.force, reading.torque))
            # a sensor that reads exactly zero has failed (a dropout): it is no contact, though the
            # foot's weight, removed, would read as one (some 18 N on HURON)
            feet[side] = FootReading(reading.position, force, torque, bool(force[2] > contact_threshold and raw.any()),
                                     raw=raw)
        measurement = Measurement.from_feet(feet, self._last_cop)
        self._last_cop = measurement.cop
        return measurement

    def measure(self) -> tuple[np.ndarray, float]:
        """CoP and total normal force from the ankle F/T sensors of the feet in contact; raises
        :class:`StateError` when no foot touches the ground."""
        m = self.measurement()
        if not m.normal_force:
            raise StateError("no foot touches the ground: no centre of pressure")
        return m.cop, m.normal_force

    def reference_cop(self) -> np.ndarray:
        """CoP from pybullet's own contact points (NaN when nothing touches)."""
        from ..cop import cop_from_points

        points = self.contact_points()
        forces = [f for _, _, f in points]
        if not points or sum(forces) <= 0:
            return np.full(3, np.nan)
        return cop_from_points([p for _, p, _ in points], forces)

    def feet_on_ground(self) -> list[bool]:
        """Whether each foot (in the robot's order) touches the ground, from pybullet's contact points.
        Not from the ankle sensors: they read a swinging foot's inertia as 10–15 N of load."""
        touching = {link for link, _, force in self.contact_points() if force > 0}
        return [link in touching for link in self._foot_links]

    def fallen(self, q: np.ndarray, cop: np.ndarray | None = None, max_tilt: float = 0.6) -> str | None:
        """Why the robot counts as fallen, or None: base tilt [rad], base height below
        60 % of its height at reset, or a contact other than the soles."""
        R = quaternion_matrix(q[3:7])
        tilt = float(np.arccos(np.clip(R[2, 2], -1.0, 1.0)))
        if tilt > max_tilt:
            return f"base tilted {tilt:.2f} rad"
        if q[2] < self.min_height:
            return f"base height {q[2]:.3f} m below {self.min_height:.3f} m"
        for link, _, force in self.contact_points():
            if link not in self._foot_ids and force > 0:
                return f"link {link} touches the ground"
        return None

    def close(self) -> None:
        if self.p.isConnected(self.client):
            self.p.disconnect(self.client)

    def __enter__(self) -> "PybulletSim":
        return self

    def __exit__(self, *exc) -> None:
        self.close()
