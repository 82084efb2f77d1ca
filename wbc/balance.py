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


def capture_point(com: np.ndarray, com_velocity: np.ndarray, gravity: float = GRAVITY,
                  angular_momentum: np.ndarray | None = None, mass: float | None = None) -> np.ndarray:
    """The instantaneous capture point (x, y), ξ = c + ċ / ω, ω = √(g / c_z) (Eq. 61).

    With ``angular_momentum`` H (about the CoM, world axes) and the ``mass``, the angular momentum is
    counted as a velocity the ground must take out as well: bringing H to zero through the contacts
    gives the CoM c̈ = ω² (c − p) − (Ḣ_y, −Ḣ_x) / (m c_z) (the moment balance about the CoM), so
    ċ + (H_y, −H_x) / (m c_z) takes the place of ċ. A departure from Eq. 61, which has the linear
    momentum only: a push above the CoM, and the standing controller's hip strategy, leave the body
    turning, and a step planned without it landed short.
    """
    c = np.asarray(com, float)
    if not c[2] > 0:
        raise StateError(f"CoM height {c[2]} m: the capture point needs the CoM above the ground")
    omega = math.sqrt(gravity / c[2])
    velocity = np.array(com_velocity, float)[:2]
    if angular_momentum is not None:
        if not (mass is not None and mass > 0):
            raise ParameterError(f"the capture point with angular momentum needs a positive mass, got {mass}")
        H = np.asarray(angular_momentum, float)
        velocity += np.array([H[1], -H[0]]) / (mass * c[2])
    return c[:2] + velocity / omega


def centroidal_moment_pivot(com: np.ndarray, force: np.ndarray, ground_height: float = 0.0) -> np.ndarray:
    """The centroidal moment pivot (x, y): where the line through the CoM along the ground reaction
    ``force`` meets the ground (z = ``ground_height``), c − (c_z − z_g) F_xy / F_z (Popovic, Goswami
    and Herr, 2005; not in the thesis, whose Ch. 7 takes Ḣ = 0). From the identities of this
    module's docstring it is the CoP shifted by the angular momentum rate,
    CMP = CoP + (Ḣ_y, −Ḣ_x) / F_z, the CoP itself only while Ḣ_x = Ḣ_y = 0. With the CoM height
    held (F_z = m g) the CoM moves as c̈_xy = ω² (c − CMP), ω = √(g / (c_z − z_g)), so the capture
    point of :func:`capture_point` diverges from the CMP, ξ̇ = ω (ξ − CMP), whatever the angular
    momentum does. NaN when F_z is not positive (no support)."""
    c, f = np.asarray(com, float), np.asarray(force, float)
    if not f[2] > 1e-9:
        return np.full(2, np.nan)
    return c[:2] - (c[2] - ground_height) * f[:2] / f[2]


def ground_reaction(com: np.ndarray, momentum_rate: np.ndarray, mass: float, ground_height: float = 0.0,
                    gravity: float = GRAVITY) -> tuple[np.ndarray, np.ndarray]:
    """The contacts' net force F (world, 3) and their centre of pressure on the ground plane
    z = ``ground_height`` (x, y) from the centroidal momentum rate ḣ = [L̇, Ḣ] (about the CoM, world
    axes): F = L̇ + m g ẑ and, from the identities of this module's docstring with the CoM
    c_z − z_g above that plane, p_x = c_x − (Ḣ_y + (c_z − z_g) F_x) / F_z and
    p_y = c_y + (Ḣ_x − (c_z − z_g) F_y) / F_z (NaN when F_z is not positive). Wherever the
    floating base's rows of the equations of motion hold (a QP's solution), this is the CoP of
    the contact wrenches themselves (:meth:`wbc.solvers.Solution.contact_resultant`), at the cost
    of one product with the centroidal momentum matrix instead of a wrench per contact."""
    rate = np.asarray(momentum_rate, float)
    c = np.asarray(com, float)
    force = rate[:3].copy()
    force[2] += mass * gravity
    if not force[2] > 1e-9:
        return force, np.full(2, np.nan)
    height = c[2] - ground_height
    return force, np.array([c[0] - (rate[4] + height * force[0]) / force[2],
                            c[1] + (rate[3] - height * force[1]) / force[2]])


