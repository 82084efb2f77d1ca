"""The pybullet bridge, the CoP estimate against pybullet's contact points, and
short closed-loop push scenarios that must not fall."""

import numpy as np
import pinocchio as pin
import pytest

import robots
from scenarios import Push, Scenario, run
from scenarios.thesis import THESIS
from wbc.cop import cop_from_points, cop_from_sensors, cop_from_wrenches
from wbc.errors import ParameterError, StateError
from wbc.sim import PybulletSim


@pytest.fixture(scope="module")
def huron_sim():
    robot = robots.load("huron")
    sim = PybulletSim(robot)
    yield robot, sim
    sim.close()


@pytest.mark.parametrize("name", ["huron", "talos_legs"])
def test_state_bridge_round_trips(name, rng):
    """Pinocchio state → pybullet → Pinocchio state, exactly; Talos's base inertial frame is off the
    link origin and rotated."""
    robot = robots.load(name)
    sim = PybulletSim(robot)
    for _ in range(5):
        q = robot.nominal_configuration()
        q[:3] += rng.normal(0, 0.05, 3)
        q[3:7] = pin.Quaternion(pin.exp3(rng.normal(0, 0.3, 3))).coeffs()  # (x, y, z, w)
        q[7:] += rng.normal(0, 0.1, robot.na)
        v = rng.normal(0, 0.5, robot.nv)
        sim.reset(q, v)
        q_back, v_back = sim.state()
        assert np.allclose(pin.difference(robot.model, q, q_back), 0.0, atol=1e-9)
        assert np.allclose(v_back, v, atol=1e-9)
    sim.close()


def test_cop_from_sensors_matches_contact_points(huron_sim):
    """Standing, leaning forward and leaning back: the two-sensor ZMP equals pybullet's CoP."""
    robot, sim = huron_sim
    for lean in (0.0, 0.04, -0.03):
        q = robot.nominal_configuration()
        for side in "lr":  # tilt both shanks: the CoM moves over the foot
            q[robot.model.joints[robot.model.getJointId(f"{side}_ankle_pitch")].idx_q] = -lean
        data = robot.model.createData()
        pin.framesForwardKinematics(robot.model, data, q)
        q[2] -= data.oMf[robot.frame_id("l_sole")].translation[2]
        sim.reset(q)
        for _ in range(200):  # hold the posture with stiff joint PD
            qs, vs = sim.state()
            sim.step(-400.0 * (qs[7:] - q[7:]) - 20.0 * vs[6:])
        sensors = sim.ft_sensors()
        cop, fz = cop_from_sensors(sensors, {s: sim.foot_inertia(s) for s in sensors})
        points = sim.contact_points()
        reference = cop_from_points(np.array([p for _, p, _ in points]), np.array([f for _, _, f in points]))
        assert fz == pytest.approx(robot.mass * 9.81, rel=0.02)
        assert np.allclose(cop[:2], reference[:2], atol=1e-3), (lean, cop, reference)


def test_cop_formula_and_errors():
    # one sensor 0.1 m above the ground, 100 N down on it applied 2 cm ahead: τ_y = −(0.02)(100)
    cop = cop_from_wrenches([np.array([0.0, 0.0, 0.1])], [np.array([0.0, 0.0, 100.0])], [np.array([0.0, -2.0, 0.0])])
    assert np.allclose(cop, [0.02, 0.0, 0.0])
    with pytest.raises(StateError, match="normal force"):
        cop_from_wrenches([np.zeros(3)], [np.zeros(3)], [np.zeros(3)])
    with pytest.raises(ParameterError):
        Push((80.0, 0.0, 0.0), start=1.0, duration=0.0)


def _short(name, **kw):
    """A short run of the thesis's controller (Table 3) unless ``gains`` says otherwise (the default's
    own tests are in test_capture_law.py)."""
    kw.setdefault("gains", THESIS)
    return Scenario(name, duration=kw.pop("duration", 2.5), **kw)


@pytest.mark.parametrize("approach", [1, 2])
def test_huron_recovers_from_80N(approach):
    result = run(_short("t80", approach=approach, pushes=(Push((80.0, 0, 0), 0.5, 0.1, height=0.1),)))
    m = result.metrics
    assert not m["fell"], m["fall_reason"]
    assert m["cop_peak_m"] < 0.172  # inside the sole (toe at 0.172 m from the ankle)
    assert m["cop_at_edge_s"] == 0.0  # the feet stay flat
    assert m["max_constraint_violation"] <= 1e-6


