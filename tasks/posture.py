"""Joint-space tasks: posture regulation and joint-trajectory tracking."""

from __future__ import annotations

from typing import TYPE_CHECKING, Mapping, Sequence

import numpy as np

from wbc.errors import FormulationError
from wbc.expression import RowBlock
from wbc.feedback import FeedbackLaw
from wbc.state import ModelState
from wbc.task import Task

from ._select import as_index, joint_selection, vector

if TYPE_CHECKING:  # pragma: no cover
    from wbc.formulation import Stack


class PostureTask(Task):
    """θ̈ = θ̈_r + law(θ − θ_r, θ̇ − θ̇_r) on selected actuated joints.

    With a PD law this is the thesis's joint-acceleration tracking of Eq. 71,
    θ̈_des = K_p(θ_r − θ) + K_d(θ̇_r − θ̇) + θ̈_r; with
    ``SlidingMode(ConstantPower(K_q, ε), λ_q)`` it is the posture law φ_N of
    Eq. 52–53. The reference is set per step with :meth:`set_reference`.
    """

    def __init__(
        self,
        law: FeedbackLaw,
        reference: Mapping[str, float] | Sequence[float] | None = None,
        joints: Sequence[str] | None = None,
        name: str = "posture",
    ) -> None:
        self.name = name
        self.law = law
        self.joints = None if joints is None else list(joints)
        self._initial_reference = reference

    def bind(self, stack: "Stack") -> None:
        robot = stack.robot
        self.joints, self.q_idx, self.v_idx = joint_selection(robot, self.joints, self.name)
        self.row_names = list(self.joints)
        self._q, self._v = as_index(self.q_idx), as_index(self.v_idx)
        k = len(self.joints)
        reference = self._initial_reference
        if isinstance(reference, Mapping):
            unknown = set(reference) - set(self.joints)
            if unknown:
                raise FormulationError(f"{self.name}: reference names joints not in the task: {sorted(unknown)}")
            reference = [reference.get(j, 0.0) for j in self.joints]
        self.set_reference(np.zeros(k) if reference is None else reference)

    def set_reference(self, position, velocity=0.0, acceleration=0.0) -> None:
        """θ_r, θ̇_r, θ̈_r for the task's joints [rad, rad/s, rad/s²]."""
        k = len(self.row_names)
        self.position = vector(position, k, f"{self.name} reference")
        self.velocity = vector(velocity, k, f"{self.name} reference velocity")
        self.acceleration = vector(acceleration, k, f"{self.name} reference acceleration")

    def setup(self, rows: RowBlock) -> None:
        rows.A["qdd"][np.arange(len(self.row_names)), self.v_idx] = 1.0

    def write(self, state: ModelState, rows: RowBlock) -> None:
        error = state.q[self._q] - self.position
        rate = state.v[self._v] - self.velocity
        np.add(self.acceleration, self.law(error, rate), out=rows.target)


#: Thesis Eq. 71 by its name: the same task, given a PD law and a moving reference.
JointTrackingTask = PostureTask
