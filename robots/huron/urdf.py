"""Writes HURON's URDF from the facts in ``shared/huron.md``.

Run ``python -m robots.huron.urdf`` to regenerate ``huron.urdf`` beside this
file; a test checks that the committed file matches this generator.

Frames: x forward, y left, z up; every joint at zero is the straight, upright
posture and every link frame is then world-aligned, so the inertias of
``huron.md`` (given about each link CoM in world-aligned axes) are used as they
are. Visuals and collisions are primitive shapes. Each foot carries a sole
frame on the sole plane directly below the ankle axis, its four corners, and an
ankle force/torque sensor frame on the ankle-roll axis.

Effort limits are not in ``huron.md`` (the public description has
placeholders): :data:`EFFORT_LIMITS` are this project's documented defaults,
well above the thesis's peak torques (< 20 N m) and below what an 80:1 (hip,
knee) or 160:1 (ankle) reduction of the robot's BLDC motors can deliver. They
are configurable per robot description.
"""

from __future__ import annotations

import os
from dataclasses import dataclass

HERE = os.path.dirname(os.path.abspath(__file__))
URDF_PATH = os.path.join(HERE, "huron.urdf")

HIP_Y = 0.0775
SOLE_DEPTH = 0.0983
SOLE_FRONT, SOLE_BACK, SOLE_HALF_WIDTH = 0.172, 0.050, 0.041
JOINT_DAMPING = 0.5
VELOCITY_LIMIT = 10.0

EFFORT_LIMITS = {
    "hip_yaw": 60.0,
    "hip_roll": 100.0,
    "hip_pitch": 100.0,
    "knee": 100.0,
    "ankle_pitch": 60.0,
    "ankle_roll": 60.0,
}


@dataclass(frozen=True)
class Body:
    mass: float
    com: tuple[float, float, float]
    inertia: tuple[float, float, float, float, float, float]  # ixx iyy izz ixy ixz iyz


def _leg_bodies(sign: int) -> dict[str, Body]:
    """Leg link inertias of ``huron.md``; ``sign`` is +1 for left, -1 for right."""
    s = float(sign)
    return {
        "hip_yaw_link": Body(1.6968, (-0.0005, -s * 0.0006, 0.0635), (0.00267, 0.00227, 0.00124, 0, 0, 0)),
        "hip_roll_link": Body(1.1884, (-0.0005, s * 0.0720, 0.0061), (0.00092, 0.00098, 0.00097, 0, 0, 0)),
        "thigh": Body(4.2544, (0.0, s * 0.0531, -0.2510), (0.01003, 0.01009, 0.00345, 0, 0, -s * 0.00198)),
        "shank": Body(3.4875, (-0.0007, s * 0.0029, -0.1340), (0.01976, 0.01735, 0.00648, 0, 0, 0)),
        "ankle_pitch_link": Body(2.4242, (-0.0010, 0.0, 0.0298), (0.00451, 0.00492, 0.00251, 0, -0.00026, 0)),
        "foot": Body(1.8633, (0.0640, 0.0, -0.0735), (0.00130, 0.00841, 0.00868, s * 0.00012, -0.00024, 0)),
    }


PELVIS = Body(3.4072, (0.0, 0.0, 0.026975), (0.010531, 0.003190, 0.012315, 0, 0, 0))
BATTERY = Body(3.90089, (0.0, 0.0, 0.0), (0.012863, 0.018901, 0.008785, 0, 0, 0))
BATTERY_OFFSET = 0.0895


def _vec(v) -> str:
    return " ".join(f"{x:.6g}" for x in v)


def _inertial(body: Body | None) -> str:
    if body is None:  # explicit zero mass: pybullet would otherwise give the link 1 kg
        return '<inertial><mass value="0"/><inertia ixx="0" iyy="0" izz="0" ixy="0" ixz="0" iyz="0"/></inertial>'
    ixx, iyy, izz, ixy, ixz, iyz = body.inertia
    return (
        f'<inertial><origin xyz="{_vec(body.com)}"/><mass value="{body.mass}"/>'
        f'<inertia ixx="{ixx}" iyy="{iyy}" izz="{izz}" ixy="{ixy}" ixz="{ixz}" iyz="{iyz}"/></inertial>'
    )


def _shape(kind: str, geometry: str, xyz, material: str | None = None) -> str:
    mat = f'<material name="{material}"/>' if material else ""
    return f'<{kind}><origin xyz="{_vec(xyz)}"/><geometry>{geometry}</geometry>{mat}</{kind}>'


def _link(name: str, body: Body | None, shapes: list[tuple[str, str, tuple, str | None]] = ()) -> str:
    inner = _inertial(body) + "".join(_shape(*s) for s in shapes)
    return f'  <link name="{name}">{inner}</link>\n'


def _joint(name, kind, parent, child, xyz, axis=None, limits=None) -> str:
    out = f'  <joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>'
    out += f'<origin xyz="{_vec(xyz)}"/>'
    if axis is not None:
        lo, hi, effort = limits
        out += f'<axis xyz="{_vec(axis)}"/><limit lower="{lo}" upper="{hi}" effort="{effort}" velocity="{VELOCITY_LIMIT}"/>'
        out += f'<dynamics damping="{JOINT_DAMPING}" friction="0"/>'
    return out + "</joint>\n"


def _cylinder(radius, length) -> str:
    return f'<cylinder radius="{radius}" length="{length}"/>'


def _box(x, y, z) -> str:
    return f'<box size="{_vec((x, y, z))}"/>'


