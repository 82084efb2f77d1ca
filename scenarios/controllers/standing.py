"""The thesis's standing push-recovery controller (Ch. 4) as a stack of prioritised tasks.

Priority 1, disturbance absorption (Sec. 4.2):
    * L̇_x by sliding mode with the variable power reaching law
      (Eq. 16–22, 38): s = ė + λe, c̈_x,des = ṡ(s) − λė, L̇_x,des = m c̈_x,des.
    * Ḣ_y by approach 1 (Eq. 41) or approach 2 (Eq. 42, F_z low-passed).
Priority 2, posture recovery (Sec. 4.3): every joint back to the home posture
by the constant-power sliding mode φ_N = −K_q|s_q|^ε sgn(s_q) − λ_q ė_q
(Eq. 52–53), with, at the same level and small weights, the momentum
components the thesis's planar model does not have (CoM y, Ḣ_x, Ḣ_z).

Redundancy. With both feet fixed the robot's free motion is six-dimensional
(the base; the legs follow). Taking all six momentum components on top would
leave nothing for the posture; the thesis's planar robot has three joints, two
momentum tasks and one degree of freedom for its posture. The same structure
is kept in 3D: the two sagittal components L̇_x and Ḣ_y on top, leaving four
for the posture level, where the lateral CoM and the yaw/roll angular momentum
are regulated only as far as they do not starve the posture (with
``StandingGains.momentum_capture()``, L̇_y and Ḣ_x are on top as well, leaving two). L̇_z is not
regulated: from straight legs (the home posture) no joint acceleration moves
the CoM vertically, and the posture keeps the height.

Torques come from the contact-consistent floating-base inverse dynamics (the
equations of motion are a hard constraint of the stack: the counterpart of
Eq. 55–58 with contact forces). Two solver paths over the same stack:
``"nullspace"`` (the thesis's pseudo-inverse projections, equalities only:
friction and torque limits are not enforced, only reported) and ``"hqp"``
(the strict-priority QP cascade with friction pyramids, CoP inside each sole
through non-negative corner forces, torque limits and joint position limits).

Sign convention (spec: one right-handed frame, x forward, y left, z up).
The thesis writes Ḣ_y with the opposite sign (its Eq. 12 takes
(p_x − c_x) F_z as positive and F_GR,x reversed). Here
Ḣ_y = −c_z f_x − (p_x − c_x) f_z, so the thesis's Eq. 41 becomes
Ḣ_y,des = +k_H (p_x − c_x) and its Eq. 42 becomes
Ḣ_y,des = k_H [(p_x − c_x) F_z + c_z m c̈_x,des] = −k_H Ḣ_y,expected: oppose the
angular-momentum rate that the measured CoP and the commanded linear
momentum would produce. Both bend the trunk forward when pushed forward, as
in the thesis (hip strategy).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from robots import Robot
from tasks import (AngularMomentumTask, ComTask, ForceRegularizationTask, JointPositionLimits, LinearMomentumTask,
                   PlanarContact, PostureTask, TorqueLimits, WeldedFootLimits)
from wbc import ModelState, Stack
from wbc.balance import capture_point
from wbc.errors import ParameterError, StateError
from wbc.feedback import PD, ConstantPower, ConstantRate, SaturatedConstantPower, SlidingMode, VariablePower
from wbc.filters import LowPass
from wbc.controller import Controller, Measurement, StepInfo
from wbc.solvers import HierarchicalQP, NullspaceSolver
from wbc.solvers.base import failure_policy

from .static_torque import StaticTorqueDescent

GRAVITY = 9.81  # [m/s²]

APPROACHES = (1, 2)
LATERAL_LAWS = ("pd", "capture")
REACHING_LAWS = ("variable_power", "constant_power", "constant_rate")
LINEAR_LAWS = ("sliding_mode", "damping", "capture")
TRUNK_FEEDBACK = ("pitch_pd", "posture_momentum")
POSTURE_LAWS = ("home", "static_torque")
SOLVERS = ("nullspace", "hqp")


@dataclass(frozen=True)
class StandingGains:
    """Thesis Table 3 values (the defaults) and this project's additions.

    Thesis: linear, the linear-momentum law (``"sliding_mode"``, or
    ``"damping"`` with k2 for Abdallah–Goswami's reflex; ours: ``"capture"``, the capture-point law
    of :meth:`StandingPushRecovery._capture` on x with capture_gain, the CoP it asks for kept
    sagittal_margin [m] inside the soles, the capture point's return capped at capture_speed
    [m/s]; with capture_momentum, on each axis whose law is the capture law, the angular momentum
    counted in the capture point and Ḣ_des its decay at momentum_decay [1/s] plus the trunk's PD,
    see :meth:`StandingPushRecovery._capture_momentum`; :meth:`capture` and :meth:`momentum_capture`
    give the tested values); reaching, its reaching law (``"variable_power"``,
    Eq. 21–22, the proposed one; ``"constant_power"`` and ``"constant_rate"``,
    Sec. 5.3's comparisons, with k, rho (ρ), phi (φ)); lam (λ), k1, k3,
    sigma (σ), eta (η) of the variable power law;
    k_h (k_H) of Eq. 41/42; k_q (K_q), lam_q (λ_q), eps (ε) of the posture law.
    Ours: fz_cutoff_hz, the second-order low-pass on F_z (the thesis does not
    give its cut-off); one_sided, keep only Ḣ_y,des ≥ 0 in approach 2, the
    thesis's "only the positive Ḣ" (Sec. 5.2); lateral_kp, spin_damping and
    secondary_weight for the components the planar model lacks; trunk, what
    restores the trunk pitch through Ḣ_y,des: ``"pitch_pd"``, a PD of gains
    trunk_kp [N m/rad] and trunk_kd [N m s/rad] on the base pitch, or
    ``"posture_momentum"``, the angular-momentum rate of the posture law
    (:meth:`StandingPushRecovery.posture_momentum`); posture, the lower level:
    ``"home"`` (Eq. 50–54, back to the home posture) or ``"static_torque"``
    (Abdallah and Goswami's recovery phase, gain k_static, with the reflex
    switched on above reflex_on and off below reflex_off [m/s] of |ċ_x|; see
    :mod:`.static_torque`); and
    reaching_q [1/s], the linear term of the reaching law (see
    :meth:`StandingPushRecovery.angular_target` and
    :class:`wbc.feedback.VariablePower`; zero gives the thesis's laws alone);
    weight_estimate_hz [Hz], model-error compensation (zero: none, the thesis's): the cut-off of
    the low-pass on the measured weight whose difference from the model's is compensated (see
    :meth:`StandingPushRecovery.compensate`); lateral, the lateral CoM law: ``"pd"`` (lateral_kp,
    at the posture's level) or ``"capture"`` (L̇_y on top from the lateral capture point, gain
    capture_gain [1/s], the CoP kept lateral_margin [m] inside the feet; see
    :meth:`StandingPushRecovery._capture`); force_weight, the contact forces' regularisation
    at the posture's level, and force_rate_weight, its pull to the last control step's forces
    (:class:`tasks.ForceRegularizationTask`'s rate; 0: none); min_corner_load, the share of the
    model's weight each corner of each sole carries at least (:class:`tasks.PlanarContact`'s
    ``f_min``; 0: none). :meth:`quiet` and :meth:`momentum_capture` set the last three.
    on_failure, what a control step whose QP fails does (:class:`wbc.solvers.base.Solver`'s
    policies, for the QP solvers; the null-space projection does not fail): ``"previous"`` holds
    the last torques, ``"release"`` solves the step again with the soles' motion rows given up but
    for a floor under their corners, the forces kept in their cones, ``"relax"`` with the
    inequalities given up.
    """

    linear: str = "sliding_mode"
    trunk: str = "pitch_pd"
    posture: str = "home"
    reaching: str = "variable_power"
    lam: float = 1.9
    k1: float = 0.001
    k3: float = 7.0
    sigma: float = 1.0
    eta: float = 1.0
    reaching_q: float = 5.0
    k_h: float = 3.0
    k_q: float = 1.95
    lam_q: float = 6.1
    eps: float = 1.0
    fz_cutoff_hz: float = 20.0
    one_sided: bool = True
    trunk_kp: float = 100.0
    trunk_kd: float = 20.0
    lateral_kp: float = 20.0
    spin_damping: float = 10.0
    secondary_weight: float = 1e-2
    force_weight: float = 1e-6
    force_rate_weight: float = 0.0
    min_corner_load: float = 0.0
    limit_horizon: float = 0.05
    k: float = 1.0
    rho: float = 3.0
    phi: float = 0.6
    k2: float = 2.0
    k_static: float = 1.5
    reflex_on: float = 0.05
    reflex_off: float = 0.01
    weight_estimate_hz: float = 0.0
    lateral: str = "pd"
    capture_gain: float = 1.0
    lateral_margin: float = 0.02
    sagittal_margin: float = 0.015
    capture_speed: float = math.inf
    capture_momentum: bool = False
    momentum_decay: float = 5.0
    on_failure: str = "previous"

    def __post_init__(self) -> None:
        if self.reaching not in REACHING_LAWS:
            raise ParameterError(f"reaching must be one of {REACHING_LAWS}, got {self.reaching!r}")
        if self.linear not in LINEAR_LAWS:
            raise ParameterError(f"linear must be one of {LINEAR_LAWS}, got {self.linear!r}")
        if self.trunk not in TRUNK_FEEDBACK:
            raise ParameterError(f"trunk must be one of {TRUNK_FEEDBACK}, got {self.trunk!r}")
        if self.posture not in POSTURE_LAWS:
            raise ParameterError(f"posture must be one of {POSTURE_LAWS}, got {self.posture!r}")
        if self.lateral not in LATERAL_LAWS:
            raise ParameterError(f"lateral must be one of {LATERAL_LAWS}, got {self.lateral!r}")
        if not (math.isfinite(self.weight_estimate_hz) and self.weight_estimate_hz >= 0):
            raise ParameterError(f"weight_estimate_hz must be a cut-off >= 0 [Hz] (0: off), got {self.weight_estimate_hz!r}")
        if not (math.isfinite(self.momentum_decay) and self.momentum_decay >= 0):
            raise ParameterError(f"momentum_decay must be a rate >= 0 [1/s], got {self.momentum_decay!r}")
        if self.capture_momentum and self.linear != "capture" and self.lateral != "capture":
            raise ParameterError(f"capture_momentum needs linear='capture' or lateral='capture', got "
                                 f"linear={self.linear!r}, lateral={self.lateral!r}")
        if not (self.capture_gain >= 0 and self.capture_speed > 0):
            raise ParameterError(f"need capture_gain >= 0 [1/s] and capture_speed > 0 [m/s], got "
                                 f"{self.capture_gain!r}, {self.capture_speed!r}")
        if not (self.force_weight > 0 and self.force_rate_weight >= 0 and 0 <= self.min_corner_load < 0.125):
            raise ParameterError(f"need force_weight > 0, force_rate_weight >= 0 and 0 <= min_corner_load < 0.125 (a "
                                 f"share of the weight per sole corner), got {self.force_weight!r}, "
                                 f"{self.force_rate_weight!r}, {self.min_corner_load!r}")
        failure_policy(self.on_failure)
        if not 0 <= self.reflex_off <= self.reflex_on:
            raise ParameterError(f"need 0 <= reflex_off <= reflex_on, got {self.reflex_off}, {self.reflex_on}")

    @property
    def uses_approach(self) -> bool:
        """Whether Ḣ_y comes from Eq. 41/42 (approach 1 or 2): not where the capture law on x counts the
        angular momentum (:meth:`momentum_capture`), whose Ḣ_y is its own."""
        return not (self.capture_momentum and self.linear == "capture")

    def linear_law(self):
        """c̈_x,des as a function of the CoM error: the sliding mode (Eq. 16–18, 38) or,
        for Abdallah and Goswami's reflex phase, L̇_x = −k₂ L_x (c̈ = −k₂ ċ, no position term)."""
        if self.linear == "damping":
            return PD(0.0, self.k2)
        if self.linear == "capture":  # the reference carries the acceleration (_capture)
            return PD(0.0, 0.0)
        return SlidingMode(self.reaching_law(), self.lam)

    def reaching_law(self):
        """The linear-momentum reaching law these gains select."""
        if self.reaching == "variable_power":
            return VariablePower(self.k1, self.k3, self.sigma, self.eta, self.reaching_q)
        if self.reaching == "constant_power":
            return SaturatedConstantPower(self.k, self.rho, self.phi)
        return ConstantRate(self.k)

    @classmethod
    def thesis_only(cls) -> "StandingGains":
        """Table 3 with this project's additions switched off (no linear reaching
        term, no trunk feedback): the thesis's laws as printed."""
        return cls(reaching_q=0.0, trunk_kp=0.0, trunk_kd=0.0)

    @classmethod
    def constant_power(cls) -> "StandingGains":
        """Sec. 5.3's CPRL-SMC comparison: ṡ = −k|s|^ρ sat(s/φ), λ = 2.2, k = 1, ρ = 3, φ = 0.6."""
        return cls(reaching="constant_power", lam=2.2, k=1.0, rho=3.0, phi=0.6)

    @classmethod
    def abdallah_goswami(cls) -> "StandingGains":
        """Sec. 5.3's Abdallah–Goswami controller, k₁ = 1, k₂ = 2, k = 1.5. Reflex phase:
        L̇_x = −k₂ L_x, Ḣ_y = k₁ (p_x − c_x) (approach 1's form); recovery phase: the
        descent on the static joint torques, q̈ = −k(q̇ + J⁻¹G)."""
        return cls(linear="damping", k2=2.0, k_h=1.0, posture="static_torque", k_static=1.5)

    @classmethod
    def capture(cls) -> "StandingGains":
        """The capture-point law on x (``linear="capture"``, :meth:`StandingPushRecovery._capture`)
        in place of Eq. 16–22's sliding mode, approach 2's Ḣ_y kept: k = 1 /s, the capture point's
        return to the reference capped at 0.05 m/s (uncapped, the return after a large push asked
        for the CoP on the heel, 5 cm behind the ankle, and the feet rocked back)."""
        return cls(linear="capture", capture_gain=1.0, capture_speed=0.05)

    @classmethod
    def momentum_capture(cls) -> "StandingGains":
        """The capture-point laws on x and y with the angular momentum counted
        (``capture_momentum``, :meth:`StandingPushRecovery._capture_momentum`): Ḣ_des = −5 H plus
        the trunk's PD in place of Eq. 42 (Ḣ_y) and the posture-level damping (Ḣ_x), the CoP kept
        1 cm inside the soles on both axes, k = 5 /s and the return capped at 0.2 m/s.
        Measured on HURON, pushed forward (3 s runs, 10 N steps; the x law alone, y as the default):
        with k = 1 /s and 0.05 m/s, as :meth:`capture`, the feet stay flat to 170 N and the return
        from 80 N takes over 5 s; with these, to 180 N, and 1.95 s (1.96 s with the y law too);
        uncapped, to 180 N as well, but the CoP reaches 0.159 m at 80 N (0.126 m capped). A margin
        of 1.5 cm fell at 170 N; 0.5 cm touched the toe edge. Laterally (both laws) a 2 cm margin
        fell at 80 N to the left; 0.5 cm fell at 100 N. The forces are pulled to the last step's as
        in :meth:`quiet`: at 80 and 100 N sideways the
        chattering index drops from 0.94 and 0.52 to 0.15 and 0.16 (4 s runs), and the sweep's worst
        up to 60 % of each direction's robust maximum from 0.018 to 0.007. The weight estimate is on
        (weight_estimate_hz 0.5, :meth:`StandingPushRecovery.compensate`): with every mass 10 % off
        the 80 N push is recovered with the CoM back within 1 mm (6.1 mm without it); without a
        fault it moves the estimate by 1 N of HURON's 364 N and the forward edge not at all (180 N
        stands, 182 N falls, either way). Every sole corner carries at least 0.75 % of the weight
        (min_corner_load; 2.7 N on HURON, 11 N a sole, within the 1 cm margins): a push that takes
        the CoP to the near foot's outer edge unloaded the far foot, which slid and landed tilted.
        On the 16-direction sweeps (20 N grid) it keeps the feet flat further in 3 directions of 16 on
        HURON (45°: 100 N, against 80 N without it and with 0.5 % or 1 %; 1 % rocks from 180 N
        forward) and in 9 on Talos legs, and none less; it lowers four of HURON's robust maxima by
        20 N (45°, 67.5°, 315°, 337.5°), raises one (157.5°) and moves none of Talos's; the soak's
        soles creep 0.03 mm (0.42 mm without it). See docs/standing.md's tables. A failed QP is
        solved again with the soles' motion released (on_failure ``"release"``, as the stepping
        controller's): on HURON's sweep it raises the robust maxima at ±22.5° from 160 to 180 N and at
        45° from 120 to 140 N (those pushes, which fell, survive with the feet rocking) and moves no
        other cell; on Talos legs' none."""
        return cls(linear="capture", capture_gain=5.0, capture_speed=0.2, capture_momentum=True,
                   momentum_decay=5.0, sagittal_margin=0.01, lateral="capture", lateral_margin=0.01,
                   force_weight=1e-8, force_rate_weight=1e-4, weight_estimate_hz=0.5, min_corner_load=0.0075,
                   on_failure="release")

    @classmethod
    def quiet(cls) -> "StandingGains":
        """Approach 2 with the feet kept loaded and their forces kept from switching, for quality
        sideways: every sole corner carries at least 4 % of the weight (min_corner_load), and the
        forces are pulled to the last step's at 1e-4 (force_rate_weight) with the pull to zero
        lowered to 1e-8 (force_weight; at 1e-6 it pulls to the least-norm split, which switches).
        Not the thesis's: its QP has neither. A sideways push otherwise unloads the far foot, which
        slides and lands with a jolt, and the split of the load between the feet switches from
        one step to the next (chattering index 0.25–0.32 at 40–60 N to the left on HURON; 0.019
        with these). The price: corners loaded evenly keep the CoP within 1.4 cm behind HURON's
        ankle (its heel is 5 cm behind it): pushed backward it topples from 25 N, where approach 2
        survives 60 N with its heels lifting; see docs/standing.md's tables."""
        return cls(force_weight=1e-8, force_rate_weight=1e-4, min_corner_load=0.04)

    @classmethod
    def constant_rate(cls) -> "StandingGains":
        """Sec. 5.3's CRL-SMC comparison: ṡ = −k sgn(s), λ = 2.2, k = 0.05."""
        return cls(reaching="constant_rate", lam=2.2, k=0.05)


#: The scalars every standing-type controller logs (:attr:`wbc.controller.StepInfo.values`).
STANDING_LOG = ("h_y_desired", "l_x_desired", "sliding_surface", "fz_filtered")


class StandingPushRecovery(Controller):
    """Momentum control on top, posture recovery below.

    Args:
        robot: a floating-base biped with two feet, or the fixed-base planar model.
        approach: 1 (Eq. 41) or 2 (Eq. 42) for Ḣ_y,des.
        solver: ``"nullspace"`` or ``"hqp"``.
        gains: :class:`StandingGains` (thesis Table 3 by default).
        mu: foot friction coefficient of the friction pyramids.
        home: home posture (joint angles); all zeros, the thesis's upright posture, by default.
        dt: control period [s].
    """

    def __init__(self, robot: Robot, approach: int = 2, solver: str = "hqp", gains: StandingGains | None = None,
                 mu: float = 0.9, home: np.ndarray | None = None, dt: float = 1e-3) -> None:
        if approach not in APPROACHES:
            raise ParameterError(f"approach must be 1 or 2, got {approach!r}")
        if solver not in SOLVERS:
            raise ParameterError(f"solver must be one of {SOLVERS}, got {solver!r}")
        if robot.floating_base and len(robot.feet) != 2:
            raise ParameterError(f"{robot.name}: the standing controller needs a biped with two feet")
        self.robot, self.approach, self.solver_name = robot, approach, solver
        self.gains = g = gains or StandingGains()
        self.state = ModelState(robot)
        self.home = np.zeros(robot.na) if home is None else np.asarray(home, float)
        # the planar model's foot is welded to the world: no contact forces, τ = M q̈ + h (Eq. 55–58)
        corner_load = g.min_corner_load * self.state.mass * GRAVITY
        contacts = ([PlanarContact(robot, side, mu=mu, f_min=corner_load) for side in robot.feet]
                    if robot.floating_base else [])
        self.stack = stack = Stack(robot, contacts)
        if solver == "hqp":
            stack.add_constraint(TorqueLimits())
            stack.add_constraint(JointPositionLimits(horizon=g.limit_horizon))
            if not robot.floating_base:  # the welded foot's CoP and friction, as the corner forces do in 3D
                for side in robot.feet:
                    stack.add_constraint(WeldedFootLimits(side, mu=mu))
        self.law = g.linear_law()
        self.linear = stack.add(LinearMomentumTask(self.law, np.zeros(3), axes="x", name="L_x"), priority=1)
        self.angular = stack.add(AngularMomentumTask(axes="y", name="H_y"), priority=1)
        self.recovery = None
        if g.posture == "static_torque":
            self.recovery = StaticTorqueDescent(robot, robot.standing_configuration(self.home))
            posture_law = PD(0.0, g.k_static)
        else:
            posture_law = SlidingMode(ConstantPower(g.k_q, g.eps), g.lam_q)
        self.posture = stack.add(PostureTask(posture_law, self.home, name="posture"), priority=2)
        self.reflex = True  # the momentum level is in the stack (Abdallah–Goswami switches it by phase)
        self.lateral = None
        self.lateral_cop = float("nan")  # the lateral CoP the capture-point law asks for (lateral="capture")
        self._corners = ([robot.frame_id(c) for side in robot.feet for c in robot.corner_frames(side)]
                         if robot.floating_base else [])
        if (g.linear == "capture" or g.capture_momentum) and not robot.floating_base:
            raise ParameterError("linear='capture' and capture_momentum read the soles' corners: they need a "
                                 "floating-base robot")
        if robot.floating_base and g.lateral == "capture":
            self.lateral = stack.add(LinearMomentumTask(PD(0.0, 0.0), np.zeros(3), axes="y", name="L_y"), priority=1)
        elif robot.floating_base:  # the components the planar model does not have
            self.lateral = stack.add(ComTask(PD(g.lateral_kp), np.zeros(3), axes="y", name="com_y"), priority=2,
                                     weight=g.secondary_weight)
        self.roll = None  # Ḣ_x on top, when the lateral capture law counts the angular momentum
        if robot.floating_base and g.lateral == "capture" and g.capture_momentum:
            self.roll = stack.add(AngularMomentumTask(axes="x", name="H_x"), priority=1)
            stack.add(AngularMomentumTask(axes="z", damping=g.spin_damping, name="H_z"), priority=2,
                      weight=g.secondary_weight)
        elif robot.floating_base:
            stack.add(AngularMomentumTask(axes="xz", damping=g.spin_damping, name="H_xz"), priority=2,
                      weight=g.secondary_weight)
        # spread the forces (and with a rate, keep their split from switching) at the posture's level
        # (a level of its own costs a QP)
        self.force_tasks = [stack.add(ForceRegularizationTask(contact.name, rate=g.force_rate_weight / g.force_weight),
                                      priority=2, weight=g.force_weight) for contact in contacts]
        self.qp = NullspaceSolver(inequalities="ignore") if solver == "nullspace" else HierarchicalQP(on_failure=g.on_failure)
        self.fz_filter = LowPass(g.fz_cutoff_hz, 1.0 / dt)
        self.cop_filter = LowPass(g.fz_cutoff_hz, 1.0 / dt)
        self.weight_filter = None
        self.extra_weight = 0.0  # [N], the compensation's estimate of the weight the model lacks
        if g.weight_estimate_hz > 0 and robot.floating_base:
            self.weight_filter = LowPass(g.weight_estimate_hz, 1.0 / dt)
            self.weight_filter(self.state.mass * GRAVITY)  # it starts from the model's weight
        # the trunk: the free-flyer's frame, or the planar model's hip link
        self.base_frame = robot.model.names[1] if robot.floating_base else "hip"
        self._reference_set = False

    @property
    def com_reference(self) -> np.ndarray:
        """CoM reference of the linear-momentum task (world) [m]."""
        return self._com_reference

    def set_com_reference(self, com: np.ndarray) -> None:
        """CoM reference of the linear-momentum and lateral tasks (world) [m]."""
        self._com_reference = np.array(com, float)
        self.linear.set_reference(com)
        if self.lateral is not None:
            self.lateral.set_reference(com)
        self._reference_set = True

    def compensate(self, fz: float, learn: bool = True) -> None:
        """Model-error compensation (``weight_estimate_hz`` > 0): the weight the feet carry, from the
        measured normal forces low-passed at that cut-off, against the model's m g; the difference,
        ΔW, is taken as a vertical force at the CoM that the model does not know of, and added to
        the nonlinear effects the QP's equations of motion use, h + J_cᵀ (0, 0, ΔW). For masses all
        off by one factor this is exact (gravity's generalised force is J_cᵀ m g); for one heavy
        link it is the nearest force at the CoM. A departure from the thesis, whose controller
        computes its torques for the model's masses: with every mass 10 % heavier the robot sags
        and its CoM wanders (4.1 mm from where it stood, 3 s after an 80 N push)."""
        if self.weight_filter is None:
            return
        s = self.state
        if learn:
            self.extra_weight = self.weight_filter(fz) - s.mass * GRAVITY
        s.h += s.J_com[2] * self.extra_weight

    def _corner_points(self) -> np.ndarray:
        """The soles' corners (world, 8 x 3) at the state, for the capture laws."""
        return np.array([self.state.frame_placement(fid).translation for fid in self._corners])

    def _capture(self, axis: int, task: LinearMomentumTask, margin: float, corners: np.ndarray) -> float:
        """A capture-point law on one horizontal axis (0: x, ``linear="capture"``; 1: y,
        ``lateral="capture"``), from the linear inverted pendulum: the capture point
        ξ = c + ċ/ω (Eq. 61 on that axis) is driven to the CoM reference as ξ̇ = −k (ξ − c_ref) by
        the CoP p = ξ + (k/ω)(ξ − c_ref), clipped to the soles' extent along the axis less
        ``margin``, and the CoM is given c̈ = ω² (c − p) through ``task``. Returns p.

        A departure from the thesis. Laterally its planar model has no y: the default (``"pd"``)
        regulates the lateral CoM at the posture's level, and a 60 N sideways push takes the CoP
        to the outer sole edge and unloads the far foot (``lateral_margin`` keeps the far foot a
        share of the weight). Along x the thesis's sliding mode (Eq. 16–22, 38) asks for an
        acceleration from the CoM error alone; this law asks for the CoP that stops the pendulum,
        and uses the sole to its toe (``sagittal_margin`` short of it) as soon as the capture point
        is there. ``corners``: :meth:`_corner_points`."""
        s = self.state
        c, dc = s.com, s.com_velocity
        omega = math.sqrt(GRAVITY / c[2])
        cop = self._capture_cop(axis, c[axis] + dc[axis] / omega, omega, margin, corners)
        acceleration = np.zeros(3)
        acceleration[axis] = omega**2 * (c[axis] - cop)
        task.set_reference(c, dc, acceleration)
        return cop

    def _capture_cop(self, axis: int, xi: float, omega: float, margin: float, corners: np.ndarray) -> float:
        """The CoP p = ξ + (k/ω)(ξ − c_ref) of the capture-point laws, the return's rate k (ξ − c_ref)
        capped at ``capture_speed``, clipped to the soles' extent along ``axis`` less ``margin``."""
        g = self.gains
        rate = g.capture_gain * (xi - self._com_reference[axis])
        cop = xi + min(max(rate, -g.capture_speed), g.capture_speed) / omega
        extent = corners[:, axis]
        return min(max(cop, float(extent.min()) + margin), float(extent.max()) - margin)

    def _capture_momentum(self, fz: float, corners: np.ndarray) -> dict[int, float]:
        """The capture-point laws with the whole body's angular momentum counted
        (``capture_momentum``), on x with ``linear="capture"`` and on y with ``lateral="capture"``:
        sets L̇_des on those axes and returns Ḣ_des [N m] by axis (0: Ḣ_y, 1: Ḣ_x; the level-1
        tasks take them). ``corners``: :meth:`_corner_points`.

        A push above the CoM gives the robot angular momentum as well as linear momentum (at
        0.1 m above HURON's hip, 0.43 m above its CoM: 43 N m s per 100 N s), and HURON has no
        upper body to keep it in: it must leave through the CoP like the linear momentum. On x,
        about a ground point p below the CoM at height z, the momentum L_p = m z ċ_x + H_y changes
        only by gravity's moment, L̇_p = F_z (c_x − p), so the capture point of L_p,
        ξ = c_x + (ċ_x + H_y / (m z)) / ω (:func:`wbc.balance.capture_point` with the angular
        momentum; on y, −H_x in place of H_y), obeys ξ̇ = ω (ξ − p) − H_y / (m z): the linear
        inverted pendulum's, with the CoP p, plus what angular momentum the body holds. p follows
        from ξ as in :meth:`_capture`, kept ``sagittal_margin`` (``lateral_margin``) inside the
        soles. Ḣ_des = −k H (``momentum_decay``) plus a PD on the trunk's pitch (roll; with the
        pitch's gains trunk_kp and trunk_kd; ``trunk="posture_momentum"`` applies on x only), and the
        CoM is given c̈_x = [F_z (c_x − p_x) − Ḣ_y,des] / (m z), c̈_y = [F_z (c_y − p_y) + Ḣ_x,des]
        / (m z), so that the level-1 tasks together put the QP's CoP on p (from
        Ḣ = (p − c) × F, module docstring) whatever the angular momentum asks for: the CoP is spent
        on the pendulum first; the trunk's rate trades against the CoM's acceleration instead.

        A departure from the thesis: Eq. 42 sets Ḣ_y from the measured CoP and Eq. 38 c̈_x from the
        CoM error alone, each without the other's CoP; with the capture law of :meth:`_capture` and
        Eq. 42 kept, the trunk feedback after a 160 N push took the QP's CoP to the toe, 4 cm past
        what the capture law asked for, and the feet rocked. Laterally the roll angular momentum
        is then on top (Ḣ_x) instead of damped at the posture's level, where it moved the CoP past
        the lateral law's and unloaded the far foot. F_z is the measured normal force (low-passed),
        m g if the feet carry nothing."""
        g, s = self.gains, self.state
        c, dc = s.com, s.com_velocity
        height = c[2] - float(corners[:, 2].mean())  # above the soles' corners
        if not height > 0:  # a falling robot whose feet went up (the run's fall check is every few steps)
            raise StateError(f"the CoM is {height:.3f} m above the soles' corners: the capture laws need it above them")
        omega = math.sqrt(GRAVITY / height)
        xi = capture_point([c[0], c[1], height], dc, angular_momentum=s.momentum[3:], mass=s.mass)
        weight = fz if fz > 0 else s.mass * GRAVITY
        rates = {}
        for axis in (1, 0):
            if (g.linear if axis == 0 else g.lateral) != "capture":
                continue
            margin = g.sagittal_margin if axis == 0 else g.lateral_margin
            cop = self._capture_cop(axis, float(xi[axis]), omega, margin, corners)
            h = float(s.momentum[4 - axis])  # H_y for x, H_x for y
            if axis == 0 and g.trunk == "posture_momentum":
                rate = -g.momentum_decay * h + self.posture_momentum()
            else:
                angle, angle_rate = self.trunk_pitch() if axis == 0 else self.trunk_roll()
                rate = -g.momentum_decay * h - g.trunk_kp * angle - g.trunk_kd * angle_rate
            acceleration = np.zeros(3)
            # F_x = [F_z (c_x − p_x) − Ḣ_y] / z and F_y = [F_z (c_y − p_y) + Ḣ_x] / z
            acceleration[axis] = (weight * (c[axis] - cop) + (rate if axis else -rate)) / (s.mass * height)
            (self.linear if axis == 0 else self.lateral).set_reference(c, dc, acceleration)
            if axis == 1:
                self.lateral_cop = cop
            rates[axis] = rate
        return rates

    def angular_target(self, cop_x: float, fz: float, com_acc: float) -> float:
        """Ḣ_y,des [N m]: Eq. 41 or Eq. 42 (signs as in the module docstring), plus trunk feedback.

        Departure from the thesis. With L̇_x and Ḣ_y both pinned on top, one
        sagittal motion keeps both at their targets while the trunk pitches:
        Ḣ_y = Ḣ_des fixes no angle, so that mode has no restoring force and the
        posture level cannot reach it. On HURON it drifted in quiet standing and,
        after an 80 N push, the trunk kept pitching until the robot fell. A PD on
        the base pitch θ, −(k_θ θ + d_θ ω_y), is added to Ḣ_y,des; it is zero
        upright at rest, so the thesis's laws are unchanged there.

        ``com_acc`` is the linear-momentum law's c̈_x,des = ṡ(s) − λė (Eq. 38).
        """
        s = self.state
        g = self.gains
        if self.approach == 1:
            value = g.k_h * (cop_x - s.com[0])
        else:
            value = g.k_h * ((cop_x - s.com[0]) * fz + s.com[2] * s.mass * com_acc)
            value = max(value, 0.0) if g.one_sided else value
        if g.trunk == "posture_momentum":
            return value + self.posture_momentum()
        pitch, omega_y = self.trunk_pitch()
        return value - g.trunk_kp * pitch - g.trunk_kd * omega_y

    def trunk_pitch(self) -> tuple[float, float]:
        """The trunk's pitch θ [rad] and pitch rate ω_y [rad/s] (world y): the free flyer's, or the
        planar model's hip link's."""
        s = self.state
        if self.robot.floating_base:  # the free flyer's placement and twist, without a frame query
            R = s.data.oMi[1].rotation
            omega_y = float(R[1] @ s.v[3:6])
        else:
            base = s.frame(self.base_frame)
            R, omega_y = base.rotation, float(base.velocity[4])
        return math.atan2(R[0, 2], R[2, 2]), omega_y

    def trunk_roll(self) -> tuple[float, float]:
        """The free flyer's roll φ [rad] and roll rate ω_x [rad/s] (world x)."""
        R = self.state.data.oMi[1].rotation
        return math.atan2(R[2, 1], R[2, 2]), float(R[0] @ self.state.v[3:6])

    def posture_momentum(self) -> float:
        """Ḣ_y that the posture law's joint accelerations φ_N would produce, A_H,y q̈ + Ȧ_H,y q̇.

        Floating base: with the base acceleration that best keeps both soles still
        (least squares; φ_N need not respect the closed chain through both feet).
        An alternative to the trunk-pitch PD (``StandingGains.trunk``): on 3D HURON
        at 80 N it gave CoP 0.119 m (0.112 with the PD) but a 1.0 mm steady CoM
        offset (0.1 mm); on the planar model it recovers 45 N with approach 1,
        which the PD does not.
        """
        s, p = self.state, self.posture
        qdd = np.zeros(self.robot.nv)
        qdd[p.v_idx] = p.acceleration + p.law(s.q[p.q_idx] - p.position, s.v[p.v_idx] - p.velocity)
        if self.robot.floating_base:
            soles = [s.frame(foot.sole_frame) for foot in self.robot.feet.values()]
            J = np.vstack([f.jacobian for f in soles])
            drift = np.concatenate([f.drift for f in soles])
            qdd[:6] = -np.linalg.lstsq(J[:, :6], J[:, 6:] @ qdd[6:] + drift, rcond=None)[0]
        return float(s.Ag[4] @ qdd + s.Ag_drift[4])

    def _switch_phase(self) -> None:
        """Abdallah–Goswami: the momentum reflex runs while |ċ_x| is above ``reflex_on`` and
        until it drops below ``reflex_off``; the recovery (posture level) runs throughout."""
        speed = abs(float(self.state.com_velocity[0]))
        reflex = speed > self.gains.reflex_on or (self.reflex and speed > self.gains.reflex_off)
        if reflex != self.reflex:
            for task in (self.linear, self.angular):
                if reflex:
                    self.stack.add(task, priority=1)
                else:
                    self.stack.remove(task.name)
            self.reflex = reflex

    log_names = STANDING_LOG

    def step(self, t: float, q: np.ndarray, v: np.ndarray, measurement: Measurement) -> tuple[np.ndarray, StepInfo]:
        """Joint torques for state (q, v) and the measured CoP and total normal force."""
        return self.compute(q, v, measurement.cop, measurement.normal_force, not measurement.substituted)

    def compute(self, q: np.ndarray, v: np.ndarray, cop: np.ndarray, fz: float,
                sensors_ok: bool = True) -> tuple[np.ndarray, StepInfo]:
        """Joint torques for state (q, v) and the measured CoP and total normal force; with
        ``sensors_ok`` False (a failed sensor bridged) the weight estimate holds its value."""
        s = self.state.update(q, v)
        if not self._reference_set:
            self.set_com_reference(s.com.copy())
        if self.recovery is not None:
            self._switch_phase()
            p = self.posture
            p.set_reference(s.q[p.q_idx], self.recovery.velocity(s)[p.v_idx])
        fz_filtered = self.fz_filter(fz)
        self.compensate(fz, sensors_ok)
        g = self.gains
        corners = (self._corner_points() if self.robot.floating_base and "capture" in (g.linear, g.lateral)
                   else None)
        rates = self._capture_momentum(fz_filtered, corners) if g.capture_momentum else {}
        if self.roll is not None:
            self.roll.set_target({"Hx": rates[1]})
        elif g.lateral == "capture" and self.robot.floating_base:
            self.lateral_cop = self._capture(1, self.lateral, g.lateral_margin, corners)
        if g.linear == "capture" and 0 not in rates:
            self._capture(0, self.linear, g.sagittal_margin, corners)
        com_acc = float(self.linear.com_acceleration(s)[0])
        if 0 in rates:  # Ḣ_y is the law's: Eq. 41/42 and their filtered CoP are not used
            h_y = rates[0]
        else:
            cop_x = self.cop_filter(float(cop[0])) if self.approach == 2 else float(cop[0])
            h_y = self.angular_target(cop_x, fz_filtered, com_acc)
        self.angular.set_target({"Hy": h_y})
        solution = self.qp.solve(self.stack.build(s))
        for task in self.force_tasks:
            task.follow(solution)
        surface = (float(self.law.surface(s.com[0] - self.linear.position[0], s.com_velocity[0] - self.linear.velocity[0]))
                   if isinstance(self.law, SlidingMode) else float("nan"))
        values = {"h_y_desired": h_y, "l_x_desired": s.mass * com_acc, "sliding_surface": surface,
                  "fz_filtered": fz_filtered}
        return solution.tau, StepInfo(solution, values, self.com_reference)
