"""State bridge between pybullet and Pinocchio.

pybullet reports the base pose of the base's *inertial* frame and its twist in
world axes; Pinocchio's free flyer is the base *link* frame, quaternion
(x, y, z, w) (pybullet's order too), with the twist in the base link frame.
Joints are matched by name, so the two models may order them differently.
:func:`from_pinocchio` goes one way (resetting the simulator);
:meth:`~.pybullet_sim.PybulletSim.state` the other, on floats.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from ..vec3 import cross


def quaternion_matrix(xyzw) -> np.ndarray:
    """Rotation matrix of an (x, y, z, w) quaternion."""
    x, y, z, w = xyzw
    return pin.Quaternion(w, x, y, z).normalized().toRotationMatrix()


def from_pinocchio(q: np.ndarray, v: np.ndarray, inertial_position, inertial_xyzw=(0, 0, 0, 1)) -> dict:
    """pybullet base pose (inertial frame) and world twist for a Pinocchio (q, v)."""
    R = quaternion_matrix(q[3:7])
    offset_world = R @ np.asarray(inertial_position, float)
    omega = R @ v[3:6]
    v_origin = R @ v[:3]
    com_quat = pin.Quaternion(R @ quaternion_matrix(inertial_xyzw))
    return {
        "com_position": q[:3] + offset_world,
        "com_xyzw": np.array([com_quat.x, com_quat.y, com_quat.z, com_quat.w]),
        "linear_velocity": v_origin + cross(omega, offset_world),
        "angular_velocity": omega,
        "joint_positions": q[7:],
        "joint_velocities": v[6:],
    }
