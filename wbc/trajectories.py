"""Reference generators for a recovery step (thesis Ch. 7): the CoM path and the swing foot.

Each generator is a pure function of time with analytic position, velocity and
acceleration (:meth:`sample` returns all three); before its start it holds its
first point, after its end its last one, with zero rate.

* :class:`BezierCom`: the quadratic Bezier CoM path of Sec. 7.1,
  B(s) = (1 − s)² P₀ + 2 s (1 − s) P₁ + s² P₂, through the current CoM P₀ towards
  the new support's midpoint P₂, bent towards the stance foot P₁ (a control
  point: the path does not pass through it), in the horizontal plane at a held
  height, with the quintic ease-in/ease-out s = 6u⁵ − 15u⁴ + 10u³, u = t/T, so
  that the reference velocity and acceleration start and end at zero.
* :class:`GaussianSwing`: the swing foot. The thesis's horizontal motion is an
  integrated Gaussian velocity and its height a Gaussian bump; a Gaussian never
  reaches zero, so both are normalised: v(t) ∝ g(t) − g(0) with
  g(t) = exp(−(t − T/2)² / 2σ²), scaled so that the displacement over [0, T] is
  exactly the step, and z = h (g(t) − g(0)) / (1 − g(0)). Endpoints and the peak
  height h are then exact and the horizontal speed is zero at lift-off and
  touchdown; the vertical speed there is small but not zero
  (h g'(0) / (1 − g(0)), 5 cm/s for h = 0.1 m, T = 0.4 s, σ = T/6), which
  presses the foot onto the ground at touchdown rather than hovering.
"""

from __future__ import annotations

import copy
import math
from dataclasses import dataclass

import numpy as np
from scipy.special import erf

from .errors import ParameterError


def quintic(u: float) -> tuple[float, float, float]:
    """The ease-in/ease-out profile s(u) = 6u⁵ − 15u⁴ + 10u³ on [0, 1] and its first two derivatives."""
    if u <= 0.0:
        return 0.0, 0.0, 0.0
    if u >= 1.0:
        return 1.0, 0.0, 0.0
    return (u**3 * (10.0 - 15.0 * u + 6.0 * u * u), 30.0 * u * u * (1.0 - u) ** 2,
            60.0 * u * (1.0 - u) * (1.0 - 2.0 * u))


def _points(*points, size: int) -> list[np.ndarray]:
    out = []
    for p in points:
        arr = np.asarray(p, float)
        if arr.shape != (size,) or not np.all(np.isfinite(arr)):
            raise ParameterError(f"expected {size} finite coordinates, got {p!r}")
        out.append(arr)
    return out


def _duration(duration: float) -> float:
    if not (math.isfinite(duration) and duration > 0):
        raise ParameterError(f"duration must be positive and finite, got {duration}")
    return float(duration)


