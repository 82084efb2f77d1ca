"""A scenario names a robot, a controller and its options, the pushes, the duration
and the sensor noise; :func:`run` simulates it in pybullet and logs everything.

>>> from scenarios import Scenario, Push, run
>>> s = Scenario("my-push", robot="huron",   # the default standing controller, momentum_capture()
...              pushes=(Push((80, 0, 0), start=1.0, duration=0.1, height=0.1),), duration=4.0)
>>> result = run(s)            # result.metrics, result.log
>>> thesis = run(s.with_options(gains=StandingGains(), approach=2))   # the thesis's Table 3
"""

from __future__ import annotations

import collections
import time
from dataclasses import dataclass, field, replace

import numpy as np

import robots
from wbc import ModelState, balance
from wbc.errors import ParameterError, StateError, WbcError
from wbc.sensor_monitor import SensorMonitor
from wbc.sim import Faults, PlanarSim, Push, PybulletSim
from wbc.viewer import Frame

from .controllers import CONTROLLERS, LqrGains, StandingGains, SteppingGains, build_controller
from .metrics import compute_metrics
from .run_log import RunLog

FALL_CHECK_PERIOD = 0.01  # s
AIRBORNE_LIMIT = 0.05  # s without a foot on the ground count as a fall (a bounce at touchdown does not)


