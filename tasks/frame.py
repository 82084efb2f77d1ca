"""Frame tasks: pose, position or orientation of a frame, with component masks.

Error in world axes at the frame (LOCAL_WORLD_ALIGNED):
e = [p − p_ref, log₃(R R_refᵀ)], ė = twist − twist_ref, and the task asks for
J q̈ + J̇ q̇ = a_ref + law(e, ė) on the selected components.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Sequence

import numpy as np
import pinocchio as pin

from wbc.expression import RowBlock
from wbc.feedback import FeedbackLaw
from wbc.state import ModelState
from wbc.task import Task

from ._select import MOTION, as_index, component_rows, vector

if TYPE_CHECKING:  # pragma: no cover
    from wbc.formulation import Stack


class FrameTask(Task):
    """Track an SE3 reference of a frame on ``components`` of (x, y, z, wx, wy, wz)."""

    def __init__(
        self,
        frame: str,
        law: FeedbackLaw,
        reference: pin.SE3 | None = None,
        components: Sequence[str] = MOTION,
        name: str | None = None,
    ) -> None:
        self.frame = frame
        self.name = name or f"frame:{frame}"
        self.law = law
        self.rows = component_rows(components, MOTION, self.name)
        self.row_names = [MOTION[i] for i in self.rows]
        self._index = as_index(self.rows)
        self.reference = pin.SE3.Identity() if reference is None else reference
        self.velocity = np.zeros(6)
        self.acceleration = np.zeros(6)

    def bind(self, stack: "Stack") -> None:
        self.frame_id = stack.robot.frame_id(self.frame)

    def set_reference(self, placement: pin.SE3, velocity=0.0, acceleration=0.0) -> None:
        """Reference placement and LWA twist / classical acceleration (linear first)."""
        self.reference = placement
        self.velocity = vector(velocity, 6, f"{self.name} reference velocity")
        self.acceleration = vector(acceleration, 6, f"{self.name} reference acceleration")

    def error(self, state: ModelState) -> np.ndarray:
        """[p − p_ref, log₃(R R_refᵀ)] (6,)."""
        frame = state.frame(self.frame_id)
        rotation_error = pin.log3(frame.rotation @ self.reference.rotation.T)
        return np.concatenate([frame.position - self.reference.translation, rotation_error])

    def write(self, state: ModelState, rows: RowBlock) -> None:
        frame = state.frame(self.frame_id)
        desired = self.acceleration + self.law(self.error(state), frame.velocity - self.velocity)
        i = self._index
        rows.A["qdd"][:] = frame.jacobian[i]
        np.subtract(desired[i], frame.drift[i], out=rows.target)


class FramePositionTask(FrameTask):
    """Position-only frame task (x, y, z by default)."""

    def __init__(self, frame: str, law: FeedbackLaw, position=None, components=("x", "y", "z"), name=None) -> None:
        reference = pin.SE3(np.eye(3), np.zeros(3) if position is None else vector(position, 3, "position"))
        super().__init__(frame, law, reference, components, name or f"position:{frame}")


class FrameOrientationTask(FrameTask):
    """Orientation-only frame task (wx, wy, wz by default)."""

    def __init__(self, frame: str, law: FeedbackLaw, rotation=None, components=("wx", "wy", "wz"), name=None) -> None:
        reference = pin.SE3(np.eye(3) if rotation is None else np.asarray(rotation, float), np.zeros(3))
        super().__init__(frame, law, reference, components, name or f"orientation:{frame}")
