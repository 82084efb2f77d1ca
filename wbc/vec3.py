"""3-vector helpers for hot paths (numpy's cross costs ~10 µs per call on 3-vectors)."""

from __future__ import annotations

import numpy as np


def cross(a, b) -> np.ndarray:
    """a × b for two 3-vectors."""
    a0, a1, a2 = a
    b0, b1, b2 = b
    return np.array([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0])
