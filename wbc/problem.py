"""A built control-step problem: what every solver reads and a user can inspect.

All matrices are views into the stack's compiled layout (:mod:`wbc.layout`):
building the next step rewrites them in place, so a :class:`Problem` always
shows the latest step. Names, residuals and violations are computed only when
asked.

The decision vector x holds ``qdd`` and the contact force blocks; the torques
follow from the equations of motion, τ = T x + t (:meth:`Problem.tau`).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from .expression import VariableLayout

if TYPE_CHECKING:  # pragma: no cover
    from .state import ModelState
    from .task import Term


@dataclass
class Rows:
    """Stacked rows ``lower ≤ A x ≤ upper`` (``lower == upper`` for equalities).

    ``owners`` maps each term to its row range; ``weights`` (tasks only) are the
    per-row weights of the least-squares objective.
    """

    A: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    names: list[str]
    owners: list[tuple["Term", slice]] = field(default_factory=list)
    weights: np.ndarray | None = None

    @property
    def rows(self) -> int:
        return self.A.shape[0]

    @property
    def b(self) -> np.ndarray:
        return self.lower

    def view(self, start: int, stop: int) -> "Rows":
        """Rows ``start:stop`` as views (owners re-based)."""
        owners = [(t, slice(s.start - start, s.stop - start)) for t, s in self.owners if start <= s.start < stop]
        weights = None if self.weights is None else self.weights[start:stop]
        return Rows(self.A[start:stop], self.lower[start:stop], self.upper[start:stop], self.names[start:stop],
                    owners, weights)

    @staticmethod
    def empty(n: int) -> "Rows":
        z = np.zeros(0)
        return Rows(np.zeros((0, n)), z, z.copy(), [], [], z.copy())


def violation(rows: Rows, x: np.ndarray) -> np.ndarray:
    """Per-row violation of ``lower ≤ A x ≤ upper`` (0 where met)."""
    ax = rows.A @ x
    return np.maximum(0.0, rows.lower - ax) + np.maximum(0.0, ax - rows.upper)


@dataclass
class Level:
    """One priority level: least-squares rows and soft inequality rows (views)."""

    priority: int
    equalities: Rows
    inequalities: Rows


class Problem:
    """The rows of one control step, in the stack's compiled layout.

    Attributes:
        layout: the decision blocks (``qdd``, ``f:<contact>``...).
        hard: every hard row, equalities first (``n_eq`` of them), then inequalities.
        equalities, inequalities: the two parts of ``hard`` (views).
        objective, soft: every level's task rows, highest priority first (views);
            ``levels`` splits them by priority.
        T, t: the torque map τ = T x + t (None for a kinematic stack).
        contacts: the contacts of this layout, by name.
        metric: the quadratic form (n x n) that regularisations of x use: the identity on
            ``qdd`` and, on each contact's block, the norm of its point forces (for a sole,
            its least-norm corner forces), so that ‖x‖ means the same whether a sole is
            one wrench or four corner forces.
        state: the state the rows were last written at.
        version: a number of its own per compiled layout (solvers key their buffers by it).
    """

    def __init__(self, layout: VariableLayout, hard: Rows, n_eq: int, objective: Rows, soft: Rows,
                 levels: list[Level], T: np.ndarray | None, contacts: dict, version: int) -> None:
        self.layout = layout
        self.hard = hard
        self.n_eq = n_eq
        self.equalities = hard.view(0, n_eq)
        self.inequalities = hard.view(n_eq, hard.rows)
        self.objective = objective
        self.soft = soft
        self.levels = levels
        self.T = T
        self.t: np.ndarray | None = None
        self.contacts = contacts
        self.metric = np.eye(layout.size)
        for contact in contacts.values():
            cols = layout.slice(contact.block)
            P = contact.force_components()
            self.metric[cols, cols] = P.T @ P
        self.state: "ModelState | None" = None
        self.version = version

    @property
    def n(self) -> int:
        return self.layout.size

    def contact_motion_rows(self) -> np.ndarray:
        """A mask over ``equalities``: the rows of the terms with ``contact_motion`` (the rigid
        contacts' J_c q̈ + J̇_c q̇ rows), the rest being the equations of motion and other hard
        equalities."""
        mask = np.zeros(self.n_eq, bool)
        for term, rows in self.equalities.owners:
            mask[rows] = term.contact_motion
        return mask

    def stacked(self) -> tuple[Rows, Rows]:
        """All levels' equality and inequality task rows, stacked."""
        return self.objective, self.soft

    def tau(self, x: np.ndarray) -> np.ndarray:
        """The torques of a decision vector (empty for a kinematic stack)."""
        if self.T is None:
            return np.zeros(0)
        return self.T @ x + self.t

    def residuals(self, x: np.ndarray) -> dict[str, float]:
        """Norm of each task's residual at x (inequality tasks: norm of violation)."""
        out: dict[str, float] = {}
        r = self.objective.A @ x - self.objective.lower
        for term, s in self.objective.owners:
            out[term.name] = float(np.linalg.norm(r[s]))
        v = violation(self.soft, x)
        for term, s in self.soft.owners:
            out[term.name] = float(np.linalg.norm(v[s]))
        return out

    def max_violation(self, x: np.ndarray) -> float:
        """The largest violation of any hard row at x."""
        return float(violation(self.hard, x).max(initial=0.0))

    def violations(self, x: np.ndarray, tol: float = 1e-6, inequalities: bool = True) -> list[tuple[str, float]]:
        """Hard-constraint rows violated by more than ``tol`` at x, worst first."""
        hard = self.hard if inequalities else self.equalities
        amount = violation(hard, x)
        if amount.max(initial=0.0) <= tol:
            return []
        found = [(hard.names[i], float(amount[i])) for i in np.flatnonzero(amount > tol)]
        return sorted(found, key=lambda item: -item[1])

    def __repr__(self) -> str:
        return (f"Problem({self.layout}, {self.n_eq} equality and {self.hard.rows - self.n_eq} inequality hard rows, "
                f"{len(self.levels)} levels)")
