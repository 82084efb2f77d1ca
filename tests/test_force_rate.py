"""The contact forces' rate regularisation (``ForceRegularizationTask(rate=...)``): its one set of
rows is the sum of the pull to the reference and the pull to the last solution's forces; and the
standing controller's quiet-feet gains (``StandingGains.quiet()``): every sole corner loaded, and
in closed loop a sideways push on HURON without the torques switching from step to step."""

import numpy as np
import pytest

import robots
from scenarios import Push, Scenario, run
from scenarios.controllers import StandingGains
from scenarios.controllers.standing import GRAVITY, StandingPushRecovery
from tasks import ComTask, ForceRegularizationTask, PlanarContact, PostureTask, TorqueLimits
from wbc import PD, ModelState, Stack, WeightedQP
from wbc.errors import ParameterError
from wbc.testing import check_solution


def _standing_stack(robot, state, com_offset, force_tasks):
    """Both feet down, the CoM pushed ``com_offset`` off, a posture held, and the force tasks given."""
    stack = Stack(robot, [PlanarContact(robot, side, mu=0.9) for side in robot.feet])
    stack.add_constraint(TorqueLimits())
    stack.add(ComTask(PD(50.0), state.com + com_offset), 1)
    stack.add(PostureTask(PD(50.0), state.q[7:]), 1, weight=1e-2)
    for task, weight in force_tasks:
        stack.add(task, 1, weight=weight)
    return stack


def test_the_rate_rows_are_the_pull_to_zero_plus_the_pull_to_the_last_forces(huron_bent):
    state = ModelState(huron_bent)
    state.update(huron_bent.nominal_configuration(), np.zeros(huron_bent.nv))
    weight, rate = 1e-4, 30.0
    tasks = [ForceRegularizationTask(side, rate=rate) for side in huron_bent.feet]
    stack = _standing_stack(huron_bent, state, np.array([0.02, 0.0, 0.0]), [(t, weight) for t in tasks])
    qp = WeightedQP()
    first = qp.solve(stack.build(state))
    for task in tasks:
        task.follow(first)
        np.testing.assert_allclose(task.previous, task._map @ first.force(task.contact))
    stack.tasks[0][0].set_reference(state.com + np.array([0.0, 0.03, 0.0]))  # the CoM now goes sideways
    pulled = qp.solve(stack.build(state))
    check_solution(pulled)

    previous = {task.contact: task.previous.copy() for task in tasks}
    twin = _standing_stack(huron_bent, state, np.array([0.0, 0.03, 0.0]),
                           [(ForceRegularizationTask(side, name=f"zero:{side}"), weight) for side in huron_bent.feet]
                           + [(ForceRegularizationTask(side, reference=previous[side], name=f"last:{side}"), weight * rate)
                              for side in huron_bent.feet])
    two_tasks = WeightedQP().solve(twin.build(state))
    np.testing.assert_allclose(pulled.x, two_tasks.x, atol=1e-5 * np.abs(two_tasks.x).max())

    plain = _standing_stack(huron_bent, state, np.array([0.0, 0.03, 0.0]),
                            [(ForceRegularizationTask(side), weight) for side in huron_bent.feet])
    unpulled = WeightedQP().solve(plain.build(state))
    lateral_force = lambda s: s.force("left")[1]  # noqa: E731 - the split of the sideways force
    # the pull holds the left foot's sideways force nearer the first solution's than the plain task does
    assert abs(lateral_force(pulled) - lateral_force(first)) < 0.5 * abs(lateral_force(unpulled) - lateral_force(first))


def test_a_solution_without_the_contact_leaves_the_last_forces(huron_bent):
    state = ModelState(huron_bent)
    state.update(huron_bent.nominal_configuration(), np.zeros(huron_bent.nv))
    task = ForceRegularizationTask("left", rate=1.0)
    stack = _standing_stack(huron_bent, state, np.zeros(3), [(task, 1e-4)])
    task.follow(WeightedQP().solve(stack.build(state)))
    kept = task.previous.copy()
    assert np.abs(kept).max() > 1.0  # it carries part of the weight
    one_foot = Stack(huron_bent, [PlanarContact(huron_bent, "right", mu=0.9)])
    one_foot.add(PostureTask(PD(10.0), state.q[7:]), 1)
    task.follow(WeightedQP().solve(one_foot.build(state)))
    np.testing.assert_array_equal(task.previous, kept)


@pytest.mark.parametrize("rate", [-1.0, float("nan"), float("inf")])
def test_a_bad_rate_is_named(rate):
    with pytest.raises(ParameterError, match="rate"):
        ForceRegularizationTask("left", rate=rate)


@pytest.mark.parametrize("changes", [dict(force_weight=0.0), dict(force_rate_weight=-1e-4),
                                     dict(min_corner_load=0.2)])
def test_bad_force_gains_are_named(changes):
    with pytest.raises(ParameterError, match="force_weight > 0"):
        StandingGains(**changes)


def test_quiet_feet_load_every_corner():
    robot = robots.load("huron")
    controller = StandingPushRecovery(robot, gains=StandingGains.quiet())
    q = robot.nominal_configuration()
    v = np.zeros(robot.nv)
    v[1] = 0.3  # moving to the left: without the bound the right foot would be unloaded
    controller.compute(q, v, np.zeros(3), controller.state.mass * GRAVITY)
    solution = controller.qp.last
    check_solution(solution)
    least = 0.04 * controller.state.mass * GRAVITY
    for side in robot.feet:
        _, forces = solution.point_forces(side)
        assert forces[:, 2].min() >= least - 1e-4


def test_a_sideways_push_with_quiet_feet_does_not_chatter():
    """HURON, 40 N to the left for 0.1 s: the thesis's gains' torques switch (chattering index about
    0.25, the far foot unloaded); the quiet feet's do not, and the soles stay where they were."""
    push = (Push((0.0, 40.0, 0.0), 1.0, 0.1, height=0.1),)
    default = run(Scenario("sideways", robot="huron", pushes=push, duration=2.5, gains=StandingGains())).metrics
    result = run(Scenario("sideways", robot="huron", pushes=push, duration=2.5, gains=StandingGains.quiet()))
    quiet = result.metrics
    assert not default["fell"] and not quiet["fell"]
    assert default["chattering_index"] > 0.15
    assert quiet["chattering_index"] < 0.05
    soles = np.asarray(result.log["soles"])
    assert np.abs(soles[-1] - soles[0]).max() < 1e-3
