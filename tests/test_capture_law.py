"""The standing controller's capture-point law on x (``StandingGains.capture()``): the CoP it asks
for and its capped return, the CoM acceleration of the linear inverted pendulum; and in closed loop
on HURON, a forward push the thesis's sliding mode survives only by rocking on its toes, with the
feet flat."""

import math

import numpy as np
import pytest

import robots
from scenarios import Push, Scenario, run
from scenarios.controllers import StandingGains
from scenarios.controllers.standing import GRAVITY, StandingPushRecovery
from wbc.errors import ParameterError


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
    cop = controller._capture(0, controller.linear, gains.sagittal_margin)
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


def test_the_planar_model_has_no_soles_for_the_capture_law():
    with pytest.raises(ParameterError, match="floating-base"):
        StandingPushRecovery(robots.load("huron_sagittal"), gains=StandingGains.capture())


def test_a_130N_push_forward_the_sliding_mode_rocks_through_the_capture_law_keeps_the_feet_flat():
    push = (Push((130.0, 0.0, 0.0), 1.0, 0.1, height=0.1),)
    thesis = run(Scenario("thesis", pushes=push, duration=3.0)).metrics
    capture = run(Scenario("capture", pushes=push, duration=3.0, gains=StandingGains.capture())).metrics
    assert not thesis["fell"] and thesis["cop_at_edge_s"] > 0.05  # on its toes
    assert not capture["fell"] and capture["cop_at_edge_s"] == 0.0 and capture["cop_peak_m"] < 0.165
    assert capture["chattering_index"] < 0.05
