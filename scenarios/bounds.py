"""The linear inverted pendulum's bounds that the largest pushes are measured against.

Standing, the ankle strategy (issue 11): :func:`ankle_bound_ns`, m ω d with the push an impulse on
the CoM, and :func:`push_bound_ns`, the same pendulum given the push as it is applied (its height
and duration). Stepping, one step (issue 10): :func:`step_bound_ns`, the pendulum's capture point
under the stepping controller's timing, reach and CoP in any horizontal direction, and
:func:`step_push_bound_ns`, the same for the push as applied. Each from the robot's nominal
stance; the push as applied scales the impulse bounds by :func:`wbc.balance.applied_push_factor`.
"""

from __future__ import annotations

import functools
import math

import numpy as np

import robots
from wbc import ModelState
from wbc.balance import (GRAVITY, applied_push_factor, distance_to_edge, nearest_in_polygon, polygon_margin,
                         support_polygon)
from wbc.errors import ParameterError
from wbc.sim.pybullet_sim import hip_height

#: what :func:`scenario_bounds` returns, in words
BOUND_NAMES = {"ankle_bound_ns": "the LIPM ankle bound (an impulse on the CoM)",
               "push_bound_ns": "the ankle bound for the push as applied",
               "step_bound_ns": "the LIPM one-step bound (an impulse on the CoM)",
               "step_push_bound_ns": "the one-step bound for the push as applied"}


@functools.lru_cache(maxsize=None)
def _nominal(robot_name: str) -> tuple:
    """A robot and its state in the nominal stance, at rest (once per robot)."""
    robot = robots.load(robot_name)
    return robot, ModelState(robot).update(robot.nominal_configuration(), np.zeros(robot.nv))


def _stance(robot_name: str) -> tuple[float, np.ndarray, np.ndarray, float]:
    """Mass, CoM, support polygon and the height of the hip-pitch axis above the ground, of a
    robot's nominal stance."""
    robot, state = _nominal(robot_name)
    q = robot.nominal_configuration()
    return robot.mass, state.com.copy(), support_polygon(robot.sole_corners(q)[:, :2]), float(q[2] + hip_height(robot))


def ankle_bound_ns(robot_name: str, direction_deg: float) -> float:
    """m ω d [N s]: the largest impulse the linear inverted pendulum absorbs with its CoP at the
    support's edge, d the distance from the CoM's ground point to that edge along the push, in the
    robot's nominal stance (the push taken as an impulse on the CoM, its moment left out)."""
    mass, com, polygon, _ = _stance(robot_name)
    angle = math.radians(direction_deg)
    d = distance_to_edge(com[:2], np.array([math.cos(angle), math.sin(angle)]), polygon)
    return float(mass * math.sqrt(GRAVITY / com[2]) * d)


def push_bound_ns(robot_name: str, direction_deg: float, height: float, duration: float) -> float:
    """The largest impulse F T [N s] of a constant push of ``duration`` T, ``height`` above the
    hip-pitch axis (as the simulator applies it), that a body holding no angular momentum about its
    CoM absorbs with its CoP at the support's edge from the push's start: :func:`ankle_bound_ns`
    times :func:`wbc.balance.applied_push_factor` (HURON, 0.1 m and 0.1 s: 0.72)."""
    _, com, _, hip = _stance(robot_name)
    return float(ankle_bound_ns(robot_name, direction_deg) * applied_push_factor(com[2], hip + height, duration))


