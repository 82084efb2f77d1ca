"""How to describe a biped to the framework, without editing the library.

A :class:`RobotDescription` names a URDF and the few facts a balance controller
needs that a URDF does not carry: which frames are the soles, the sole
rectangle, where the ankle force/torque sensors sit, the nominal posture and
configurable effort limits. :func:`load_robot` turns it into a :class:`Robot`
(a floating-base Pinocchio model plus those facts).

Conventions: x forward, y left, z up. Sole frames have z along the contact
normal and their origin on the sole plane. Pinocchio's free-flyer
configuration is ``[x, y, z, qx, qy, qz, qw, joints...]`` and its base velocity
is expressed in the base (local) frame.
"""

from __future__ import annotations

import os
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from typing import Mapping, Sequence

import numpy as np
import pinocchio as pin

from .errors import FrameNotFoundError, RobotDescriptionError, UrdfError


@dataclass(frozen=True)
class SoleRectangle:
    """Sole rectangle in the sole frame: extents from the frame origin [m]."""

    front: float
    back: float
    half_width: float

    def __post_init__(self) -> None:
        if min(self.front + self.back, self.half_width) <= 0.0:
            raise RobotDescriptionError(f"sole rectangle has no area: {self}")

    @property
    def centre(self) -> np.ndarray:
        """The rectangle's centre in the sole frame (3,)."""
        return np.array([(self.front - self.back) / 2, 0.0, 0.0])

    def shrunk(self, margin: float) -> "SoleRectangle":
        """The rectangle with every edge moved ``margin`` [m] inwards."""
        return SoleRectangle(self.front - margin, self.back - margin, self.half_width - margin)

    def corners(self) -> np.ndarray:
        """The four corners (front-left, front-right, back-right, back-left), 4 x 3."""
        f, b, w = self.front, -self.back, self.half_width
        return np.array([[f, w, 0.0], [f, -w, 0.0], [b, -w, 0.0], [b, w, 0.0]])


@dataclass(frozen=True)
class FootDescription:
    """One foot: its sole frame, sole rectangle and optional ankle F/T frame."""

    sole_frame: str
    sole: SoleRectangle
    ft_frame: str | None = None


@dataclass(frozen=True)
class RobotDescription:
    """Everything the framework needs to know about a biped beyond its URDF.

    Attributes:
        name: robot name.
        urdf: path of the URDF file.
        feet: side name (``"left"``, ``"right"``) to :class:`FootDescription`.
        nominal_posture: joint name to angle [rad]; joints not named are zero.
        base_height: pelvis height above the soles in the nominal posture [m]
            (computed from the kinematics when ``None``).
        effort_limits: joint name to effort limit [N m]; overrides the URDF.
        floating_base: add a free-flyer root joint (False for planar models
            whose base is welded to the world).
        package_dirs: directories searched for ``package://`` meshes.
        hip_pitch_joint: one hip-pitch joint; pushes are placed relative to its axis.
    """

    name: str
    urdf: str
    feet: Mapping[str, FootDescription]
    nominal_posture: Mapping[str, float] = field(default_factory=dict)
    base_height: float | None = None
    effort_limits: Mapping[str, float] = field(default_factory=dict)
    floating_base: bool = True
    package_dirs: Sequence[str] = ()
    hip_pitch_joint: str | None = None