@dataclass(frozen=True)
class Scenario:
    """Everything a run needs. ``robot`` is a name known to :func:`robots.load` or a user's own
    :class:`~robots.RobotDescription` (its URDF, sole frames and rectangles, nominal posture);
    ``controller`` a name of the registry (:data:`~scenarios.controllers.CONTROLLERS`):
    the momentum controller (``gains``, None for the default, :attr:`standing_gains`; ``solver``, and
    ``approach`` where the gains use Eq. 41/42), a Sec. 5.3 comparison, the joint-space LQR or Stephens's integral CoP
    control (``lqr_gains``; None gives :class:`LqrGains` for the LQR and
    :meth:`LqrGains.stephens` for Stephens), or a user's own.
    ``control_period`` [s] is a multiple of the 1 ms simulation step: the controller
    runs (and the log samples) once per period, its torques held in between."""

    name: str
    robot: str | robots.RobotDescription = "huron"
    controller: str = "momentum"
    approach: int = 2
    solver: str = "hqp"
    pushes: tuple[Push, ...] = ()
    duration: float = 4.0
    ft_noise: tuple[float, float] = (0.0, 0.0)
    gains: StandingGains | None = None
    mu: float = 0.9
    control_period: float = 1e-3
    lqr_gains: LqrGains | None = None
    stepping: SteppingGains | None = None
    faults: Faults = field(default_factory=Faults)
    description: str = ""

    def __post_init__(self) -> None:
        """Every field checked here, before anything runs: a bad value is a :class:`ParameterError`
        naming the field and the value."""
        if self.controller not in CONTROLLERS:
            raise ParameterError(f"controller must be one of {', '.join(CONTROLLERS)}, got {self.controller!r}")
        if isinstance(self.robot, str):
            if self.robot not in robots.available():
                raise ParameterError(f"robot must be one of {', '.join(robots.available())} or a RobotDescription, "
                                     f"got {self.robot!r}")
        elif not isinstance(self.robot, robots.RobotDescription):
            raise ParameterError(f"robot must be a robot's name or a RobotDescription, got {self.robot!r}")
        if self.approach not in (1, 2):
            raise ParameterError(f"approach must be 1 or 2, got {self.approach!r}")
        if self.solver not in ("nullspace", "hqp"):
            raise ParameterError(f"solver must be 'nullspace' or 'hqp', got {self.solver!r}")
        for name in ("control_period", "duration", "mu"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not (np.isfinite(value) and value > 0):
                raise ParameterError(f"{name} must be a positive number, got {value!r}")
        if self.duration < 2 * self.control_period:
            raise ParameterError(f"duration {self.duration} s is shorter than two control periods "
                                 f"({self.control_period} s): nothing to measure")
        if isinstance(self.pushes, Push) or not isinstance(self.pushes, (tuple, list)) \
                or not all(isinstance(p, Push) for p in self.pushes):
            raise ParameterError(f"pushes must be a tuple of Push (one push: pushes=(push,)), got {self.pushes!r}")
        object.__setattr__(self, "pushes", tuple(self.pushes))
        for push in self.pushes:
            if push.start >= self.duration:
                raise ParameterError(f"a push starts at {push.start} s, after the run ends at {self.duration} s")
        try:
            noise = np.asarray(self.ft_noise, float)
        except (TypeError, ValueError):
            noise = np.array([np.nan])
        if noise.shape != (2,) or not np.all(np.isfinite(noise)) or np.any(noise < 0):
            raise ParameterError(f"ft_noise must be two finite standard deviations >= 0 (force [N], torque "
                                 f"[N m]), got {self.ft_noise!r}")
        object.__setattr__(self, "ft_noise", (float(noise[0]), float(noise[1])))
        if not isinstance(self.faults, Faults):
            raise ParameterError(f"faults must be a Faults, got {self.faults!r}")
        if self.gains is not None and not isinstance(self.gains, StandingGains):
            raise ParameterError(f"gains must be a StandingGains or None (the default), got {self.gains!r}")

    @property
    def standing_gains(self) -> StandingGains:
        """The momentum controller's gains: ``gains``, or the default for the robot. The default is
        :meth:`StandingGains.momentum_capture`, the strongest standing controller with the feet flat and
        the quietest in the 16-direction sweeps (docs/standing.md); the thesis's Table 3 (``StandingGains()``)
        on the planar model, whose controller has no capture law."""
        if self.gains is not None:
            return self.gains
        floating = (robots.floating_base(self.robot) if isinstance(self.robot, str)
                    else self.robot.floating_base)
        return StandingGains.momentum_capture() if floating else StandingGains()

    def control_steps(self, dt: float) -> int:
        """Simulation steps per control period."""
        steps = int(round(self.control_period / dt))
        if steps < 1 or abs(steps * dt - self.control_period) > 1e-9:
            raise ParameterError(f"control period {self.control_period} s must be a multiple of the {dt} s simulation step")
        return steps

    def label(self) -> str:
        """The controller in words: ``approach 2, solver hqp``, ``joint-space LQR``..."""
        return CONTROLLERS[self.controller].label(self)

    def with_options(self, **changes) -> "Scenario":
        """A copy with some fields changed (``robot``, ``approach``, ``solver``...); a None is no change
        (``dataclasses.replace(scenario, gains=None)`` gives a scenario the default's gains back)."""
        unknown = set(changes) - set(self.__dataclass_fields__)
        if unknown:
            raise ParameterError(f"unknown scenario options {sorted(unknown)}")
        return replace(self, **{k: v for k, v in changes.items() if v is not None})


@dataclass
class RunResult:
    scenario: Scenario
    metrics: dict
    log: dict[str, np.ndarray]
    joint_names: list[str]


def run(scenario: Scenario, viewer=None, on_step=None, log_dir: str | None = None, on_control=None) -> RunResult:
    """Simulate a scenario at 1 kHz; stops early when the robot falls.

    3D robots run in pybullet; the sagittal model (``robot="huron_sagittal"``)
    runs on its own dynamics (:class:`~wbc.sim.PlanarSim`). ``viewer``, if
    given, is a :class:`~wbc.viewer.MeshcatViewer` of the same robot: it is
    shown a frame whenever one is due at its display rate. ``on_step``, if given, is called
    with the time after every control step (a progress bar, a memory probe); ``on_control``, with
    what the controller is given at every control step, (t, q, v, measurement), before it runs (the
    replay benchmark records them). With ``log_dir`` the log streams to memory-mapped ``.npy`` files
    there (:mod:`.run_log`) instead of memory.
    """
    robot = (robots.load(scenario.robot) if isinstance(scenario.robot, str)
             else robots.load_robot(scenario.robot, with_geometry=viewer is not None))
    dt = 1e-3
    if not robot.floating_base:
        if scenario.faults != Faults():
            raise ParameterError(f"{robot.name}: faults are simulated in pybullet; the planar model has none")
        if any(scenario.ft_noise):
            raise ParameterError(f"{robot.name} has no force/torque sensors to add noise to (its CoP is the "
                                 "simulated ground reaction)")
        return _simulate(scenario, robot, PlanarSim(robot, dt), dt, viewer, on_step, log_dir, on_control)
    sim = PybulletSim(robot, dt=dt, mu=scenario.mu, ft_noise=scenario.ft_noise, seed=scenario.faults.seed,
                      faults=scenario.faults)
    try:
        return _simulate(scenario, robot, sim, dt, viewer, on_step, log_dir, on_control)
    finally:
        sim.close()


def _frame(controller, sim, scenario: Scenario, q, cop, t, info, in_contact: list[str]) -> Frame:
    """What the viewer shows now: CoM, its reference, CoP, the support polygon of the feet measured in
    contact, contact forces, the push and the controller's markers."""
    state = controller.state
    forces = []
    if info.solution is not None:
        for name in info.solution.problem.contacts:
            forces.extend(zip(*info.solution.point_forces(name)))
    reference = state.com.copy() if info.com_reference is None else info.com_reference
    active = [p for p in scenario.pushes if p.active(t)]
    push = (sim.push_point(active[0]), np.asarray(active[0].force, float)) if active else None
    text = f"push {np.linalg.norm(active[0].force):.0f} N" if active else ""
    corners = [state.frame_placement(state.robot.frame_id(c)).translation for side in in_contact
               for c in state.robot.corner_frames(side)]
    support = None
    if corners:
        hull = balance.support_polygon(np.array(corners))
        support = np.column_stack([hull, np.zeros(len(hull))])
    return Frame(q=q, com=state.com.copy(), com_ref=reference, cop=cop, support=support, forces=forces, push=push,
                 text=text, markers=info.marker_points())


def support_polygon(robot, q) -> np.ndarray:
    """Convex hull (in order, on the ground) of the sole corners at configuration q."""
    hull = balance.support_polygon(robot.sole_corners(q))
    return np.column_stack([hull, np.zeros(len(hull))])


def _ankle_x(robot, state, q0) -> float:
    """x of the ankle axis (the thesis measures CoP and CoM from it)."""
    if not robot.floating_base:
        return 0.0
    state.update(q0, np.zeros(robot.nv))
    return float(np.mean([state.frame(f.sole_frame).position[0] for f in robot.feet.values()]))


def _simulate(scenario: Scenario, robot, sim, dt: float, viewer, on_step, log_dir, on_control=None) -> RunResult:
    sim.check_pushes(scenario.pushes)
    q0 = robot.nominal_configuration()
    sim.reset(q0)
    if robot.floating_base:  # one unpowered millisecond: contact forces and sensor readings exist
        sim.step(np.zeros(robot.na))
        sim.steps, sim.time = 0, 0.0
    controller = build_controller(scenario, robot, scenario.control_period)
    if viewer is not None and robot.feet:
        viewer.set_support_polygon(support_polygon(robot, q0))
    steps = int(round(scenario.duration / dt))
    ankle_x = _ankle_x(robot, controller.state, q0)
    names = ("t", "com", "com_velocity", "com_reference", "cop", "cop_contacts", "tau", "q", "foot_fz",
             "foot_contact", "foot_on_ground", "soles", "sole_corners", "push", "violation", "qp_ok", "qp_partial",
             "qp_relaxed", "time_us", "sensor_substituted") + tuple(controller.log_names)
    soles = [robot.frame_id(foot.sole_frame) for foot in robot.feet.values()]
    corners = [[robot.frame_id(c) for c in robot.corner_frames(side)] for side in robot.feet] if robot.floating_base else []
    fell, reason = False, None
    wall = time.perf_counter()
    hold = scenario.control_steps(dt)
    log = RunLog(names, -(-steps // hold), log_dir)  # one row per control step, allocated once
    tau = np.zeros(robot.na)  # replaced at step 0, the first control step
    # the planar model's fall, its CoP leaving the sole, is an instant's: it is checked every step
    check_every = max(1, int(round(FALL_CHECK_PERIOD / (hold * dt)))) if robot.floating_base else 1
    airborne = 0.0
    # the faults' delays: the controller reads what the sensors said, and its torques act, that many steps late
    true_com = scenario.faults.changes_model
    readings = collections.deque(maxlen=scenario.faults.sensor_delay + 1)
    # with a sensor delay the controller's state is late: the log's CoM and soles come from the present one
    present = ModelState(robot) if scenario.faults.sensor_delay else None
    commands = collections.deque(maxlen=scenario.faults.control_delay + 1)
    monitor = SensorMonitor()
    for k in range(steps):
        if k % hold:  # between control steps the torques are held (zero-order hold)
            sim.step(tau, scenario.pushes)
            continue
        t = k * dt
        t0 = time.perf_counter()
        q, v = sim.state()
        try:
            measurement = monitor.check(sim.measurement())  # a failed F/T sensor bridged, and counted
        except StateError:  # the planar model's foot would leave the ground
            fell, reason = True, "no normal force on the feet"
            break
        airborne = airborne + hold * dt if not measurement.normal_force else 0.0
        if airborne > AIRBORNE_LIMIT:
            fell, reason = True, f"no foot on the ground for {AIRBORNE_LIMIT * 1e3:.0f} ms"
            break
        cop = measurement.cop
        readings.append((q, v, measurement))
        if on_control is not None:
            on_control(t, *readings[0])
        t1 = time.perf_counter()
        try:
            command, info = controller.step(t, *readings[0])
        except WbcError as exc:
            fell, reason = True, f"controller failed: {exc}"
            break
        t2 = time.perf_counter()
        commands.append(command)
        tau = commands[0]
        cop_contacts, on_ground = sim.reference_cop(), sim.feet_on_ground()  # read with the sensors, before the step
        sim.step(tau, scenario.pushes)
        t3 = time.perf_counter()
        state = controller.state if present is None else present.update(q, v)
        log["t"].append(t)
        # the true CoM under model error (the controller's model computes another one)
        log["com"].append(sim.com() if true_com else state.com.copy())
        log["com_velocity"].append(state.com_velocity.copy())
        log["com_reference"].append(state.com.copy() if info.com_reference is None else info.com_reference.copy())
        log["cop"].append(cop)
        log["cop_contacts"].append(cop_contacts)
        log["tau"].append(tau)
        log["q"].append(q[robot.nq - robot.na :].copy())
        log["foot_fz"].append([foot.normal_force for foot in measurement.feet.values()])
        log["foot_contact"].append([foot.contact for foot in measurement.feet.values()])
        log["foot_on_ground"].append(on_ground)
        log["soles"].append([state.frame_placement(fid).translation.copy() for fid in soles])
        log["sole_corners"].append([[state.frame_placement(fid).translation.copy() for fid in foot] for foot in corners])
        for name in controller.log_names:
            log[name].append(info.values[name])
        log["push"].append(float(any(p.active(t) for p in scenario.pushes)))
        log["sensor_substituted"].append(float(len(measurement.substituted)))
        solution = info.solution
        log["violation"].append(solution.problem.max_violation(solution.x) if solution else 0.0)
        log["qp_ok"].append(float(solution.ok) if solution else 1.0)
        log["qp_partial"].append(float(solution is not None and solution.unsolved_priority is not None))
        log["qp_relaxed"].append(float(solution is not None and solution.relaxed))
        log["time_us"].append((1e6 * (t1 - t0), 1e6 * (t2 - t1), 1e6 * solution.solve_time if solution else 0.0,
                               1e6 * (t3 - t2)))
        if on_step is not None:
            on_step(t)
        if viewer is not None and viewer.due(t):
            in_contact = measurement.in_contact() if robot.floating_base else []
            viewer.show(t, _frame(controller, sim, scenario, q, cop, t, info, in_contact))
        if (k // hold) % check_every == 0:
            reason = sim.fallen(q, cop)
            if reason:
                fell = True
                break
    wall = time.perf_counter() - wall
    arrays = log.arrays()
    arrays["ankle_x"] = np.array(ankle_x)
    corners_x = robot.sole_corners(q0)[:, 0]
    arrays["sole_x"] = np.array([corners_x.min(), corners_x.max()])
    arrays["feet"] = np.array(list(robot.feet))  # the order of the per-foot columns
    metrics = compute_metrics(arrays, scenario.pushes, robot.joint_names, fell, reason, wall, controller.steps)
    metrics["scenario"] = scenario.name
    metrics["robot"] = scenario.robot if isinstance(scenario.robot, str) else robot.name
    metrics["controller"] = scenario.controller
    metrics["control_period_s"] = scenario.control_period
    metrics["approach"] = scenario.approach
    metrics["solver"] = scenario.solver
    return RunResult(scenario, metrics, arrays, list(robot.joint_names))
