"""Centre of pressure from two ankle force/torque sensors (thesis Appendix C, corrected).

For sensors j at world positions p_j measuring the wrench (f_j, τ_j) that the
ground (and the foot below the sensor) applies, in world axes and about p_j,
the CoP on the ground plane z = z_g is (Kajita et al., Introduction to
Humanoid Robotics, Eq. 3.26–3.27 for two feet):

    p_x = Σ_j (−τ_jy − (p_jz − z_g) f_jx + p_jx f_jz) / Σ_j f_jz
    p_y = Σ_j ( τ_jx − (p_jz − z_g) f_jy + p_jy f_jz) / Σ_j f_jz

The thesis's Eq. 88–89 print f_Lx + f_Rx as the denominator; it is the total
normal force f_Lz + f_Rz.
"""

from __future__ import annotations

from typing import Sequence

import numpy as np

from .errors import StateError
from .vec3 import cross


def cop_from_wrenches(positions: Sequence[np.ndarray], forces: Sequence[np.ndarray], torques: Sequence[np.ndarray],
                      ground_height: float = 0.0, min_normal: float = 1.0) -> np.ndarray:
    """CoP (x, y, z_g) from sensor positions, forces and torques (world axes).

    Raises :class:`StateError` when the total normal force is below
    ``min_normal`` [N] (feet in the air: no CoP).
    """
    fz_total = 0.0
    mx = my = 0.0
    for p, f, tau in zip(positions, forces, torques):
        d = p[2] - ground_height
        mx += -tau[1] - d * f[0] + p[0] * f[2]
        my += tau[0] - d * f[1] + p[1] * f[2]
        fz_total += f[2]
    if fz_total < min_normal:
        raise StateError(f"total normal force {fz_total:.3g} N is below {min_normal} N: no centre of pressure")
    return np.array([mx / fz_total, my / fz_total, ground_height])


def cop_from_points(points, normal_forces) -> np.ndarray:
    """CoP of point contacts: the normal-force-weighted mean of their positions."""
    total = float(sum(normal_forces))
    if total <= 0:
        raise StateError("no normal force at the contact points: no centre of pressure")
    return np.asarray(normal_forces, float) @ np.asarray(points, float) / total


def ground_wrench(sensor_position, force, torque, foot_mass: float, foot_com, gravity) -> tuple[np.ndarray, np.ndarray]:
    """The ground's wrench on a foot, about the sensor, from an ankle sensor reading.

    The sensor sits above the foot, so it reads the ground wrench plus the
    foot's weight (quasi-static: the feet do not accelerate while standing);
    the weight, m g at the foot's CoM, is removed. 3-vectors of any kind.
    """
    weight = [foot_mass * g for g in gravity]
    arm = [c - p for c, p in zip(foot_com, sensor_position)]
    return (np.array([f - w for f, w in zip(force, weight)]),
            np.asarray(torque, float) - cross(arm, weight))


def cop_from_sensors(sensors: dict, foot_inertia: dict, gravity=(0.0, 0.0, -9.81), compensate: bool = True,
                     ground_height: float = 0.0) -> tuple[np.ndarray, float]:
    """CoP and total normal force [N] from ankle sensors (``side -> SensorWrench``).

    ``foot_inertia`` maps each side to (mass, world CoM) of the foot below the
    sensor; with ``compensate`` its weight is removed first (:func:`ground_wrench`).
    """
    positions, forces, torques = [], [], []
    for side, reading in sensors.items():
        force, torque = reading.force, reading.torque
        if compensate:
            mass, com = foot_inertia[side]
            force, torque = ground_wrench(reading.position, force, torque, mass, com, gravity)
        positions.append(reading.position)
        forces.append(force)
        torques.append(torque)
    cop = cop_from_wrenches(positions, forces, torques, ground_height)
    return cop, float(sum(f[2] for f in forces))
