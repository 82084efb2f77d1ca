"""The controller protocol: what a control loop gives a controller and gets back.

Every controller (the standing momentum controller, the LQR, Stephens's,
Abdallah–Goswami's, the stepping controller) implements :class:`Controller`:
given the time, the robot state (q, v) and a :class:`Measurement` (the
per-foot ground wrenches from the ankle force/torque sensors and which feet
are in contact), it returns the joint torques and a :class:`StepInfo`. A
simulator or a robot driver produces the measurement; the scenario loop runs
any controller through this protocol.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from .cop import cop_from_wrenches
from .solvers import Solution
from .state import ModelState


@dataclass
class FootReading:
    """One foot's ankle sensor: the ground's wrench on the foot (its own weight removed), in world
    axes, the torque about the sensor at ``position``; ``contact``: its normal force is above the
    contact threshold; ``raw``: the six values the sensor gave, before the weight was removed
    (None where there is no sensor), which :class:`wbc.sensor_monitor.SensorMonitor` checks."""

    position: np.ndarray
    force: np.ndarray
    torque: np.ndarray
    contact: bool
    raw: np.ndarray | None = None

    @property
    def normal_force(self) -> float:
        return float(self.force[2])


@dataclass
class Measurement:
    """What the sensors say this control step: the CoP and the total normal force of the feet in
    contact, and each foot's reading; ``substituted``: the feet whose reading is a failed
    sensor's last good one (:class:`wbc.sensor_monitor.SensorMonitor`)."""

    cop: np.ndarray
    normal_force: float
    feet: dict[str, FootReading]
    substituted: tuple[str, ...] = ()

    @classmethod
    def from_feet(cls, feet: dict[str, FootReading], last_cop: np.ndarray,
                  substituted: tuple[str, ...] = ()) -> "Measurement":
        """The CoP and total normal force of the feet in contact; with none in contact (a bounce at
        touchdown, or a fall) the normal force is 0 and the CoP ``last_cop``."""
        touching = [f for f in feet.values() if f.contact]
        if not touching:
            return cls(np.array(last_cop, float), 0.0, feet, substituted)
        cop = cop_from_wrenches([f.position for f in touching], [f.force for f in touching],
                                [f.torque for f in touching])
        return cls(cop, float(sum(f.force[2] for f in touching)), feet, substituted)

    def in_contact(self) -> list[str]:
        return [side for side, foot in self.feet.items() if foot.contact]


@dataclass
class StepInfo:
    """What a controller decided this step, for logs, plots and the viewer.

    ``solution``: the QP's solution (None for controllers that solve no stack).
    ``values``: named scalars logged every step (NaN where they do not apply);
    a controller logs the same names every step, its :attr:`Controller.log_names`.
    ``com_reference``: the CoM reference [m] (None: none). ``markers``: named points
    and curves (k x 3, world) for the viewer, e.g. a planned foothold; or a function of no
    argument that returns them, called only when a viewer draws this step (:meth:`marker_points`),
    so that a run without one does not pay for them.
    """

    solution: Solution | None
    values: dict[str, float]
    com_reference: np.ndarray | None = None
    markers: dict[str, np.ndarray] | Callable[[], dict[str, np.ndarray]] = field(default_factory=dict)

    def marker_points(self) -> dict[str, np.ndarray]:
        """The markers of this step (computed now if :attr:`markers` is a function)."""
        return dict(self.markers() if callable(self.markers) else self.markers)


class Controller(ABC):
    """A controller of the protocol. ``state`` is its per-step model state (valid after a step);
    ``log_names`` the names of :attr:`StepInfo.values`."""

    state: ModelState
    log_names: tuple[str, ...] = ()

    @property
    def steps(self) -> list[dict]:
        """The steps taken so far, for the metrics: each a dict with ``t`` (lift-off decided) [s],
        ``swing`` (the side), ``start`` and ``planned`` (the swing sole's origin at lift-off and its
        last planned foothold, world) and, once landed, ``touchdown_t`` and ``landed``. A controller
        that never steps takes none."""
        return []

    @abstractmethod
    def step(self, t: float, q: np.ndarray, v: np.ndarray, measurement: Measurement) -> tuple[np.ndarray, StepInfo]:
        """Joint torques (na,) for the time t [s], the state (q, v) and the sensors."""
