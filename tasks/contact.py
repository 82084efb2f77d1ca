"""Contacts: a flat sole (one 6-D wrench) and a point (one 3-D force), each with its own constraints.

Both express their force block in the contact frame (Pinocchio's ``LOCAL``,
z along the normal), where the friction constraints are constant. Added to a
:class:`~wbc.formulation.Stack`, a contact brings a rigid-contact constraint
(J_c q̈ + J̇_c q̇ = 0, thesis Eq. 65) and its force constraints: the contact
wrench cone of the sole rectangle (:mod:`.wrench_cone`) or the friction
pyramid of the point (:mod:`.friction`), each with lower and upper bounds on
the normal force. A contact given a ``hold`` law pulls its frame back to where
the contact began (:class:`RigidContact`).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from robots import Robot
from wbc.errors import ParameterError
from wbc.expression import RowBlock
from wbc.feedback import FeedbackLaw
from wbc.state import ModelState
from wbc.task import Constraint, Contact

from .friction import FrictionPyramid
from .wrench_cone import WrenchCone, corner_distribution, least_norm_corner_map

LINEAR = ("ax", "ay", "az")
SPATIAL = ("ax", "ay", "az", "alpha_x", "alpha_y", "alpha_z")
WRENCH = ("fx", "fy", "fz", "tx", "ty", "tz")


class _ContactBase(Contact):
    def __init__(self, robot: Robot, name: str, frame: str, mu: float, f_min: float, inner_pyramid: bool,
                 hold: FeedbackLaw | None) -> None:
        if hold is not None and not isinstance(hold, FeedbackLaw):
            raise ParameterError(f"contact {name!r}: hold must be a feedback law such as PD(10), got {hold!r}")
        if not (np.isfinite(mu) and mu > 0):
            raise ParameterError(f"contact {name!r}: friction coefficient must be positive, got {mu}")
        if not (np.isfinite(f_min) and f_min >= 0):
            raise ParameterError(f"contact {name!r}: minimum normal force must be >= 0, got {f_min}")
        self.name = name
        self.frame = frame
        self.frame_id = robot.frame_id(frame)
        self.mu = float(mu)
        self.f_min = float(f_min)
        self.inner_pyramid = inner_pyramid
        self.mu_facet = self.mu / np.sqrt(2.0) if inner_pyramid else self.mu
        self.max_normal_force = float("inf")
        self.hold = hold

    def force_jacobian(self, state: ModelState) -> np.ndarray:
        return state.frame_local(self.frame_id)[0][: self.force_dim]

    def normal_force(self, value: np.ndarray) -> float:
        return float(value[2])

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.name!r}, frame={self.frame!r})"


class PointContact(_ContactBase):
    """One point on a frame, a 3-D force in the frame's axes; the frame's z axis is the normal.

    ``f_min`` bounds its normal force from below. ``inner_pyramid`` (default):
    the friction pyramid inscribed in the cone, μ' = μ/√2 (see :class:`.FrictionPyramid`).
    ``hold``: see :class:`RigidContact`.
    """

    force_dim = 3
    component_names = ("fx", "fy", "fz")

    def __init__(self, robot: Robot, frame: str, name: str | None = None, mu: float = 0.9, f_min: float = 0.0,
                 inner_pyramid: bool = True, hold: FeedbackLaw | None = None) -> None:
        super().__init__(robot, name or frame, frame, mu, f_min, inner_pyramid, hold)
        self.point_names = [frame]
        self.touching = np.zeros((1, 3))  # the point on the ground, contact frame

    def constraints(self) -> list[Constraint]:
        return [RigidContact(self, LINEAR), FrictionPyramid(self)]

    def force_components(self) -> np.ndarray:
        """The map from the force block to the point force (the identity)."""
        return np.eye(3)

    def point_forces(self, state: ModelState, value: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        frame = state.frame(self.frame_id)
        return frame.position[None].copy(), (frame.rotation @ value)[None]

    def world_wrench(self, state: ModelState, value: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        placement = state.frame_placement(self.frame_id)  # the placement alone: no Jacobian needed
        return placement.translation.copy(), placement.rotation @ value, np.zeros(3)


class PlanarContact(_ContactBase):
    """A flat sole: the sole frame is fixed (6 rows) and the ground acts on it by one
    wrench [f, τ] in the sole frame, about its origin.

    The wrench is limited by the contact wrench cone of the sole rectangle
    (:class:`.WrenchCone`): exactly the wrenches that four corner forces, each
    in its friction pyramid with a normal force of at least ``f_min``, can
    produce. So the centre of pressure stays in the sole, the yaw torque within
    what friction can give, and the solution is the corner formulation's with 6
    instead of 12 force variables. :meth:`point_forces` gives corner forces
    that reproduce the wrench. ``margin`` [m] shrinks the rectangle the cone is
    built on, so that the CoP keeps that far from the sole's edges (a CoP on
    the edge tips a real or simulated foot at the slightest error). ``hold``: see
    :class:`RigidContact`.
    """

    force_dim = 6

    def __init__(self, robot: Robot, side: str, name: str | None = None, mu: float = 0.9, f_min: float = 0.0,
                 inner_pyramid: bool = True, margin: float = 0.0, hold: FeedbackLaw | None = None) -> None:
        foot = robot.foot(side)
        super().__init__(robot, name or side, foot.sole_frame, mu, f_min, inner_pyramid, hold)
        sole = foot.sole
        if not (np.isfinite(margin) and 0 <= margin < min(sole.front + sole.back, 2 * sole.half_width) / 2):
            raise ParameterError(f"contact {self.name!r}: sole margin {margin} m must be >= 0 and leave a sole")
        self.side = side
        self.margin = float(margin)
        self.sole = sole.shrunk(margin)
        self.corners = self.sole.corners()
        self.touching = sole.corners()  # the sole's own corners on the ground (not shrunk), sole frame
        self.point_names = robot.corner_frames(side)
        self.component_names = tuple(f"p{i}.f{a}" for i in range(4) for a in "xyz")

    def constraints(self) -> list[Constraint]:
        return [RigidContact(self, SPATIAL), WrenchCone(self)]

    def force_components(self) -> np.ndarray:
        """The least-norm corner forces of a wrench (12 x 6), stacked per corner in the sole frame."""
        return least_norm_corner_map(self.corners)

    def point_forces(self, state: ModelState, value: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        frame = state.frame(self.frame_id)
        R, p = frame.rotation, frame.position
        local = corner_distribution(self.sole, value)
        return p + self.corners @ R.T, local @ R.T

    def world_wrench(self, state: ModelState, value: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The sole's wrench in world axes, about the sole frame's origin (no corner forces needed)."""
        placement = state.frame_placement(self.frame_id)  # the placement alone: no Jacobian needed
        return placement.translation.copy(), placement.rotation @ value[:3], placement.rotation @ value[3:]


