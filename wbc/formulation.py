"""A stack of prioritised tasks and hard constraints, and the problem it builds.

:class:`Stack` holds the decision layout (``qdd``, ``tau``, one force block
per contact), the hard constraints (the floating-base dynamics, each contact's
rigid-contact and friction constraints, anything added) and the tasks, each
with a priority (1 = highest) and a weight. :meth:`Stack.build` evaluates
every term at the current state into a :class:`Problem`: dense matrices with a
name per row, which any solver of :mod:`wbc.solvers` takes and which a user can
inspect (:meth:`Problem.residuals`, :meth:`Problem.violations`).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Iterable, Sequence

import numpy as np

from robots import Robot

from .dynamics import DynamicsConstraint
from .errors import FormulationError
from .expression import Affine, Inequality, VariableLayout, place
from .state import ModelState
from .task import Constraint, Contact, Task, Term


@dataclass
class Rows:
    """Stacked rows ``lower ≤ A x ≤ upper`` (``lower == upper`` for equalities)."""

    A: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    names: list[str]
    owners: list[tuple[Term, slice]] = field(default_factory=list)
    weights: np.ndarray | None = None  # per-row weights, tasks only

    @property
    def rows(self) -> int:
        return self.A.shape[0]

    @property
    def b(self) -> np.ndarray:
        return self.lower

    @staticmethod
    def empty(n: int) -> "Rows":
        z = np.zeros(0)
        return Rows(np.zeros((0, n)), z, z.copy(), [], [], z.copy())


@dataclass
class Level:
    """One priority level: least-squares rows and soft inequality rows."""

    priority: int
    equalities: Rows
    inequalities: Rows


@dataclass
class Problem:
    """A built control-step problem. Solvers read it; users inspect it.

    ``objective`` and ``soft`` stack the task rows of every level (highest
    priority first); each level's rows are views into them.
    """

    layout: VariableLayout
    equalities: Rows
    inequalities: Rows
    levels: list[Level]
    objective: Rows | None = None
    soft: Rows | None = None

    @property
    def n(self) -> int:
        return self.layout.size

    def stacked(self) -> tuple[Rows, Rows]:
        """All levels' equality and inequality task rows, stacked."""
        if self.objective is None or self.soft is None:
            n = self.layout.size
            return stack_rows([lvl.equalities for lvl in self.levels], n), stack_rows([lvl.inequalities for lvl in self.levels], n)
        return self.objective, self.soft

    def residuals(self, x: np.ndarray) -> dict[str, float]:
        """Norm of each task's residual at x (inequality tasks: norm of violation)."""
        out: dict[str, float] = {}
        for level in self.levels:
            rows = level.equalities
            r = rows.A @ x - rows.lower
            for term, s in rows.owners:
                out[term.name] = float(np.linalg.norm(r[s]))
            rows = level.inequalities
            v = _violation(rows, x)
            for term, s in rows.owners:
                out[term.name] = float(np.linalg.norm(v[s]))
        return out

    def violations(self, x: np.ndarray, tol: float = 1e-6, inequalities: bool = True) -> list[tuple[str, float]]:
        """Hard-constraint rows violated by more than ``tol`` at x, worst first."""
        eq = np.abs(self.equalities.A @ x - self.equalities.lower)
        ineq = _violation(self.inequalities, x) if inequalities else np.zeros(0)
        if max(eq.max(initial=0.0), ineq.max(initial=0.0)) <= tol:
            return []
        found = [(self.equalities.names[i], float(eq[i])) for i in np.flatnonzero(eq > tol)]
        found += [(self.inequalities.names[i], float(ineq[i])) for i in np.flatnonzero(ineq > tol)]
        return sorted(found, key=lambda item: -item[1])


def stack_rows(rows: list[Rows], n: int) -> Rows:
    """Rows stacked into one block (owners dropped)."""
    rows = [r for r in rows if r.rows]
    if not rows:
        return Rows.empty(n)
    return Rows(
        np.vstack([r.A for r in rows]),
        np.concatenate([r.lower for r in rows]),
        np.concatenate([r.upper for r in rows]),
        [name for r in rows for name in r.names],
        weights=np.concatenate([r.weights if r.weights is not None else np.ones(r.rows) for r in rows]),
    )


def _violation(rows: Rows, x: np.ndarray) -> np.ndarray:
    ax = rows.A @ x
    return np.maximum(0.0, rows.lower - ax) + np.maximum(0.0, ax - rows.upper)


def _evaluate(entries: Sequence[tuple[Term, float]], state: ModelState):
    """Compute each term once; split the results into equality and inequality rows."""
    eq, ineq = [], []
    for term, weight in entries:
        expr = term.compute(state)
        (eq if isinstance(expr, Affine) else ineq).append((term, weight, expr))
    return eq, ineq


class _Assembler:
    """Evaluates terms into preallocated rows, reallocating only when shapes change."""

    def __init__(self, layout: VariableLayout) -> None:
        self.layout = layout
        self._key: tuple | None = None
        self._rows: Rows | None = None

    def assemble(self, exprs: Sequence[tuple[Term, float, Affine | Inequality]], equality: bool) -> Rows:
        # Same terms, row counts and blocks as last step: the zero pattern is the
        # same, so only the blocks are rewritten.
        key = tuple((id(t), e.rows, tuple(e.terms)) for t, _, e in exprs)
        if key != self._key:
            self._allocate(exprs)
            self._key = key
        rows = self._rows
        for (term, weight, expr), (_, s) in zip(exprs, rows.owners):
            place(rows.A[s], expr.terms, self.layout)
            if equality:
                rows.lower[s] = expr.target
                rows.upper[s] = expr.target
            else:
                rows.lower[s] = expr.lower
                rows.upper[s] = expr.upper
        return rows

    def _allocate(self, exprs) -> None:
        m = sum(e.rows for _, _, e in exprs)
        rows = Rows(np.zeros((m, self.layout.size)), np.zeros(m), np.zeros(m), [], [], np.zeros(m))
        start = 0
        for term, weight, expr in exprs:
            s = slice(start, start + expr.rows)
            rows.owners.append((term, s))
            rows.names.extend(f"{term.name}[{n}]" for n in expr.names)
            rows.weights[s] = weight
            start += expr.rows
        self._rows = rows


