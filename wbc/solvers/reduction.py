"""Eliminating the torques from a problem before it reaches a QP back end.

The actuated rows of the equations of motion define the torques explicitly,
τ = M_a q̈ + h_a − J_aᵀ f (the rows of :class:`~wbc.dynamics.DynamicsConstraint`
below the six base rows), so τ can be substituted into every other row: the
QP shrinks by na variables and na equality rows (for HURON 54 → 42 variables,
30 → 18 equalities) and τ is recovered exactly afterwards. Tasks and
constraints still speak of the ``tau`` block; only the solver sees the
reduced problem.
"""

from __future__ import annotations

import numpy as np

from ..dynamics import DynamicsConstraint
from ..expression import VariableLayout
from ..formulation import Level, Problem, Rows


class TorqueElimination:
    """The map x' ↦ x (τ = T x' + t) and the reduced problem.

    The structure (which rows and columns go) is computed once per problem
    layout and reused across control steps; :meth:`reduce` then costs a few
    copies and one product per row block that involves τ.
    """

    def __init__(self) -> None:
        self._key: tuple | None = None
        self.applicable = False

    def _prepare(self, problem: Problem) -> None:
        layout, eq = problem.layout, problem.equalities
        # the stack re-uses its row buffers while the structure stays the same
        key = (id(layout), id(eq.A), eq.rows)
        if key == self._key:
            return
        self._key = key
        self._involves_tau: dict[int, bool] = {}
        self.applicable = False
        if "tau" not in layout:
            return
        tau = layout.slice("tau")
        for term, s in eq.owners:
            if isinstance(term, DynamicsConstraint):
                self.rows = np.arange(s.start, s.stop)[-(tau.stop - tau.start):]
                self.applicable = True
        if not self.applicable:
            return
        self.tau = tau
        self.keep = np.r_[0 : tau.start, tau.stop : layout.size]
        self.n = self.keep.size
        self.others = np.setdiff1d(np.arange(eq.rows), self.rows)
        self.other_names = [eq.names[i] for i in self.others]
        self.layout = VariableLayout([(name, s.stop - s.start) for name, s in layout.slices.items() if name != "tau"])

    def reduce(self, problem: Problem) -> Problem | None:
        """The problem without τ, or None when it has no equations of motion."""
        self._prepare(problem)
        if not self.applicable:
            return None
        eq = problem.equalities
        # actuated rows read A_keep x' − τ = b, hence τ = A_keep x' − b
        self.T = eq.A[self.rows][:, self.keep]
        self.t = -eq.lower[self.rows]
        objective, soft = problem.stacked()
        objective, soft = self._rows(objective), self._rows(soft)
        levels = []
        for level in problem.levels:  # the levels are consecutive row ranges of the stacked rows
            levels.append(Level(level.priority, _take(objective, level.equalities.rows, levels, "equalities"),
                                _take(soft, level.inequalities.rows, levels, "inequalities")))
        return Problem(self.layout, self._rows(eq, self.others), self._rows(problem.inequalities), levels,
                       objective, soft)

    def _rows(self, rows: Rows, select: np.ndarray | None = None) -> Rows:
        A, lower, upper, names, weights = rows.A, rows.lower, rows.upper, rows.names, rows.weights
        start, stop = self.tau.start, self.tau.stop
        involves_tau = self._involves_tau.get(id(A))
        if involves_tau is None:  # a row buffer's zero pattern is fixed for its lifetime
            involves_tau = self._involves_tau[id(A)] = bool(A[:, start:stop].any())
        if select is not None:
            A, lower, upper = A[select], lower[select], upper[select]
            names = self.other_names
            weights = None if weights is None else weights[select]
        reduced = np.empty((A.shape[0], self.n))
        reduced[:, :start] = A[:, :start]
        reduced[:, start:] = A[:, stop:]
        A_tau = A[:, start:stop]
        if involves_tau:  # most rows (contacts, friction, momentum) do not involve τ
            reduced += A_tau @ self.T
            shift = A_tau @ self.t
            lower, upper = lower - shift, upper - shift
        return Rows(reduced, lower, upper, names, [], weights)

    def expand(self, x_reduced: np.ndarray) -> np.ndarray:
        """The full decision vector, τ recovered from the eliminated rows."""
        x = np.empty(self.keep.size + self.T.shape[0])
        x[self.keep] = x_reduced
        x[self.tau] = self.T @ x_reduced + self.t
        return x


def _take(stacked: Rows, rows: int, previous: list[Level], kind: str) -> Rows:
    """The next ``rows`` rows of ``stacked`` after those of the previous levels."""
    start = sum(getattr(level, kind).rows for level in previous)
    stop = start + rows
    return Rows(stacked.A[start:stop], stacked.lower[start:stop], stacked.upper[start:stop],
                stacked.names[start:stop], [], None if stacked.weights is None else stacked.weights[start:stop])
