"""Reaching time of a sliding-mode reaching law (thesis Theorem 2, Eq. 26–34).

From ṡ = r(s) with s(0) = s₀, the time to reach s = 0 is

    t_r = ∫₀^{|s₀|} ds / |r(s)|,

an integral over a finite interval with an integrable singularity at s = 0
for the power laws (|r| ~ k|s|^ρ, 0 < ρ < 1). The thesis evaluates it by a
double-exponential transform and the trapezoidal rule (Eq. 29, 33–34), but
prints Ooura and Mori's transform for (0, ∞) (Eq. 31–32). For a finite
interval the matching double-exponential rule is Takahasi and Mori's tanh-sinh
transform, implemented here:

    s = |s₀| / (1 + exp(−π sinh t)),
    ds/dt = |s₀| (π/4) cosh t / cosh²((π/2) sinh t),
    t_r ≈ h Σ_{k=−N}^{N} f(s(kh)) s'(kh).

The form s = |s₀|/(1 + e^{−π sinh t}) evaluates points near s = 0 without
cancellation, so the endpoint singularity is sampled accurately.
"""

from __future__ import annotations

import math
from typing import Callable

import numpy as np

from .errors import ParameterError


def tanh_sinh(f: Callable[[np.ndarray], np.ndarray], upper: float, h: float = 1.0 / 16, t_max: float = 4.5) -> float:
    """∫₀^upper f(s) ds by the tanh-sinh rule with step h over t ∈ [−t_max, t_max]."""
    if not upper > 0:
        raise ParameterError(f"the upper limit must be positive, got {upper}")
    t = np.arange(-t_max, t_max + h / 2, h)
    u = 0.5 * math.pi * np.sinh(t)
    s = upper / (1.0 + np.exp(-2.0 * u))
    weight = upper * 0.25 * math.pi * np.cosh(t) / np.cosh(u) ** 2
    keep = (s > 0) & (weight > 0)
    return float(h * np.sum(f(s[keep]) * weight[keep]))


def reaching_time(law: Callable[[np.ndarray], np.ndarray], s0: float, h: float = 1.0 / 16) -> float:
    """Time [s] for ``law`` (a :class:`~wbc.feedback.ReachingLaw`) to bring s from s0 to 0."""
    s0 = abs(float(s0))
    if s0 == 0.0:
        return 0.0
    sign = 1.0 if s0 > 0 else -1.0

    def inverse_rate(s: np.ndarray) -> np.ndarray:
        rate = np.abs(law(sign * s))
        if np.any(rate <= 0):
            raise ParameterError("the reaching law vanishes away from s = 0: it never reaches the surface")
        return 1.0 / rate

    return tanh_sinh(inverse_rate, s0, h)
