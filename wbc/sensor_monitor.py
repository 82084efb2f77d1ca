"""A failed ankle force/torque sensor, detected and bridged (issue 13, item 3).

A working sensor's six values change from one control step to the next (the robot is never
perfectly still, and real sensors are noisy); a sensor whose bus or driver has failed repeats
its last values to the bit, or reads exactly zero. :class:`SensorMonitor` takes either as a
failure of that foot's sensor and gives the controller the foot's last good reading instead,
with the CoP and the normal force recomputed, and says which feet it substituted
(:attr:`Measurement.substituted`: the model-error compensation of the standing controller stops
learning while it is not empty). It counts the substituted steps per foot for the metrics.

What it cannot see: a sensor that fails to plausible, changing values (a drift, a gain error).
"""

from __future__ import annotations

import numpy as np

from .controller import FootReading, Measurement


class SensorMonitor:
    """Checks each foot's raw reading (:attr:`FootReading.raw`) every control step."""

    def __init__(self) -> None:
        self._previous: dict[str, bytes] = {}  # each foot's last raw reading, as its bytes
        self._good: dict[str, FootReading] = {}
        self._last_cop = np.zeros(3)
        self.substituted_steps: dict[str, int] = {}

    @staticmethod
    def failed(raw: np.ndarray, previous: bytes | None) -> bool:
        """A reading is a failed sensor's if it is exactly zero or repeats the last one to the bit."""
        return not raw.any() or raw.tobytes() == previous

    def check(self, measurement: Measurement) -> Measurement:
        """The measurement, with a failed sensor's foot replaced by its last good reading."""
        feet: dict[str, FootReading] = {}
        substituted = []
        for side, foot in measurement.feet.items():
            if foot.raw is None:  # no sensor to check (the planar model's welded foot)
                feet[side] = foot
                continue
            failed = self.failed(foot.raw, self._previous.get(side))
            self._previous[side] = foot.raw.tobytes()
            if failed and side in self._good:
                feet[side] = self._good[side]
                substituted.append(side)
                self.substituted_steps[side] = self.substituted_steps.get(side, 0) + 1
            else:
                feet[side] = self._good[side] = foot
        if not substituted:
            self._last_cop = measurement.cop
            return measurement
        checked = Measurement.from_feet(feet, self._last_cop, tuple(substituted))
        self._last_cop = checked.cop
        return checked