def test_a_slower_control_period_holds_the_torques_between_control_steps():
    with pytest.raises(ParameterError, match="multiple of the 0.001 s simulation step"):
        run(_short("odd", control_period=0.0025))
    with pytest.raises(ParameterError, match="control_period must be a positive number"):
        _short("zero", control_period=0.0)
    with pytest.raises(ParameterError, match="no force/torque sensors"):
        run(_short("noisy-planar", robot="huron_sagittal", ft_noise=(1.0, 0.1)))
    result = run(_short("t80-4ms", control_period=0.004, pushes=(Push((80.0, 0, 0), 0.5, 0.1, height=0.1),),
                        duration=1.5))
    m, t = result.metrics, result.log["t"]
    assert np.allclose(np.diff(t), 0.004) and np.isclose(m["sim_seconds"], 1.5)
    assert not m["fell"], m["fall_reason"]
    assert m["cop_peak_m"] < 0.172


@pytest.mark.parametrize("gains", [THESIS, None], ids=["thesis", "default"])
@pytest.mark.parametrize("force", [(-40.0, 0.0, 0.0), (0.0, 80.0, 0.0), (50.0, 50.0, 0.0)],
                         ids=["backward-40N", "sideways-80N", "diagonal-71N"])
def test_huron_recovers_from_pushes_in_other_directions(force, gains):
    """Backward (the heel is 0.05 m behind the ankle; 40 N is the default's robust maximum there),
    sideways and diagonal pushes, by the thesis's controller and the default; a level the back end
    cannot solve must not make the step hold a stale solution."""
    m = run(_short("dir", pushes=(Push(force, 0.5, 0.1, height=0.1),), duration=2.5, gains=gains)).metrics
    assert not m["fell"], m["fall_reason"]
    assert m["qp_fallbacks"] == 0


def test_huron_two_pushes():
    pushes = (Push((60.0, 0, 0), 0.5, 0.1), Push((60.0, 0, 0), 1.5, 0.1))
    m = run(_short("two", pushes=pushes, duration=3.0)).metrics
    assert not m["fell"], m["fall_reason"]


def test_quiet_standing_holds_still():
    m = run(_short("still", duration=1.5)).metrics
    assert not m["fell"]
    assert m["steady_state_com_error_m"] < 1e-3


def test_an_unrecoverable_push_is_detected_as_a_fall():
    m = run(_short("huge", pushes=(Push((400.0, 0, 0), 0.3, 0.2),), duration=2.0)).metrics
    assert m["fell"] and m["fall_reason"]


def test_talos_legs_recovers_by_changing_the_robot_only():
    pushes = (Push((60.0, 0, 0), 0.5, 0.1), Push((60.0, 0, 0), 1.5, 0.1))
    m = run(_short("two-talos", robot="talos_legs", pushes=pushes, duration=3.0)).metrics
    assert not m["fell"], m["fall_reason"]
    assert m["robot"] == "talos_legs"


def test_planar_model_ground_reaction_is_the_static_balance():
    """Standing still on its own dynamics: the ground holds the weight under the CoM."""
    from wbc.sim import PlanarSim

    planar = robots.load("huron_sagittal")
    sim = PlanarSim(planar)
    q = np.array([0.05, -0.1, 0.08])
    sim.reset(q)  # holds with gravity-compensating torques
    cop, fz = sim.measure()
    data = planar.model.createData()
    com = pin.centerOfMass(planar.model, data, q)
    assert fz == pytest.approx(planar.mass * 9.81, rel=1e-9)
    assert cop[0] == pytest.approx(com[0], abs=1e-9)
    sim.step(pin.computeGeneralizedGravity(planar.model, data, q))
    assert np.allclose(sim.state()[0], q, atol=1e-12) and np.allclose(sim.state()[1], 0.0, atol=1e-12)


def test_planar_push_moves_the_cop_forward():
    from wbc.sim import PlanarSim

    planar = robots.load("huron_sagittal")
    sim = PlanarSim(planar)
    sim.reset(np.zeros(3))
    tau = pin.computeGeneralizedGravity(planar.model, planar.model.createData(), np.zeros(3))
    sim.step(tau, (Push((80.0, 0.0, 0.0), 0.0, 0.1),))  # joints held: the push's moment reaches the ground
    cop, _ = sim.measure()
    assert cop[0] > 0.003  # forward, as Eq. 15 says (the joints yield, so less than the rigid-body shift)


