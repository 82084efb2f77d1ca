"""The stepping controller's planner (Eq. 61-64 on hand-built states, the swing leg from the push
direction, reach clipping) and its contact switching (single-support solutions against the
equations of motion and the wrench cone, the swing foot carrying no force)."""

import numpy as np
import pinocchio as pin
import pytest

import robots
from scenarios.controllers import StandingGains
from scenarios.controllers.step_planner import PlannerGains, StepPlanner
from scenarios.controllers.stepping import SteppingGains, SteppingStack
from scenarios.controllers.swing_ik import SwingLegIK
from wbc.testing import check_solution
from wbc import ModelState
from wbc.balance import capture_point, nearest_in_polygon
from wbc.errors import ParameterError


def _qv(robot, velocity):
    """The nominal stance with the whole robot moving at ``velocity`` (world, m/s): the base twist."""
    q = robot.nominal_configuration()
    v = np.zeros(robot.nv)
    v[:3] = velocity  # the base is upright: local axes are world axes
    return q, v


def _moving(robot, velocity):
    return ModelState(robot).update(*_qv(robot, velocity))


def test_the_planner_steps_only_when_the_damped_cop_leaves_the_support(huron):
    planner = StepPlanner(huron, PlannerGains(), 0.3)
    still = _moving(huron, [0.0, 0.0, 0.0])
    step, margin = planner.should_step(still, ["left", "right"])
    assert not step and margin > 0.04  # the CoM is 6 mm ahead of the ankles, inside the soles
    slow = _moving(huron, [0.1, 0.0, 0.0])
    assert not planner.should_step(slow, ["left", "right"])[0]
    fast = _moving(huron, [0.6, 0.0, 0.0])
    step, margin = planner.should_step(fast, ["left", "right"])
    assert step and margin < 0
    # Eq. 63 by hand: p_x = c_x + c_z d_l L_x / (m g) (no angular momentum in a pure translation)
    when = planner.cops(fast)[0]
    expected = fast.com[0] + fast.com[2] * 6.0 * fast.momentum[0] / (huron.mass * 9.81)
    assert when[0] == pytest.approx(expected) and when[1] == pytest.approx(0.0, abs=1e-9)


def test_one_sole_polygon_is_its_rectangle_counter_clockwise(huron):
    """The planner's single-sole polygon skips the hull: the same points as the hull of its corners, in
    counter-clockwise order, for a sole turned and tilted (an ankle rolled 0.2 rad, the base yawed)."""
    from wbc.balance import polygon_centroid, polygon_margin, support_polygon

    planner = StepPlanner(huron, PlannerGains(), 0.3)
    q, v = _qv(huron, [0.0, 0.0, 0.0])
    q[3:7] = pin.Quaternion(pin.utils.rotate("z", 0.7)).coeffs()
    q[7 + huron.joint_names.index("r_ankle_roll")] += 0.2
    state = ModelState(huron).update(q, v)
    for side in huron.feet:
        fast = planner.polygon(state, [side], 0.01)
        placement = state.frame_placement(planner.sole_frames[side])
        hull = support_polygon(planner._corners(side, 0.01) @ placement.rotation.T + placement.translation)
        assert sorted(map(tuple, np.round(fast, 12))) == sorted(map(tuple, np.round(hull, 12)))
        assert polygon_centroid(fast) == pytest.approx(polygon_centroid(hull))
        assert polygon_margin(polygon_centroid(hull), fast) > 0  # counter-clockwise: inside is positive


