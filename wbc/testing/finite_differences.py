"""A task's or a constraint's rows against finite differences of the quantity it controls.

For a quantity x(q) of the configuration (a CoM, a frame's position: ``order=2``) the rows must
be its acceleration, ẍ = A q̈ + J̇ v; for a quantity y(q, v) of the velocity too (a momentum:
``order=1``), its rate ẏ = A q̈ + ẏ|_{q̈=0}. Both are measured along the curve
q(t) = q ⊕ (t v + ½ t² a), whose velocity is v + t a + O(t²) (``pin.integrate``: the
free flyer's quaternion stays on its sphere): ẍ ≈ (x(q(h)) − 2 x(q) + x(q(−h))) / h² and
ẏ ≈ (y(q(h), v + h a) − y(q(−h), v − h a)) / 2h. The rate at a = 0 is the drift; the rate at
a = e_j less the drift is the Jacobian's column j, checked column by column (a failure names the
joint). The target then checks the drift: with the task's feedback off (zero gains, no reference
acceleration) the target is −drift; otherwise pass ``desired``. Inequality rows have their
Jacobian checked, not their bounds.
"""

from __future__ import annotations

from typing import Callable

import numpy as np
import pinocchio as pin

from ..errors import ParameterError
from ..expression import Affine
from ..formulation import Stack
from ..state import ModelState
from .states import random_states

H2 = 1e-4  # step of the second difference
H1 = 1e-6  # step of the first difference


class CheckFailed(AssertionError):
    """A check that failed: the term, the row, the block, the seed and the worst error beside the
    tolerance are in the message and as attributes."""

    def __init__(self, term: str, row: str, block: str, seed: int | None, state_index: int | None, error: float,
                 tolerance: float, what: str) -> None:
        self.term, self.row, self.block, self.seed, self.state_index = term, row, block, seed, state_index
        self.error, self.tolerance = error, tolerance
        where = "" if seed is None else f" (random state {state_index} of seed {seed})"
        super().__init__(f"{term}: {what} wrong in row {row!r} (block {block!r}): error {error:.3g} > tolerance "
                         f"{tolerance:.3g}{where}")


def _curve(model, q, v, a, t):
    return pin.integrate(model, q, t * v + 0.5 * t * t * a)


def measured_rate(quantity: Callable, order: int, model, q, v, a) -> np.ndarray:
    """ẍ (order 2, ``quantity(q)``) or ẏ (order 1, ``quantity(q, v)``) along q ⊕ (t v + ½ t² a)."""
    if order == 2:
        return (np.asarray(quantity(_curve(model, q, v, a, H2)), float) - 2 * np.asarray(quantity(q), float)
                + np.asarray(quantity(_curve(model, q, v, a, -H2)), float)) / H2**2
    if order == 1:
        return (np.asarray(quantity(_curve(model, q, v, a, H1), v + H1 * a), float)
                - np.asarray(quantity(_curve(model, q, v, a, -H1), v - H1 * a), float)) / (2 * H1)
    raise ParameterError(f"order must be 2 (a quantity of q) or 1 (of q and v), got {order!r}")


def _attach(term, robot, stack: Stack | None) -> None:
    """Bind the term to a kinematic stack of its own unless it is in ``stack`` already."""
    if getattr(term, "_dims", None) is not None:
        return
    from ..task import Constraint

    target = stack if stack is not None else Stack(robot, dynamics=False)
    if isinstance(term, Constraint):
        target.add_constraint(term)
    else:
        target.add(term)