def test_sensor_noise_is_gaussian_with_the_given_spread():
    robot = robots.load("huron")
    with PybulletSim(robot, ft_noise=(2.0, 0.1), seed=3) as noisy:
        noisy.reset(robot.nominal_configuration())
        noisy.step(np.zeros(robot.na))
        readings = np.array([noisy.ft_sensors()["left"].force for _ in range(400)])
    assert readings.std(axis=0) == pytest.approx([2.0, 2.0, 2.0], rel=0.15)


def test_welded_foot_limits_predict_the_planar_ground_reaction(rng):
    """The constraint's CoP, normal and friction rows, evaluated at the accelerations the
    planar dynamics produce, equal the ground reaction the simulator computes (RNEA)."""
    from tasks import WeldedFootLimits
    from wbc import ModelState, Stack
    from wbc.sim import PlanarSim

    planar = robots.load("huron_sagittal")
    sim = PlanarSim(planar)
    limits = WeldedFootLimits("welded", mu=0.7, f_min=0.0)
    Stack(planar, []).add_constraint(limits)
    state = ModelState(planar)
    back, front = planar.foot("welded").sole.back, planar.foot("welded").sole.front
    for _ in range(5):
        q, v = rng.uniform(-0.3, 0.3, 3), rng.uniform(-1.0, 1.0, 3)
        tau = pin.computeGeneralizedGravity(planar.model, planar.model.createData(), q) + rng.normal(0, 3, 3)
        sim.reset(q, v, tau)
        force, _ = sim.ground_wrench()
        cop, fz = sim.measure()
        qdd = pin.aba(planar.model, planar.model.createData(), q, v, tau)
        rows = limits.compute(state.update(q, v))
        value = rows.terms["qdd"] @ qdd - rows.lower  # front margin, back margin, F_z, μF_z − F_x, μF_z + F_x
        assert value[2] == pytest.approx(fz, rel=1e-9)
        assert front - value[0] / fz == pytest.approx(cop[0], abs=1e-9)
        assert -back + value[1] / fz == pytest.approx(cop[0], abs=1e-9)
        assert (value[4] - value[3]) / 2 == pytest.approx(force[0], abs=1e-9)


def test_constant_rate_reaching_law_chatters_where_the_variable_power_law_does_not():
    """Thesis Sec. 5.3.1 (Fig. 39): with the constant rate law −k sgn(s) the torques chatter
    on the sliding surface, i.e. while standing (pushed, the robot is in the reaching phase)."""
    from scenarios.controllers import StandingGains

    def index(gains):
        m = run(Scenario("law", approach=1, duration=0.6, gains=gains)).metrics
        assert not m["fell"]
        return m["chattering_index"]

    assert index(StandingGains.constant_rate()) > 5 * index(StandingGains())


def test_the_push_outcome_of_a_one_push_scenario():
    """``push_outcome`` scales a one-push scenario's push (feet flat at 40 N, a fall at 600 N) and
    refuses a scenario with two pushes (the robust maximum itself: tests/test_robust_maximum.py)."""
    from scenarios.maxpush import FELL, FLAT, push_outcome

    outcome = push_outcome(Scenario("search", pushes=(Push((80.0, 0.0, 0.0), 0.1, 0.1),), duration=1.0), settle=1.0)
    assert outcome(40.0) == FLAT and outcome(600.0) == FELL
    two = Scenario("two", pushes=(Push((60.0, 0.0, 0.0), 0.1, 0.1), Push((60.0, 0.0, 0.0), 0.5, 0.1)))
    with pytest.raises(ParameterError, match="one push"):
        push_outcome(two)
    from scenarios.controllers import StandingGains

    with pytest.raises(ParameterError, match="reaching"):
        StandingGains(reaching="exponential")


