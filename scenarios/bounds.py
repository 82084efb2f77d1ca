"""The linear inverted pendulum's bounds that the largest pushes are measured against.

Standing, the ankle strategy (issue 11): :func:`ankle_bound_ns`, m ω d with the push an impulse on
the CoM, and :func:`push_bound_ns`, the same pendulum given the push as it is applied (its height
and duration). Stepping, one step (issue 10): :func:`step_bound_ns`, :func:`wbc.balance.capturable_impulse`
for the stepping controller's timing and reach, and :func:`step_push_bound_ns`, the same for the
push as applied. Each from the robot's nominal stance; the push as applied scales the impulse
bounds by :func:`wbc.balance.applied_push_factor`.
"""

from __future__ import annotations

import functools
import math

import numpy as np

import robots
from wbc import ModelState
from wbc.balance import GRAVITY, applied_push_factor, capturable_impulse, distance_to_edge, support_polygon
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


def _soles(robot_name: str) -> dict:
    """Each sole's frame origin (world) and rectangle in the robot's nominal stance."""
    robot, state = _nominal(robot_name)
    return {side: (state.frame_placement(robot.frame_id(foot.sole_frame)).translation.copy(), foot.sole)
            for side, foot in robot.feet.items()}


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


def _axis(direction_deg: float) -> int:
    """The push's principal direction: 0 forward, 1 left, 2 backward, 3 right."""
    quarter = (direction_deg % 360.0) / 90.0
    if abs(quarter - round(quarter)) > 1e-9:
        raise ParameterError(f"the one-step bound is for pushes along the robot's axes (0, 90, 180, 270 deg), "
                             f"got {direction_deg:g} deg")
    return int(round(quarter)) % 4


def step_bound_ns(robot_name: str, direction_deg: float, gains=None) -> float:
    """The largest impulse [N s] the linear inverted pendulum captures with one step of the stepping
    controller (:func:`wbc.balance.capturable_impulse`): the step lands ``lift_ramp + step_duration``
    after the push (decided at once), as far as the planner reaches (``max_step`` along x,
    ``max_width`` between the soles across), the CoP until then on the stance sole's edge along the
    push and the capture point at touchdown at the new sole's far edge, both ``sole_margin`` in; the
    nominal stance, the push an impulse on the CoM. Forward and backward either foot steps; to a side,
    the foot on that side. Sideways the CoM starts beyond the stance sole's inner edge, between the
    feet, so the one step from double support captures less than the ankle bound of both feet
    (bent-knee HURON 6.1 against 17.8 N s): the bound says not to step, as the planner decides
    (:meth:`~scenarios.controllers.step_planner.StepPlanner.worth_stepping`). ``gains``:
    :class:`~scenarios.controllers.stepping.SteppingGains` (its defaults when None)."""
    from .controllers.stepping import SteppingGains

    g = gains or SteppingGains()
    axis = _axis(direction_deg)
    mass, com, _, _ = _stance(robot_name)
    origin, sole = _soles(robot_name)["right" if axis == 1 else "left"]  # a push to the left steps the left foot
    sign = 1.0 if axis in (0, 1) else -1.0  # positions along the push
    if axis in (0, 2):
        centre = origin[0] + (sole.front - sole.back) / 2
        half = (sole.front + sole.back) / 2
        com_x, reach = com[0], g.planner.max_step
    else:
        centre, half, com_x, reach = origin[1], sole.half_width, com[1], g.planner.max_width
    edge = sign * centre + half - g.sole_margin
    new_edge = sign * centre + reach + half - g.sole_margin
    return float(capturable_impulse(mass, com[2], sign * com_x, edge, new_edge, g.lift_ramp + g.step_duration))


def step_push_bound_ns(robot_name: str, direction_deg: float, height: float, duration: float, gains=None) -> float:
    """:func:`step_bound_ns` for the push as applied, ``height`` above the hip-pitch axis for
    ``duration`` [s]: times :func:`wbc.balance.applied_push_factor`, the pendulum's capture point
    at touchdown with the push's moment and its duration, the CoP at the stance edge from the push's
    start (the step landing after the push has ended)."""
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
    along the robot's axes, ``step_bound_ns`` and ``step_push_bound_ns`` with its gains too. With
    them, why a bound is missing (None when none is): a user's own robot description, a push at a
    body's point (no height above the hip) or not horizontal, a push off the axes or longer than the
    step."""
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
    except ParameterError as error:  # off the axes, or a push longer than the step
        return out, f"no one-step bound: {error}"
    if out["step_bound_ns"] < out["ankle_bound_ns"]:
        return out, "the one step from double support captures less than the feet do (the bound says not to step)"
    return out, None
