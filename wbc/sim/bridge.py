"""State bridge between pybullet and Pinocchio.

pybullet reports the base pose of the base's *inertial* frame and its twist in
world axes; Pinocchio's free flyer is the base *link* frame, quaternion
(x, y, z, w) (pybullet's order too), with the twist in the base link frame.
Joints are matched by name, so the two models may order them differently.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from ..vec3 import cross


def quaternion_matrix(xyzw) -> np.ndarray:
    """Rotation matrix of an (x, y, z, w) quaternion."""
    x, y, z, w = xyzw
    return pin.Quaternion(w, x, y, z).normalized().toRotationMatrix()


def base_link_pose(com_position, com_xyzw, inertial_position, inertial_xyzw) -> tuple[np.ndarray, np.ndarray]:
    """Base link position and rotation from pybullet's inertial-frame pose.

    ``inertial_*`` is the inertial frame in the link frame (pybullet's
    ``getDynamicsInfo(body, -1)[3:5]``).
    """
    # world_link = world_com * link_com⁻¹
    rotation = quaternion_matrix(com_xyzw) @ quaternion_matrix(inertial_xyzw).T
    return np.asarray(com_position, float) - rotation @ np.asarray(inertial_position, float), rotation


def to_pinocchio(base_position, base_rotation, com_linear_world, angular_world, inertial_position,
                 joint_positions, joint_velocities) -> tuple[np.ndarray, np.ndarray]:
    """Pinocchio (q, v) of a floating-base robot from world-frame pybullet quantities.

    ``com_linear_world`` is the velocity of the base's inertial-frame origin,
    ``inertial_position`` that origin in the base link frame.
    """
    R = np.asarray(base_rotation)
    omega = np.asarray(angular_world, float)
    offset_world = R @ np.asarray(inertial_position, float)
    v_origin_world = np.asarray(com_linear_world, float) - cross(omega, offset_world)
    quat = pin.Quaternion(R)
    q = np.concatenate([base_position, [quat.x, quat.y, quat.z, quat.w], joint_positions])
    v = np.concatenate([R.T @ v_origin_world, R.T @ omega, joint_velocities])
    return q, v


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