def test_comparison_laws_are_the_thesis_ones():
    """Sec. 5.3: Abdallah–Goswami's reflex L̇_x = −k₂ L_x has no position term; CPRL saturates."""
    from scenarios.controllers import StandingGains

    ag = StandingGains.abdallah_goswami().linear_law()
    assert ag(np.array([0.05]), np.array([0.2])) == pytest.approx([-0.4])  # −k₂ ċ, k₂ = 2
    assert ag(np.array([0.3]), np.array([0.0])) == pytest.approx([0.0])
    cprl = StandingGains.constant_power().reaching_law()
    s = np.array([-2.0, -0.3, 0.3, 2.0])
    assert np.allclose(cprl(s), -np.abs(s) ** 3 * np.clip(s / 0.6, -1, 1))
    with pytest.raises(ParameterError, match="linear"):
        StandingGains(linear="lqr")


def test_posture_momentum_is_the_posture_laws_angular_momentum_with_the_feet_held(rng):
    """trunk="posture_momentum": Ḣ_y from the posture law's accelerations and the least-squares
    base acceleration for still soles, against Pinocchio's own centroidal momentum rate."""
    import pinocchio as pin

    from scenarios.controllers import StandingGains, StandingPushRecovery

    robot = robots.load("huron")
    controller = StandingPushRecovery(robot, gains=StandingGains(trunk="posture_momentum"))
    q = robot.nominal_configuration()
    q[7:] += rng.normal(0.0, 0.05, robot.na)
    v = np.concatenate([np.zeros(6), rng.normal(0.0, 0.3, robot.na)])
    s = controller.state.update(q, v)
    value = controller.posture_momentum()
    p = controller.posture
    qdd = np.zeros(robot.nv)
    qdd[p.v_idx] = p.law(s.q[p.q_idx] - p.position, s.v[p.v_idx] - p.velocity)
    soles = [s.frame(f.sole_frame) for f in robot.feet.values()]
    J = np.vstack([f.jacobian for f in soles])
    drift = np.concatenate([f.drift for f in soles])
    qdd[:6] = np.linalg.lstsq(J[:, :6], -(J[:, 6:] @ qdd[6:] + drift), rcond=None)[0]
    data = robot.model.createData()
    pin.computeCentroidalMomentumTimeVariation(robot.model, data, q, v, qdd)
    assert value == pytest.approx(data.dhg.angular[1], abs=1e-9)
    with pytest.raises(ParameterError, match="trunk"):
        StandingGains(trunk="none")


@pytest.mark.parametrize("name", ["huron", "huron_sagittal"])
def test_static_torque_descent_is_a_newton_step_back_to_upright(name, rng):
    """Abdallah–Goswami's recovery, q̇_ref = −J⁻¹G: a small displacement along the free
    motion (soles still) is undone in one unit of time, to first order, on top of the step
    from home to the nearby posture of zero static torque (HURON's feet put its CoM 6 mm
    ahead of the ankles)."""
    import pinocchio as pin

    from scenarios.controllers import StandingGains, StandingPushRecovery
    from wbc.linearization import linearize_standing

    robot = robots.load(name)
    controller = StandingPushRecovery(robot, approach=1, gains=StandingGains.abdallah_goswami())
    q0 = robot.nominal_configuration()
    N = linearize_standing(robot, q0).N
    controller.state.update(q0, np.zeros(robot.nv))
    at_home = controller.recovery.velocity(controller.state)
    q = pin.integrate(robot.model, q0, N @ rng.normal(0.0, 1e-3, N.shape[1]))
    controller.state.update(q, np.zeros(robot.nv))
    displacement = pin.difference(robot.model, q0, q)
    step = controller.recovery.velocity(controller.state) - at_home
    assert np.allclose(step, -displacement, atol=0.05 * np.abs(displacement).max())


def test_abdallah_goswami_switches_its_reflex_by_the_com_speed():
    """Reflex (momentum level) on above reflex_on, off again below reflex_off; recovery always."""
    from scenarios.controllers import StandingGains, StandingPushRecovery

    robot = robots.load("huron")
    controller = StandingPushRecovery(robot, approach=1, gains=StandingGains.abdallah_goswami())
    q, cop = robot.nominal_configuration(), np.array([0.006, 0.0, 0.0])
    names = lambda: {t.name for t, _, _ in controller.stack.tasks}  # noqa: E731
    controller.compute(q, np.zeros(robot.nv), cop, 364.0)
    assert "L_x" not in names() and "posture" in names()
    v = np.zeros(robot.nv)
    v[0] = 0.2  # the base (and the CoM) moving forward at 0.2 m/s
    controller.compute(q, v, cop, 364.0)
    assert {"L_x", "H_y", "posture"} <= names()
    v[0] = 0.03  # between the thresholds: stays on
    controller.compute(q, v, cop, 364.0)
    assert "L_x" in names()
    controller.compute(q, np.zeros(robot.nv), cop, 364.0)
    assert "L_x" not in names()
    with pytest.raises(ParameterError, match="reflex_off"):
        StandingGains(reflex_on=0.01, reflex_off=0.05)