def test_the_swing_leg_follows_the_push_and_the_foothold_its_reach(huron):
    planner = StepPlanner(huron, PlannerGains(planner="momentum"), 0.3)  # the foothold at Eq. 63-64's CoP
    loads = {"left": 150.0, "right": 210.0}
    forward = planner.plan(_moving(huron, [0.6, 0.0, 0.0]), loads)
    assert forward.swing == "left" and forward.stance == "right"  # forward: the less loaded foot
    assert forward.foothold[0] > forward.start[0] + 0.1
    assert forward.foothold[1] == pytest.approx(forward.start[1], abs=1e-9)  # not narrower than the stance
    left = planner.plan(_moving(huron, [0.1, 0.5, 0.0]), loads)
    right = planner.plan(_moving(huron, [0.1, -0.5, 0.0]), loads)
    assert left.swing == "left" and right.swing == "right"  # a push to the left steps the left foot
    assert left.foothold[1] > left.stance_position[1] + 0.15 and right.foothold[1] < right.stance_position[1] - 0.15
    huge = planner.plan(_moving(huron, [5.0, 0.0, 0.0]), loads)
    centre = (huron.foot("left").sole.front - huron.foot("left").sole.back) / 2
    assert huge.foothold[0] + centre == pytest.approx(huge.stance_position[0] + centre + planner.gains.max_step)
    wide = planner.plan(_moving(huron, [0.0, 5.0, 0.0]), loads)
    assert wide.foothold[1] - wide.stance_position[1] == pytest.approx(0.35)  # max_width
    assert np.allclose(forward.midpoint, 0.5 * (forward.foothold[:2] + forward.stance_position[:2]) + [centre, 0.0])
    with pytest.raises(ParameterError, match="planner"):
        PlannerGains(planner="oracle")


@pytest.mark.parametrize("planner_name", ["momentum", "predicted_capture"])
def test_a_turned_robot_plans_the_turned_step(huron, planner_name):
    """The plan turns with the robot: the whole robot yawed 40° about the vertical through the
    origin, moving the same way in its own axes, gets the same step turned 40°, its reach clipped
    along the stance sole's heading and across it (clipped in world x and y, a fast push forward
    put the left foot 2 cm to the right of the right one)."""
    planner = StepPlanner(huron, PlannerGains(planner=planner_name), 0.3)
    loads = {"left": 150.0, "right": 210.0}
    for velocity in ([5.0, 0.0, 0.0], [0.6, 0.05, 0.0], [0.3, 5.0, 0.0]):  # past the reach, within it, wide
        straight = planner.plan(_moving(huron, velocity), loads)
        yaw = np.deg2rad(40.0)
        turn = pin.utils.rotate("z", yaw)
        q, v = _qv(huron, velocity)
        q[:3] = turn @ q[:3]
        q[3:7] = pin.Quaternion(turn).coeffs()
        turned = planner.plan(ModelState(huron).update(q, v), loads)  # v is in the base's axes: turned too
        assert (turned.swing, turned.stance) == (straight.swing, straight.stance)
        np.testing.assert_allclose(turned.foothold, turn @ straight.foothold, atol=1e-9)
        np.testing.assert_allclose(turned.midpoint, (turn @ np.r_[straight.midpoint, 0.0])[:2], atol=1e-9)
        across = (turn.T @ (turned.foothold - turned.stance_position))[1]
        assert across * (1.0 if turned.swing == "left" else -1.0) >= planner.gains.min_width - 1e-9


def _pendulum(com, velocity, cop, height, duration, dt=1e-5):
    """The capture point after ``duration`` of the linear inverted pendulum on the fixed CoP, by
    integration (x y)."""
    c, v = np.array(com[:2], float), np.array(velocity[:2], float)
    omega2 = 9.81 / height
    for _ in range(int(round(duration / dt))):
        v = v + omega2 * (c - cop) * dt
        c = c + v * dt
    return c + v / np.sqrt(omega2)


def test_the_predicted_capture_point_is_the_pendulums(huron):
    """The default foothold: the capture point T from now with the CoP held at the point of the
    stance sole (shrunk by the controller's CoP margin) nearest it, checked against an integration
    of the pendulum, then moved ``capture_margin`` further on."""
    gains = PlannerGains(capture_margin=0.04)
    margin = 0.015
    planner = StepPlanner(huron, gains, 0.3, cop_margin=margin)
    sole = huron.foot("right").sole
    for speed in (0.5, 1.2):  # the capture point inside the stance sole along x, then past its toe
        state = _moving(huron, [speed, 0.0, 0.0])
        xi = planner.cops(state)[2]
        origin = state.frame_placement(planner.sole_frames["right"]).translation
        # the upright nominal stance: the sole is axis-aligned, its CoP box is its rectangle shrunk
        cop = np.clip(xi, origin[:2] + [-sole.back + margin, -sole.half_width + margin],
                      origin[:2] + [sole.front - margin, sole.half_width - margin])
        grown = _pendulum(state.com, state.com_velocity, cop, state.com[2], 0.3)
        predicted = planner.predicted_capture(state, "right", xi, 0.3)
        assert np.linalg.norm(predicted - grown) == pytest.approx(gains.capture_margin, abs=1e-3)
        assert (predicted - grown) @ (grown - cop) > 0  # the margin is further on, away from the CoP
        assert predicted[1] > 0.05  # with the CoM between the feet it falls towards the swing side
        if speed < 1.0:
            assert xi[0] < origin[0] + sole.front - margin and grown[0] == pytest.approx(xi[0], abs=1e-3)
        else:
            assert grown[0] > xi[0] + 0.1
        # the swing sole's centre goes there (within the reach)
        foothold, _ = planner.foothold(state, "left", "right", 0.155, 0.3)
        assert foothold[0] + (sole.front - sole.back) / 2 == pytest.approx(min(predicted[0], origin[0] + (
            sole.front - sole.back) / 2 + gains.max_step))


