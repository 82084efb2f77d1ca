"""The protocols of the task and constraint library (``tasks/`` implements them).

A :class:`Task` or :class:`Constraint` is a small object that, given the
per-step :class:`~wbc.state.ModelState`, returns an
:class:`~wbc.expression.Affine` (equality rows) or an
:class:`~wbc.expression.Inequality` over named decision blocks. A
:class:`Contact` owns a block of contact-point forces and knows its Jacobians.
Objects are bound to a :class:`~wbc.formulation.Stack` when added, which is
where they check that the blocks and frames they need exist.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import TYPE_CHECKING, Sequence

import numpy as np

from .expression import Affine, Inequality
from .state import ModelState

if TYPE_CHECKING:  # pragma: no cover
    from .formulation import Stack


class Term(ABC):
    """Common part of tasks and constraints: a name and static row names."""

    name: str

    def bind(self, stack: "Stack") -> None:
        """Called once when added to a stack; check blocks and frames here."""

    @abstractmethod
    def compute(self, state: ModelState) -> Affine | Inequality:
        """The rows of this term at the current state."""

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.name!r})"


class Task(Term):
    """An objective: equality rows are tracked in least squares, inequality
    rows have their violation minimised (both within their priority level)."""


class Constraint(Term):
    """A hard constraint, enforced at every priority level."""


class Contact(ABC):
    """A set of contact points on one body, each with a 3D force in world axes.

    Attributes:
        name: contact name; its force block is ``f:<name>``.
        point_frames: frame ids of the contact points.
        mu: friction coefficient; f_min: minimum normal force per point [N].
    """

    name: str
    point_frames: Sequence[int]
    mu: float
    f_min: float

    @property
    def block(self) -> str:
        return f"f:{self.name}"

    @property
    def force_dim(self) -> int:
        return 3 * len(self.point_frames)

    def force_jacobian(self, state: ModelState) -> np.ndarray:
        """Stacked linear Jacobians of the points (3k x nv): generalized force = Jᵀ f."""
        return np.vstack([state.frame_jacobian(fid)[:3] for fid in self.point_frames])

    def point_positions(self, state: ModelState) -> np.ndarray:
        """World positions of the contact points (k x 3)."""
        return np.array([state.frame(fid).position for fid in self.point_frames])

    @abstractmethod
    def normal_rotation(self, state: ModelState) -> np.ndarray:
        """Rotation whose z column is the contact normal (world axes)."""

    @abstractmethod
    def motion_constraint(self, state: ModelState) -> Affine:
        """Rigid contact: the contact body does not accelerate (J qdd + J̇ q̇ = 0)."""
