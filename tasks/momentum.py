"""Centroidal momentum tasks: the momentum rate ḣ = Ag q̈ + Ȧg q̇ (Pinocchio's CMM).

Thesis Eq. 39–40 (Ḣ_y = A q̈ + Ȧ q̇), Eq. 68 and 70 (L̇ and Ḣ from the centroidal
momentum matrix), Eq. 35–38 and 66–67 (CoM feedback as a linear momentum rate).
The momentum is about the CoM, world axes, linear part first: h = [L, H].
"""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np

from wbc.errors import FormulationError
from wbc.expression import RowBlock
from wbc.feedback import FeedbackLaw
from wbc.state import ModelState
from wbc.task import Task

from ._select import MOMENTUM, as_index, component_rows, vector

_MOMENTUM_INDEX = {name: i for i, name in enumerate(MOMENTUM)}


class CentroidalMomentumTask(Task):
    """Track a desired momentum rate on chosen components, e.g. only L̇_x and Ḣ_y.

    Residual rows: ``Ag[k] q̈ − (ḣ_des[k] − Ȧg q̇[k])`` for k in ``components``.
    The desired rate [N, N m] is set with :meth:`set_target` (zero by default,
    the thesis's Ḣ_des = 0 of Eq. 69), or computed by a subclass.
    """

    def __init__(self, components: Sequence[str] = MOMENTUM, name: str = "momentum") -> None:
        self.name = name
        self.rows = component_rows(components, MOMENTUM, name)
        self.row_names = [MOMENTUM[i] for i in self.rows]
        self._index = as_index(self.rows)
        self.target = np.zeros(6)

    def set_target(self, rate) -> None:
        """Desired momentum rate: 6 values [L̇, Ḣ], or a dict {component: value}."""
        if isinstance(rate, dict):
            for key, value in rate.items():
                index = _MOMENTUM_INDEX.get(key)
                value = float(value)
                if index is None or not math.isfinite(value):
                    raise FormulationError(f"{self.name} target: {key!r}: {value} (components: {MOMENTUM}, finite values)")
                self.target[index] = value
        else:
            self.target = vector(rate, 6, f"{self.name} target")

    def desired_rate(self, state: ModelState) -> np.ndarray:
        return self.target

    def write(self, state: ModelState, rows: RowBlock) -> None:
        i = self._index
        rows.A["qdd"][:] = state.Ag[i]
        np.subtract(self.desired_rate(state)[i], state.Ag_drift[i], out=rows.target)


class LinearMomentumTask(CentroidalMomentumTask):
    """L̇_des = m (c̈_ref + law(c − c_ref, ċ − ċ_ref)) on chosen axes.

    With ``law = SlidingMode(VariablePower(...), λ)`` this is the thesis's
    linear-momentum controller (Eq. 16–22, 38); with a PD it is Eq. 66–67.
    """

    def __init__(self, law: FeedbackLaw, reference, axes: str = "xyz", name: str = "linear_momentum") -> None:
        super().__init__([f"L{a}" for a in axes], name)
        self.law = law
        self.set_reference(reference)

    def set_reference(self, position, velocity=0.0, acceleration=0.0) -> None:
        """CoM reference position, velocity and acceleration (world) [m, m/s, m/s²]."""
        self.position = vector(position, 3, f"{self.name} reference")
        self.velocity = vector(velocity, 3, f"{self.name} reference velocity")
        self.acceleration = vector(acceleration, 3, f"{self.name} reference acceleration")
        self._at: tuple = ()  # the state and step c̈_des was last computed at

    def com_acceleration(self, state: ModelState) -> np.ndarray:
        """Desired CoM acceleration c̈_des (3,), computed once per state update."""
        if self._at == (state, state.step):
            return self._acceleration
        error = state.com - self.position
        rate = state.com_velocity - self.velocity
        self._acceleration = self.acceleration + self.law(error, rate)
        self._at = (state, state.step)
        return self._acceleration

    def desired_rate(self, state: ModelState) -> np.ndarray:
        rate = np.zeros(6)
        rate[:3] = state.mass * self.com_acceleration(state)
        return rate


class ComTask(LinearMomentumTask):
    """The same CoM feedback in acceleration units: J_com q̈ + J̇_com q̇ = c̈_des (Eq. 36)."""

    def __init__(self, law: FeedbackLaw, reference, axes: str = "xyz", name: str = "com") -> None:
        super().__init__(law, reference, axes, name)
        self.row_names = list(axes)

    def write(self, state: ModelState, rows: RowBlock) -> None:
        i, inverse_mass = self._index, state.inverse_mass
        np.multiply(state.Ag[i], inverse_mass, out=rows.A["qdd"])
        np.subtract(self.com_acceleration(state)[i], state.Ag_drift[i] * inverse_mass, out=rows.target)


class AngularMomentumTask(CentroidalMomentumTask):
    """Ḣ_des on chosen axes: a set target (default 0, Eq. 69), minus ``damping`` · H.

    The damping form Ḣ_des = −d_h H is the thesis's Eq. 63 assumption.
    """

    def __init__(self, axes: str = "xyz", damping: float = 0.0, name: str = "angular_momentum") -> None:
        super().__init__([f"H{a}" for a in axes], name)
        self.damping = float(damping)

    def desired_rate(self, state: ModelState) -> np.ndarray:
        rate = self.target.copy()
        rate[3:] -= self.damping * state.momentum[3:]
        return rate
