"""Streaming digital filters (designed with scipy.signal, applied sample by sample)."""

from __future__ import annotations

from functools import lru_cache

import numpy as np
from scipy import signal

from .errors import ParameterError


class LowPass:
    """Butterworth low-pass of a given order, one sample at a time.

    Thesis Sec. 5.2 filters the vertical ground reaction force with a
    second-order low-pass before Eq. 42. Transposed direct form II; the state
    starts at steady state on the first sample, so there is no start-up transient.
    """

    def __init__(self, cutoff_hz: float, sample_hz: float, order: int = 2) -> None:
        if not 0 < cutoff_hz < sample_hz / 2:
            raise ParameterError(f"cut-off {cutoff_hz} Hz must be in (0, {sample_hz / 2}) Hz")
        self.b, self.a, self._zi_unit = _butterworth(order, float(cutoff_hz), float(sample_hz))
        self._z: np.ndarray | None = None

    def __call__(self, x: float) -> float:
        b, a = self.b, self.a
        if self._z is None:
            self._z = self._zi_unit * x
        z = self._z
        y = b[0] * x + z[0]
        for i in range(len(z) - 1):
            z[i] = b[i + 1] * x + z[i + 1] - a[i + 1] * y
        z[-1] = b[-1] * x - a[-1] * y
        return float(y)

    def reset(self) -> None:
        self._z = None


@lru_cache(maxsize=64)
def _butterworth(order: int, cutoff_hz: float, sample_hz: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The filter's coefficients b, a and its unit steady state, designed once per (order, cut-off, rate)
    and shared, read-only: scipy's design took 0.3 ms, and the stepping controller makes a standing
    controller, with three filters, in the control step that hands back to it."""
    b, a = signal.butter(order, cutoff_hz, fs=sample_hz)
    zi = signal.lfilter_zi(b, a)
    for array in (b, a, zi):
        array.setflags(write=False)
    return b, a, zi
