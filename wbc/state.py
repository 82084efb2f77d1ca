"""The per-step model state: every Pinocchio quantity tasks need, computed once.

:meth:`ModelState.update` runs the Pinocchio algorithms once per control step;
tasks and constraints then only read attributes. Frame quantities are computed
on first request in a step and cached until the next update, so a stack pays
only for the frames it uses.

Conventions:
    * ``q`` is Pinocchio's configuration (free-flyer quaternion x, y, z, w) and
      ``v`` its velocity (free-flyer twist in the base frame).
    * Frame Jacobians, velocities and drifts are in ``LOCAL_WORLD_ALIGNED``:
      origin at the frame, axes of the world.
    * Drifts are classical accelerations at zero joint acceleration:
      ``a_frame = J qdd + drift`` (the ``J̇ q̇`` term of thesis Eq. 36 and 49).
    * :meth:`ModelState.frame_local` gives the same in the frame's own axes
      (``LOCAL``), where a sole's contact wrench and its cone are constant.
    * The matrices (M, h, Ag) are Pinocchio's own buffers, valid until the
      next update: copy them to keep them.
"""

from __future__ import annotations

from dataclasses import dataclass

import math

import numpy as np
import pinocchio as pin

from robots import Robot

from .errors import StateError

LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
LOCAL = pin.ReferenceFrame.LOCAL


@dataclass
class FrameState:
    """A frame's placement, Jacobian (6 x nv), twist and drift (LWA, linear first)."""

    placement: pin.SE3
    jacobian: np.ndarray
    velocity: np.ndarray
    drift: np.ndarray

    @property
    def position(self) -> np.ndarray:
        return self.placement.translation

    @property
    def rotation(self) -> np.ndarray:
        return self.placement.rotation


