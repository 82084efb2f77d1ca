"""Component masks and joint selections shared by the tasks."""

from __future__ import annotations

from typing import Sequence

import numpy as np

from robots import Robot
from wbc.errors import FormulationError

MOTION = ("x", "y", "z", "wx", "wy", "wz")
MOMENTUM = ("Lx", "Ly", "Lz", "Hx", "Hy", "Hz")


def component_rows(components: Sequence[str], allowed: Sequence[str], what: str) -> np.ndarray:
    """Indices of the named components, in the order of ``allowed``."""
    components = tuple(components)
    unknown = [c for c in components if c not in allowed]
    if unknown or not components:
        raise FormulationError(f"{what}: components must be a non-empty subset of {allowed}, got {components}")
    if len(set(components)) != len(components):
        raise FormulationError(f"{what}: repeated component in {components}")
    return np.array([allowed.index(c) for c in allowed if c in components])


def as_index(rows: np.ndarray) -> slice | np.ndarray:
    """A slice when the indices are contiguous and increasing (a view, no copy), else the indices."""
    if rows.size and np.array_equal(rows, np.arange(rows[0], rows[0] + rows.size)):
        return slice(int(rows[0]), int(rows[0]) + rows.size)
    return rows


def joint_selection(robot: Robot, joints: Sequence[str] | None, what: str) -> tuple[list[str], np.ndarray, np.ndarray]:
    """Names, q indices and v indices of 1-DoF actuated joints (all when ``joints`` is None)."""
    names = list(robot.joint_names if joints is None else joints)
    if not names:
        raise FormulationError(f"{what}: no joints selected")
    q_idx, v_idx = [], []
    for name in names:
        if name not in robot.joint_names:
            raise FormulationError(f"{what}: {robot.name} has no actuated joint {name!r}")
        joint = robot.model.joints[robot.model.getJointId(name)]
        if joint.nq != 1 or joint.nv != 1:
            raise FormulationError(f"{what}: joint {name!r} is not a 1-DoF joint (nq={joint.nq}, nv={joint.nv})")
        q_idx.append(joint.idx_q)
        v_idx.append(joint.idx_v)
    return names, np.array(q_idx), np.array(v_idx)


def vector(value, size: int, what: str) -> np.ndarray:
    """A float vector of ``size`` entries (a scalar is broadcast)."""
    if type(value) is np.ndarray and value.dtype == np.float64 and value.shape == (size,):
        arr = value  # what np.asarray would return, without its cost: references are set every step
    else:
        arr = np.asarray(value, dtype=float)
        if arr.ndim == 0:
            arr = np.full(size, float(arr))
        if arr.shape != (size,):
            raise FormulationError(f"{what}: expected {size} values, got shape {arr.shape}")
    if not np.isfinite(arr).all():  # the method: np.all's wrapper costs more than the check, every step
        raise FormulationError(f"{what}: non-finite values {arr}")
    return arr
