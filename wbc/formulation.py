"""A stack of prioritised tasks and hard constraints over contacts that come and go.

:class:`Stack` holds the contacts (each with a force block and its own
constraints), the hard constraints (the floating-base dynamics, the contacts'
constraints, anything added) and the tasks, each with a priority (1 = highest)
and a weight. Its structure is compiled once into a fixed layout
(:mod:`wbc.layout`) and recompiled only when it changes; :meth:`Stack.build`
then writes every term's values in place and returns the
:class:`~wbc.problem.Problem`, which any solver of :mod:`wbc.solvers` takes and
a user can inspect (row names, residuals, violations).

Contacts are added and removed at run time, as TSID's ``addRigidContact`` /
``removeRigidContact(name, transition_duration)`` and PlaCo's
``add_planar_contact`` / ``remove_contact``: a contact's force block, its
rigid-contact and friction rows and its Jᵀf in the equations of motion come
and go together. With a ramp, the upper bound on its normal force falls
linearly to zero before the contact is removed (lift-off) or rises from zero
after it is added (touchdown).
"""

from __future__ import annotations

import logging
from dataclasses import dataclass
from typing import Iterable, Sequence

import numpy as np

from robots import Robot

from .dynamics import DynamicsConstraint
from .errors import FormulationError, ParameterError
from .layout import CompiledLayout
from .problem import Problem
from .state import ModelState
from .task import Constraint, Contact, Task, Term

log = logging.getLogger("wbc.formulation")


@dataclass
class _Ramp:
    """A normal-force bound moving linearly from ``start_force`` to ``end_force`` over ``duration``."""

    removing: bool
    duration: float
    start_force: float
    end_force: float
    start: float | None = None  # time of the first build after the ramp was asked for

    def bound(self, t: float) -> tuple[float, bool]:
        """The bound at time t, and whether the ramp is over."""
        if self.start is None:
            self.start = t
        fraction = (t - self.start) / self.duration
        if fraction >= 1.0:
            return self.end_force, True
        return self.start_force + fraction * (self.end_force - self.start_force), False


