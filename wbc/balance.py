"""When and where to step (thesis Eq. 61–64), and the support polygon.

In this project's frame (x forward, y left, z up), with the ground force
F = L̇ + m g ẑ and the centre of pressure p on the ground (z = 0), the
identities L̇ = m g + Σ fᵢ and Ḣ = Σ (pᵢ − c) × fᵢ give
Ḣ_x = (p_y − c_y) F_z + c_z F_y and Ḣ_y = −(p_x − c_x) F_z − c_z F_x, hence

    p_x = c_x − (Ḣ_y + c_z L̇_x) / (L̇_z + m g),   p_y = c_y + (Ḣ_x − c_z L̇_y) / (L̇_z + m g).

Asking the momenta to decay, L̇ = −d_l L and Ḣ = −d_h H (Eq. 63–64), gives the
CoP that would do it (:func:`damped_momentum_cop`):

    p_x = c_x + (d_h H_y + c_z d_l L_x) / (L̇_z + m g),
    p_y = c_y + (−d_h H_x + c_z d_l L_y) / (L̇_z + m g).

The thesis prints Eq. 64 in this form; its Eq. 63 has −d_h H_y because its H_y is
clockwise. A forward push (L_x > 0) moves p_x forward. With small damping the
CoP asks to stop the robot slowly: if even that CoP leaves the support polygon,
the robot must step (*when*); with large damping it asks to stop it fast: the
foothold goes there (*where*). The instantaneous capture point (Eq. 61),
ξ = c + ċ / ω with ω = √(g / c_z), is the linear inverted pendulum's answer to
both (:func:`capture_point`).
"""

from __future__ import annotations

import math

import numpy as np
from scipy.spatial import ConvexHull

from .errors import ParameterError, StateError

GRAVITY = 9.81


def damped_momentum_cop(com: np.ndarray, momentum: np.ndarray, mass: float, d_linear: float, d_angular: float,
                        vertical_rate: float = 0.0, gravity: float = GRAVITY) -> np.ndarray:
    """The CoP (x, y) that makes the momenta decay as L̇ = −d_l L, Ḣ = −d_h H (Eq. 63–64).

    ``momentum`` is the centroidal momentum [L, H] (linear first, about the CoM,
    world axes); ``vertical_rate`` L̇_z [N] (zero: the CoM height held).
    """
    if d_linear < 0 or d_angular < 0:
        raise ParameterError(f"damping must be >= 0, got d_l={d_linear}, d_h={d_angular}")
    normal = vertical_rate + mass * gravity
    if normal <= 0:
        raise StateError(f"no normal force ({normal:.3g} N): the CoP is undefined")
    c, L, H = np.asarray(com, float), momentum[:3], momentum[3:]
    return np.array([c[0] + (d_angular * H[1] + c[2] * d_linear * L[0]) / normal,
                     c[1] + (-d_angular * H[0] + c[2] * d_linear * L[1]) / normal])


def capture_point(com: np.ndarray, com_velocity: np.ndarray, gravity: float = GRAVITY) -> np.ndarray:
    """The instantaneous capture point (x, y), ξ = c + ċ / ω, ω = √(g / c_z) (Eq. 61)."""
    c = np.asarray(com, float)
    if not c[2] > 0:
        raise StateError(f"CoM height {c[2]} m: the capture point needs the CoM above the ground")
    omega = math.sqrt(gravity / c[2])
    return c[:2] + np.asarray(com_velocity, float)[:2] / omega


def capturable_impulse(mass: float, com_height: float, com_x: float, stance_edge: float, new_edge: float,
                       step_time: float, gravity: float = GRAVITY) -> float:
    """The largest horizontal impulse [N s] the linear inverted pendulum captures with one step: the CoP
    on the stance sole's edge ``stance_edge`` until the new sole lands ``step_time`` later, the capture
    point then at most at the new sole's far edge ``new_edge`` (positions along the push, [m]).

    With ξ = c + ċ/ω and ξ̇ = ω (ξ − p): ξ(T) = p + (ξ₀ − p) e^{ωT} ≤ x_new, so
    ċ₀ ≤ ω (p − c₀ + (x_new − p) e^{−ωT}) and the impulse m ċ₀. The push is taken as instantaneous
    and acting on the CoM (a 0.1 s push while the step is planned, and its moment, make the real
    figure smaller)."""
    if not (mass > 0 and com_height > 0 and step_time >= 0):
        raise ParameterError(f"need mass > 0, com_height > 0 and step_time >= 0, got {mass}, {com_height}, {step_time}")
    omega = math.sqrt(gravity / com_height)
    return mass * omega * (stance_edge - com_x + (new_edge - stance_edge) * math.exp(-omega * step_time))


def support_polygon(points: np.ndarray) -> np.ndarray:
    """The convex hull (counter-clockwise, x y) of ground contact points (k x 2 or k x 3)."""
    xy = np.asarray(points, float)[:, :2]
    if len(xy) < 3:
        raise StateError(f"a support polygon needs at least 3 points, got {len(xy)}")
    return xy[ConvexHull(xy).vertices]


def nearest_in_polygon(point: np.ndarray, polygon: np.ndarray) -> np.ndarray:
    """The point of a convex counter-clockwise polygon nearest to ``point`` (x, y): the point itself
    when inside, else its projection on the boundary."""
    p = np.asarray(point, float)[:2]
    if polygon_margin(p, polygon) >= 0:
        return p.copy()
    best, best_distance = p, math.inf
    k = len(polygon)
    for i in range(k):
        a, b = polygon[i], polygon[(i + 1) % k]
        edge = b - a
        u = min(max(((p - a) @ edge) / (edge @ edge), 0.0), 1.0)
        candidate = a + u * edge
        distance = float(np.linalg.norm(p - candidate))
        if distance < best_distance:
            best, best_distance = candidate, distance
    return np.array(best, float)


def polygon_margin(point: np.ndarray, polygon: np.ndarray) -> float:
    """Signed distance [m] from a point (x, y) to a convex counter-clockwise polygon's edge:
    positive inside, negative outside."""
    p = np.asarray(point, float)[:2]
    best_inside, best_outside = math.inf, 0.0
    inside = True
    k = len(polygon)
    for i in range(k):
        a, b = polygon[i], polygon[(i + 1) % k]
        edge = b - a
        length = math.hypot(edge[0], edge[1])
        side = (edge[0] * (p[1] - a[1]) - edge[1] * (p[0] - a[0])) / length  # > 0: left of the edge, inside
        best_inside = min(best_inside, side)
        if side < 0:
            inside = False
    if inside:
        return best_inside
    # outside: the distance to the nearest point of the boundary
    for i in range(k):
        a, b = polygon[i], polygon[(i + 1) % k]
        edge = b - a
        u = min(max(((p - a) @ edge) / (edge @ edge), 0.0), 1.0)
        distance = float(np.linalg.norm(p - (a + u * edge)))
        best_outside = distance if best_outside == 0.0 else min(best_outside, distance)
    return -best_outside