def test_pushes_on_named_bodies(huron_sim):
    """A push names the body it acts on; an unknown one is an error naming the links."""
    from robots.sagittal import ANKLE_HEIGHT, THESIS_LINKS
    from wbc.sim import PlanarSim

    planar = PlanarSim(robots.load("huron_sagittal"))
    planar.reset(np.zeros(3))
    knee = planar.push_point(Push((10.0, 0.0, 0.0), 0.0, 0.1, body="thigh"))
    assert np.allclose(knee, [0.0, 0.0, ANKLE_HEIGHT + THESIS_LINKS[0].length])
    hip = planar.push_point(Push((10.0, 0.0, 0.0), 0.0, 0.1))
    assert np.isclose(hip[2], ANKLE_HEIGHT + THESIS_LINKS[0].length + THESIS_LINKS[1].length + 0.1)
    with pytest.raises(ParameterError, match="no such link; links: crus, thigh, hip"):
        planar.check_pushes((Push((10.0, 0.0, 0.0), 0.0, 0.1, body="shin"),))
    robot, sim = huron_sim
    with pytest.raises(ParameterError, match="'l_knee_link': huron has no such link"):
        sim.check_pushes((Push((10.0, 0.0, 0.0), 0.0, 0.1, body="l_knee_link"),))
    sim.reset(robot.nominal_configuration())
    on_pelvis = sim.push_point(Push((10.0, 0.0, 0.0), 0.0, 0.1, body="pelvis", point=(0.0, 0.0, 0.05)))
    assert np.allclose(on_pelvis, robot.nominal_configuration()[:3] + [0.0, 0.0, 0.05])


@pytest.mark.parametrize("start, duration", [(1.0, 0.1), (0.2, 0.1), (2.0, 0.1), (0.3, 0.05)])
def test_a_push_acts_for_its_duration_in_steps(start, duration, huron_sim):
    """A push of T seconds from a step acts on T/dt steps, from that step: compared on a running sum
    of dt the thesis's 0.1 s push from 1 s acted on 101 steps, and one from 2 s began a step late.
    The log's push flag marks the same steps."""
    robot, sim = huron_sim
    push = Push((30.0, 0.0, 0.0), start, duration)
    sim.reset(robot.nominal_configuration())
    applied, step = [], [0]
    apply = sim.p.applyExternalForce
    try:
        sim.p.applyExternalForce = lambda *args, **kwargs: (applied.append(step[0]), apply(*args, **kwargs))
        for step[0] in range(int(round((start + duration) / sim.dt)) + 5):
            sim.step(np.zeros(robot.na), (push,))
    finally:
        sim.p.applyExternalForce = apply
    first = int(round(start / sim.dt))
    assert applied == list(range(first, first + int(round(duration / sim.dt))))
    if start <= 0.3:
        log = run(Scenario("flag", duration=start + duration + 0.01, pushes=(push,))).log
        assert np.flatnonzero(log["push"]).tolist() == applied


def test_the_logged_contact_cop_is_the_sensors_step_and_the_com_the_present_one(huron_sim):
    """The CoP of pybullet's contact points is logged from the step the sensors were read in (it
    was a physics step late, and the CoP estimate's error read 6 mm where it is a fraction of one);
    pybullet's own CoM is that of the links where they are now."""
    metrics = run(Scenario("cop", duration=1.5, pushes=(Push((80.0, 0.0, 0.0), 0.2, 0.1),))).metrics
    assert metrics["cop_estimate_error_m"] < 1e-3
    robot, sim = huron_sim
    sim.reset(robot.nominal_configuration())
    tau = np.zeros(robot.na)
    tau[robot.joint_index("l_hip_pitch")] = 20.0  # the links move against the base
    for _ in range(30):
        sim.step(tau)
        q, v = sim.state()
        data = robot.model.createData()
        np.testing.assert_allclose(sim.com(), pin.centerOfMass(robot.model, data, q), atol=1e-6)
