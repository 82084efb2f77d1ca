"""When to step, which foot and where (thesis Eq. 61–64), for the stepping controller.

*When*: the CoP that would damp the momenta with small gains (Eq. 63–64, see
:func:`wbc.balance.damped_momentum_cop`) leaves the support polygon by more
than a margin. *Where* (the swing sole's centre goes there): by default the
capture point predicted at touchdown, ``horizon`` seconds ahead, with the CoP
held at the stance sole's point nearest it (the linear inverted pendulum's
ξ(T) = p + (ξ₀ − p) e^{ωT}, :meth:`StepPlanner.predicted_capture`), a little
further on; the thesis's foot placement, the same damped-momentum CoP with
large gains (``planner="momentum"``), and the instantaneous capture point of
Eq. 61 (``planner="capture_point"``) are the alternatives; all three are
logged. The Bezier path ends at the midpoint of the placement and the stance
sole, as the thesis's Sec. 7.1.2.2. A departure: the thesis's placement and
the instantaneous capture point both ignore that the CoM keeps diverging over
the stance sole until touchdown; with either, Talos legs fell at 150 and 200 N
forward in pybullet, where the predicted capture point stood (measured on Talos's
former mesh soles).

The swing foot is the one on the side the CoM moves to (a push to the left
steps the left foot); for a push mostly forward or backward, the less loaded
foot. The foothold is clipped to the leg's reach (``max_step`` forward and
backward of the stance foot, a lateral distance between ``min_width`` and
``max_width``), both along the stance sole's heading and across it, so that
the legs never cross, a turned robot's either.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from wbc.balance import (GRAVITY, capture_point, damped_momentum_cop, nearest_in_polygon, polygon_centroid,
                         polygon_margin, support_polygon)
from wbc.errors import ParameterError
from wbc.state import ModelState

PLANNERS = ("momentum", "capture_point", "predicted_capture")


@dataclass(frozen=True)
class PlannerGains:
    """Eq. 63–64's dampings [1/s] for *when* (small) and *where* (large), the trigger margin [m]
    (how far outside the support polygon the *when* CoP must be; negative, how near its edge: -0.01
    saved Talos legs' 150 N backward push on 2026-12-20, which stands with one step without it
    since), ``planner`` (where the foothold
    goes: ``"predicted_capture"``, ``"momentum"`` or ``"capture_point"``, see the module
    docstring), ``capture_margin`` [m] (how far past the predicted capture point; 0: the prediction
    holds the CoP where the controller asks for it, 1.5 cm inside the stance sole's edge, and so
    already lands 4 cm past a prediction with the CoP on the edge), the reach:
    ``max_step`` [m] along x from the stance sole, the soles' lateral distance in [``min_width``,
    ``max_width``] [m]; and ``lateral_threshold``: the swing foot follows the CoM's sideways
    velocity once it exceeds this fraction of the forward one (and 2 cm/s). ``angular_momentum``: the
    share of the centroidal angular momentum counted in the capture point
    (:func:`wbc.balance.capture_point`; 0, the default, is Eq. 61's; 1 counts all of it as a velocity
    the step must take out): measured on both robots, 6 s runs at 25 N steps (README), it left
    bent-knee HURON's forward survival at 125–200 N and cost Talos legs 225 N, so it is
    offered, not the default. ``max_step`` is
    0.48 m. It was 0.35 m, then 0.45 m: at 200 N forward HURON's capture point at touchdown was past
    the shorter step's reach (one-step bounds in the README). With the soles held (the stepping
    controller's ``contact_kp``), on the 2 N grid from 40 N (2026-12-22), bent-knee HURON stood every
    push forward to 224 N with 0.48 m, to 206 N with 0.45 m, and from 180 N to 204 N with 0.5 or
    0.55 m, whose longer plans the swing, at its hip's torque limit, lands further short of (a
    failed QP then held the last torques; with the soles' motion released, 222 N with 0.48 m, 226–232 N
    standing above 224 N)."""

    when_linear: float = 6.0
    when_angular: float = 2.0
    where_linear: float = 6.0
    where_angular: float = 2.0
    margin: float = 0.0
    planner: str = "predicted_capture"
    max_step: float = 0.48
    min_width: float = 0.15
    max_width: float = 0.35
    lateral_threshold: float = 0.1
    capture_margin: float = 0.0
    angular_momentum: float = 0.0

    def __post_init__(self) -> None:
        if self.planner not in PLANNERS:
            raise ParameterError(f"planner must be one of {PLANNERS}, got {self.planner!r}")
        if min(self.when_linear, self.when_angular, self.where_linear, self.where_angular) < 0:
            raise ParameterError("planner dampings must be >= 0")
        if not 0 < self.min_width <= self.max_width or not self.max_step > 0:
            raise ParameterError(f"bad reach: max_step={self.max_step}, widths {self.min_width}..{self.max_width}")


@dataclass(frozen=True)
class StepPlan:
    """A planned step: the swing and stance sides, the swing sole's start and target positions
    (sole frame origins, world), the stance sole's position, the new support's middle (the
    midpoint of the two sole centres after the step, x y) and the least lateral distance of the
    soles [m] (the present stance width, at least ``min_width``: the legs never cross)."""

    swing: str
    stance: str
    start: np.ndarray
    foothold: np.ndarray
    stance_position: np.ndarray
    midpoint: np.ndarray
    width: float


class StepPlanner:
    """Decides when, which foot and where from the state (:mod:`module docstring <.step_planner>`).
    ``horizon`` [s]: from the step's decision to touchdown, how far ahead the capture point is
    predicted; ``cop_margin`` [m]: how far inside the stance sole's edges the CoP is held until then.
    The stepping controller passes its lift-off ramp plus its swing's duration, and its sole margin."""

    def __init__(self, robot, gains: PlannerGains, horizon: float, cop_margin: float = 0.0) -> None:
        if not horizon > 0 or not cop_margin >= 0:
            raise ParameterError(f"the planner needs horizon > 0 and cop_margin >= 0, got {horizon}, {cop_margin}")
        self.robot, self.gains, self.horizon, self.cop_margin = robot, gains, float(horizon), float(cop_margin)
        self.sole_frames = {side: robot.frame_id(foot.sole_frame) for side, foot in robot.feet.items()}
        self.centre_offset = {side: foot.sole.centre for side, foot in robot.feet.items()}
        self._sole_corners: dict[tuple[str, float], np.ndarray] = {}
        self._cops: tuple = ()  # (state, step, cops): the CoPs computed once per state update
        self._polygons_at: tuple = ()  # (state, step) the polygons below were computed at
        self._polygons: dict = {}

    def cops(self, state: ModelState) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The *when* CoP, the *where* CoP and the capture point (x, y)."""
        if self._cops and self._cops[0] is state and self._cops[1] == state.step:
            return self._cops[2]
        g = self.gains
        when = damped_momentum_cop(state.com, state.momentum, state.mass, g.when_linear, g.when_angular)
        where = damped_momentum_cop(state.com, state.momentum, state.mass, g.where_linear, g.where_angular)
        angular = g.angular_momentum * state.momentum[3:] if g.angular_momentum else None
        cops = when, where, capture_point(state.com, state.com_velocity, angular_momentum=angular, mass=state.mass)
        self._cops = (state, state.step, cops)
        return cops

    def polygon(self, state: ModelState, sides, margin: float = 0.0) -> np.ndarray:
        """The support polygon of the soles on ``sides``, each sole shrunk by ``margin`` [m] (computed
        once per state update: the controller and the planner ask for the same ones)."""
        key = (tuple(sides), margin)
        if self._polygons_at != (state, state.step):
            self._polygons_at, self._polygons = (state, state.step), {}
        polygon = self._polygons.get(key)
        if polygon is None:
            corners = []
            for side in sides:
                placement = state.frame_placement(self.sole_frames[side])
                corners.append(self._corners(side, margin) @ placement.rotation.T + placement.translation)
            if len(corners) == 1 and placement.rotation[2, 2] > 0:  # one sole facing down: its rectangle,
                polygon = corners[0][::-1, :2]  # counter-clockwise, is its own hull (no hull to compute)
            else:
                polygon = support_polygon(np.vstack(corners))
            self._polygons[key] = polygon
        return polygon

    def _corners(self, side: str, margin: float) -> np.ndarray:
        """A sole's corners (4 x 3, sole frame), shrunk by ``margin``, computed once."""
        key = (side, margin)
        corners = self._sole_corners.get(key)
        if corners is None:
            corners = self._sole_corners[key] = self.robot.foot(side).sole.shrunk(margin).corners()
        return corners

    def support_middle(self, state: ModelState) -> np.ndarray:
        """The middle of the double support (x, y): its polygon's area centroid."""
        return polygon_centroid(self.polygon(state, list(self.sole_frames)))

    def polygon_after(self, state: ModelState, plan: StepPlan, margin: float = 0.0) -> np.ndarray:
        """The support polygon once ``plan`` has landed: the stance sole where it is and the swing sole at
        the foothold with its present orientation, each shrunk by ``margin``."""
        corners = []
        for side, origin in ((plan.stance, None), (plan.swing, plan.foothold)):
            placement = state.frame_placement(self.sole_frames[side])
            corners.append(self._corners(side, margin) @ placement.rotation.T
                           + (placement.translation if origin is None else origin))
        return support_polygon(np.vstack(corners))

    def step_helps(self, state: ModelState, plan: StepPlan, margin: float = 0.0) -> bool:
        """Whether the step brings the support nearer the capture point predicted at its touchdown than
        the present support is: a trailing foot that cannot move towards it (a lateral push past the
        leading foot, which the legs may not cross) only takes weight off the support."""
        _, _, capture = self.cops(state)
        predicted = self.predicted_capture(state, plan.stance, capture, self.horizon)
        now = polygon_margin(predicted, self.polygon(state, list(self.sole_frames), margin))
        return polygon_margin(predicted, self.polygon_after(state, plan, margin)) > now + 1e-3

    def worth_stepping(self, state: ModelState, plan: StepPlan, margin: float = 0.0) -> bool:
        """Whether to take ``plan`` from double support: if the capture point is outside the support
        already (the linear inverted pendulum cannot stop there, a step is the only way), or if the
        step captures the pendulum, the capture point predicted at touchdown (``capture_margin``
        further on included) inside the support after the step; soles shrunk by ``margin``.
        Sideways, with the CoM between the feet, the pendulum diverges over the stance sole all
        through the swing, and the standing controller on both feet, rocking them and spinning
        the trunk, saves what one step cannot."""
        _, _, capture = self.cops(state)
        if polygon_margin(capture, self.polygon(state, list(self.sole_frames), margin)) < 0:
            return True
        predicted = self.predicted_capture(state, plan.stance, capture, self.horizon)
        return polygon_margin(predicted, self.polygon_after(state, plan, margin)) >= 0

    def should_step(self, state: ModelState, sides) -> tuple[bool, float]:
        """Whether the *when* CoP is outside the support polygon by more than the margin, and its margin [m]."""
        when, _, _ = self.cops(state)
        margin = polygon_margin(when, self.polygon(state, sides))
        return margin < -self.gains.margin, margin

    def plan(self, state: ModelState, loads: dict[str, float], swing: str | None = None) -> StepPlan:
        """The step to take now; ``loads`` are the feet's measured normal forces [N]; ``swing`` imposes
        the swing foot (the trailing foot of a second step)."""
        velocity = state.com_velocity
        if swing is not None:
            if swing not in self.sole_frames:
                raise ParameterError(f"no foot {swing!r}; feet are {sorted(self.sole_frames)}")
        elif abs(velocity[1]) > self.gains.lateral_threshold * max(abs(velocity[0]), 1e-9) and abs(velocity[1]) > 0.02:
            swing = "left" if velocity[1] > 0 else "right"
        else:
            swing = min(loads, key=loads.get)
        stance = next(side for side in self.robot.feet if side != swing)
        position = {side: state.frame_placement(fid).translation.copy() for side, fid in self.sole_frames.items()}
        _, lateral = self._heading_axes(state, stance, position[swing][:2] - position[stance][:2])
        width = max(self.gains.min_width, (1.0 if swing == "left" else -1.0) * lateral)
        foothold, midpoint = self.foothold(state, swing, stance, width, self.horizon)
        return StepPlan(swing, stance, position[swing], foothold, position[stance], midpoint, width)

    def foothold(self, state: ModelState, swing: str, stance: str, width: float, remaining: float):
        """The swing sole's target (its frame origin, world) and the new support's middle (x, y), for a
        touchdown ``remaining`` seconds from now, the soles at least ``width`` apart laterally."""
        g = self.gains
        _, where, capture = self.cops(state)
        stance_position = state.frame_placement(self.sole_frames[stance]).translation
        stance_centre = self.sole_centre(state, stance)
        if g.planner == "capture_point":
            centre = capture
        elif g.planner == "momentum":
            centre = where
        else:
            centre = self.predicted_capture(state, stance, capture, remaining)
        # the reach along the stance sole's heading and across it (world x and y while it faces x)
        forward, lateral = self._heading_axes(state, stance, centre[:2] - stance_centre[:2])
        forward = min(max(forward, -g.max_step), g.max_step)
        side = 1.0 if swing == "left" else -1.0
        lateral = side * min(max(side * lateral, width), max(width, g.max_width))
        c, s = self._heading(state, stance)
        centre = stance_centre[:2] + np.array([c * forward - s * lateral, s * forward + c * lateral])
        foothold = np.array([centre[0], centre[1], 0.0]) - self._centre(state, swing)
        foothold[2] = stance_position[2]
        return foothold, 0.5 * (centre + stance_centre[:2])

    def predicted_capture(self, state: ModelState, stance: str, capture: np.ndarray, remaining: float) -> np.ndarray:
        """The capture point at touchdown, ``remaining`` seconds from now, with the CoP held on the stance sole
        (shrunk by ``cop_margin``, as the stepping controller asks for it) at the point nearest the capture
        point (the linear inverted pendulum: ξ(T) = p + (ξ₀ − p) e^{ωT}), moved ``capture_margin`` further
        along the way it goes."""
        cop = nearest_in_polygon(capture, self.polygon(state, [stance], self.cop_margin))
        omega = np.sqrt(GRAVITY / state.com[2])
        predicted = cop + (capture - cop) * np.exp(omega * max(remaining, 0.0))
        direction = predicted - cop
        norm = np.linalg.norm(direction)
        return predicted + (self.gains.capture_margin * direction / norm if norm > 1e-9 else 0.0)

    def _heading(self, state: ModelState, side: str) -> tuple[float, float]:
        """cos and sin of a sole's heading (its x axis's direction on the ground)."""
        rotation = state.frame_placement(self.sole_frames[side]).rotation
        yaw = math.atan2(rotation[1, 0], rotation[0, 0])
        return math.cos(yaw), math.sin(yaw)

    def _heading_axes(self, state: ModelState, side: str, offset: np.ndarray) -> tuple[float, float]:
        """A ground offset (world x y) along a sole's heading and to its left."""
        c, s = self._heading(state, side)
        return c * offset[0] + s * offset[1], -s * offset[0] + c * offset[1]

    def _centre(self, state: ModelState, side: str) -> np.ndarray:
        """The sole centre's offset from the sole frame origin, world axes."""
        return state.frame_placement(self.sole_frames[side]).rotation @ self.centre_offset[side]

    def sole_centre(self, state: ModelState, side: str) -> np.ndarray:
        """The centre of a sole's rectangle (world)."""
        return state.frame_placement(self.sole_frames[side]).translation + self._centre(state, side)