class Robot:
    """A loaded robot: Pinocchio model, geometry models and description.

    Corner frames ``<sole_frame>_corner_<i>`` are added to the model for every
    foot whose URDF does not already define them, so contacts always have four
    named points per sole.
    """

    def __init__(
        self,
        description: RobotDescription,
        model: pin.Model,
        visual_model: pin.GeometryModel | None = None,
        collision_model: pin.GeometryModel | None = None,
    ) -> None:
        self.description = description
        self.model = model
        self.visual_model = visual_model
        self.collision_model = collision_model
        self.name = description.name
        self.floating_base = description.floating_base
        self.nq, self.nv = model.nq, model.nv
        self.n_base = 6 if self.floating_base else 0
        self.na = self.nv - self.n_base
        self.mass = float(sum(inertia.mass for inertia in model.inertias))
        self.joint_names = [model.names[j] for j in range(1 + self.floating_base, model.njoints)]
        self.feet = dict(description.feet)
        for foot in self.feet.values():
            self.frame_id(foot.sole_frame)
            if foot.ft_frame is not None:
                self.frame_id(foot.ft_frame)
            self._add_corner_frames(foot)
        self._apply_effort_limits(description.effort_limits)

    def frame_id(self, name: str) -> int:
        """Frame index of ``name``; raises :class:`FrameNotFoundError` if absent."""
        if not self.model.existFrame(name):
            raise FrameNotFoundError(name, self.name)
        return self.model.getFrameId(name)

    def corner_frames(self, side: str) -> list[str]:
        """Names of the four sole-corner frames of foot ``side``."""
        foot = self.foot(side)
        return [f"{foot.sole_frame}_corner_{i}" for i in range(4)]

    def sole_corners(self, q: np.ndarray) -> np.ndarray:
        """World positions (one row each) of every foot's four sole corners at configuration ``q``."""
        data = self.model.createData()
        pin.framesForwardKinematics(self.model, data, q)
        return np.array([data.oMf[self.frame_id(c)].translation for side in self.feet for c in self.corner_frames(side)])

    def foot(self, side: str) -> FootDescription:
        if side not in self.feet:
            raise RobotDescriptionError(f"{self.name} has no foot {side!r}; feet: {sorted(self.feet)}")
        return self.feet[side]

    def leg_joints(self, side: str) -> list[str]:
        """The actuated joints between the base and foot ``side``'s sole, base first."""
        frame = self.model.frames[self.frame_id(self.foot(side).sole_frame)]
        chain = [j for j in self.model.supports[frame.parentJoint] if j > 0]
        return [self.model.names[j] for j in chain if self.model.names[j] in self.joint_names]

    def joint_index(self, joint: str) -> int:
        """Index of a 1-DoF joint in the actuated-joint vector."""
        if joint not in self.joint_names:
            raise RobotDescriptionError(f"{self.name} has no joint {joint!r}")
        return self.joint_names.index(joint)

    @property
    def effort_limit(self) -> np.ndarray:
        """Effort limits of the actuated joints [N m]."""
        return np.array(self.model.effortLimit[self.n_base :])

    def nominal_configuration(self) -> np.ndarray:
        """q for the nominal posture, base placed so that the soles touch z = 0."""
        q = pin.neutral(self.model)
        for joint, angle in self.description.nominal_posture.items():
            jid = self.model.getJointId(joint)
            if jid >= self.model.njoints:
                raise RobotDescriptionError(f"nominal posture names unknown joint {joint!r}")
            q[self.model.joints[jid].idx_q] = angle
        q = self.standing_configuration(q[self.nq - self.na :])
        if self.floating_base and self.description.base_height is not None:
            q[2] = self.description.base_height
        return q

    def standing_configuration(self, joints: np.ndarray) -> np.ndarray:
        """q with these actuated-joint angles, the base upright and placed so that the soles touch z = 0."""
        joints = np.asarray(joints, float)
        if joints.shape != (self.na,):
            raise RobotDescriptionError(f"{self.name} has {self.na} actuated joints, got {joints.shape}")
        q = pin.neutral(self.model)
        q[self.nq - self.na :] = joints
        if self.floating_base:
            data = self.model.createData()
            pin.framesForwardKinematics(self.model, data, q)
            q[2] = -min(data.oMf[self.frame_id(f.sole_frame)].translation[2] for f in self.feet.values())
        return q

    def _add_corner_frames(self, foot: FootDescription) -> None:
        sole_id = self.frame_id(foot.sole_frame)
        sole = self.model.frames[sole_id]
        for i, corner in enumerate(foot.sole.corners()):
            name = f"{foot.sole_frame}_corner_{i}"
            if self.model.existFrame(name):
                continue
            placement = sole.placement * pin.SE3(np.eye(3), corner)
            self.model.addFrame(pin.Frame(name, sole.parentJoint, sole_id, placement, pin.FrameType.OP_FRAME))

    def _apply_effort_limits(self, limits: Mapping[str, float]) -> None:
        effort = self.model.effortLimit.copy()
        for joint, limit in limits.items():
            if limit <= 0:
                raise RobotDescriptionError(f"effort limit of {joint!r} must be positive, got {limit}")
            effort[self.n_base + self.joint_index(joint)] = limit
        if self.floating_base:
            effort[:6] = np.inf
        self.model.effortLimit = effort


def _check_urdf(path: str) -> None:
    if not os.path.isfile(path):
        raise UrdfError(path, "file not found")
    try:
        root = ET.parse(path).getroot()
    except ET.ParseError as exc:
        raise UrdfError(path, f"not well-formed XML ({exc})") from exc
    if root.tag != "robot":
        raise UrdfError(path, f"root element is <{root.tag}>, expected <robot>")


def load_robot(description: RobotDescription, with_geometry: bool = False) -> Robot:
    """Build a :class:`Robot` from a description.

    Raises:
        UrdfError: the URDF is missing or does not parse.
        FrameNotFoundError: a sole or sensor frame named by the description is absent.
    """
    _check_urdf(description.urdf)
    try:
        if description.floating_base:
            model = pin.buildModelFromUrdf(description.urdf, pin.JointModelFreeFlyer())
        else:
            model = pin.buildModelFromUrdf(description.urdf)
    except (RuntimeError, ValueError) as exc:
        raise UrdfError(description.urdf, str(exc)) from exc
    visual = collision = None
    if with_geometry:
        dirs = list(description.package_dirs)
        visual = pin.buildGeomFromUrdf(model, description.urdf, pin.GeometryType.VISUAL, package_dirs=dirs)
        collision = pin.buildGeomFromUrdf(model, description.urdf, pin.GeometryType.COLLISION, package_dirs=dirs)
    return Robot(description, model, visual, collision)
