"""The standing controller's capture-point law on x (``StandingGains.capture()``): the CoP it asks
for and its capped return, the CoM acceleration of the linear inverted pendulum; and in closed loop
on HURON, a forward push the thesis's sliding mode survives only by rocking on its toes, with the
feet flat."""

import dataclasses
import math

import numpy as np
import pytest

import robots
from robots.huron import huron_description
from scenarios import Push, Scenario, run
from scenarios.controllers import StandingGains
from scenarios.controllers.standing import GRAVITY, StandingPushRecovery
from wbc.errors import ParameterError, StateError


@pytest.mark.parametrize("speed, offset", [(0.02, 0.0), (0.6, 0.0), (0.0, 0.2)], ids=["inside", "clipped", "capped"])
def test_the_cop_drives_the_capture_point_home_within_the_soles(speed, offset):
    robot = robots.load("huron")
    gains = StandingGains(linear="capture", capture_gain=2.0, capture_speed=0.05, sagittal_margin=0.015)
    controller = StandingPushRecovery(robot, gains=gains)
    q = robot.nominal_configuration()
    v = np.zeros(robot.nv)
    v[0] = speed  # the base (and the CoM with it) moving forward
    state = controller.state.update(q, v)
    controller.set_com_reference(state.com - np.array([offset, 0.0, 0.0]))  # the CoM `offset` ahead of it
    cop = controller._capture(0, controller.linear, gains.sagittal_margin, controller._corner_points())
    c, dc = state.com, state.com_velocity
    omega = math.sqrt(GRAVITY / c[2])
    xi = c[0] + dc[0] / omega
    rate = min(2.0 * (xi - controller.com_reference[0]), 0.05)
    xs = [state.frame_placement(robot.frame_id(f)).translation[0] for side in robot.feet for f in robot.corner_frames(side)]
    expected = min(max(xi + rate / omega, min(xs) + 0.015), max(xs) - 0.015)
    assert cop == pytest.approx(expected)
    assert (xi + rate / omega > max(xs) - 0.015) == (speed > 0.5)  # the fast case is the clipped one
    assert (rate == 0.05) == (offset > 0 or speed > 0.5)  # a far reference: the return is capped
    assert controller.linear.acceleration[0] == pytest.approx(omega**2 * (c[0] - expected))
    np.testing.assert_allclose(controller.linear.com_acceleration(state), [omega**2 * (c[0] - expected), 0, 0])
    np.testing.assert_allclose(controller.com_reference, state.com - [offset, 0, 0])  # the reference kept


@pytest.mark.parametrize("changes, message", [({"capture_speed": 0.0}, "capture_speed"),
                                              ({"capture_gain": -1.0}, "capture_gain"),
                                              ({"linear": "nosuch"}, "linear")])
def test_bad_capture_gains_are_named(changes, message):
    with pytest.raises(ParameterError, match=message):
        StandingGains(**changes)


def test_a_scenario_s_default_gains_are_momentum_capture_and_the_thesis_s_on_the_planar_model():
    assert Scenario("3d").standing_gains == StandingGains.momentum_capture()
    assert Scenario("3d", robot="talos_legs").standing_gains == StandingGains.momentum_capture()
    assert Scenario("planar", robot="huron_sagittal").standing_gains == StandingGains()
    fixed = dataclasses.replace(huron_description(), floating_base=False)  # a user's fixed-base description
    assert Scenario("fixed", robot=fixed).standing_gains == StandingGains()
    assert Scenario("own", gains=StandingGains.quiet()).standing_gains == StandingGains.quiet()
    with pytest.raises(ParameterError, match="gains must be a StandingGains"):
        Scenario("bad", gains="momentum_capture")


def test_the_planar_model_has_no_soles_for_the_capture_law():
    with pytest.raises(ParameterError, match="floating-base"):
        StandingPushRecovery(robots.load("huron_sagittal"), gains=StandingGains.capture())
    with pytest.raises(ParameterError, match="capture_momentum"):  # not silently ignored on y
        StandingPushRecovery(robots.load("huron_sagittal"), gains=StandingGains(lateral="capture", capture_momentum=True))


