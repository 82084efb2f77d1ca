"""Random states for checks: configurations within the joint limits, velocities, reproducible."""

from __future__ import annotations

import numpy as np
import pinocchio as pin


def random_states(robot, n: int = 5, seed: int = 0, v_scale: float = 0.5) -> list[tuple[np.ndarray, np.ndarray]]:
    """``n`` pairs (q, v) from ``seed``: each joint uniform within its limits (clipped to ±2 rad), the
    free flyer's position uniform within ±2 m and its orientation the exponential of a standard
    normal rotation vector, the velocity normal with standard deviation ``v_scale`` [rad/s, m/s]
    (not clipped to the velocity limits)."""
    model = robot.model
    rng = np.random.default_rng(seed)
    low = np.where(np.isfinite(model.lowerPositionLimit), np.maximum(model.lowerPositionLimit, -2.0), -1.0)
    high = np.where(np.isfinite(model.upperPositionLimit), np.minimum(model.upperPositionLimit, 2.0), 1.0)
    out = []
    for _ in range(n):
        q = low + (high - low) * rng.random(model.nq)
        if robot.floating_base:
            q[3:7] = pin.Quaternion(pin.exp3(rng.normal(0.0, 1.0, 3))).coeffs()  # (x, y, z, w)
        q = pin.normalize(model, q)
        out.append((q, v_scale * rng.standard_normal(model.nv)))
    return out