def check_rows(term, robot, quantity: Callable, order: int = 2, desired: Callable | None = None,
               states: int = 5, seed: int = 0, rtol: float = 1e-4, atol: float = 1e-6,
               stack: Stack | None = None) -> int:
    """The shared check of :func:`check_task` and :func:`check_constraint`; returns the rows checked.

    The Jacobian column by column (the rate at a = e_j less the rate at a = 0: exactly A e_j for
    rows linear in q̈), each row against its own scale; the drift (the rate at a = 0) against the
    target, for equality rows only (an inequality's bounds are not checked)."""
    if not callable(quantity):
        raise ParameterError(f"{term.name}: quantity must be a function of q (order 2) or of q and v (order 1)")
    _attach(term, robot, stack)
    state = ModelState(robot)
    model = robot.model
    joints = _velocity_names(model)
    rows = 0
    for k, (q, v) in enumerate(random_states(robot, states, seed)):
        state.update(q, v)
        expression = term.compute(state)
        if set(expression.terms) - {"qdd"}:
            blocks = sorted(set(expression.terms) - {"qdd"})
            raise ParameterError(f"{term.name}: rows on blocks {blocks} have no quantity of the motion to "
                                 "differentiate; check_task checks rows on qdd alone")
        A = expression.terms["qdd"]
        names = list(expression.names)
        drift = measured_rate(quantity, order, model, q, v, np.zeros(model.nv))
        if drift.shape != (len(names),):
            raise ParameterError(f"{term.name}: quantity gives {drift.shape[0] if drift.ndim else 1} values for the "
                                 f"term's {len(names)} rows {names}")
        J = np.column_stack([measured_rate(quantity, order, model, q, v, e) - drift for e in np.eye(model.nv)])
        # per row: what the finite differences can resolve (rounding grows with the quantity itself)
        size = np.abs(np.asarray(quantity(q) if order == 2 else quantity(q, v), float))
        scale = atol + rtol * (np.abs(J).max(axis=1) + np.abs(drift)) + (1e-7 if order == 2 else 1e-9) * (1.0 + size)
        error = np.abs(A - J)
        row, column = np.unravel_index(int(np.argmax(error / scale[:, None])), error.shape)
        if not error[row, column] <= scale[row]:
            raise CheckFailed(term.name, names[row], "qdd", seed, k, float(error[row, column]), float(scale[row]),
                              f"Jacobian column {column} ({joints[column]})")
        if isinstance(expression, Affine):  # equality rows: target = desired − drift
            wanted = np.zeros(len(names)) if desired is None else np.asarray(desired(state), float)
            error = np.abs(expression.target - (wanted - drift))
            row = int(np.argmax(error / scale))
            if not error[row] <= scale[row]:
                raise CheckFailed(term.name, names[row], "qdd", seed, k, float(error[row]), float(scale[row]),
                                  "drift (target − desired)")
        rows += len(names)
    return rows


def _velocity_names(model) -> list[str]:
    """A name per velocity index: the joint's, with its axis index for multi-dof joints."""
    names = []
    for j in range(1, model.njoints):
        width = model.joints[j].nv
        names += [model.names[j]] if width == 1 else [f"{model.names[j]}[{i}]" for i in range(width)]
    return names


def check_task(task, robot, quantity: Callable, order: int = 2, desired: Callable | None = None,
               states: int = 5, seed: int = 0, rtol: float = 1e-4, atol: float = 1e-6,
               stack: Stack | None = None) -> int:
    """Check a task's rows against finite differences of ``quantity`` on ``states`` random states.

    Args:
        task: the task (bound to a kinematic stack of its own unless already in one, or in ``stack``).
        robot: the robot it runs on.
        quantity: what the rows control, as many values as the task has rows: ``quantity(q)`` for
            ``order=2`` (a position: the rows are its acceleration), ``quantity(q, v)`` for
            ``order=1`` (a velocity-level quantity: the rows are its rate).
        desired: the desired value of the rows at a state, ``desired(state)`` (default zero: build the
            task with its feedback off); the target must be desired − drift.
        states, seed: how many random states, and their seed (:func:`random_states`).
        rtol, atol: tolerance, relative to the rates' size, and absolute.

    Returns the number of rows checked; raises :class:`CheckFailed` naming the task, the row, the
    block, the seed and the worst error beside the tolerance.
    """
    return check_rows(task, robot, quantity, order, desired, states, seed, rtol, atol, stack)
