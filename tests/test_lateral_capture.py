"""The standing controller's lateral capture-point law (``StandingGains(lateral="capture")``):
the CoP it asks for, clipped to the feet's lateral extent less the margin, the CoM acceleration
of the linear inverted pendulum, L̇_y on top; and in closed loop on Talos legs, the forward push
without the sideways sway of the default law."""

import math

import numpy as np
import pytest

import robots
from scenarios import Push, Scenario, run
from scenarios.controllers import StandingGains
from scenarios.controllers.standing import GRAVITY, StandingPushRecovery
from wbc.errors import ParameterError


@pytest.mark.parametrize("lateral_speed", [0.05, 0.6], ids=["inside", "clipped"])
def test_the_lateral_cop_drives_the_capture_point_home_within_the_feet(lateral_speed):
    robot = robots.load("huron")
    gains = StandingGains(lateral="capture", capture_gain=1.5, lateral_margin=0.02)
    controller = StandingPushRecovery(robot, gains=gains)
    q = robot.nominal_configuration()
    v = np.zeros(robot.nv)
    v[1] = lateral_speed  # the base (and the CoM with it) moving to the left
    state = controller.state.update(q, v)
    controller.set_com_reference(state.com.copy())
    lateral_cop = controller._capture(1, controller.lateral, gains.lateral_margin, controller._corner_points())
    c, dc = state.com, state.com_velocity
    omega = math.sqrt(GRAVITY / c[2])
    xi = c[1] + dc[1] / omega
    wanted = xi + 1.5 / omega * (xi - c[1])
    outer = max(state.frame_placement(robot.frame_id(f)).translation[1]
                for side in robot.feet for f in robot.corner_frames(side)) - 0.02
    expected = min(wanted, outer)
    assert lateral_cop == pytest.approx(expected)
    assert (wanted > outer) == (lateral_speed > 0.5)  # the fast case is the clipped one
    assert controller.lateral.acceleration[1] == pytest.approx(omega**2 * (c[1] - expected))
    assert controller.lateral.acceleration[1] < 0  # decelerating the CoM
    assert ("L_y", 1) in [(task.name, priority) for task, priority, _ in controller.stack.tasks]


def test_the_lateral_law_is_checked():
    with pytest.raises(ParameterError, match="lateral must be one of"):
        StandingGains(lateral="sideways")


def test_on_talos_a_forward_push_does_not_sway_the_com_sideways():
    """Issue 13's goal is < 5 mm; on Talos's former mesh soles the thesis's controller swayed 3.9 mm."""
    push = (Push((80.0, 0.0, 0.0), 1.0, 0.1, height=0.1),)
    default = run(Scenario("fwd", robot="talos_legs", duration=3.0, pushes=push, gains=StandingGains())).metrics
    capture = run(Scenario("fwd", robot="talos_legs", duration=3.0, pushes=push,
                           gains=StandingGains(lateral="capture"))).metrics
    assert not default["fell"] and not capture["fell"]
    assert default["com_peak_y_m"] < 1e-3 and capture["com_peak_y_m"] < 1e-3  # 0.4 and 0.0 mm