def test_a_130N_push_forward_the_sliding_mode_rocks_through_the_capture_law_keeps_the_feet_flat():
    push = (Push((130.0, 0.0, 0.0), 1.0, 0.1, height=0.1),)
    thesis = run(Scenario("thesis", pushes=push, duration=3.0, gains=StandingGains())).metrics
    capture = run(Scenario("capture", pushes=push, duration=3.0, gains=StandingGains.capture())).metrics
    assert not thesis["fell"] and thesis["cop_at_edge_s"] > 0.05  # on its toes
    assert not capture["fell"] and capture["cop_at_edge_s"] == 0.0 and capture["cop_peak_m"] < 0.165
    assert capture["chattering_index"] < 0.05


@pytest.mark.parametrize("axis", [0, 1], ids=["x", "y"])
@pytest.mark.parametrize("fast", [False, True], ids=["inside", "clipped"])
def test_counting_the_angular_momentum_the_qps_cop_is_the_capture_laws(axis, fast):
    """``momentum_capture()``: on each axis the capture point counts the angular momentum (H_y on x,
    −H_x on y; from a state whose soles do not move), and L̇_des folds Ḣ_des in, so that the QP's own CoP is the one the law asks for
    (against the formula rebuilt here), at the soles' edge less the margin when clipped, while Ḣ is
    what the law asks for: its decay and the trunk's pitch (roll) PD."""
    robot = robots.load("huron_bent")  # straight legs cannot roll the base with the soles put
    gains = StandingGains.momentum_capture()
    controller = StandingPushRecovery(robot, gains=gains)
    q = robot.nominal_configuration()
    v = np.zeros(robot.nv)
    # the base turning so that its top moves along +axis (pitching forward; rolling to the left), the
    # CoM moving at `speed`, and the legs moving so that the soles stay put
    v[4 - axis] = 0.5 if axis == 0 else -0.2
    speed = (0.5 if fast else 0.1) if axis == 0 else (0.25 if fast else 0.02)
    v[axis] = speed - controller.state.update(q, v).com_velocity[axis]
    soles = [controller.state.frame(foot.sole_frame).jacobian for foot in robot.feet.values()]
    J = np.vstack(soles)
    v[6:] = -np.linalg.lstsq(J[:, 6:], J[:, :6] @ v[:6], rcond=None)[0]  # the legs keeping the soles put
    assert np.linalg.norm(J @ v) < 1e-6
    state = controller.state.update(q, v)
    controller.set_com_reference(state.com.copy())
    c, dc, mass = state.com.copy(), state.com_velocity.copy(), state.mass
    spin = float(state.momentum[4]) if axis == 0 else -float(state.momentum[3])  # H_y, −H_x
    corners = np.array([state.frame_placement(robot.frame_id(f)).translation for side in robot.feet
                        for f in robot.corner_frames(side)])
    z = c[2] - corners[:, 2].mean()
    omega = math.sqrt(GRAVITY / z)
    xi = c[axis] + (dc[axis] + spin / (mass * z)) / omega
    assert spin > 0.1 and xi > c[axis] + dc[axis] / omega  # the turning moves the capture point along +axis
    rate = gains.capture_gain * (xi - c[axis])
    wanted = xi + min(max(rate, -gains.capture_speed), gains.capture_speed) / omega
    margin = gains.sagittal_margin if axis == 0 else gains.lateral_margin
    expected = min(wanted, corners[:, axis].max() - margin)
    assert (wanted > expected) == fast
    tau, info = controller.compute(q, v, np.array([c[0], c[1], 0.0]), mass * GRAVITY)
    R = state.data.oMi[1].rotation
    if axis == 0:
        target = -gains.momentum_decay * state.momentum[4] - gains.trunk_kp * math.atan2(R[0, 2], R[2, 2]) \
            - gains.trunk_kd * float(R[1] @ v[3:6])
        assert info.values["h_y_desired"] == pytest.approx(target)
    else:
        target = -gains.momentum_decay * state.momentum[3] - gains.trunk_kp * math.atan2(R[2, 1], R[2, 2]) \
            - gains.trunk_kd * float(R[0] @ v[3:6])
        assert controller.lateral_cop == pytest.approx(expected)
    qdd = info.solution.qdd
    # on y at the clip the near sole carries nearly all: the level's two tasks meet to 2 %
    tolerance = 0.02 * abs(target) if fast and axis == 1 else 0.05
    assert state.Ag[4 - axis] @ qdd + state.Ag_drift[4 - axis] == pytest.approx(target, abs=tolerance)
    force, cop = info.solution.contact_resultant(ground_height=corners[:, 2].mean())
    assert force[2] == pytest.approx(mass * GRAVITY, rel=0.1)
    # the law assumed the measured F_z (m g here); the QP's own scales the CoP's distance from the CoM
    assert cop[axis] == pytest.approx(c[axis] - mass * GRAVITY / force[2] * (c[axis] - expected), abs=1e-3)