@pytest.mark.parametrize("name", ["huron_bent", "talos_legs"])
def test_single_support_after_a_lift_off_ramp(name):
    """The stepping stack lifts a sole with a force ramp: its normal force stays under the bound,
    then its force block and rows are gone; single-support solutions meet the equations of motion
    and the stance sole's wrench cone while the swing sole follows its frame task."""
    robot = robots.load(name)
    gains = SteppingGains()
    s = SteppingStack(robot, gains, 0.9)
    q = robot.nominal_configuration()
    v = np.zeros(robot.nv)
    state = s.state.update(q, v)
    s.linear.set_reference(state.com.copy())
    s.height.set_reference(state.com.copy())
    s.posture.set_reference(q[7:])
    start = s.solve(0.0).normal_force("left")
    s.lift("left", start)
    ramp = gains.lift_ramp
    dt = ramp / 10  # the ramp starts at the first build after lift(), t = dt
    for k in range(1, 11):
        solution = s.solve(k * dt)
        assert solution.normal_force("left") <= start * (1 - (k - 1) * dt / ramp) + 1e-6
    assert solution.normal_force("left") <= 0.1 * start + 1e-6  # 9/10 of the ramp: a tenth of the force
    solution = s.solve(ramp + 1.5 * dt)
    assert "left" not in solution.problem.contacts and "f:left" not in solution.layout
    rotation = s.state.frame_placement(robot.frame_id(robot.foot("left").sole_frame)).rotation.copy()
    task = s.track_swing("left", rotation)
    target = s.state.frame_placement(robot.frame_id(robot.foot("left").sole_frame)).translation + [0.0, 0.0, 0.05]
    task.set_reference(pin.SE3(rotation, target))
    solution = s.solve(ramp + 2.5 * dt)
    assert solution.ok
    check_solution(solution)
    sole = s.state.frame(robot.frame_id(robot.foot("left").sole_frame))
    assert (sole.jacobian @ solution.qdd + sole.drift)[2] > 1.0  # the swing sole accelerates upwards
    s.land("left")
    solution = s.solve(ramp + 3.5 * dt)
    assert "left" in solution.problem.contacts and solution.normal_force("left") <= 1e-6  # the touchdown ramp starts at 0


def test_the_capture_point_reference_asks_for_the_cop_that_slows_it_most(huron):
    """In single support L̇_xy_des = m ω² (c − p), p the stance sole's point nearest the capture point
    (its toe for a fast forward CoM); after touchdown p also pulls the capture point to the goal."""
    s = SteppingStack(huron, SteppingGains(), 0.9)
    state = s.state.update(*_qv(huron, [1.2, 0.0, 0.0]))
    planner = StepPlanner(huron, PlannerGains(), 0.3)
    margin = 0.015
    sole = planner.polygon(state, ["right"], margin)
    s.follow_capture_point(sole, None, 0.0, state.com[2], capture_point(state.com, state.com_velocity))
    omega2 = 9.81 / state.com[2]
    cop = nearest_in_polygon(capture_point(state.com, state.com_velocity), sole)
    toe = state.frame_placement(planner.sole_frames["right"]).translation[0] + huron.foot("right").sole.front - margin
    assert cop[0] == pytest.approx(toe)
    desired = s.linear.desired_rate(state)[:3]
    assert desired[:2] == pytest.approx(huron.mass * omega2 * (state.com[:2] - cop))
    both = planner.polygon(state, ["left", "right"], margin)
    goal = both.mean(axis=0)
    xi = capture_point(state.com, state.com_velocity)
    s.follow_capture_point(both, goal, 3.0, state.com[2], xi)
    pulled = nearest_in_polygon(xi + 3.0 / np.sqrt(omega2) * (xi - goal), both)
    assert s.linear.desired_rate(state)[:2] == pytest.approx(huron.mass * omega2 * (state.com[:2] - pulled))