class RigidContact(Constraint):
    """The contact frame does not accelerate: J_c q̈ + J̇_c q̇ = 0 (thesis Eq. 65; its own axes, the
    linear rows only for a point contact).

    With the contact's ``hold`` law (a :class:`~wbc.feedback.PD`, say) the frame is pulled back to
    its ``anchor``, its placement at the first build of the stack after
    :meth:`~wbc.formulation.Stack.add_contact`: J_c q̈ + J̇_c q̇ = law(e, J_c q̇) with
    e = log(M_anchor⁻¹ M) in the frame's axes (a point's: e = Rᵀ(p − p_anchor), a PD on its world
    position); Baumgarte's stabilisation, with the gains TSID's contact tasks carry (for a sole, ė is
    J_c q̇ to first order, as there). A departure from Eq. 65, which holds the contact's velocity
    wherever it is: a sole counted as a contact but off the ground (a trailing foot lifted by the
    landing foot's impact) then stays in the air at the speed it left with, and the QP's forces
    under it act on nothing. A sole at rest where it was anchored gives Eq. 65's row; one that has
    slipped or settled since (or was anchored landing on an edge) is pulled back there, against
    the ground, which can leave the QP infeasible.
    """

    contact_motion = True

    def __init__(self, contact: Contact, components: tuple[str, ...]) -> None:
        self.contact = contact
        self.name = f"contact:{contact.name}"
        self.row_names = list(components)
        self._rows = len(components)
        self.anchor: pin.SE3 | None = None  # with a hold: set at the first build (a new term per add_contact)

    def released(self, state: ModelState, A: np.ndarray, target: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Released, the contact may lift or tip but not sink: the normal acceleration of each point
        it touches the ground with (``contact.touching``: a sole's corners, r in the contact
        frame) is at least what these rows ask of it (the hold's pull included),
        a_z(r) = a_z + α_x r_y − α_y r_x + ω_z (ω · r) − |ω|² r_z ≥ target_z(r), ω the frame's
        angular velocity (the classical acceleration of a point fixed on the frame)."""
        points = self.contact.touching
        if self._rows == 3:
            return A[2:3].copy(), target[2:3].copy()
        omega = state.frame_local(self.contact.frame_id)[0][3:] @ state.v
        mix = np.column_stack([np.ones(len(points)), points[:, 1], -points[:, 0]])  # az, alpha_x, alpha_y
        rows = mix @ A[[2, 3, 4]]
        lower = mix @ target[[2, 3, 4]] - (omega[2] * (points @ omega) - (omega @ omega) * points[:, 2])
        return rows, lower

    def write(self, state: ModelState, rows: RowBlock) -> None:
        J, drift = state.frame_local(self.contact.frame_id)
        k = self._rows
        rows.A["qdd"][:] = J[:k]
        np.negative(drift[:k], out=rows.target)
        hold = self.contact.hold
        if hold is not None:
            placement = state.frame_placement(self.contact.frame_id)
            if self.anchor is None:
                self.anchor = placement.copy()
            if k == 6:
                error = pin.log6(self.anchor.actInv(placement)).vector
            else:
                error = placement.rotation.T @ (placement.translation - self.anchor.translation)
            rows.target += hold(error, J[:k] @ state.v)