def capturable_impulse(mass: float, com_height: float, com_x: float, stance_edge: float, new_edge: float,
                       step_time: float, gravity: float = GRAVITY) -> float:
    """The largest horizontal impulse [N s] the linear inverted pendulum captures with one step: the CoP
    on the stance sole's edge ``stance_edge`` until the new sole lands ``step_time`` later, the capture
    point then at most at the new sole's far edge ``new_edge`` (positions along the push, [m]).

    With ξ = c + ċ/ω and ξ̇ = ω (ξ − p): ξ(T) = p + (ξ₀ − p) e^{ωT} ≤ x_new, so
    ċ₀ ≤ ω (p − c₀ + (x_new − p) e^{−ωT}) and the impulse m ċ₀. The push is taken as instantaneous
    and acting on the CoM: a push applied above the CoM for a while changes it by
    :func:`applied_push_factor` (its moment makes it smaller, its duration larger)."""
    if not (mass > 0 and com_height > 0 and step_time >= 0):
        raise ParameterError(f"need mass > 0, com_height > 0 and step_time >= 0, got {mass}, {com_height}, {step_time}")
    omega = math.sqrt(gravity / com_height)
    return mass * omega * (stance_edge - com_x + (new_edge - stance_edge) * math.exp(-omega * step_time))


def applied_push_factor(com_height: float, push_height: float, duration: float, gravity: float = GRAVITY) -> float:
    """How much larger [–] the impulse F T of a constant push of ``duration`` T applied ``push_height``
    above the ground may be than the impulse on the CoM of :func:`capturable_impulse` or the ankle
    bound m ω d, for a body that holds no angular momentum about its CoM:

        (z_c / z_p) · ωT / (1 − e^{−ωT}).

    About the CoP P on the ground the momentum L_P = m z_c ċ + H_G changes by the push's moment
    F z_p and gravity's; with H_G = 0 that is the linear inverted pendulum with the push as an
    acceleration a = F z_p / (m z_c) of its CoM, and its capture point ξ = c + ċ/ω moves as
    ξ̇ = ω (ξ − p) + a/ω. A push acting from t = 0 to T moves ξ at any later time by
    (a/ω²)(e^{ωT} − 1) e^{−ωT} times e^{ωt}, where an impulse m a T at t = 0 on the CoM moves it by
    (a T/ω) e^{ωt}: the ratio of the two is the second factor (the CoP working while the push acts;
    1.21 for 0.1 s on HURON), the push's moment the first (0.60 for HURON's 0.1 m above the hip).
    So it holds for every bound whose capture condition comes after the push has ended."""
    if not (com_height > 0 and push_height > 0 and duration > 0):
        raise ParameterError(f"need com_height, push_height and duration > 0, got {com_height}, {push_height}, {duration}")
    wt = math.sqrt(gravity / com_height) * duration
    return com_height / push_height * wt / -math.expm1(-wt)


def support_polygon(points: np.ndarray) -> np.ndarray:
    """The convex hull (counter-clockwise, x y) of ground contact points (k x 2 or k x 3).

    Andrew's monotone chain, written here because the planner asks for it every control step
    on 4 or 8 sole corners, where scipy's ``ConvexHull`` (Qhull) takes 7 times as long (8 points,
    2026-12-21: 83 µs against 12 µs on a slow machine). Collinear points are left out of the hull."""
    xy = np.asarray(points, float)[:, :2]
    if len(xy) < 3:
        raise StateError(f"a support polygon needs at least 3 points, got {len(xy)}")
    ordered = sorted(xy.tolist())  # plain floats: no numpy scalars in the loops below

    def cross(o, a, b) -> float:
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lower: list = []
    for p in ordered:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 1e-12:
            lower.pop()
        lower.append(p)
    upper: list = []
    for p in reversed(ordered):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 1e-12:
            upper.pop()
        upper.append(p)
    hull = lower[:-1] + upper[:-1]
    if len(hull) < 3:
        raise StateError(f"the {len(xy)} contact points are collinear: no support polygon")
    return np.array(hull)