class ModelState:
    """Per-step dynamics and kinematics of a robot.

    Attributes (valid after :meth:`update`):
        q, v: configuration and velocity.
        M: joint-space mass matrix (nv x nv), symmetric.
        h: nonlinear effects C(q, v) v + g(q) (nv,).
        Ag: centroidal momentum matrix (6 x nv), linear rows first.
        Ag_drift: Ȧg v (6,), so that the momentum rate is ``Ag qdd + Ag_drift``.
        momentum: centroidal momentum hg = Ag v (6,): [L, H].
        com, com_velocity: CoM position and velocity (3,).
        J_com: CoM Jacobian (3 x nv); com_drift: CoM acceleration at qdd = 0 (3,).
        mass: total mass [kg].
    """

    def __init__(self, robot: Robot) -> None:
        self.robot = robot
        self.model = robot.model
        self.data = robot.model.createData()
        self.mass = robot.mass
        self.inverse_mass = 1.0 / robot.mass
        self.nq, self.nv, self.na = robot.nq, robot.nv, robot.na
        self.gravity_vector = np.array(self.model.gravity.linear)
        self._zero_v = np.zeros(self.nv)
        self._frames: dict[int, FrameState] = {}
        self._jacobians: dict[int, np.ndarray] = {}
        self._local: dict[int, tuple[np.ndarray, np.ndarray]] = {}
        self._shapes = ((self.nq,), (self.nv,))
        self._gravity: np.ndarray | None = None
        self.step = 0
        self.q = pin.neutral(self.model)
        self.v = np.zeros(self.nv)

    def update(self, q: np.ndarray, v: np.ndarray) -> "ModelState":
        """Compute every per-step quantity at (q, v). Raises :class:`StateError` on bad input."""
        q, v = self._checked(q, v)
        model, data = self.model, self.data
        # The momentum-rate pass at qdd = 0 gives the drift Ȧg q̇, the CoM and the momentum
        # (not Ag: pin 3.8 leaves data.Ag at zero) and leaves data.v and data.a holding
        # the twists and drift accelerations that frame() reads; crba returns the whole
        # symmetric M.
        pin.computeCentroidalMomentumTimeVariation(model, data, q, v, self._zero_v)
        self.Ag = pin.computeCentroidalMap(model, data, q)
        self.M = pin.crba(model, data, q)
        self.h = pin.nonLinearEffects(model, data, q, v)
        pin.computeJointJacobians(model, data)
        self.Ag_drift = data.dhg.vector
        self.momentum = data.hg.vector
        self.com = data.com[0].copy()
        self.com_velocity = self.momentum[:3] * self.inverse_mass
        self.q, self.v = q, v
        self._frames.clear()
        self._jacobians.clear()
        self._local.clear()
        self._gravity = None
        self.step += 1
        return self

    @property
    def J_com(self) -> np.ndarray:
        """CoM Jacobian (3 x nv): the linear rows of Ag over the mass."""
        return self.Ag[:3] * self.inverse_mass

    @property
    def com_drift(self) -> np.ndarray:
        """CoM acceleration at q̈ = 0 (3,)."""
        return self.Ag_drift[:3] * self.inverse_mass

    @property
    def gravity(self) -> np.ndarray:
        """Generalized gravity g(q) (nv,), computed on first use in a step."""
        if self._gravity is None:
            self._gravity = pin.computeGeneralizedGravity(self.model, self.data, self.q).copy()
        return self._gravity

    def frame(self, name_or_id: str | int) -> FrameState:
        """Placement, Jacobian, twist and drift of a frame (cached for this step)."""
        fid = self.robot.frame_id(name_or_id) if isinstance(name_or_id, str) else name_or_id
        cached = self._frames.get(fid)
        if cached is not None:
            return cached
        model, data = self.model, self.data
        placement = pin.updateFramePlacement(model, data, fid).copy()
        jacobian = self.frame_jacobian(fid)
        velocity = pin.getFrameVelocity(model, data, fid, LWA).vector
        drift = pin.getFrameClassicalAcceleration(model, data, fid, LWA).vector
        state = FrameState(placement, jacobian, velocity, drift)
        self._frames[fid] = state
        return state

    def frame_placement(self, fid: int) -> pin.SE3:
        """A frame's placement alone (no Jacobian): cheaper than :meth:`frame`."""
        cached = self._frames.get(fid)
        if cached is not None:
            return cached.placement
        return pin.updateFramePlacement(self.model, self.data, fid)

    def frame_jacobian(self, fid: int) -> np.ndarray:
        """A frame's LWA Jacobian alone (cached for this step): cheaper than :meth:`frame`."""
        jacobian = self._jacobians.get(fid)
        if jacobian is None:
            jacobian = pin.getFrameJacobian(self.model, self.data, fid, LWA)
            self._jacobians[fid] = jacobian
        return jacobian

    def frame_local(self, fid: int) -> tuple[np.ndarray, np.ndarray]:
        """A frame's Jacobian (6 x nv) and classical drift (6,) in its own axes (cached for this step)."""
        cached = self._local.get(fid)
        if cached is None:
            cached = (pin.getFrameJacobian(self.model, self.data, fid, LOCAL),
                      pin.getFrameClassicalAcceleration(self.model, self.data, fid, LOCAL).vector)
            self._local[fid] = cached
        return cached

    def _checked(self, q: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        q = np.asarray(q, dtype=float)
        v = np.asarray(v, dtype=float)
        if (q.shape, v.shape) == self._shapes and math.isfinite(q @ q + v @ v):
            if self.nq == self.nv or abs(q[3:7] @ q[3:7] - 1.0) <= 2e-3:
                return q, v
        if q.shape != (self.nq,):
            raise StateError(f"q has shape {q.shape}, {self.robot.name} needs ({self.nq},)")
        if v.shape != (self.nv,):
            raise StateError(f"v has shape {v.shape}, {self.robot.name} needs ({self.nv},)")
        if not np.all(np.isfinite(q)):
            raise StateError(f"q has non-finite entries at {np.flatnonzero(~np.isfinite(q)).tolist()}")
        if not np.all(np.isfinite(v)):
            raise StateError(f"v has non-finite entries at {np.flatnonzero(~np.isfinite(v)).tolist()}")
        if self.robot.floating_base:
            norm = np.linalg.norm(q[3:7])
            if abs(norm - 1.0) > 1e-3:
                raise StateError(f"base quaternion (x, y, z, w) = {q[3:7]} has norm {norm:.6f}, expected 1")
        return q, v
