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
        key = (id(layout), eq.rows, tuple((id(t), s.start, s.stop) for t, s in eq.owners))
        if key == self._key:
            return
        self._key = key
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
        return Problem(
            self.layout,
            self._rows(eq, self.others),
            self._rows(problem.inequalities),
            [Level(lvl.priority, self._rows(lvl.equalities), self._rows(lvl.inequalities)) for lvl in problem.levels],
        )

    def _rows(self, rows: Rows, select: np.ndarray | None = None) -> Rows:
        A, lower, upper, names, weights = rows.A, rows.lower, rows.upper, rows.names, rows.weights
        if select is not None:
            A, lower, upper = A[select], lower[select], upper[select]
            names = [names[i] for i in select]
            weights = None if weights is None else weights[select]
        start, stop = self.tau.start, self.tau.stop
        reduced = np.empty((A.shape[0], self.n))
        reduced[:, :start] = A[:, :start]
        reduced[:, start:] = A[:, stop:]
        A_tau = A[:, start:stop]
        if A_tau.any():  # most rows (contacts, friction, momentum) do not involve τ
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