def _level_view(rows: Rows, priority_of: dict[int, int], priority: int) -> Rows:
    """The rows of one priority level, as views (levels are contiguous, in priority order)."""
    mine = [(t, s) for t, s in rows.owners if priority_of[id(t)] == priority]
    if not mine:
        return Rows.empty(rows.A.shape[1])
    start, stop = mine[0][1].start, mine[-1][1].stop
    owners = [(t, slice(s.start - start, s.stop - start)) for t, s in mine]
    return Rows(rows.A[start:stop], rows.lower[start:stop], rows.upper[start:stop], rows.names[start:stop], owners,
                rows.weights[start:stop])


class Stack:
    """Prioritised tasks over hard constraints, for one robot and contact set.

    Args:
        robot: the robot.
        contacts: active contacts; each adds a force block and its own
            constraints (rigid contact, friction pyramid).
        dynamics: include actuated torques and the floating-base equations of
            motion as a hard constraint (False: a kinematic stack over ``qdd``).
    """

    def __init__(self, robot: Robot, contacts: Iterable[Contact] = (), dynamics: bool = True) -> None:
        self.robot = robot
        self.contacts: dict[str, Contact] = {}
        for contact in contacts:
            if contact.name in self.contacts:
                raise FormulationError(f"two contacts are named {contact.name!r}")
            self.contacts[contact.name] = contact
        if self.contacts and not dynamics:
            raise FormulationError("contact forces need the dynamics: pass dynamics=True")
        blocks = [("qdd", robot.nv)]
        if dynamics:
            blocks.append(("tau", robot.na))
        blocks += [(c.block, c.force_dim) for c in self.contacts.values()]
        self.layout = VariableLayout(blocks)
        self.constraints: list[Constraint] = []
        self._tasks: list[tuple[Task, int, float]] = []
        self._names: set[str] = set()
        if dynamics:
            self.add_constraint(DynamicsConstraint())
        for contact in self.contacts.values():
            for constraint in contact.constraints():
                self.add_constraint(constraint)
        self._hard = (_Assembler(self.layout), _Assembler(self.layout))
        self._objective = (_Assembler(self.layout), _Assembler(self.layout))

    def add(self, task: Task, priority: int = 1, weight: float = 1.0) -> Task:
        """Add a task at ``priority`` (1 is the highest) with a weight within its level."""
        if not isinstance(task, Task):
            raise FormulationError(f"{task!r} is not a Task")
        if priority < 1:
            raise FormulationError(f"priority must be >= 1 (hard constraints are added with add_constraint), got {priority}")
        if not weight > 0:
            raise FormulationError(f"weight of {task.name!r} must be positive, got {weight}")
        self._register(task)
        self._tasks.append((task, int(priority), float(weight)))
        return task

    def add_constraint(self, constraint: Constraint) -> Constraint:
        """Add a hard constraint (enforced at every level)."""
        if not isinstance(constraint, Constraint):
            raise FormulationError(f"{constraint!r} is not a Constraint")
        self._register(constraint)
        self.constraints.append(constraint)
        return constraint

    def remove(self, name: str) -> None:
        """Remove a task or constraint by name."""
        self._tasks = [t for t in self._tasks if t[0].name != name]
        self.constraints = [c for c in self.constraints if c.name != name]
        if name not in self._names:
            raise FormulationError(f"no task or constraint named {name!r}")
        self._names.discard(name)

    def task(self, name: str) -> Task:
        for task, _, _ in self._tasks:
            if task.name == name:
                return task
        raise FormulationError(f"no task named {name!r}")

    @property
    def priorities(self) -> list[int]:
        return sorted({p for _, p, _ in self._tasks})

    @property
    def tasks(self) -> list[tuple[Task, int, float]]:
        return list(self._tasks)

    def build(self, state: ModelState) -> Problem:
        """Evaluate every term at ``state`` into a :class:`Problem`."""
        if state.robot is not self.robot:
            raise FormulationError("the state belongs to another robot than this stack")
        hard_eq, hard_ineq = _evaluate([(c, 1.0) for c in self.constraints], state)
        ordered = sorted(self._tasks, key=lambda entry: entry[1])  # stable: insertion order within a level
        eq, ineq = _evaluate([(t, w) for t, _, w in ordered], state)
        objective = self._objective[0].assemble(eq, True)
        soft = self._objective[1].assemble(ineq, False)
        priority_of = {id(t): p for t, p, _ in self._tasks}
        levels = [Level(p, _level_view(objective, priority_of, p), _level_view(soft, priority_of, p)) for p in self.priorities]
        hard = (self._hard[0].assemble(hard_eq, True), self._hard[1].assemble(hard_ineq, False))
        return Problem(self.layout, hard[0], hard[1], levels, objective, soft)

    def _register(self, term: Term) -> None:
        if term.name in self._names:
            raise FormulationError(f"a task or constraint named {term.name!r} is already in the stack")
        term.bind(self)
        self._names.add(term.name)
