"""The compiled layout of a stack: every term's rows and columns in preallocated matrices.

A stack is compiled when its structure changes (a term or contact added or
removed). Compiling fixes the decision columns (``qdd`` and one block per
contact), gives every term its row range in one of three buffers (hard rows,
equalities first; the tasks' least-squares rows, level by level; the tasks'
soft inequality rows) and hands it a :class:`~wbc.expression.RowBlock` of
views into them. Each control step then only writes values in place.

The torques are substituted, not solved for: the actuated rows of the
equations of motion give τ = T x + t (T = [M_a, −J_aᵀ], t = h_a, written by
:class:`~wbc.dynamics.DynamicsConstraint`). A term that writes the ``tau``
block writes it into a scratch matrix S; its rows become S T (plus its other
blocks) and its target or bounds are shifted by S t. No matrix keyed by a
buffer's identity survives a structure change: the layout is rebuilt.
"""

from __future__ import annotations

import itertools
from typing import TYPE_CHECKING, Sequence

import numpy as np

from .errors import FormulationError
from .expression import RowBlock, VariableLayout
from .problem import Level, Problem, Rows
from .state import ModelState
from .task import Term

if TYPE_CHECKING:  # pragma: no cover
    from .formulation import Stack

_serial = itertools.count()  # a number per compiled layout, never reused: solvers key their buffers by it


class _Substitution:
    """A term that writes the torques: its rows are rewritten as S T + own, shifted by S t."""

    def __init__(self, term: Term, A: np.ndarray, target, lower, upper, n: int, na: int,
                 columns: VariableLayout) -> None:
        m = len(term.row_names)
        self.term, self.A = term, A
        self.S = np.zeros((m, na))
        others = [b for b in term.blocks if b != "tau"]
        self.own = np.zeros((m, n)) if others else None
        views = {"tau": self.S}
        views.update({b: self.own[:, columns.slice(b)] for b in others})
        self.shift = np.zeros(m)
        self.target, self.lower, self.upper = target, lower, upper
        if term.inequality:
            self.rows = RowBlock(views, lower=np.full(m, -np.inf), upper=np.full(m, np.inf))
        else:
            self.rows = RowBlock(views, target=np.zeros(m))

        self.identity = False

    def prepare(self) -> None:
        """After the term's setup: rows that are the torques themselves (S = I for good, as in
        torque limits) are copied from T instead of multiplied."""
        S = self.S
        self.identity = (self.term.constant_rows and self.own is None and S.shape[0] == S.shape[1]
                         and np.array_equal(S, np.eye(S.shape[0])))

    def write(self, state: ModelState, T: np.ndarray, t: np.ndarray) -> None:
        self.term.write(state, self.rows)
        if self.identity:
            np.copyto(self.A, T)
            self.shift = t
        else:
            np.matmul(self.S, T, out=self.A)
            if self.own is not None:
                self.A += self.own
            np.matmul(self.S, t, out=self.shift)
        if self.target is not None:
            np.subtract(self.rows.target, self.shift, out=self.target)
        else:
            np.subtract(self.rows.lower, self.shift, out=self.lower)
            np.subtract(self.rows.upper, self.shift, out=self.upper)


class _Buffer:
    """One preallocated block of rows, its bounds, names, owners and weights."""

    def __init__(self, entries: Sequence[tuple[Term, float]], n: int, equality_bounds_shared: bool) -> None:
        m = sum(len(term.row_names) for term, _ in entries)
        self.A = np.zeros((m, n))
        self.lower = np.zeros(m)
        self.upper = self.lower if equality_bounds_shared else np.zeros(m)
        self.weights = np.ones(m)
        self.names: list[str] = []
        self.owners: list[tuple[Term, slice]] = []
        start = 0
        for term, weight in entries:
            s = slice(start, start + len(term.row_names))
            self.owners.append((term, s))
            self.names.extend(f"{term.name}[{row}]" for row in term.row_names)
            self.weights[s] = weight
            if term.inequality:
                self.lower[s], self.upper[s] = -np.inf, np.inf
            start = s.stop

    def rows(self) -> Rows:
        return Rows(self.A, self.lower, self.upper, self.names, self.owners, self.weights)