def polygon_centroid(polygon: np.ndarray) -> np.ndarray:
    """The area centroid (x, y) of a convex counter-clockwise polygon (the shoelace formula)."""
    xy = np.asarray(polygon, float)[:, :2]
    x, y = xy[:, 0], xy[:, 1]
    xn, yn = np.roll(x, -1), np.roll(y, -1)
    cross = x * yn - xn * y
    area = 0.5 * cross.sum()
    if not area > 0:
        raise StateError(f"a polygon of area {area:.3g} m² has no centroid (need counter-clockwise, non-degenerate)")
    return np.array([((x + xn) * cross).sum(), ((y + yn) * cross).sum()]) / (6.0 * area)


def distance_to_edge(point: np.ndarray, direction: np.ndarray, polygon: np.ndarray) -> float:
    """How far the boundary of ``polygon`` (convex, k x 2) is from ``point`` (inside it) along the
    horizontal ``direction`` [m]: the ray point + t d meets an edge at the smallest t ≥ 0."""
    d = np.asarray(direction, float)[:2]
    if not np.linalg.norm(d) > 0:
        raise ParameterError("distance_to_edge needs a non-zero direction")
    d = d / np.linalg.norm(d)
    px, py = float(point[0]), float(point[1])
    best = math.inf
    for (ax, ay), (bx, by) in _edges(polygon):
        ex, ey = bx - ax, by - ay
        den = d[0] * ey - d[1] * ex
        if abs(den) < 1e-12:  # the ray runs along this edge
            continue
        wx, wy = ax - px, ay - py
        t = (wx * ey - wy * ex) / den
        s = (wx * d[1] - wy * d[0]) / den
        if t >= 0.0 and -1e-12 <= s <= 1.0 + 1e-12:
            best = min(best, t)
    if not math.isfinite(best) or polygon_margin(np.asarray(point, float), polygon) < -1e-9:
        raise ParameterError(f"distance_to_edge: the point {np.round(point[:2], 4).tolist()} is outside the polygon")
    return best


def _edges(polygon: np.ndarray) -> list:
    """The polygon's edges as pairs of corners [x, y] (plain floats: ``tolist`` once, no numpy scalars)."""
    corners = np.asarray(polygon, float)[:, :2].tolist()
    return list(zip(corners, corners[1:] + corners[:1]))


def _nearest_on_boundary(px: float, py: float, edges) -> tuple[float, tuple[float, float]]:
    """The distance from (px, py) to a polygon's boundary and the nearest boundary point."""
    best, nearest = math.inf, (px, py)
    for (ax, ay), (bx, by) in edges:
        ex, ey = bx - ax, by - ay
        u = min(max(((px - ax) * ex + (py - ay) * ey) / (ex * ex + ey * ey), 0.0), 1.0)
        distance = math.hypot(px - ax - u * ex, py - ay - u * ey)
        if distance < best:
            best, nearest = distance, (ax + u * ex, ay + u * ey)
    return best, nearest


def polygon_margin(point: np.ndarray, polygon: np.ndarray) -> float:
    """Signed distance [m] from a point (x, y) to a convex counter-clockwise polygon's edge:
    positive inside, negative outside. (Plain floats: on 4 to 8 corners, numpy's per-call
    overhead made it 2.5 times slower, and the planner asks every control step.)"""
    px, py = float(point[0]), float(point[1])
    edges = _edges(polygon)
    inside = _inside_distance(px, py, edges)
    if inside >= 0:
        return inside
    return -_nearest_on_boundary(px, py, edges)[0]


def _inside_distance(px: float, py: float, edges) -> float:
    """The smallest signed distance from (px, py) to the edges' lines, > 0 on their left (inside)."""
    inside = math.inf
    for (ax, ay), (bx, by) in edges:
        ex, ey = bx - ax, by - ay
        inside = min(inside, (ex * (py - ay) - ey * (px - ax)) / math.hypot(ex, ey))
    return inside


def nearest_in_polygon(point: np.ndarray, polygon: np.ndarray) -> np.ndarray:
    """The point of a convex counter-clockwise polygon nearest to ``point`` (x, y): the point itself
    when inside, else its projection on the boundary."""
    px, py = float(point[0]), float(point[1])
    edges = _edges(polygon)
    if _inside_distance(px, py, edges) >= 0:
        return np.array([px, py])
    return np.array(_nearest_on_boundary(px, py, edges)[1])