@dataclass(frozen=True)
class BezierCom:
    """CoM reference along a quadratic Bezier from ``start`` (P₀) to ``end`` (P₂) bent towards
    ``pivot`` (P₁), horizontal (x, y) points, at the constant ``height`` [m], over ``duration`` [s]
    from ``t0`` [s]."""

    start: np.ndarray
    pivot: np.ndarray
    end: np.ndarray
    height: float
    duration: float
    t0: float = 0.0

    def __post_init__(self) -> None:
        p0, p1, p2 = _points(self.start, self.pivot, self.end, size=2)
        object.__setattr__(self, "start", p0)
        object.__setattr__(self, "pivot", p1)
        object.__setattr__(self, "end", p2)
        object.__setattr__(self, "duration", _duration(self.duration))
        if not math.isfinite(self.height):
            raise ParameterError(f"height must be finite, got {self.height}")

    def sample(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Position, velocity and acceleration (3-vectors, world) at time t."""
        T = self.duration
        s, ds, dds = quintic((t - self.t0) / T)
        p0, p1, p2 = self.start, self.pivot, self.end
        point = (1 - s) ** 2 * p0 + 2 * s * (1 - s) * p1 + s * s * p2
        tangent = 2 * (1 - s) * (p1 - p0) + 2 * s * (p2 - p1)
        curvature = 2 * (p2 - 2 * p1 + p0)
        velocity = tangent * ds / T
        acceleration = curvature * (ds / T) ** 2 + tangent * dds / T**2
        return (np.array([point[0], point[1], self.height]), np.array([velocity[0], velocity[1], 0.0]),
                np.array([acceleration[0], acceleration[1], 0.0]))

    def positions(self, times: np.ndarray) -> np.ndarray:
        """Positions (k x 3) at the given times, vectorised (a curve to draw: :meth:`sample` is per time)."""
        u = np.clip((np.asarray(times, float) - self.t0) / self.duration, 0.0, 1.0)
        s = (u**3 * (10.0 - 15.0 * u + 6.0 * u * u))[:, None]
        xy = (1 - s) ** 2 * self.start + 2 * s * (1 - s) * self.pivot + s * s * self.end
        return np.column_stack([xy, np.full(len(xy), self.height)])


@dataclass(frozen=True)
class GaussianSwing:
    """Swing-foot reference from ``start`` to ``end`` (3-D, world) over ``duration`` [s] from ``t0``,
    with a bump of ``height`` [m] (0.10, the thesis's) and Gaussian width ``width`` (σ, default T/6)."""

    start: np.ndarray
    end: np.ndarray
    duration: float
    height: float = 0.10
    width: float | None = None
    t0: float = 0.0

    def __post_init__(self) -> None:
        start, end = _points(self.start, self.end, size=3)
        object.__setattr__(self, "start", start)
        object.__setattr__(self, "end", end)
        T = _duration(self.duration)
        object.__setattr__(self, "duration", T)
        sigma = T / 6.0 if self.width is None else float(self.width)
        if not (math.isfinite(sigma) and sigma > 0) or not (math.isfinite(self.height) and self.height >= 0):
            raise ParameterError(f"swing needs a positive width and a height >= 0, got {sigma}, {self.height}")
        object.__setattr__(self, "width", sigma)
        g0 = math.exp(-(T / 2) ** 2 / (2 * sigma * sigma))
        total = self._integral(T) - g0 * T  # ∫₀ᵀ (g − g₀) dt
        object.__setattr__(self, "_g0", g0)
        object.__setattr__(self, "_total", total)

    def _integral(self, t: float) -> float:
        """∫₀ᵗ g(τ) dτ."""
        sigma, half = self.width, self.duration / 2
        scale = sigma * math.sqrt(math.pi / 2)
        return scale * (math.erf((t - half) / (sigma * math.sqrt(2))) - math.erf(-half / (sigma * math.sqrt(2))))

    def sample(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Position, velocity and acceleration (3-vectors, world) at time t."""
        T, sigma, g0 = self.duration, self.width, self._g0
        tau = min(max(t - self.t0, 0.0), T)
        moving = 0.0 < t - self.t0 < T
        g = math.exp(-(tau - T / 2) ** 2 / (2 * sigma * sigma))
        dg = -(tau - T / 2) / sigma**2 * g
        ddg = ((tau - T / 2) ** 2 / sigma**4 - 1 / sigma**2) * g
        share = (self._integral(tau) - g0 * tau) / self._total
        rate = (g - g0) / self._total if moving else 0.0
        rate_dot = dg / self._total if moving else 0.0
        step = self.end - self.start
        bump = self.height / (1.0 - g0)
        position = self.start + step * share
        position[2] += bump * (g - g0)
        velocity = step * rate
        velocity[2] += bump * dg if moving else 0.0
        acceleration = step * rate_dot
        acceleration[2] += bump * ddg if moving else 0.0
        return position, velocity, acceleration

    def positions(self, times: np.ndarray) -> np.ndarray:
        """Positions (k x 3) at the given times, vectorised (a curve to draw: :meth:`sample` is per time)."""
        T, sigma, g0 = self.duration, self.width, self._g0
        tau = np.clip(np.asarray(times, float) - self.t0, 0.0, T)
        g = np.exp(-((tau - T / 2) ** 2) / (2 * sigma * sigma))
        integral = sigma * math.sqrt(math.pi / 2) * (erf((tau - T / 2) / (sigma * math.sqrt(2)))
                                                     - math.erf(-T / 2 / (sigma * math.sqrt(2))))
        share = (integral - g0 * tau) / self._total
        out = self.start + np.outer(share, self.end - self.start)
        out[:, 2] += self.height / (1.0 - g0) * (g - g0)
        return out

    def retarget(self, end: np.ndarray, t: float) -> "GaussianSwing":
        """The same swing ending at ``end`` instead, its position at time ``t`` unchanged: the start is
        moved so that start + (end − start)·share(t) is where the reference is now, so a foothold
        re-planned during the swing bends the reference without a jump (its velocity changes by
        (Δend − Δstart)·rate(t)). At or after the end there is no swing left to bend: the reference
        moves to ``end``."""
        (end,) = _points(end, size=3)
        tau = t - self.t0
        if tau <= 0.0:
            return self._between(self.start, end)
        share = (self._integral(tau) - self._g0 * tau) / self._total
        if tau >= self.duration or share > 1.0 - 1e-9:
            return self._between(end, end)
        baseline = self.start + (self.end - self.start) * share
        return self._between((baseline - end * share) / (1.0 - share), end)

    def _between(self, start: np.ndarray, end: np.ndarray) -> "GaussianSwing":
        """This swing between other (finite) ends: its timing, and what follows from it alone, kept
        rather than computed and checked again (the stepping controller re-plans every control step
        of the swing's first half)."""
        swing = copy.copy(self)
        object.__setattr__(swing, "start", start)
        object.__setattr__(swing, "end", end)
        return swing
