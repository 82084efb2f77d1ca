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

The printed rule, Eq. 31–34, is also here (:func:`ooura_mori`, with Eq. 32's
α = β/√(1 + M log(1 + M)/(4π)), the division by 4π of Ooura and Mori's
paper where the thesis prints a product). It integrates over (0, ∞), so the
reaching-time integral is first mapped by s = |s₀|(1 − e^{−x}). It is built
for Fourier-type integrands: for t > 0, Mφ(t) → M t, so far from the origin
its nodes are π apart whatever M, and on this non-oscillating integrand its
accuracy depends on M and on the law (measured, s₀ = 0.8 / 0.3 / 0.5): constant
power (ρ = 0.5) 2e-7 at M = 5, 5e-4 at M = 10, 5e-3 at M = 20; constant
rate 9e-7, 2e-7, 2e-5; the variable power law with q = 5 1.5e-3, 2e-6, 2e-5
against tanh-sinh. The tests check M = 5 (closed forms) and M = 10
(variable power); tanh-sinh reaches 1e-6 on all of them with one setting.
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


def reaching_time(law: Callable[[np.ndarray], np.ndarray], s0: float, h: float = 1.0 / 16,
                  method: str = "tanh-sinh", M: float = 5.0) -> float:
    """Time [s] for ``law`` (a :class:`~wbc.feedback.ReachingLaw`) to bring s from s0 to 0,
    by the tanh-sinh rule (step h) or by Eq. 31–34 (``method="ooura-mori"``, parameter M)."""
    if method not in ("tanh-sinh", "ooura-mori"):
        raise ParameterError(f"method must be 'tanh-sinh' or 'ooura-mori', got {method!r}")
    sign = 1.0 if float(s0) >= 0 else -1.0
    s0 = abs(float(s0))
    if s0 == 0.0:
        return 0.0

    def inverse_rate(s: np.ndarray) -> np.ndarray:
        rate = np.abs(law(sign * s))
        if np.any(rate <= 0):
            raise ParameterError("the reaching law vanishes away from s = 0: it never reaches the surface")
        return 1.0 / rate

    if method == "ooura-mori":  # s = |s₀|(1 − e^{−x}), ds = |s₀| e^{−x} dx, x ∈ (0, ∞)
        return ooura_mori(lambda x: inverse_rate(-s0 * np.expm1(-x)) * s0 * np.exp(-x), M)
    return tanh_sinh(inverse_rate, s0, h)


def ooura_mori(f: Callable[[np.ndarray], np.ndarray], M: float = 5.0, t_max: float = 4.0) -> float:
    """∫₀^∞ f(x) dx by Ooura and Mori's transform x = Mφ(t) (Eq. 31–32) and the
    trapezoidal rule with Mh = π over t ∈ [−t_max, t_max] (Eq. 33–34)."""
    if not M > 0:
        raise ParameterError(f"M must be positive, got {M}")
    beta = 0.25
    alpha = beta / math.sqrt(1.0 + M * math.log(1.0 + M) / (4.0 * math.pi))
    h = math.pi / M
    n = int(math.ceil(t_max / h))
    t = h * np.arange(-n, n + 1)
    t = t[t != 0.0]
    u = 2.0 * t + alpha * (1.0 - np.exp(-t)) + beta * (np.exp(t) - 1.0)
    du = 2.0 + alpha * np.exp(-t) + beta * np.exp(t)
    d = -np.expm1(-u)  # 1 − e^{−u}
    with np.errstate(over="ignore", invalid="ignore"):
        phi = t / d
        dphi = (d - t * np.exp(-u) * du) / d**2
    keep = np.isfinite(phi) & np.isfinite(dphi) & (phi > 0)
    # t = 0: φ(0) = 1/c₁, φ'(0) = (c₁² − c₂)/(2c₁²) with c₁ = u'(0) = 2 + α + β, c₂ = u''(0) = β − α
    c1, c2 = 2.0 + alpha + beta, beta - alpha
    centre = float(f(np.array([M / c1]))[0]) * (c1**2 - c2) / (2.0 * c1**2)
    return float(M * h * (np.sum(f(M * phi[keep]) * dphi[keep]) + centre))
