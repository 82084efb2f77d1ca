"""A task weighted per row, and a hard constraint turned into a task (``AsTask``): a joint limit
that the torques cannot meet bends instead of making the QP infeasible."""

import numpy as np
import pytest

from tasks import AsTask, ComTask, JointPositionLimits, PlanarContact, PostureTask, TorqueLimits
from wbc import PD, InfeasibleError, ModelState, Stack, WeightedQP
from wbc.errors import FormulationError
from wbc.testing import check_solution


def _com_against_posture(robot, weight):
    """A CoM task 3 cm off in x and y against a posture task that holds the joints: they conflict."""
    state = ModelState(robot)
    q = robot.nominal_configuration()
    state.update(q, np.zeros(robot.nv))
    stack = Stack(robot, [PlanarContact(robot, side, mu=0.9) for side in robot.feet])
    stack.add_constraint(TorqueLimits())
    com = stack.add(ComTask(PD(50.0), state.com + np.array([0.03, 0.03, 0.0])), 1, weight=weight)
    stack.add(PostureTask(PD(50.0), q[7:]), 1, weight=1.0)
    solution = WeightedQP().solve(stack.build(state))
    check_solution(solution)
    return com.compute(state), solution


def test_a_row_weighted_more_is_met_better(huron_bent):
    rows, scalar = _com_against_posture(huron_bent, 1.0)
    same, per_row = _com_against_posture(huron_bent, [1.0, 1.0, 1.0])
    np.testing.assert_allclose(per_row.x, scalar.x, atol=1e-10)  # one weight per row, all equal: the same QP
    _, heavy_x = _com_against_posture(huron_bent, [100.0, 1.0, 1.0])
    error = lambda s: np.abs(rows.terms["qdd"] @ s.qdd - rows.target)  # noqa: E731 - per row x, y, z
    assert error(scalar)[0] > 1e-3  # the conflict is real
    assert error(heavy_x)[0] < 0.5 * error(scalar)[0]  # x met better
    assert error(heavy_x)[1] == pytest.approx(error(scalar)[1], rel=0.2)  # y traded as before


@pytest.mark.parametrize("weight, message", [([1.0, 1.0], "3 rows"), ([1.0, -1.0, 1.0], "positive"),
                                             ([[1.0]], "positive"), (float("nan"), "positive"),
                                             ("heavy", "positive"), ({"x": 1.0}, "positive")])
def test_bad_row_weights_are_named(huron_bent, weight, message):
    state = ModelState(huron_bent)
    state.update(huron_bent.nominal_configuration(), np.zeros(huron_bent.nv))
    stack = Stack(huron_bent)
    with pytest.raises(FormulationError, match=message):
        stack.add(ComTask(PD(1.0), state.com, name="com"), 1, weight=weight)
    assert "com" not in [task.name for task, _, _ in stack.tasks]
    stack.add(ComTask(PD(1.0), state.com, name="com"), 1)  # the name is free again


def _knee_rushing_at_its_limit(robot):
    """The left knee 0.02 rad from its upper limit and closing at 15 rad/s: stopping it within the
    limits' horizon needs more than the motors give."""
    knee = robot.model.joints[robot.model.getJointId("l_knee")]
    q = robot.nominal_configuration()
    q[knee.idx_q] = robot.model.upperPositionLimit[knee.idx_q] - 0.02
    v = np.zeros(robot.nv)
    v[knee.idx_v] = 15.0
    state = ModelState(robot)
    state.update(q, v)
    return state, knee.idx_v


def _limited_stack(robot, soft: bool):
    stack = Stack(robot, [PlanarContact(robot, side, mu=0.9) for side in robot.feet])
    stack.add_constraint(TorqueLimits())
    limits = JointPositionLimits(horizon=0.02)
    if soft:
        stack.add(AsTask(limits), 1, weight=1e4)
    else:
        stack.add_constraint(limits)
    stack.add(PostureTask(PD(10.0)), 1, weight=1e-3)
    return stack


def test_a_hard_limit_the_torques_cannot_meet_is_infeasible_and_as_a_task_it_bends(huron_bent):
    state, knee = _knee_rushing_at_its_limit(huron_bent)
    with pytest.raises(InfeasibleError, match="joint_position_limits"):
        WeightedQP().solve(_limited_stack(huron_bent, soft=False).build(state))
    solution = WeightedQP().solve(_limited_stack(huron_bent, soft=True).build(state))
    check_solution(solution)  # the equations of motion, the friction cones and the torque limits hold
    free = _limited_stack(huron_bent, soft=True)
    free.remove("joint_position_limits")
    unlimited = WeightedQP().solve(free.build(state))
    assert solution.qdd[knee] < unlimited.qdd[knee] - 100.0  # the knee brakes hard, as far as the motors let it
    k = huron_bent.joint_names.index("l_knee")
    assert abs(solution.tau[k]) == pytest.approx(huron_bent.effort_limit[k], rel=1e-6)  # at its motor's limit


def test_as_task_takes_constraints_only(huron_bent):
    with pytest.raises(FormulationError, match="not a Constraint"):
        AsTask(PostureTask(PD(1.0)))