@pytest.mark.parametrize("name", ["huron_bent", "talos_legs"])
def test_the_swing_ik_reaches_its_target_from_the_measured_base(name):
    """Thesis Sec. 7.1.3's θ_r from the swing sole's reference (PlaCo's KinematicsSolver): along a
    0.2 m, 0.3 s swing the IK's sole is within 1 mm of the reference at every control step; the base
    and the stance leg stay where the measured configuration has them (also when it moves: a
    pitched trunk); θ̈_r has no start-up spike and stays that of a smooth motion."""
    robot = robots.load(name)
    dt = 1e-3
    ik = SwingLegIK(robot, dt)
    q = robot.nominal_configuration()
    ik.start(q, "left", "right")
    state = ModelState(robot).update(q, np.zeros(robot.nv))
    start = state.frame_placement(robot.frame_id(robot.foot("left").sole_frame))
    stance = [7 + robot.joint_index(j) for j in robot.leg_joints("right")]
    accelerations = []
    for k in range(300):
        s = k / 299
        target = pin.SE3(start.rotation, start.translation + [0.2 * s, 0.02 * s, 0.05 * np.sin(np.pi * s)])
        measured = q.copy()
        measured[3:7] = pin.Quaternion(pin.utils.rotate("y", 0.05 * s)).coeffs()  # the trunk pitches
        theta, rate, acceleration = ik.reference(target, measured)
        assert ik.sole_error(target) < 1e-3
        placed = np.asarray(ik.wrapper.state.q)
        assert np.allclose(placed[:7], measured[:7]) and np.allclose(placed[stance], measured[stance])
        if k < 2:
            assert not np.any(acceleration)  # too few samples for a second difference
        accelerations.append(np.abs(acceleration).max())
    assert max(accelerations) < 200.0  # rad/s²: a 0.3 s swing, not 1/dt² noise
    assert ik.joints == robot.leg_joints("left") and len(theta) == 6


def test_swing_modes_are_checked():
    with pytest.raises(ParameterError, match="swing"):
        SteppingGains(swing="teleport")


def test_failure_policies_are_checked_and_reach_the_qps(huron_bent):
    with pytest.raises(ParameterError, match="on_failure"):
        SteppingGains(on_failure="pray")
    with pytest.raises(ParameterError, match="on_failure"):
        StandingGains(on_failure="pray")
    gains = SteppingGains()
    assert gains.on_failure == "release" and gains.standing.on_failure == "release"
    assert SteppingStack(huron_bent, SteppingGains(on_failure="previous"), 0.9).qp.on_failure == "previous"


def test_the_stepping_contacts_hold_the_soles_unless_told_not_to(huron_bent):
    """``contact_kp`` (10 by default) gives the stepping stack's soles a hold (a PD, critically
    damped), ``None`` leaves Eq. 65's rigid contact; a non-positive gain is refused."""
    plain = SteppingStack(huron_bent, SteppingGains(contact_kp=None), 0.9)
    assert all(contact.hold is None for contact in plain.stack.contacts.values())
    held = SteppingStack(huron_bent, SteppingGains(), 0.9)
    laws = [contact.hold for contact in held.stack.contacts.values()]
    assert len(laws) == 2 and all(law.kp == 10.0 and law.kd == pytest.approx(2 * np.sqrt(10.0)) for law in laws)
    held.stack.remove_contact("left")
    held.land("left")  # a sole that lands is held too
    assert held.stack.contacts["left"].hold.kp == 10.0
    with pytest.raises(ParameterError, match="contact_kp"):
        SteppingGains(contact_kp=0.0)
