"""Contacts: point and planar (four sole corners), each with its own constraints.

A contact owns the block ``f:<name>`` of its points' world-frame forces. Added
to a :class:`~wbc.formulation.Stack`, it brings a rigid-contact constraint
(J_c q̈ + J̇_c q̇ = 0, thesis Eq. 65) and a friction pyramid per point.
"""

from __future__ import annotations

import numpy as np

from robots import Robot
from wbc.errors import ParameterError
from wbc.expression import Affine
from wbc.state import ModelState
from wbc.task import Constraint, Contact

from .friction import FrictionPyramid

LINEAR = ("ax", "ay", "az")
SPATIAL = ("ax", "ay", "az", "alpha_x", "alpha_y", "alpha_z")


class _ContactBase(Contact):
    def __init__(self, robot: Robot, name: str, frame: str, point_frames: list[str], mu: float, f_min: float,
                 inner_pyramid: bool) -> None:
        if not mu > 0:
            raise ParameterError(f"contact {name!r}: friction coefficient must be positive, got {mu}")
        if f_min < 0:
            raise ParameterError(f"contact {name!r}: minimum normal force must be >= 0, got {f_min}")
        self.name = name
        self.frame = frame
        self.frame_id = robot.frame_id(frame)
        self.point_names = list(point_frames)
        self.point_frames = [robot.frame_id(f) for f in point_frames]
        self.mu = float(mu)
        self.f_min = float(f_min)
        self.inner_pyramid = inner_pyramid

    def normal_rotation(self, state: ModelState) -> np.ndarray:
        return state.frame(self.frame_id).rotation

    def constraints(self) -> list[Constraint]:
        return [RigidContact(self), FrictionPyramid(self, inner=self.inner_pyramid)]

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.name!r}, frame={self.frame!r}, points={len(self.point_frames)})"


class PointContact(_ContactBase):
    """One point on a frame; the frame's z axis is the contact normal."""

    def __init__(self, robot: Robot, frame: str, name: str | None = None, mu: float = 0.9, f_min: float = 0.0,
                 inner_pyramid: bool = True) -> None:
        super().__init__(robot, name or frame, frame, [frame], mu, f_min, inner_pyramid)

    def motion_constraint(self, state: ModelState) -> Affine:
        frame = state.frame(self.frame_id)
        return Affine({"qdd": frame.jacobian[:3]}, -frame.drift[:3], LINEAR)


class PlanarContact(_ContactBase):
    """A flat sole: the sole frame is fixed (6 rows), the force acts at its four corners.

    The centre of pressure then lies in the corners' convex hull by
    construction (each corner force has f_z ≥ f_min ≥ 0).
    """

    def __init__(self, robot: Robot, side: str, name: str | None = None, mu: float = 0.9, f_min: float = 0.0,
                 inner_pyramid: bool = True) -> None:
        foot = robot.foot(side)
        super().__init__(robot, name or side, foot.sole_frame, robot.corner_frames(side), mu, f_min, inner_pyramid)
        self.side = side

    def motion_constraint(self, state: ModelState) -> Affine:
        frame = state.frame(self.frame_id)
        return Affine({"qdd": frame.jacobian}, -frame.drift, SPATIAL)


class RigidContact(Constraint):
    """The contact body does not accelerate: J_c q̈ + J̇_c q̇ = 0."""

    def __init__(self, contact: Contact) -> None:
        self.contact = contact
        self.name = f"contact:{contact.name}"

    def compute(self, state: ModelState) -> Affine:
        return self.contact.motion_constraint(state)