def _leg(side: str, sign: int) -> str:
    p = side[0]
    bodies = _leg_bodies(sign)
    roll_limits = (-0.01, 0.5236) if sign > 0 else (-0.5236, 0.01)
    chain = [
        # joint, axis, origin in parent, child link, limits
        ("hip_yaw", (0, 0, 1), (0, sign * HIP_Y, -0.14512), "hip_yaw_link", (-3.1416, 3.1416)),
        ("hip_roll", (1, 0, 0), (0, 0, 0), "hip_roll_link", roll_limits),
        ("hip_pitch", (0, 1, 0), (0, 0, -0.0165), "thigh", (-1.2217, 1.2217)),
        ("knee", (0, 1, 0), (0, 0, -0.49628), "shank", (-1.5708, 1.5708)),
        ("ankle_pitch", (0, 1, 0), (0, 0, -0.37), "ankle_pitch_link", (-0.5236, 0.1745)),
        ("ankle_roll", (1, 0, 0), (0, 0, 0), "foot", (-0.3491, 0.3491)),
    ]
    grey, dark = "grey", "dark"
    shapes = {
        "hip_yaw_link": [("visual", _cylinder(0.04, 0.08), (0, 0, 0.06), dark)],
        "hip_roll_link": [("visual", _box(0.08, 0.06, 0.06), (0, 0, 0), grey)],
        "thigh": [
            ("visual", _cylinder(0.045, 0.42), (0, 0, -0.248), grey),
            ("collision", _cylinder(0.045, 0.42), (0, 0, -0.248), None),
        ],
        "shank": [
            ("visual", _cylinder(0.04, 0.30), (0, 0, -0.185), grey),
            ("collision", _cylinder(0.04, 0.30), (0, 0, -0.185), None),
        ],
        "ankle_pitch_link": [("visual", _box(0.05, 0.05, 0.05), (0, 0, 0), dark)],
        "foot": [
            ("visual", _box(0.05, 0.06, 0.07), (0, 0, -0.04), grey),
            ("visual", _box(SOLE_FRONT + SOLE_BACK, 2 * SOLE_HALF_WIDTH, 0.03),
             ((SOLE_FRONT - SOLE_BACK) / 2, 0, -SOLE_DEPTH + 0.015), dark),
            ("collision", _box(SOLE_FRONT + SOLE_BACK, 2 * SOLE_HALF_WIDTH, 0.03),
             ((SOLE_FRONT - SOLE_BACK) / 2, 0, -SOLE_DEPTH + 0.015), None),
        ],
    }
    out = ""
    parent = "pelvis"
    for joint, axis, xyz, link, (lo, hi) in chain:
        out += _link(f"{p}_{link}", bodies[link], shapes[link])
        out += _joint(f"{p}_{joint}", "revolute", parent, f"{p}_{link}", xyz, axis, (lo, hi, EFFORT_LIMITS[joint]))
        parent = f"{p}_{link}"
    foot = f"{p}_foot"
    out += _link(f"{p}_ankle_ft", None)
    out += _joint(f"{p}_ankle_ft_joint", "fixed", foot, f"{p}_ankle_ft", (0, 0, 0))
    out += _link(f"{p}_sole", None)
    out += _joint(f"{p}_sole_joint", "fixed", foot, f"{p}_sole", (0, 0, -SOLE_DEPTH))
    corners = [(SOLE_FRONT, SOLE_HALF_WIDTH), (SOLE_FRONT, -SOLE_HALF_WIDTH),
               (-SOLE_BACK, -SOLE_HALF_WIDTH), (-SOLE_BACK, SOLE_HALF_WIDTH)]
    for i, (x, y) in enumerate(corners):
        out += _link(f"{p}_sole_corner_{i}", None)
        out += _joint(f"{p}_sole_corner_{i}_joint", "fixed", f"{p}_sole", f"{p}_sole_corner_{i}", (x, y, 0))
    return out


def urdf_text() -> str:
    """The whole HURON URDF as a string."""
    out = '<?xml version="1.0"?>\n<!-- Generated by robots/huron/urdf.py from shared/huron.md; do not edit. -->\n'
    out += '<robot name="huron">\n'
    out += '  <material name="grey"><color rgba="0.7 0.7 0.72 1"/></material>\n'
    out += '  <material name="dark"><color rgba="0.25 0.25 0.3 1"/></material>\n'
    out += '  <material name="body"><color rgba="0.2 0.45 0.8 1"/></material>\n'
    out += _link("pelvis", PELVIS, [
        ("visual", _box(0.12, 0.24, 0.07), (0, 0, 0.01), "body"),
        ("collision", _box(0.12, 0.24, 0.07), (0, 0, 0.01), None),
    ])
    out += _link("battery", BATTERY, [
        ("visual", _box(0.12, 0.2, 0.11), (0, 0, 0), "dark"),
        ("collision", _box(0.12, 0.2, 0.11), (0, 0, 0), None),
        # massless placeholder for the upper body, for looks only
        ("visual", _box(0.16, 0.28, 0.25), (0, 0, 0.055 + 0.125), "body"),
    ])
    out += _joint("battery_joint", "fixed", "pelvis", "battery", (0, 0, BATTERY_OFFSET))
    out += _leg("left", +1)
    out += _leg("right", -1)
    return out + "</robot>\n"


def write(path: str = URDF_PATH) -> str:
    with open(path, "w") as f:
        f.write(urdf_text())
    return path


if __name__ == "__main__":
    print(write())
