"""Stepping push recovery (thesis Ch. 7): when and where to step, the Bezier CoM and Gaussian swing
references, and the QP of Eq. 65–71 over contacts that come and go.

Status (robust maxima on a 2 N grid from 40 N, 3 s after the push, 2026-12-22; the README's
stepping section has the one-step bounds beside them): on bent-knee HURON every push up to 222 N
forward stands (standing alone, Table 3, falls at 136 N; the issue asks for 225 N, which stands, as
do 226–232 N, while 224 N falls) and up to 126 N backward (77 N); on Talos legs up to 232 N forward (160 N). What stops HURON: in single support the
QP's contact forces put the centroidal moment pivot behind the stance ankle (logged as
``qp_cmp_x``) to carry the swing leg, 40 % of HURON's mass, with nothing above the pelvis to take
its angular momentum. Sideways it steps only where a step captures the
pendulum and otherwise survives what the standing controller does; a second push of 40 N during
the swing is absorbed within the step, ones of 60 and 80 N only at some times.

The controller is a sequence of phases with explicit transitions:

* :class:`Standing`: the standing controller (:class:`.StandingPushRecovery`, :func:`stepping_standing_gains`) is in
  charge; every step the planner checks whether the *when* CoP left the support polygon
  (:mod:`.step_planner`). If it did, the step is planned and the swing starts.
* :class:`Swing`: the swing sole's contact is ramped out (``lift_ramp``) and removed; the CoM is
  driven through the capture point with the CoP at the stance sole's point nearest it (or, with
  ``single_support_com="bezier"``, along the quadratic Bezier path of
  :class:`wbc.trajectories.BezierCom`), and the swing sole follows the Gaussian swing to the
  foothold (:class:`wbc.trajectories.GaussianSwing`), re-planned in the first half of the swing.
  Touchdown is the swing foot's measured normal force rising above ``touchdown_force`` after
  ``touchdown_window`` of the swing, with the sole within ``touchdown_height`` of the ground (in
  the air the ankle sensor reads the foot's own inertia, 30 N on Talos in a fast swing): early
  touchdown is accepted where it happens; if the foot has not landed when the swing ends, its
  reference keeps descending at ``descend_speed`` until it does.
* :class:`Landing`: the swing foot's contact is added with a force ramp (``touchdown_ramp``),
  the CoP is asked to bring the capture point to the new support's middle, and once the CoM has
  slowed below ``settle_speed`` (or after ``settle_time``) a new standing controller takes over
  at the new footholds, its home posture the current one and its CoM reference re-centred over
  the new support. If the capture point is outside the new support and moving the trailing foot
  helps (:meth:`.StepPlanner.step_helps`), the trailing foot steps.

The stepping QP is Eq. 65–71 as a weighted QP of the library's tasks over (q̈, F), the torques
following from the dynamics: w₁‖L̇_des − L̇‖² with L̇_des = m(k_L(c_r − c) + d_L(ċ_r − ċ) + c̈_r)
(Eq. 66–67; the capture-point reference sets c_r, ċ_r to the present CoM and c̈_r = ω²(c − p)), w₂‖Ḣ_des − Ḣ‖² with Ḣ_des = −d_H H (Eq. 69 is d_H = 0), w₃‖θ̈_des − θ̈‖² with θ̈_des
from a PD on the joints (Eq. 71); contact, dynamics and friction (the soles' wrench cones,
Eq. 65), torque and joint limits. The swing leg: the thesis gives its joints references from inverse kinematics
(``swing="ik"``, :mod:`.swing_ik`); the default tracks the swing sole with a frame task in the
same QP instead (what TSID users do), so that the swing foot's error is a task error the QP
trades openly against the others. Departures, each written in :class:`SteppingGains`; among
them the soles' contacts pulled back to where they began (``contact_kp``), and the trunk's
orientation held by a frame task, because Ḣ_des alone fixes no angle (the same reason as the
standing controller's trunk feedback).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, field, replace

import numpy as np
import pinocchio as pin

from robots import Robot
from tasks import (AngularMomentumTask, AsTask, ForceRegularizationTask, FrameOrientationTask, FrameTask, JointPositionLimits,
                   LinearMomentumTask, PlanarContact, PostureTask, TorqueLimits)
from wbc import PD, HierarchicalQP, ModelState, Stack, WeightedQP
from wbc.controller import Controller, Measurement, StepInfo
from wbc.balance import GRAVITY, centroidal_moment_pivot, ground_reaction, nearest_in_polygon, polygon_margin
from wbc.errors import ParameterError
from wbc.solvers.base import failure_policy
from wbc.trajectories import BezierCom, GaussianSwing

from .standing import STANDING_LOG, StandingGains, StandingPushRecovery
from .step_planner import PlannerGains, StepPlan, StepPlanner
from .swing_ik import SwingLegIK

SINGLE_SUPPORT_COM = ("capture", "hold", "bezier")
SWING_MODES = ("frame", "ik")
LATE_DEPTH = 0.03  # m: how much further down a late swing reference goes
PHASES = {"standing": 0, "swing": 1, "landing": 2}  # the log's phase codes (step_metrics.PHASE_NAMES names them)
STANDING_SOLVER = "hqp"  # the standing phases' solver (a cascade: the momentum level above the posture)
ZERO3 = np.zeros(3)
NAN3 = np.full(3, np.nan)


def stepping_standing_gains() -> StandingGains:
    """The stepping controller's standing phases: the default standing controller's capture law with
    the angular momentum on x (:meth:`StandingGains.momentum_capture`), with the thesis's lateral
    PD on y at the posture's level (``lateral="pd"``) in place of its lateral capture law. A departure
    from the thesis, whose Ch. 7 stands with its Table 3 controller between steps. Measured on
    2026-12-21 (``wbc maxpush``, 6.25 N grid, 2 N at the edge, 3 s after the push; and 6 s runs 25 N
    apart), robust maxima, these against Table 3 against the whole default:

    * bent-knee HURON forward 212.5 N against 185.25 N against 193.5 N;
    * HURON backward 106.25 N against 68.5 N (Table 3's feet rocked at 68.75 N and it fell at the
      rebound, where 75–118.75 N stepped and stood) against 108.25 N;
    * Talos legs forward 229 N against 225 N against 254 N.

    The whole default's lateral law steps sideways where Table 3 stands and falls (HURON from 100 N
    to the left, Talos legs at 225 and 250 N); with the PD on y HURON stands 100 and 125 N to the
    left without a step as with Table 3, and Talos legs 125–225 N, falling at 250 N (Table 3 stands
    there). A failed QP is solved again with the soles' motion released, as in the default and in
    the stepping QP (:class:`SteppingGains`'s ``on_failure``)."""
    return replace(StandingGains.momentum_capture(), lateral="pd")


@dataclass(frozen=True)
class SteppingGains:
    """The stepping controller's parameters, thesis values where it gives them.

    Timing [s]: ``step_duration`` (T, the swing), ``lift_ramp`` and ``touchdown_ramp`` (the force
    ramps at lift-off and touchdown), ``settle_time`` (the most double support lasts before the
    standing controller returns), ``touchdown_window`` (the fraction of T after which a contact
    counts as touchdown). ``swing_height`` [m]: the bump; 0.05 m where the thesis has 0.10 m,
    because on HURON's 100 N m hips the 0.10 m bump in 0.3 s saturated the stance hip pitch
    and tipped the trunk (bent-knee HURON, 150 N forward: falls with 0.10 m, stands with 0.05 m).
    ``swing_width``: the Gaussian's σ as a fraction of T (the thesis gives none; at the defaults,
    T = 0.3 s and a 0.05 m bump, σ = T/4 asks for a peak vertical acceleration of 10 m/s² where
    T/6 asks for 20, and meets the ground descending at 0.21 m/s).
    ``touchdown_depth`` [m]: the swing reference ends this far below the foothold, so that the
    sole meets the ground while still descending (ending on it, the foot hovered a few mm above
    the ground on its tracking error and touchdown came late or never).
    ``touchdown_force`` [N], ``touchdown_height`` [m] (the sole must be this near the ground as
    well); late, the reference descends at ``descend_speed`` [m/s] for at most 3 cm more, and
    ``late_touchdown`` [s] after the swing's end any measured contact counts. Double support lasts
    at least ``touchdown_ramp`` + ``settle_min`` [s], until the CoM is slower than ``settle_speed``
    [m/s] (or ``settle_time`` has passed).
    QP (Eq. 65–71): ``com_kp`` [1/s²] (k_L; d_L critically damped), ``angular_damping`` [1/s]
    (d_H; 0 is Eq. 69's Ḣ_des = 0), ``posture_kp`` (K_p of Eq. 71, K_d critically damped),
    ``swing_kp`` (the swing sole's frame task), ``trunk_kp`` (the trunk's orientation), weights
    ``w_linear`` (L̇_x, L̇_y), ``w_height`` (L̇_z), ``w_angular``, ``w_posture``, ``w_swing``,
    ``w_trunk``, ``w_force``; ``sole_margin`` [m], how far the CoP keeps from the soles' edges.
    ``w_height`` is 1 where it was 10: HURON's legs are 40 % of its mass each, and lifting the
    swing sole 5 cm raises the CoM 2 cm; holding the CoM height at weight 10 pulled the swing sole
    down (at 175 N forward it reached 1.7 cm of its 5 cm bump, touched down at 70 % of the swing
    and 9 cm short, and the robot fell). ``swing_height_weight``: the swing sole's z row weighs this
    many times ``w_swing`` (per-row weights of :meth:`wbc.Stack.add`): a sole that lags along x
    catches up, one that scuffs the ground lands early and short. ``w_limits``: the joint position
    limits as a task of this weight at the top level (:class:`tasks.AsTask`, a slack per row) rather
    than a hard constraint (``None``): hard, a swing hip roll reaching its stop at speed made the QP
    infeasible (stopping it needed a negative normal force under the stance sole), the torques were
    held and the robot fell (bent-knee HURON, 225 N). The README's stepping section measures the
    three. ``contact_kp`` [1/s²]: the soles' contacts pulled back to where each began, critically
    damped (:class:`tasks.contact.RigidContact`'s hold, TSID's contact gains); ``None`` is Eq. 65.
    A departure from Eq. 65, under which a sole counted as a contact keeps whatever velocity it
    has: a trailing sole lifted 4 cm by the landing foot's impact stayed in the air, turning, while
    the QP counted its force (bent-knee HURON, 225 N forward: half a second, 40°, and a fall
    sideways). Measured on 2026-12-22 after the push-timing fix (robust maxima on a 2 N grid from
    40 N, 3 s after the push, the planner's reach then 0.45 m; Eq. 65's beside): bent-knee HURON
    forward 206 N (192 N), backward 108 N (100 N), Talos legs forward 230 N (230 N). Before that
    fix and the controller's two of that day, on a 6.25 N grid from 125 N, it had given 189.5 N
    forward against Eq. 65's 212.5 N (and 221.25 N on the grid from 40 N). The hold's pull on a sole tipping on its edge can leave
    the QP infeasible (at 193.75 N then, 64 control steps held the last torques and the trailing
    foot kicked up 18 cm); 20 or 40 did worse forward then (191.5, 212.5 N on that grid).
    ``solver``: ``"weighted"`` (Eq. 65's one weighted QP) or ``"hqp"`` (the linear momentum and
    the trunk a level above the angular momentum, the swing, the posture and the regularisation).
    ``single_support_com``, the CoM reference from lift-off to the standing controller's return:
    ``"capture"`` (default) drives the capture point: L̇_xy = m ω² (c − p) with p the stance
    sole's point nearest the capture point in single support (the CoP that slows it most; the
    planner's prediction assumes the same CoP) and, after touchdown, the CoP that brings the
    capture point to the new support's middle at ``capture_gain`` [1/s], clipped to the support
    (:meth:`SteppingStack.follow_capture_point`). A departure from Eq. 66–67's PD on a Bezier
    path: that PD asked for CoPs outside the single stance sole, and the QP then met the other
    tasks with large angular momentum rates that tipped the trunk. ``"bezier"`` is the thesis's
    path (Talos legs fell with it at 150 N forward, on its former mesh soles); ``"hold"`` keeps the
    reference at the CoM's lift-off position in single support. After touchdown both follow a Bezier path to the new
    support's middle over ``step_duration``.
    ``step_check``: when Eq. 63–64's CoP asks for a step, take it only if the capture point is
    outside the support already or the step captures the linear inverted pendulum
    (:meth:`.StepPlanner.worth_stepping`; a departure: the thesis steps whenever that CoP leaves
    the support, and sideways that step made bent-knee HURON fall at 125 N where standing survives
    150 N). ``replan``: re-plan the foothold from the current state during the first ``replan_until`` of
    the swing (a fraction of T), while the push may still be acting; the swing reference bends to
    the new foothold without a jump (:meth:`wbc.trajectories.GaussianSwing.retarget`).
    ``swing``: ``"frame"`` tracks the swing sole with a frame task in the QP (what TSID users do;
    ``swing_components`` its components), ``"ik"`` gives the swing leg's joints references from
    inverse kinematics (:mod:`.swing_ik`, the thesis's way), tracked by a joint task with the
    same gain ``swing_kp`` and weight ``w_swing``. ``planner``:
    :class:`PlannerGains`; ``on_failure``: what a control step whose QP fails does (as
    :class:`StandingGains`'s); ``"release"``, the default, solves the step again with the soles'
    motion rows given up, every inequality and the equations of motion kept (a departure: the
    thesis does not say; holding the last torques, bent-knee HURON fell at 226 N forward after 61
    held control steps, a trailing sole 1.3 cm in the air that the QP counted as a contact).
    ``standing``: the standing phases' gains, :func:`stepping_standing_gains`
    (the project's default standing controller on x, the thesis's lateral PD on y; Table 3 with
    ``--thesis-gains``).
    """

    step_duration: float = 0.3
    swing_height: float = 0.05
    swing_width: float = 0.25
    lift_ramp: float = 0.03
    touchdown_ramp: float = 0.02
    touchdown_window: float = 0.5
    touchdown_force: float = 30.0
    touchdown_height: float = 0.02
    touchdown_depth: float = 0.02
    descend_speed: float = 0.2
    settle_time: float = 1.5
    settle_min: float = 0.2
    late_touchdown: float = 0.2
    settle_speed: float = 0.02
    com_kp: float = 30.0
    angular_damping: float = 2.0
    posture_kp: float = 30.0
    swing_kp: float = 600.0
    trunk_kp: float = 200.0
    w_linear: float = 1.0
    w_height: float = 1.0
    w_angular: float = 1e-2
    w_posture: float = 1e-3
    w_swing: float = 100.0
    swing_height_weight: float = 10.0
    w_trunk: float = 10.0
    w_force: float = 1e-7
    w_limits: float | None = 1e4
    contact_kp: float | None = 10.0
    sole_margin: float = 0.015
    solver: str = "weighted"
    single_support_com: str = "capture"
    capture_gain: float = 3.0
    step_check: bool = True
    replan: bool = True
    replan_until: float = 0.5
    swing: str = "frame"
    swing_components: tuple[str, ...] = ("x", "y", "z", "wx", "wy", "wz")
    on_failure: str = "release"
    planner: PlannerGains = field(default_factory=PlannerGains)
    standing: StandingGains = field(default_factory=stepping_standing_gains)

    def __post_init__(self) -> None:
        for name in ("step_duration", "lift_ramp", "touchdown_ramp", "settle_time", "com_kp", "swing_kp"):
            if not getattr(self, name) > 0:
                raise ParameterError(f"{name} must be positive, got {getattr(self, name)}")
        if self.contact_kp is not None and not self.contact_kp > 0:
            raise ParameterError(f"contact_kp must be positive or None, got {self.contact_kp}")
        failure_policy(self.on_failure)
        if self.solver not in ("weighted", "hqp"):
            raise ParameterError(f"solver must be 'weighted' or 'hqp', got {self.solver!r}")
        if self.swing not in SWING_MODES:
            raise ParameterError(f"swing must be one of {SWING_MODES}, got {self.swing!r}")
        if self.single_support_com not in SINGLE_SUPPORT_COM:
            raise ParameterError(f"single_support_com must be one of {SINGLE_SUPPORT_COM}, got {self.single_support_com!r}")
        if not 0 < self.touchdown_window < 1:
            raise ParameterError(f"touchdown_window must be in (0, 1), got {self.touchdown_window}")


class SteppingStack:
    """The Eq. 65–71 stack over both soles, whose contacts the phases remove and add."""

    def __init__(self, robot: Robot, gains: SteppingGains, mu: float) -> None:
        self.robot, self.gains, self.mu = robot, gains, mu
        g = gains
        self.state = ModelState(robot)
        self.stack = stack = Stack(robot, [self.contact(side) for side in robot.feet])
        stack.add_constraint(TorqueLimits())
        top, low = (1, 2) if g.solver == "hqp" else (1, 1)  # balance above the swing and the posture
        self.low = low
        limits = JointPositionLimits(horizon=g.standing.limit_horizon)
        if g.w_limits is None:
            stack.add_constraint(limits)
        else:
            stack.add(AsTask(limits), top, weight=g.w_limits)
        self.linear = stack.add(LinearMomentumTask(PD(g.com_kp), np.zeros(3), axes="xy", name="L_xy"), top,
                                weight=g.w_linear)
        self.height = stack.add(LinearMomentumTask(PD(g.com_kp), np.zeros(3), axes="z", name="L_z"), top,
                                weight=g.w_height)
        base = robot.model.names[1]
        self.trunk = stack.add(FrameOrientationTask(base, PD(g.trunk_kp), name="trunk"), top, weight=g.w_trunk)
        self.angular = stack.add(AngularMomentumTask(damping=g.angular_damping, name="H"), low, weight=g.w_angular)
        self.posture = stack.add(PostureTask(PD(g.posture_kp), name="posture"), low, weight=g.w_posture)
        for side in robot.feet:
            stack.add(ForceRegularizationTask(side), low, weight=g.w_force)
        self.swing_task: FrameTask | PostureTask | None = None
        self.cop_target = np.full(2, np.nan)  # the CoP the capture-point reference asks for, x y
        self.qp = (HierarchicalQP if g.solver == "hqp" else WeightedQP)(on_failure=g.on_failure)

    def contact(self, side: str) -> PlanarContact:
        """A sole's contact, held where it begins by ``contact_kp`` (:class:`tasks.contact.RigidContact`)."""
        g = self.gains
        hold = None if g.contact_kp is None else PD(g.contact_kp)
        return PlanarContact(self.robot, side, mu=self.mu, margin=g.sole_margin, hold=hold)

    def lift(self, side: str, force: float) -> None:
        """Ramp the swing sole's force out; it is removed after ``lift_ramp``."""
        self.stack.remove_contact(side, ramp=self.gains.lift_ramp, from_force=max(force, 0.0))

    def track_swing(self, side: str, rotation: np.ndarray) -> FrameTask:
        """The swing sole's frame task (position and orientation), once its contact is gone."""
        law = PD(self.gains.swing_kp)
        g = self.gains
        task = FrameTask(self.robot.foot(side).sole_frame, law, pin.SE3(rotation, np.zeros(3)),
                         components=g.swing_components, name="swing")
        weights = [g.w_swing * (g.swing_height_weight if row == "z" else 1.0) for row in g.swing_components]
        self.swing_task = self.stack.add(task, self.low, weight=weights)
        return self.swing_task

    def track_swing_joints(self, side: str) -> PostureTask:
        """The swing leg's joint task (``swing="ik"``), once its contact is gone."""
        task = PostureTask(PD(self.gains.swing_kp), joints=self.robot.leg_joints(side), name="swing")
        self.swing_task = self.stack.add(task, self.low, weight=self.gains.w_swing)
        return self.swing_task

    def land(self, side: str) -> None:
        """Stop tracking the swing sole and add its contact with a force ramp."""
        if self.swing_task is not None:
            self.stack.remove(self.swing_task.name)
            self.swing_task = None
        self.stack.add_contact(self.contact(side), ramp=self.gains.touchdown_ramp)
        self.stack.add(ForceRegularizationTask(side), self.low, weight=self.gains.w_force)

    def solve(self, t: float):
        """The QP at the state last updated (``self.state.update(q, v)``)."""
        return self.qp.solve(self.stack.build(self.state, t))

    def follow_capture_point(self, polygon: np.ndarray, goal: np.ndarray | None, gain: float, height: float,
                             xi: np.ndarray) -> None:
        """Set the CoM tasks' references so that L̇_xy = m ω² (c − p) with p the CoP that drives the
        capture point ``xi`` (the planner's: ξ = c + ċ/ω, Eq. 61, with its share of the angular
        momentum) to ``goal`` as ξ̇ = −gain (ξ − goal), clipped to ``polygon`` (with no goal, p is the
        polygon's point nearest ξ: the CoP that slows ξ the most). The height is held at ``height``.
        The linear inverted pendulum's ξ̇ = ω (ξ − p) gives the rest."""
        state = self.state
        c, dc = state.com, state.com_velocity
        omega = np.sqrt(GRAVITY / c[2])
        cop = xi if goal is None else xi + gain / omega * (xi - np.asarray(goal, float)[:2])
        cop = self.cop_target = nearest_in_polygon(cop, polygon)
        acceleration = np.zeros(3)
        acceleration[:2] = omega**2 * (c[:2] - cop)
        self.linear.set_reference(c, dc, acceleration)
        self.height.set_reference(np.array([c[0], c[1], height]))


class Phase:
    """One phase of the stepping controller: ``run`` returns the torques, the step record and the
    next phase (itself to stay)."""

    name = ""

    def run(self, ctrl: "SteppingRecovery", t: float, q, v, m: Measurement):  # pragma: no cover - interface
        raise NotImplementedError


class Standing(Phase):
    """The standing controller in charge; the planner watches for a step."""

    name = "standing"

    def __init__(self, ctrl: "SteppingRecovery", home: np.ndarray, com_reference: np.ndarray | None, t: float) -> None:
        g = ctrl.gains
        self.controller = StandingPushRecovery(ctrl.robot, ctrl.approach, STANDING_SOLVER, g.standing, ctrl.mu,
                                               home=home, dt=ctrl.dt)
        if com_reference is not None:
            self.controller.set_com_reference(com_reference)
        if ctrl.stepping.state.step:  # the loop reads the active state before the next step
            self.controller.state.update(ctrl.stepping.state.q, ctrl.stepping.state.v)
        self.since = t
        self.runs = 0

    def run(self, ctrl, t, q, v, m):
        tau, info = self.controller.compute(q, v, m.cop, m.normal_force, not m.substituted)
        self.runs += 1
        if self.runs > 1:  # not in this controller's first step, which compiles its layout
            ctrl.renew_stack()
        state = self.controller.state
        # the support the standing controller stands on (a foot bouncing off the ground under a hard
        # push is no reason to wait)
        step, margin = ctrl.planner.should_step(state, list(ctrl.robot.feet))
        values = dict(info.values)
        nxt: Phase = self
        if step:
            plan = ctrl.planner.plan(state, {side: foot.normal_force for side, foot in m.feet.items()})
            if not m.feet[plan.stance].contact:
                plan = None  # the stance foot is off the ground: no step can start from it
            elif ctrl.gains.step_check and not ctrl.planner.worth_stepping(state, plan, ctrl.gains.sole_margin):
                plan = None  # standing on both feet does better than this step would
            if plan is not None:
                ctrl.renew_stack()
                nxt = Swing(ctrl, plan, t, m)
                ctrl.stepping.qp.hold_from(self.controller.qp.last)  # should the stepping QP fail at once
        return tau, ctrl.record(info.solution, state, values, margin, None), nxt


class Swing(Phase):
    """Lift-off ramp, then single support with the swing sole on its Gaussian reference."""

    name = "swing"

    def __init__(self, ctrl: "SteppingRecovery", plan: StepPlan, t: float, m: Measurement) -> None:
        g = ctrl.gains
        self.plan, self.t0 = plan, t
        s = ctrl.stepping
        state = s.state
        state.update(ctrl.state.q, ctrl.state.v)
        com = state.com
        stance_centre = ctrl.planner.sole_centre(state, plan.stance)[:2]  # the Bezier's pivot
        self.path = BezierCom(com[:2], stance_centre, plan.midpoint, com[2], g.lift_ramp + g.step_duration, t0=t)
        self.swing = GaussianSwing(plan.start, self._target(plan.foothold, g), g.step_duration, g.swing_height,
                                   width=g.swing_width * g.step_duration, t0=t + g.lift_ramp)
        # the swing sole lands flat, heading kept (it may be rocking on an edge when the step is decided)
        self.rotation = _yaw_only(state.frame_placement(ctrl.planner.sole_frames[plan.swing]).rotation)
        self.hold = com.copy()
        s.posture.set_reference(ctrl.state.q[7:])
        base = state.frame_placement(ctrl.robot.frame_id(ctrl.robot.model.names[1]))
        s.trunk.set_reference(pin.SE3(_yaw_only(base.rotation), np.zeros(3)))
        self.reference = np.full(3, np.nan)  # the swing sole's reference position, once tracked
        if g.swing == "ik":
            ctrl.swing_ik.start(state.q, plan.swing, plan.stance)
        s.lift(plan.swing, m.feet[plan.swing].normal_force)
        ctrl.steps.append({"t": t, "swing": plan.swing, "planned": plan.foothold.copy(), "start": plan.start.copy()})

    @staticmethod
    def _target(foothold: np.ndarray, g: "SteppingGains") -> np.ndarray:
        """The swing reference's end: ``touchdown_depth`` below the foothold, so that the sole meets the
        ground while its reference still descends."""
        return foothold - np.array([0.0, 0.0, g.touchdown_depth])

    def run(self, ctrl, t, q, v, m):
        g, s, plan = ctrl.gains, ctrl.stepping, self.plan
        s.state.update(q, v)
        if g.single_support_com == "capture":
            stance = ctrl.planner.polygon(s.state, [plan.stance], g.sole_margin)  # the lift-off ramp too
            s.follow_capture_point(stance, None, 0.0, self.hold[2], ctrl.planner.cops(s.state)[2])
        else:  # "hold" decelerates the CoM with the CoP at the edge of the stance sole
            c, dc, ddc = self.path.sample(t) if g.single_support_com == "bezier" else (self.hold, 0.0, 0.0)
            s.linear.set_reference(c, dc, ddc)
            s.height.set_reference(c, dc, ddc)
        elapsed = t - self.t0 - g.lift_ramp
        s.stack.advance(t)  # a lift-off ramp that ends removes the contact now: the swing task comes in this step
        if plan.swing not in s.stack.contacts and s.swing_task is None:
            if g.swing == "ik":
                s.track_swing_joints(plan.swing)
            else:
                s.track_swing(plan.swing, self.rotation)
        if g.replan and 0.0 <= elapsed < g.replan_until * g.step_duration:  # the push may still be acting
            remaining = g.step_duration - elapsed
            foothold, midpoint = ctrl.planner.foothold(s.state, plan.swing, plan.stance, plan.width, remaining)
            self.swing = self.swing.retarget(self._target(foothold, g), t)
            if g.single_support_com == "bezier":  # the path is the CoM's reference only then
                self.path = replace(self.path, end=midpoint)
            self.plan = plan = replace(plan, foothold=foothold, midpoint=midpoint)
            ctrl.steps[-1]["planned"] = foothold.copy()
        if s.swing_task is not None:
            p, dp, ddp = self.swing.sample(t)
            if elapsed > g.step_duration:  # late: keep descending until the foot lands, at most 3 cm more
                late = min(elapsed - g.step_duration, LATE_DEPTH / g.descend_speed)
                p = p.copy()
                p[2] -= g.descend_speed * late
                dp = np.array([0.0, 0.0, -g.descend_speed if late < LATE_DEPTH / g.descend_speed else 0.0])
            self.reference = p
            if g.swing == "ik":
                s.swing_task.set_reference(*ctrl.swing_ik.reference(pin.SE3(self.rotation, p), q))
            else:
                s.swing_task.set_reference(pin.SE3(self.rotation, p), np.concatenate((dp, ZERO3)),
                                           np.concatenate((ddp, ZERO3)))
        solution = s.solve(t)
        height = s.state.frame_placement(ctrl.planner.sole_frames[plan.swing]).translation[2] - plan.foothold[2]
        landed = (elapsed >= g.touchdown_window * g.step_duration and height < g.touchdown_height
                  and m.feet[plan.swing].normal_force > g.touchdown_force)
        # very late, the foot is down wherever it touches (a toe under the force threshold, say)
        landed = landed or (elapsed > g.step_duration + g.late_touchdown and m.feet[plan.swing].contact)
        nxt: Phase = Landing(ctrl, self, t) if landed else self
        return solution.tau, ctrl.record(solution, s.state, {}, np.nan, self), nxt


class Landing(Phase):
    """Double support at the new footholds until the CoM has settled."""

    name = "landing"

    def __init__(self, ctrl: "SteppingRecovery", swing: Swing, t: float) -> None:
        s = ctrl.stepping
        s.land(swing.plan.swing)
        self.t0, self.plan, self.swing = t, swing.plan, swing
        state = s.state
        actual = state.frame_placement(ctrl.planner.sole_frames[swing.plan.swing]).translation.copy()
        ctrl.steps[-1].update({"touchdown_t": t, "landed": actual})
        self.centre = ctrl.planner.support_middle(state)
        c = state.com
        self.height = swing.hold[2]
        self.path = BezierCom(c[:2], c[:2], self.centre, c[2], ctrl.gains.step_duration, t0=t)
        s.posture.set_reference(state.q[7:])

    def run(self, ctrl, t, q, v, m):
        g, s = ctrl.gains, ctrl.stepping
        s.state.update(q, v)
        polygon = ctrl.planner.polygon(s.state, list(ctrl.robot.feet), g.sole_margin)
        if g.single_support_com == "capture":
            s.follow_capture_point(polygon, self.centre, g.capture_gain, self.height, ctrl.planner.cops(s.state)[2])
        else:
            c, dc, ddc = self.path.sample(t)
            s.linear.set_reference(c, dc, ddc)
            s.height.set_reference(c, dc, ddc)
        solution = s.solve(t)
        state = s.state
        elapsed = t - self.t0
        settled = (elapsed > g.touchdown_ramp + g.settle_min
                   and np.linalg.norm(state.com_velocity[:2]) < g.settle_speed)
        nxt: Phase = self
        # the step was not enough if the capture point is outside the new support (shrunk by the sole
        # margin): the linear inverted pendulum cannot be stopped there without another step
        margin = polygon_margin(ctrl.planner.cops(state)[2], polygon)
        plan = None
        if margin < 0 and elapsed > g.touchdown_ramp:  # the trailing foot steps, if that helps
            plan = ctrl.planner.plan(state, {side: foot.normal_force for side, foot in m.feet.items()},
                                     swing=self.plan.stance)
            if not ctrl.planner.step_helps(state, plan, g.sole_margin):
                plan = None
        info = ctrl.record(solution, state, {"capture_margin": margin}, np.nan, self)
        if plan is not None:
            nxt = Swing(ctrl, plan, t, m)
        elif settled or elapsed > g.settle_time:
            reference = np.array([self.centre[0], self.centre[1], state.com[2]])
            nxt = Standing(ctrl, state.q[7:].copy(), reference, t)
            # should its first QP fail, the standing controller holds this step's torques
            nxt.controller.qp.hold_from(solution)  # the next step's stack comes later (renew_stack)
        return solution.tau, info, nxt


def _yaw_only(rotation: np.ndarray) -> np.ndarray:
    """The rotation about z alone (the trunk kept upright, its heading kept)."""
    yaw = np.arctan2(rotation[1, 0], rotation[0, 0])
    return pin.utils.rotate("z", yaw)


class SteppingRecovery(Controller):
    """Standing push recovery that steps when standing is not enough (module docstring).

    Args:
        robot: a floating-base biped with two feet.
        gains: :class:`SteppingGains`.
        approach: the standing controller's Ḣ_y approach (1 or 2).
        mu: friction coefficient.
        dt: control period [s].
    """

    log_names = STANDING_LOG + ("phase", "when_margin", "when_cop_x", "when_cop_y", "where_cop_x", "where_cop_y",
                                "capture_x", "capture_y", "capture_margin", "cop_target_x", "cop_target_y",
                                "swing_ref_x", "swing_ref_y", "swing_ref_z", "qp_cop_x", "qp_cop_y", "qp_cmp_x",
                                "qp_cmp_y")

    def __init__(self, robot: Robot, gains: SteppingGains | None = None, approach: int = 2, mu: float = 0.9,
                 dt: float = 1e-3) -> None:
        if not robot.floating_base or len(robot.feet) != 2:
            raise ParameterError(f"{robot.name}: stepping needs a floating-base biped with two feet")
        self.robot, self.gains, self.approach, self.mu, self.dt = robot, gains or SteppingGains(), approach, mu, dt
        self.planner = StepPlanner(robot, self.gains.planner, self.gains.lift_ramp + self.gains.step_duration,
                                   self.gains.sole_margin)
        self.stepping = SteppingStack(robot, self.gains, mu)
        self._steps: list[dict] = []
        self._curves: dict[str, tuple] = {}
        self.swing_ik = SwingLegIK(robot, dt) if self.gains.swing == "ik" else None
        home = robot.nominal_configuration()[7:]
        self.phase: Phase = Standing(self, home, None, 0.0)

    @property
    def steps(self) -> list[dict]:
        return self._steps

    @property
    def state(self) -> ModelState:
        phase = self.phase
        return phase.controller.state if isinstance(phase, Standing) else self.stepping.state

    def renew_stack(self) -> None:
        """A fresh stack with both soles for the next step, if the last step's is still in place (its
        state has been updated: a fresh stack's has not). The standing phase asks for it in its
        second control step (or when it decides a step): built in the step that hands back to the
        standing controller, with that controller, it made that control step 4.5 ms long
        (bent-knee HURON, 150 N forward; 0.5 ms is usual)."""
        if self.stepping.state.step:
            self.stepping = SteppingStack(self.robot, self.gains, self.mu)

    def step(self, t: float, q: np.ndarray, v: np.ndarray, measurement: Measurement) -> tuple[np.ndarray, StepInfo]:
        tau, info, self.phase = self.phase.run(self, t, q, v, measurement)
        return tau, info

    def _sampled(self, name: str, trajectory, samples: int = 20) -> np.ndarray:
        """A reference's positions at ``samples`` times (a viewer marker), computed once per trajectory."""
        cached = self._curves.get(name)
        if cached is None or cached[0] is not trajectory:
            times = np.linspace(trajectory.t0, trajectory.t0 + trajectory.duration, samples)
            cached = self._curves[name] = (trajectory, trajectory.positions(times))
        return cached[1]

    def record(self, solution, state: ModelState, values: dict, margin: float, phase: Phase | None) -> StepInfo:
        """The step record: the standing values, the planner's CoPs, the swing reference, markers."""
        when, where, capture = self.planner.cops(state)
        out = {name: values.get(name, np.nan) for name in STANDING_LOG}
        current = phase if phase is not None else self.phase
        out.update({"phase": float(PHASES.get(getattr(current, "name", "standing"), 0)), "when_margin": margin,
                    "when_cop_x": when[0], "when_cop_y": when[1], "where_cop_x": where[0], "where_cop_y": where[1],
                    "capture_x": capture[0], "capture_y": capture[1],
                    "capture_margin": values.get("capture_margin", np.nan)})
        stepping = isinstance(current, (Swing, Landing))
        target = self.stepping.cop_target if stepping else NAN3
        out.update({"cop_target_x": target[0], "cop_target_y": target[1]})
        # what the QP's contact forces do while it steps: their CoP, and the CMP the capture point
        # diverges from (NaN standing, without support, or when the QP failed and its last forces are
        # held), from the momentum rate at the QP's q̈ (6 us a step; from the contact wrenches, 31 us)
        if stepping and solution is not None and solution.ok:
            force, cop = ground_reaction(state.com, solution.momentum_rate(), state.mass)
            cmp = centroidal_moment_pivot(state.com, force)
        else:
            cop = cmp = NAN3
        out.update({"qp_cop_x": cop[0], "qp_cop_y": cop[1], "qp_cmp_x": cmp[0], "qp_cmp_y": cmp[1]})
        reference = current.reference if isinstance(current, Swing) else NAN3
        out.update({"swing_ref_x": reference[0], "swing_ref_y": reference[1], "swing_ref_z": reference[2]})
        if stepping:
            com_reference = self.stepping.linear.position.copy()
            swing = current.swing.swing if isinstance(current, Landing) else current.swing
            markers = functools.partial(self._markers, capture.copy(), current.plan.foothold.copy(), target.copy(),
                                        swing, current.path)
        else:
            com_reference = self.phase.controller.com_reference.copy() if isinstance(self.phase, Standing) else None
            markers = {"capture": np.array([[capture[0], capture[1], 0.0]])}
        return StepInfo(solution, out, com_reference, markers)

    def _markers(self, capture, foothold, target, swing, path) -> dict[str, np.ndarray]:
        """The viewer's markers while stepping (computed only when a viewer draws the step)."""
        markers = {"capture": np.array([[capture[0], capture[1], 0.0]]), "foothold": foothold[None],
                   "cop_target": np.array([[target[0], target[1], 0.0]]), "swing_path": self._sampled("swing_path", swing)}
        if self.gains.single_support_com == "bezier":
            markers["com_path"] = self._sampled("com_path", path)
        return markers