def test_counting_the_angular_momentum_needs_the_capture_law():
    with pytest.raises(ParameterError, match="capture_momentum"):
        StandingGains(capture_momentum=True)
    with pytest.raises(ParameterError, match="momentum_decay"):
        StandingGains(linear="capture", capture_momentum=True, momentum_decay=-1.0)


def test_a_170N_push_forward_the_capture_law_rocks_counting_the_angular_momentum_keeps_the_feet_flat():
    """Without the angular momentum (Eq. 42's Ḣ_y kept) the trunk's feedback takes the QP's CoP past
    the capture law's to the toe and the feet rock from 150 N; counted, 170 N is absorbed flat."""
    push = (Push((170.0, 0.0, 0.0), 1.0, 0.1, height=0.1),)
    capture = run(Scenario("capture", pushes=push, duration=3.0, gains=StandingGains.capture())).metrics
    counted = run(Scenario("counted", pushes=push, duration=3.0, gains=StandingGains.momentum_capture())).metrics
    assert capture["fell"] or capture["cop_at_edge_s"] > 0.01
    assert not counted["fell"] and counted["cop_at_edge_s"] == 0.0 and counted["cop_peak_m"] < 0.168
    assert counted["sole_tilt_m"] < 1e-3


@pytest.mark.parametrize("force", [(0.0, 60.0, 0.0), (0.0, -60.0, 0.0)], ids=["left", "right"])
def test_counting_the_angular_momentum_a_sideways_push_neither_chatters_nor_lifts_the_far_foot(force):
    """HURON, 60 N sideways, the issue on quality's case: the thesis's far foot lifts (its sole tilts
    13 mm) and its torques switch (chattering index 0.34); with the angular momentum counted on both
    axes (the default) neither happens (0.0 mm and 0.007 measured at 60 N left; 0.9 mm and 0.032
    before the far foot was kept loaded, min_corner_load), the soles stay put and the CoM comes back."""
    push = (Push(force, 1.0, 0.1, height=0.1),)
    thesis = run(Scenario("thesis", pushes=push, duration=4.0, gains=StandingGains())).metrics
    result = run(Scenario("counted", pushes=push, duration=4.0))
    counted = result.metrics
    assert result.scenario.standing_gains == StandingGains.momentum_capture()
    assert not thesis["fell"] and thesis["chattering_index"] > 0.2 and thesis["sole_tilt_m"] > 5e-3
    # the goal is 0.05; 0.02 and 0.5 mm catch the far foot unloading again (0.032, 0.9 mm before
    # every sole corner kept 0.75 % of the weight)
    assert not counted["fell"] and counted["chattering_index"] < 0.02 and counted["sole_tilt_m"] < 0.5e-3
    soles = np.asarray(result.log["soles"])
    assert np.abs(soles[-1] - soles[0]).max() < 1e-3
    assert counted["recovery_time_y_s"] is not None


def test_the_capture_laws_name_a_com_below_the_soles():
    """A falling robot can pass under its own soles between two fall checks (Talos, 130 N forward):
    a named StateError, which the run loop records as a fall, not a math domain error."""
    robot = robots.load("huron")
    controller = StandingPushRecovery(robot, gains=StandingGains.momentum_capture())
    q = robot.nominal_configuration()
    q[2] -= 1.0  # the base (and the CoM) a metre down, below the soles the legs hang from
    q[3:7] = [1.0, 0.0, 0.0, 0.0]  # upside down: x by 180 degrees (quaternion x, y, z, w)
    with pytest.raises(StateError, match="above the soles"):
        controller.compute(q, np.zeros(robot.nv), np.zeros(3), 300.0)