def step_bound_ns(robot_name: str, direction_deg: float, gains=None) -> float:
    """The largest impulse [N s] on the CoM, along ``direction_deg``, that the linear inverted
    pendulum captures with one step of the stepping controller, every smaller one captured too.

    From the nominal stance, at rest: the step is decided at once and lands T = ``lift_ramp +
    step_duration`` later; until then the CoP is the stance sole's point nearest the capture point
    ξ₀ (the sole shrunk by ``sole_margin``, as the controller asks for it), which stays the nearest
    while ξ runs away from it, so ξ(T) = p + (ξ₀ − p) e^{ωT} (Eq. 61's capture point); the step
    captures if some foothold within the planner's reach (``max_step`` along the stance sole's
    heading, ``max_width`` across, at least the present stance width, the legs never crossing) puts
    ξ(T) inside the new support polygon, both soles shrunk by ``sole_margin``: the best foothold, not
    the one the planner's ``planner`` and ``capture_margin`` choose, as a bound should. The swing
    foot is the planner's (:meth:`~scenarios.controllers.step_planner.StepPlanner.plan`, its 2 cm/s
    floor left out: the push is an impulse): the one on the push's side, or for a push along x
    either (the larger bound). Along the robot's axes this is :func:`wbc.balance.capturable_impulse`
    with the CoP on the stance sole's edge and ξ(T) on the new sole's far edge. Off them the lateral
    reach binds: the CoM, between the feet, runs sideways off the stance sole while the swing lasts
    (bent-knee HURON: 36.1 N s forward, 16.0 N s at 22.5° from it). To a side the CoM starts beyond
    the stance sole's inner edge, so one step from double support captures less than the ankle bound of both feet
    (bent-knee HURON 6.1 against 17.8 N s): the bound says not to step, as the planner decides
    (:meth:`~scenarios.controllers.step_planner.StepPlanner.worth_stepping`). ``gains``:
    :class:`~scenarios.controllers.stepping.SteppingGains` (its defaults when None)."""
    from .controllers.stepping import SteppingGains

    g = gains or SteppingGains()
    mass, com, _, _ = _stance(robot_name)
    omega = math.sqrt(GRAVITY / com[2])
    angle = math.radians(direction_deg)
    push = np.array([math.cos(angle), math.sin(angle)])
    growth = math.exp(omega * (g.lift_ramp + g.step_duration))
    soles = _shrunk_soles(robot_name, g.sole_margin)
    best = 0.0
    for swing in _swing_feet(push, g.planner):
        stance = next(side for side in soles if side != swing)
        support = _one_step_support(soles, swing, stance, g.planner)

        def captured(impulse: float) -> bool:
            xi0 = com[:2] + impulse / (mass * omega) * push
            p = nearest_in_polygon(xi0, soles[stance][1])
            return polygon_margin(p + (xi0 - p) * growth, support) >= 0

        best = max(best, _first_failure(captured, 10.0 * mass * omega))  # 10 m of capture point: beyond any reach
    return best


def _swing_feet(push: np.ndarray, planner) -> list[str]:
    """The feet the planner may step with for a push along ``push`` (x y) from rest: the foot on the
    push's side once its sideways part exceeds ``lateral_threshold`` of its forward part
    (:meth:`~scenarios.controllers.step_planner.StepPlanner.plan`), else either."""
    if abs(push[1]) > max(planner.lateral_threshold * abs(push[0]), 1e-9):
        return ["left" if push[1] > 0 else "right"]
    return ["left", "right"]


def _shrunk_soles(robot_name: str, margin: float) -> dict:
    """Each sole in the nominal stance, shrunk by ``margin``: its centre (x y), its polygon
    (counter-clockwise, x y), its corners' offsets from its centre and its heading (cos, sin)."""
    robot, state = _nominal(robot_name)
    out = {}
    for side, foot in robot.feet.items():
        placement = state.frame_placement(robot.frame_id(foot.sole_frame))
        corners = foot.sole.shrunk(margin).corners() @ placement.rotation.T + placement.translation
        centre = placement.translation + placement.rotation @ foot.sole.centre
        heading = placement.rotation[:2, 0] / np.linalg.norm(placement.rotation[:2, 0])
        out[side] = (centre[:2], support_polygon(corners), corners[:, :2] - centre[:2], heading)
    return out


def _one_step_support(soles: dict, swing: str, stance: str, planner) -> np.ndarray:
    """Where one step of ``swing`` can put the support: the convex hull (x y) of the stance sole and
    the swing sole swept over the planner's reach (its centre within ``max_step`` along the stance
    sole's heading, and across it between the present width, at least ``min_width``, and
    ``max_width`` on its own side: the legs never cross). A point is inside the support after some
    step if and only if it is inside this hull (a point of it is a convex combination of a stance
    point and a swing sole point at one foothold)."""
    centre, polygon, _, heading = soles[stance]
    swing_centre, _, corners, _ = soles[swing]
    across = np.array([-heading[1], heading[0]])
    side = 1.0 if float((swing_centre - centre) @ across) > 0 else -1.0
    width = max(planner.min_width, side * float((swing_centre - centre) @ across))
    reach = [centre + forward * heading + side * lateral * across
             for forward in (-planner.max_step, planner.max_step) for lateral in (width, max(width, planner.max_width))]
    return support_polygon(np.vstack([polygon] + [corners + foothold for foothold in reach]))