class CompiledLayout:
    """Buffers, views and write order of one structure of a stack."""

    def __init__(self, stack: "Stack") -> None:
        robot = stack.robot
        self.columns = VariableLayout([("qdd", robot.nv)] + [(c.block, c.force_dim) for c in stack.contacts.values()])
        n = self.columns.size
        self.dynamics = stack.dynamics
        if self.dynamics is not None:
            self.dynamics.attach(stack)
        self.nb = robot.n_base
        constraints = stack.hard_terms()
        eq = [(c, 1.0) for c in constraints if not c.inequality]
        ineq = [(c, 1.0) for c in constraints if c.inequality]
        ordered = sorted(stack.tasks, key=lambda entry: entry[1])  # stable: insertion order within a level
        objective = [(t, w) for t, _, w in ordered if not t.inequality]
        soft = [(t, w) for t, _, w in ordered if t.inequality]
        priority = {id(t): p for t, p, _ in ordered}
        for term, _ in eq + ineq + objective + soft:
            unknown = [b for b in term.blocks if b != "tau" and b not in self.columns]
            if unknown or ("tau" in term.blocks and self.dynamics is None):
                missing = unknown or ["tau"]
                raise FormulationError(f"{term.name} writes blocks {missing} the stack does not have "
                                       f"(blocks: {list(self.columns.slices)}{', tau' if self.dynamics else ''})")
        self.hard = _Buffer(eq + ineq, n, equality_bounds_shared=False)
        self.n_eq = sum(len(t.row_names) for t, _ in eq)
        self.objective = _Buffer(objective, n, equality_bounds_shared=True)
        self.soft = _Buffer(soft, n, equality_bounds_shared=False)
        self.direct: list[tuple[Term, RowBlock]] = []
        self.substituted: list[_Substitution] = []
        na = robot.na
        for buffer in (self.hard, self.objective, self.soft):
            for term, s in buffer.owners:
                self._place(term, buffer, s, n, na)
        hard = self.hard.rows()
        levels = []
        objective_rows, soft_rows = self.objective.rows(), self.soft.rows()
        for p in sorted({p for _, p, _ in ordered}):
            levels.append(Level(p, _range(objective_rows, priority, p), _range(soft_rows, priority, p)))
        T = self.dynamics.T if self.dynamics is not None else None
        self.problem = Problem(self.columns, hard, self.n_eq, objective_rows, soft_rows, levels, T,
                               dict(stack.contacts), next(_serial))
        self._eq_lower, self._eq_upper = self.hard.lower[: self.n_eq], self.hard.upper[: self.n_eq]

    def _place(self, term: Term, buffer: _Buffer, s: slice, n: int, na: int) -> None:
        A = buffer.A[s]
        equality = not term.inequality
        target = buffer.lower[s] if equality else None
        lower = None if equality else buffer.lower[s]
        upper = None if equality else buffer.upper[s]
        if "tau" in term.blocks:
            sub = _Substitution(term, A, target, lower, upper, n, na, self.columns)
            term.setup(sub.rows)
            sub.prepare()
            self.substituted.append(sub)
            return
        views = {block: A[:, self.columns.slice(block)] for block in term.blocks}
        rows = RowBlock(views, target=target, lower=lower, upper=upper)
        term.setup(rows)
        self.direct.append((term, rows))

    def write(self, state: ModelState) -> Problem:
        """Write every term's values at ``state``; returns the (same) problem."""
        for term, rows in self.direct:  # the dynamics first: it writes the torque map
            term.write(state, rows)
        problem = self.problem
        if self.dynamics is not None:
            t = state.h[self.nb:]
            problem.t = t
            T = self.dynamics.T
            for sub in self.substituted:
                sub.write(state, T, t)
        np.copyto(self._eq_upper, self._eq_lower)
        problem.state = state
        return problem


def _range(rows: Rows, priority: dict[int, int], p: int) -> Rows:
    """The rows of priority level p (levels are contiguous, in priority order)."""
    mine = [s for term, s in rows.owners if priority[id(term)] == p]
    if not mine:
        return Rows.empty(rows.A.shape[1])
    return rows.view(mine[0].start, mine[-1].stop)
