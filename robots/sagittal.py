"""HURON's sagittal 3-link model (thesis Section 4, Table 1; ``huron.md``).

The foot is welded to the world (the robot's one foot, ``"welded"``, carries
HURON's sole rectangle, so the ground reaction can be kept inside it); joint 1 is the ankle pitch, joint 2 the knee,
joint 3 the hip pitch, all about +y, links pointing up (+z) at zero. The
ankle axis sits ``ANKLE_HEIGHT`` above the sole plane z = 0 so that positions
compare directly with the 3D model.

Sign map to the 3D model: the 3D chain runs pelvis -> foot, this one foot ->
pelvis, so each sagittal angle is the negative of the 3D joint angle
(theta_1 = -ankle_pitch, theta_2 = -knee, theta_3 = -hip_pitch).

:data:`THESIS_LINKS` are Table 1's numbers (with the MATLAB lengths 0.3715 and
0.49478 m). :func:`links_from_3d` lumps the 3D HURON model (both legs together,
CoM offsets in x kept) so that its sagittal dynamics equal the 3D robot's with
both feet fixed and both legs moving together; a test checks that equality.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from .description import FootDescription, Robot, RobotDescription
from .errors import RobotDescriptionError
from .huron import SOLE

ANKLE_HEIGHT = 0.0983
WELDED_FOOT = "welded"
JOINTS = ("ankle_pitch", "knee", "hip_pitch")
LINKS = ("crus", "thigh", "hip")


@dataclass(frozen=True)
class SagittalLink:
    """One planar link: mass [kg], length to the next joint [m], CoM (x, z) in
    the link frame [m], inertia about the y axis through the CoM [kg m^2]."""

    mass: float
    length: float
    com_x: float
    com_z: float
    inertia_y: float

    def __post_init__(self) -> None:
        if self.mass <= 0 or self.inertia_y <= 0:
            raise RobotDescriptionError(f"sagittal link needs positive mass and inertia: {self}")


THESIS_LINKS = (
    SagittalLink(5.9117, 0.3715, 0.0, 0.15149, 0.0222),
    SagittalLink(4.2554, 0.49478, 0.0, 0.24517, 0.01009),
    SagittalLink(10.19329, 0.32662, 0.0, 0.1585, 0.0219),
)

#: HURON's sagittal joint limits [rad] in this model's sign convention (3D limits negated).
LIMITS = ((-0.1745, 0.5236), (-1.5708, 1.5708), (-1.2217, 1.2217))


def _lump(parts: list[tuple[float, np.ndarray, float]]) -> tuple[float, np.ndarray, float]:
    """Mass, CoM (x, z) and y-inertia about the CoM of rigidly joined parts."""
    mass = sum(m for m, _, _ in parts)
    com = sum(m * c for m, c, _ in parts) / mass
    inertia = sum(i + m * float(np.sum((c - com) ** 2)) for m, c, i in parts)
    return mass, com, inertia


def links_from_3d(robot: Robot) -> tuple[SagittalLink, ...]:
    """Sagittal links equivalent to the 3D HURON model with both legs together.

    Each sagittal link gathers the 3D bodies that move with it when the feet are
    fixed: crus = both shanks (the ankle-pitch links ride on the feet), thigh =
    both thighs, hip = pelvis, battery, both hip-yaw and hip-roll links.
    """
    model = robot.model
    data = model.createData()
    q = pin.neutral(model)
    pin.forwardKinematics(model, data, q)
    ankle_z = data.oMi[model.getJointId("l_ankle_pitch")].translation[2]
    knee_z = data.oMi[model.getJointId("l_knee")].translation[2]
    hip_z = data.oMi[model.getJointId("l_hip_pitch")].translation[2]
    groups = {
        "crus": ["knee"],
        "thigh": ["hip_pitch"],
        "hip": ["root_joint", "hip_yaw", "hip_roll"],
    }
    origins = {"crus": ankle_z, "thigh": knee_z, "hip": hip_z}
    ends = {"crus": knee_z, "thigh": hip_z, "hip": None}
    links = []
    for name in LINKS:
        parts = []
        for joint in groups[name]:
            names = [joint] if joint == "root_joint" else [f"l_{joint}", f"r_{joint}"]
            for jname in names:
                jid = model.getJointId(jname)
                inertia = model.inertias[jid]
                world = data.oMi[jid].act(inertia)
                com = np.array([world.lever[0], world.lever[2] - origins[name]])
                parts.append((inertia.mass, com, float(world.inertia[1, 1])))
        mass, com, iy = _lump(parts)
        length = (ends[name] - origins[name]) if ends[name] is not None else THESIS_LINKS[2].length
        links.append(SagittalLink(mass, float(length), float(com[0]), float(com[1]), iy))
    return tuple(links)


def sagittal_model(links: tuple[SagittalLink, ...] = THESIS_LINKS) -> pin.Model:
    """A fixed-base Pinocchio model of the 3-link sagittal robot."""
    if len(links) != 3:
        raise RobotDescriptionError(f"the sagittal model has 3 links, got {len(links)}")
    model = pin.Model()
    model.name = "huron_sagittal"
    parent, offset = 0, np.array([0.0, 0.0, ANKLE_HEIGHT])
    sole = pin.Frame("sole", 0, 0, pin.SE3.Identity(), pin.FrameType.OP_FRAME)
    model.addFrame(sole)
    for joint, link_name, link, (lo, hi) in zip(JOINTS, LINKS, links, LIMITS):
        jid = model.addJoint(parent, pin.JointModelRY(), pin.SE3(np.eye(3), offset), joint)
        model.lowerPositionLimit[jid - 1], model.upperPositionLimit[jid - 1] = lo, hi
        model.addJointFrame(jid)
        inertia = pin.Inertia(link.mass, np.array([link.com_x, 0.0, link.com_z]), np.eye(3) * link.inertia_y)
        model.appendBodyToJoint(jid, inertia, pin.SE3.Identity())
        model.addBodyFrame(link_name, jid, pin.SE3.Identity(), model.getFrameId(joint))
        parent, offset = jid, np.array([0.0, 0.0, link.length])
    top = pin.Frame("head", parent, model.getFrameId(LINKS[-1]), pin.SE3(np.eye(3), offset), pin.FrameType.OP_FRAME)
    model.addFrame(top)
    model.effortLimit = np.full(3, 100.0)
    model.velocityLimit = np.full(3, 10.0)
    return model


def sagittal_visuals(model: pin.Model, links: tuple[SagittalLink, ...]) -> pin.GeometryModel:
    """Primitive shapes to look at: the sole as a thin box, each link as a capsule along
    its length (the model has no URDF to take meshes from)."""
    import coal

    visuals = pin.GeometryModel()
    sole = pin.GeometryObject("sole_0", 0, pin.SE3(np.eye(3), np.array([(SOLE.front - SOLE.back) / 2, 0.0, 0.01])),
                              coal.Box(SOLE.front + SOLE.back, 2 * SOLE.half_width, 0.02))
    visuals.addGeometryObject(sole)
    for joint, name, link in zip(JOINTS, LINKS, links):
        jid = model.getJointId(joint)
        placement = pin.SE3(np.eye(3), np.array([0.0, 0.0, link.length / 2]))
        visuals.addGeometryObject(pin.GeometryObject(f"{name}_0", jid, placement, coal.Capsule(0.03, link.length)))
    for obj in visuals.geometryObjects:
        obj.meshColor = np.array([0.6, 0.6, 0.65, 1.0])
    return visuals


def sagittal_robot(links: tuple[SagittalLink, ...] = THESIS_LINKS) -> Robot:
    """The sagittal model as a :class:`Robot`: fixed base, one foot ``"welded"``
    (HURON's sole rectangle around the ankle, on the sole frame at the world origin),
    primitive visuals for the viewer."""
    description = RobotDescription(name="huron_sagittal", urdf="", feet={WELDED_FOOT: FootDescription("sole", SOLE)},
                                   floating_base=False)
    model = sagittal_model(links)
    return Robot(description, model, visual_model=sagittal_visuals(model, links))