class Stack:
    """Prioritised tasks over hard constraints, for one robot and its contacts.

    Args:
        robot: the robot.
        contacts: the initial contacts (see :meth:`add_contact`).
        dynamics: include the floating-base equations of motion as a hard
            constraint and the torques through them (False: a kinematic stack over ``qdd``).
    """

    def __init__(self, robot: Robot, contacts: Iterable[Contact] = (), dynamics: bool = True) -> None:
        self.robot = robot
        self.contacts: dict[str, Contact] = {}
        self._contact_terms: dict[str, list[Constraint]] = {}
        self._constraints: list[Constraint] = []
        self._tasks: list[tuple[Task, int, float]] = []
        self._names: set[str] = set()
        self._ramps: dict[str, _Ramp] = {}
        self._layout: CompiledLayout | None = None
        self.version = 0
        self.dynamics = DynamicsConstraint() if dynamics else None
        if self.dynamics is not None:
            self._names.add(self.dynamics.name)
        for contact in contacts:
            self.add_contact(contact)

    # structure ---------------------------------------------------------------------------------

    @property
    def has_torques(self) -> bool:
        return self.dynamics is not None

    def block_dim(self, block: str, who: str = "a term") -> int:
        """Size of a decision block (``qdd``, ``tau``, ``f:<contact>``)."""
        if block == "qdd":
            return self.robot.nv
        if block == "tau":
            if self.dynamics is None:
                raise FormulationError(f"{who}: the stack has no torques (dynamics=False)")
            return self.robot.na
        for contact in self.contacts.values():
            if contact.block == block:
                return contact.force_dim
        raise FormulationError(f"{who}: no decision block {block!r}; blocks: "
                               f"{['qdd'] + (['tau'] if self.dynamics else []) + [c.block for c in self.contacts.values()]}")

    def add(self, task: Task, priority: int = 1, weight: float | Sequence[float] = 1.0) -> Task:
        """Add a task at ``priority`` (1 is the highest) with a weight within its level: one number,
        or one per row of the task (mc_rtc's dimWeight: a swing foot whose height matters more than
        its horizontal position, say), in the order of its ``row_names``."""
        if not isinstance(task, Task):
            raise FormulationError(f"{task!r} is not a Task")
        if isinstance(priority, bool) or int(priority) != priority or priority < 1:
            raise FormulationError(f"priority must be an integer >= 1 (hard constraints are added with "
                                   f"add_constraint), got {priority!r}")
        try:
            weights = np.asarray(weight, dtype=float) if not isinstance(weight, str) else np.array(np.nan)
        except (TypeError, ValueError):
            weights = np.array(np.nan)
        if weights.ndim > 1 or not np.all(weights > 0) or not np.all(np.isfinite(weights)):
            raise FormulationError(f"weight of {task.name!r} must be positive and finite (a number or one per "
                                   f"row), got {weight!r}")
        self._register(task)
        if weights.ndim == 1 and len(weights) != len(task.row_names):
            self._names.discard(task.name)
            raise FormulationError(f"{task.name!r} has {len(task.row_names)} rows {list(task.row_names)}, got "
                                   f"{len(weights)} weights")
        self._tasks.append((task, int(priority), float(weights) if weights.ndim == 0 else weights.copy()))
        return task

    def add_constraint(self, constraint: Constraint) -> Constraint:
        """Add a hard constraint (enforced at every level)."""
        if not isinstance(constraint, Constraint):
            raise FormulationError(f"{constraint!r} is not a Constraint")
        self._register(constraint)
        self._constraints.append(constraint)
        return constraint

    def remove(self, name: str) -> None:
        """Remove a task or constraint by name (a contact's own constraints go with :meth:`remove_contact`)."""
        for contact, terms in self._contact_terms.items():
            if any(term.name == name for term in terms):
                raise FormulationError(f"{name!r} belongs to contact {contact!r}: remove the contact with "
                                       f"remove_contact({contact!r}), which also removes its force")
        if name not in self._names or (self.dynamics is not None and name == self.dynamics.name):
            raise FormulationError(f"no task or constraint named {name!r}")
        self._tasks = [t for t in self._tasks if t[0].name != name]
        self._constraints = [c for c in self._constraints if c.name != name]
        self._names.discard(name)
        self._changed()

    def add_contact(self, contact: Contact, ramp: float = 0.0) -> Contact:
        """Add a contact: its force block, its constraints and its force in the equations of motion.

        With ``ramp`` > 0 [s], the upper bound on its normal force rises linearly
        from 0 to the robot's weight over ``ramp`` (from the first build after
        this call), then is lifted (touchdown without a force jump). Needs the
        time in :meth:`build`. A contact with a ``hold`` is anchored where it is at the next build.
        """
        if not isinstance(contact, Contact):
            raise FormulationError(f"{contact!r} is not a Contact")
        if self.dynamics is None:
            raise FormulationError("contact forces need the dynamics: pass dynamics=True")
        if contact.name in self.contacts:
            raise FormulationError(f"two contacts are named {contact.name!r}")
        terms = contact.constraints()
        clash = [t.name for t in terms if t.name in self._names]
        if clash:
            raise FormulationError(f"contact {contact.name!r}: terms {clash} are already in the stack")
        self.contacts[contact.name] = contact
        try:
            for term in terms:
                term.attach(self)
        except Exception:
            del self.contacts[contact.name]
            raise
        self._names.update(t.name for t in terms)
        self._contact_terms[contact.name] = terms
        contact.max_normal_force = float("inf")
        if ramp > 0:
            contact.max_normal_force = 0.0
            self._ramps[contact.name] = _Ramp(False, self._duration(ramp), 0.0, self.robot.mass * 9.81)
        self._changed()
        return contact

    def remove_contact(self, name: str, ramp: float = 0.0, from_force: float | None = None) -> list[str]:
        """Remove a contact, now or after a ramp.

        ``ramp`` = 0: the contact, its constraints, its force block and every
        task or constraint written on that block (e.g. its force regularisation)
        go now; returns the names of the terms removed. ``ramp`` > 0 [s]: the
        upper bound on its normal force falls linearly from ``from_force``
        (default: the robot's weight) to 0 over ``ramp`` seconds from the next
        build, and the contact is removed at the first build after that (lift-off
        without a force jump). Needs the time in :meth:`build`.
        """
        if name not in self.contacts:
            raise FormulationError(f"no contact named {name!r}; contacts: {sorted(self.contacts)}")
        if ramp > 0:
            start = self.robot.mass * 9.81 if from_force is None else float(from_force)
            if not start >= 0:
                raise ParameterError(f"contact {name!r}: from_force must be >= 0, got {from_force}")
            self._ramps[name] = _Ramp(True, self._duration(ramp), start, 0.0)
            return []
        contact = self.contacts.pop(name)
        self._ramps.pop(name, None)
        removed = [t.name for t in self._contact_terms.pop(name)]
        users = [t for t, _, _ in self._tasks if contact.block in t.blocks]
        users += [c for c in self._constraints if contact.block in c.blocks]
        for term in users:
            self._tasks = [entry for entry in self._tasks if entry[0] is not term]
            self._constraints = [c for c in self._constraints if c is not term]
            removed.append(term.name)
        self._names.difference_update(removed)
        if users:
            log.info("contact %r removed with the terms on its force: %s", name, [t.name for t in users])
        self._changed()
        return removed

    def _duration(self, ramp: float) -> float:
        if not (ramp > 0 and ramp < float("inf")):
            raise ParameterError(f"ramp must be a positive finite duration [s], got {ramp}")
        return float(ramp)

    def transitions(self) -> dict[str, str]:
        """Contacts whose normal-force bound is ramping: name → ``"lift-off"`` or ``"touchdown"``."""
        return {name: "lift-off" if r.removing else "touchdown" for name, r in self._ramps.items()}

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

    @property
    def constraints(self) -> list[Constraint]:
        """Every hard constraint: the dynamics, the contacts' own, then those added."""
        return self.hard_terms()

    def hard_terms(self) -> list[Constraint]:
        terms: list[Constraint] = [self.dynamics] if self.dynamics is not None else []
        for contact_terms in self._contact_terms.values():
            terms.extend(contact_terms)
        return terms + self._constraints

    # per step ----------------------------------------------------------------------------------

    @property
    def layout(self):
        """The decision blocks of the current structure."""
        return self.compile().columns

    def compile(self) -> CompiledLayout:
        """The compiled layout of the current structure (built once per structure)."""
        if self._layout is None:
            self._layout = CompiledLayout(self)
        return self._layout

    def build(self, state: ModelState, t: float | None = None) -> Problem:
        """Write every term at ``state`` (and advance contact ramps to time ``t`` [s])."""
        if state.robot is not self.robot:
            raise FormulationError("the state belongs to another robot than this stack")
        self.advance(t)
        return self.compile().write(state)

    def advance(self, t: float | None) -> None:
        """Advance the contacts' force ramps to time ``t`` [s]: a lift-off whose ramp is over removes
        its contact now (:meth:`build` does this first; a controller that adds a task in the contact's
        place calls it before, so that the two changes make one structure, compiled once)."""
        if not self._ramps:
            return
        if t is None:
            raise FormulationError(f"contacts {sorted(self._ramps)} are ramping their force: "
                                   "pass the time, build(state, t)")
        for name, ramp in list(self._ramps.items()):
            bound, over = ramp.bound(float(t))
            if over and ramp.removing:
                self.remove_contact(name)
                continue
            self.contacts[name].max_normal_force = float("inf") if over else bound
            if over:
                del self._ramps[name]

    def _register(self, term: Term) -> None:
        if term.name in self._names:
            raise FormulationError(f"a task or constraint named {term.name!r} is already in the stack")
        term.attach(self)
        self._names.add(term.name)
        self._changed()

    def _changed(self) -> None:
        self._layout = None
        self.version += 1
