"""Model-error compensation of the standing controller (issue 13, item 3): the weight the feet
measure against the model's, taken as a force at the CoM in the equations of motion; exact for
masses all off by one factor, and in closed loop the 80 N push recovered with the CoM back where
it stood under the issue's faults, where the thesis's controller keeps a few millimetres."""

import numpy as np
import pinocchio as pin
import pytest

import robots
from scenarios import Push, Scenario, run
from scenarios.controllers import StandingGains
from scenarios.controllers.standing import GRAVITY, StandingPushRecovery
from wbc.errors import ParameterError
from wbc.sim import Faults


def test_a_weight_error_at_the_com_is_gravity_of_masses_all_scaled():
    robot = robots.load("huron")
    scaled = robot.model.copy()
    for i, inertia in enumerate(scaled.inertias):
        scaled.inertias[i] = pin.Inertia(1.1 * inertia.mass, inertia.lever, 1.1 * inertia.inertia)
    rng = np.random.default_rng(3)
    q = pin.randomConfiguration(robot.model, -np.ones(robot.model.nq), np.ones(robot.model.nq))
    controller = StandingPushRecovery(robot, gains=StandingGains(weight_estimate_hz=0.5))
    state = controller.state.update(q, rng.normal(0, 0.3, robot.nv))
    h = state.h.copy()
    weight = 1.1 * state.mass * GRAVITY
    for _ in range(20000):  # 20 s at the measured weight: the 0.5 Hz low-pass has converged
        controller.weight_filter(weight)
    controller.compensate(weight)
    assert controller.extra_weight == pytest.approx(0.1 * state.mass * GRAVITY, rel=1e-6)
    gravity_error = pin.computeGeneralizedGravity(scaled, scaled.createData(), q) - \
        pin.computeGeneralizedGravity(robot.model, robot.model.createData(), q)
    np.testing.assert_allclose(state.h - h, gravity_error, atol=1e-6 * np.abs(gravity_error).max())


def test_the_compensation_is_off_in_the_thesis_s_gains_on_in_the_default_and_its_cut_off_is_checked():
    controller = StandingPushRecovery(robots.load("huron"))
    assert controller.weight_filter is None
    assert StandingPushRecovery(robots.load("huron"), gains=StandingGains.momentum_capture()).weight_filter is not None
    with pytest.raises(ParameterError, match="weight_estimate_hz"):
        StandingGains(weight_estimate_hz=-1.0)


@pytest.mark.parametrize("gains", [StandingGains(weight_estimate_hz=0.5), None], ids=["thesis", "default"])
@pytest.mark.parametrize("faults", [Faults(mass_scale=1.1, sensor_delay=2), Faults(mass_scale=0.9, sensor_delay=2)],
                         ids=["mass+10%+delay2", "mass-10%+delay2"])
def test_the_80N_push_under_model_error_is_recovered_with_the_com_back_within_1mm(faults, gains):
    """The thesis's controller with the weight estimate, and the default, which has it."""
    push = (Push((80.0, 0.0, 0.0), 1.0, 0.1, height=0.1),)
    compensated = run(Scenario("fault", duration=4.0, pushes=push, faults=faults, gains=gains)).metrics
    assert not compensated["fell"]
    assert compensated["recovery_time_s"] is not None
    assert compensated["steady_state_com_error_m"] <= 1e-3
    assert compensated["steady_state_com_error_y_m"] <= 1e-3
