"""Feedback laws a task is given: PD and the thesis's sliding-mode reaching laws.

Every law maps an error e = x − x_ref and its rate ė to a desired error
acceleration ë_des, elementwise, so any task can use any law. A task then asks
for ẍ_des = ẍ_ref + ë_des.

Sliding mode (thesis Eq. 16, 37–38): with the surface s = ė + λe, a reaching
law prescribes ṡ(s), hence ë_des = ṡ(s) − λė. The reaching laws are the
thesis's Eq. 19 (constant rate), Eq. 20 (constant power), its saturated form
used in Sec. 5.3, and the proposed variable power law (Eq. 21–22).
"""

from __future__ import annotations

from abc import ABC, abstractmethod

import numpy as np

from .errors import ParameterError


def _positive(name: str, value, allow_zero: bool = False) -> np.ndarray | float:
    arr = np.asarray(value, dtype=float)
    bad = (arr < 0) if allow_zero else (arr <= 0)
    if not np.all(np.isfinite(arr)) or np.any(bad):
        raise ParameterError(f"{name} must be {'non-negative' if allow_zero else 'positive'} and finite, got {value}")
    return arr if arr.ndim else float(arr)


class FeedbackLaw(ABC):
    """ë_des = law(e, ė), elementwise."""

    @abstractmethod
    def __call__(self, error: np.ndarray, rate: np.ndarray) -> np.ndarray: ...


class PD(FeedbackLaw):
    """ë_des = −kp e − kd ė; critically damped (kd = 2√kp) unless kd is given."""

    def __init__(self, kp, kd=None) -> None:
        self.kp = _positive("kp", kp, allow_zero=True)
        self.kd = 2.0 * np.sqrt(self.kp) if kd is None else _positive("kd", kd, allow_zero=True)

    def __call__(self, error, rate):
        out = np.multiply(error, -self.kp)
        out -= np.multiply(rate, self.kd)
        return out

    def __repr__(self) -> str:
        return f"PD(kp={self.kp}, kd={self.kd})"


class ReachingLaw(ABC):
    """A sliding-mode reaching law ṡ = r(s), elementwise, with s ṡ < 0 for s ≠ 0."""

    @abstractmethod
    def __call__(self, s: np.ndarray) -> np.ndarray: ...


class ConstantRate(ReachingLaw):
    """ṡ = −k sgn(s) (thesis Eq. 19)."""

    def __init__(self, k) -> None:
        self.k = _positive("k", k)

    def __call__(self, s):
        return -self.k * np.sign(s)


class ConstantPower(ReachingLaw):
    """ṡ = −k |s|^ρ sgn(s) (thesis Eq. 20; Eq. 52 with k = K_q, ρ = ε for the posture)."""

    def __init__(self, k, rho) -> None:
        self.k = _positive("k", k)
        self.rho = _positive("rho", rho)

    def __call__(self, s):
        s = np.asarray(s, dtype=float)
        return -self.k * np.abs(s) ** self.rho * np.sign(s)


class SaturatedConstantPower(ReachingLaw):
    """ṡ = −k |s|^ρ sat(s/φ), sat clipping to [−1, 1] (thesis Sec. 5.3, CPRL-SMC)."""

    def __init__(self, k, rho, phi) -> None:
        self.k = _positive("k", k)
        self.rho = _positive("rho", rho)
        self.phi = _positive("phi", phi)

    def __call__(self, s):
        s = np.asarray(s, dtype=float)
        return -self.k * np.abs(s) ** self.rho * np.clip(s / self.phi, -1.0, 1.0)


class VariablePower(ReachingLaw):
    """ṡ = −k₁ |s|^δ(s) sgn(s) − q s, δ(s) = k₃ (1 − exp(−σ |s|^η)) ∈ [0, k₃].

    With q = 0 (the default) this is the thesis's Eq. 21–22. Far from the
    surface δ → k₃ (fast approach); near it δ → 0, so the law tends to
    −k₁ sgn(s): a discontinuity of size k₁ at s = 0, which is why the thesis
    takes k₁ small (0.001), and which leaves |s| < 1 almost unattracted. The
    optional linear term −q s is Gao and Hung's exponential reaching term
    (the thesis's ref. [35]): it makes s decay at rate q near the surface
    without adding any discontinuity.
    """

    def __init__(self, k1, k3, sigma, eta, q=0.0) -> None:
        self.k1 = _positive("k1", k1)
        self.k3 = _positive("k3", k3)
        self.sigma = _positive("sigma", sigma)
        self.eta = _positive("eta", eta)
        self.q = _positive("q", q, allow_zero=True)

    def delta(self, s):
        """The variable power δ(s) of Eq. 22."""
        return self.k3 * (1.0 - np.exp(-self.sigma * np.abs(np.asarray(s, dtype=float)) ** self.eta))

    def __call__(self, s):
        s = np.asarray(s, dtype=float)
        return -self.k1 * np.abs(s) ** self.delta(s) * np.sign(s) - self.q * s


class SlidingMode(FeedbackLaw):
    """s = ė + λ e (Eq. 16), ë_des = ṡ_law(s) − λ ė (Eq. 37–38)."""

    def __init__(self, reaching: ReachingLaw, lam) -> None:
        if not isinstance(reaching, ReachingLaw):
            raise ParameterError(f"reaching must be a ReachingLaw, got {reaching!r}")
        self.reaching = reaching
        self.lam = _positive("lam", lam)

    def surface(self, error, rate):
        return np.asarray(rate) + self.lam * np.asarray(error)

    def __call__(self, error, rate):
        return self.reaching(self.surface(error, rate)) - self.lam * np.asarray(rate)