def _first_failure(holds, high: float, step: float = 0.05, tolerance: float = 1e-9) -> float:
    """The least x ≥ 0 where ``holds(x)`` first turns false, scanning by ``step`` from 0 and bisecting
    the last bracket (0 if it fails at 0, ``high`` if it never fails below it)."""
    if not holds(0.0):
        return 0.0
    low = 0.0
    while low < high:
        upper = min(low + step, high)
        if not holds(upper):
            while upper - low > tolerance:
                middle = 0.5 * (low + upper)
                low, upper = (middle, upper) if holds(middle) else (low, middle)
            return low
        low = upper
    return high


def step_push_bound_ns(robot_name: str, direction_deg: float, height: float, duration: float, gains=None) -> float:
    """:func:`step_bound_ns` for the push as applied, ``height`` above the hip-pitch axis for
    ``duration`` [s]: times :func:`wbc.balance.applied_push_factor`, the pendulum's capture point
    at touchdown with the push's moment and its duration, the CoP at the stance edge from the push's
    start (the step landing after the push has ended). Along the robot's axes exact for the pendulum;
    off them an approximation, since the factor is derived with the CoP fixed while the push acts,
    and the stance sole's point nearest the capture point moves then."""
    from .controllers.stepping import SteppingGains

    g = gains or SteppingGains()
    if duration > g.lift_ramp + g.step_duration:
        raise ParameterError(f"the push ({duration:g} s) outlasts the step ({g.lift_ramp + g.step_duration:g} s "
                             "from decision to touchdown): no one-step bound for it")
    _, com, _, hip = _stance(robot_name)
    return float(step_bound_ns(robot_name, direction_deg, g) * applied_push_factor(com[2], hip + height, duration))


def scenario_bounds(scenario) -> tuple[dict[str, float], str | None]:
    """The bounds [N s] for a one-push scenario's push on a named robot (its direction, height above
    the hip and duration): ``ankle_bound_ns`` and ``push_bound_ns``; for the stepping controller,
    ``step_bound_ns`` and ``step_push_bound_ns`` with its gains too. With them, why a bound is
    missing (None when none is): a user's own robot description, a push at a body's point (no height
    above the hip) or not horizontal, a push longer than the step."""
    push = scenario.pushes[0]
    force = np.asarray(push.force, float)
    if not isinstance(scenario.robot, str):
        return {}, "no bounds for a robot description (they are for the named robots' nominal stances)"
    if push.body is not None or push.point is not None:
        return {}, "no bounds for a push at a body's point (they take the push's height above the hip)"
    if abs(force[2]) > 1e-9 * np.linalg.norm(force) or not np.linalg.norm(force[:2]) > 0:
        return {}, "no bounds for a push that is not horizontal"
    direction = math.degrees(math.atan2(force[1], force[0]))
    out = {"ankle_bound_ns": ankle_bound_ns(scenario.robot, direction),
           "push_bound_ns": push_bound_ns(scenario.robot, direction, push.height, push.duration)}
    if scenario.controller != "stepping":
        return out, None
    try:
        out["step_bound_ns"] = step_bound_ns(scenario.robot, direction, scenario.stepping)
        out["step_push_bound_ns"] = step_push_bound_ns(scenario.robot, direction, push.height, push.duration,
                                                       scenario.stepping)
    except ParameterError as error:  # a push longer than the step
        return out, f"no one-step bound: {error}"
    if out["step_bound_ns"] < out["ankle_bound_ns"]:
        return out, ("the pendulum's one step from double support captures less than its feet do "
                     "(it would stand; off the robot's axes the controller may step, and more than once)")
    return out, None
