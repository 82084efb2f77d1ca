"""The protocols of the task and constraint library (``tasks/`` implements them).

A :class:`Task` or :class:`Constraint` is a small object of the per-step
:class:`~wbc.state.ModelState`. When a stack is compiled it gives every term a
:class:`~wbc.expression.RowBlock` of views into its preallocated matrices; the
term writes its constant entries once (:meth:`Term.setup`) and its values
every control step (:meth:`Term.write`), in place, the way TSID's tasks fill
their preallocated constraints. :meth:`Term.compute` returns the same rows as
an :class:`~wbc.expression.Affine` or :class:`~wbc.expression.Inequality`
for inspection and tests.

A :class:`Contact` owns a force block (a wrench or a point force) and knows
its force Jacobian; it brings its own constraints (rigid contact, the wrench
cone or friction pyramid with the normal-force bounds).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import TYPE_CHECKING, Sequence

import numpy as np

from .errors import FormulationError
from .expression import Affine, Inequality, RowBlock
from .state import ModelState

if TYPE_CHECKING:  # pragma: no cover
    from .feedback import FeedbackLaw
    from .formulation import Stack


class Term(ABC):
    """Common part of tasks and constraints.

    Attributes (valid once bound): ``name``; ``row_names``, one per row;
    ``blocks``, the decision blocks it writes (``"tau"`` for the torques).
    ``inequality`` (class attribute): rows are ``lower ≤ A x ≤ upper`` rather
    than ``A x = target``. ``constant_rows`` (class attribute): :meth:`write`
    never changes the matrix entries, only the target or bounds (the compiled
    layout may then skip work, e.g. copy the torque rows a torque limit selects).
    ``contact_motion`` (class attribute): the rows say how a contact frame moves (a rigid
    contact's); the ``on_failure="release"`` fallback of the QP solvers gives them up, keeping
    only what :meth:`released` returns.
    """

    name: str
    inequality = False
    constant_rows = False
    contact_motion = False
    row_names: Sequence[str] = ()
    blocks: tuple[str, ...] = ("qdd",)

    def bind(self, stack: "Stack") -> None:
        """Called once when added to a stack: check blocks and frames, set ``row_names``."""

    def setup(self, rows: RowBlock) -> None:
        """Write the entries that never change (once per compiled layout)."""

    @abstractmethod
    def write(self, state: ModelState, rows: RowBlock) -> None:
        """Write this step's entries and target (or bounds) in place."""

    def released(self, state: ModelState, A: np.ndarray, target: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The rows that stay hard when the ``"release"`` fallback gives this term's rows
        ``A x = target`` up, as ``A_kept x ≥ lower`` (none here; see a rigid contact's)."""
        return np.zeros((0, A.shape[1])), np.zeros(0)

    def attach(self, stack: "Stack") -> None:
        """Bind to ``stack`` and record the block sizes (called by the stack)."""
        self.bind(stack)
        self.row_names = list(self.row_names)
        self._dims = {block: stack.block_dim(block, self.name) for block in self.blocks}

    def compute(self, state: ModelState) -> Affine | Inequality:
        """This term's rows at ``state``, in fresh arrays (inspection, tests)."""
        dims = getattr(self, "_dims", None)
        if dims is None:
            raise FormulationError(f"{self.name}: add the term to a stack before computing it")
        rows = RowBlock.fresh(len(self.row_names), dims, self.inequality)
        self.setup(rows)
        self.write(state, rows)
        return rows.expression(self.row_names)

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.name!r})"


class Task(Term):
    """An objective: equality rows are tracked in least squares, inequality
    rows have their violation minimised (both within their priority level)."""


class Constraint(Term):
    """A hard constraint, enforced at every priority level."""


class Contact(ABC):
    """A contact between one body and the environment, with its force block ``f:<name>``.

    Attributes:
        name: contact name.
        frame_id: the contact frame (its z axis is the contact normal).
        force_dim: size of the force block (6 for a wrench, 3 for a point force).
        mu: friction coefficient; f_min: minimum normal force [N] (per point,
            see the implementation).
        max_normal_force: upper bound on the normal force [N] for this step
            (inf unless a contact transition ramps it, see
            :meth:`~wbc.formulation.Stack.remove_contact`).
        hold: a feedback law pulling the contact frame back to its placement at the first build
            after the contact was added (None: the rigid contact of thesis Eq. 65; see
            :class:`tasks.contact.RigidContact`).
    """

    name: str
    frame_id: int
    force_dim: int
    mu: float
    f_min: float
    max_normal_force: float = float("inf")
    hold: FeedbackLaw | None = None

    @property
    def block(self) -> str:
        return f"f:{self.name}"

    @abstractmethod
    def force_jacobian(self, state: ModelState) -> np.ndarray:
        """J (force_dim x nv) such that the block's generalized force is Jᵀ x_block."""

    @abstractmethod
    def constraints(self) -> list[Constraint]:
        """The constraints the contact brings: rigid contact, friction and normal-force bounds."""

    @abstractmethod
    def normal_force(self, value: np.ndarray) -> float:
        """The normal force [N] of a value of the force block."""

    @abstractmethod
    def point_forces(self, state: ModelState, value: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """World positions (k x 3) and world forces (k x 3) at the contact's points."""

    def world_wrench(self, state: ModelState, value: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The contact's wrench in world axes: a point (3), the net force (3) and the moment about
        that point (3). Here from :meth:`point_forces`, about the first point; contacts with a
        wrench block override it with their own frame's origin."""
        points, forces = self.point_forces(state, value)
        origin = points[0].copy()
        return origin, forces.sum(axis=0), np.cross(points - origin, forces).sum(axis=0)
