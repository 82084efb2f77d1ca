"""The testing kit (``wbc.testing``) catches what it is for: a task with a wrong drift, a Jacobian
column off by a sign, a constraint with a transposed rotation, a solution with a perturbed torque
and a solver that lets lower levels degrade higher ones, each with a message that names what is
wrong; and the correct versions pass. The last test is written as a user would, with the pytest
plugin's fixtures."""

import dataclasses

import numpy as np
import pinocchio as pin
import pytest

import robots
from tasks import ComTask, PlanarContact, PostureTask, TorqueLimits
from wbc import PD, HierarchicalQP, ModelState, Stack, WeightedQP
from wbc.errors import ParameterError
from wbc.expression import RowBlock
from wbc.task import Constraint
from wbc.testing import (CheckFailed, PriorityDegraded, SolutionCheckFailed, check_constraint, check_priorities,
                         check_solution, check_task, random_states)

ZERO = PD(0.0, 0.0)


@pytest.fixture(scope="module")
def huron():
    return robots.load("huron", bent_knees=True)


def _com(robot):
    return lambda q: pin.centerOfMass(robot.model, robot.model.createData(), q)


class DriftlessCom(ComTask):
    """A CoM task whose author forgot the drift: target = desired, not desired − J̇ v."""

    def write(self, state, rows):
        super().write(state, rows)
        rows.target += state.com_drift[self._index]


class SignFlippedCom(ComTask):
    """A CoM task with its Jacobian's first joint column off by a sign."""

    def write(self, state, rows):
        super().write(state, rows)
        rows.A["qdd"][:, 6] *= -1.0


class SoleAccelerationWorld(Constraint):
    """The left sole's linear acceleration in world axes is zero: R (J_local q̈ + J̇_local v) = 0,
    with R the sole's rotation, or its transpose where ``transposed`` (the bug)."""

    blocks = ("qdd",)

    def __init__(self, transposed: bool = False) -> None:
        self.name = "sole_acceleration" + ("_transposed" if transposed else "")
        self.transposed = transposed
        self.row_names = ["ax", "ay", "az"]

    def bind(self, stack):
        self.fid = stack.robot.frame_id(stack.robot.foot("left").sole_frame)

    def write(self, state, rows: RowBlock) -> None:
        J, drift = state.frame_local(self.fid)
        R = state.frame_placement(self.fid).rotation
        R = R.T if self.transposed else R
        rows.A["qdd"][:] = R @ J[:3]
        rows.target[:] = -(R @ drift[:3])


def _sole_world_velocity(robot):
    fid = robot.frame_id(robot.foot("left").sole_frame)

    def velocity(q, v):
        data = robot.model.createData()
        pin.forwardKinematics(robot.model, data, q, v)
        pin.updateFramePlacements(robot.model, data)
        return pin.getFrameVelocity(robot.model, data, fid, pin.LOCAL_WORLD_ALIGNED).linear

    return velocity


def test_a_wrong_drift_is_caught_and_named(huron):
    assert check_task(ComTask(ZERO, np.zeros(3)), huron, _com(huron)) == 15
    with pytest.raises(CheckFailed, match=r"com: drift \(target − desired\) wrong in row '[xyz]' \(block 'qdd'\).*seed 0"):
        check_task(DriftlessCom(ZERO, np.zeros(3)), huron, _com(huron))


def test_a_jacobian_column_off_by_a_sign_is_caught(huron):
    for seed in range(3):  # column by column: caught on any seed, and the column named
        with pytest.raises(CheckFailed, match=r"com: Jacobian column 6 \(l_hip_yaw\) wrong in row") as caught:
            check_task(SignFlippedCom(ZERO, np.zeros(3)), huron, _com(huron), seed=seed)
        assert caught.value.seed == seed and caught.value.error > caught.value.tolerance


def test_a_transposed_rotation_in_a_constraint_is_caught(huron):
    velocity = _sole_world_velocity(huron)
    assert check_constraint(SoleAccelerationWorld(), huron, velocity, order=1) == 15
    with pytest.raises(CheckFailed, match=r"sole_acceleration_transposed: Jacobian column \d+ \(.*\) wrong"):
        check_constraint(SoleAccelerationWorld(transposed=True), huron, velocity, order=1)


def test_the_quantity_must_fit_the_rows_and_a_check_must_check_something(huron):
    with pytest.raises(ParameterError, match=r"quantity gives 3 values for the term's 2 rows"):
        check_task(ComTask(ZERO, np.zeros(3), axes="xz"), huron, _com(huron))
    with pytest.raises(ParameterError, match="give a quantity to differentiate, a solution to check, or both"):
        check_constraint(SoleAccelerationWorld(), huron)


def test_a_nan_never_passes(huron):
    class NanCom(ComTask):
        def write(self, state, rows):
            super().write(state, rows)
            rows.target[0] = np.nan

    with pytest.raises(CheckFailed, match="drift"):
        check_task(NanCom(ZERO, np.zeros(3)), huron, _com(huron))
    stack, state = _standing(huron)
    solution = HierarchicalQP().solve(stack.build(state))
    tau = solution.tau.copy()
    tau[0] = np.nan
    with pytest.raises(SolutionCheckFailed, match="equations of motion"):
        check_solution(dataclasses.replace(solution, tau=tau))


def _standing(robot):
    state = ModelState(robot).update(robot.nominal_configuration(), np.zeros(robot.nv))
    stack = Stack(robot, [PlanarContact(robot, side) for side in ("left", "right")])
    stack.add_constraint(TorqueLimits())
    stack.add(ComTask(PD(40.0), state.com + np.array([0.02, 0.0, -0.01])), priority=1)
    stack.add(PostureTask(PD(10.0), robot.nominal_configuration()[7:]), priority=2)
    return stack, state


def test_a_perturbed_torque_breaks_the_equations_of_motion(huron):
    stack, state = _standing(huron)
    solution = HierarchicalQP().solve(stack.build(state))
    report = check_solution(solution)
    assert report.ok and report.dynamics < 1e-6 and all(report.friction.values())
    tau = solution.tau.copy()
    tau[huron.joint_index("l_knee")] += 1.0
    with pytest.raises(SolutionCheckFailed, match=r"equations of motion off by 1 in velocity row \d+ \(l_knee\)"):
        check_solution(dataclasses.replace(solution, tau=tau))
    pushed = solution.x.copy()
    pushed[solution.layout.slice("f:left")][0] += 500.0  # a sideways force no friction can give
    broken = check_solution(dataclasses.replace(solution, x=pushed), raise_on_failure=False)
    assert not broken.friction["left"] and any("contact 'left'" in line for line in broken.failures)


def test_a_solution_that_violates_a_constraint_names_the_rows(huron):
    stack, state = _standing(huron)
    rigid = next(term for term in stack.constraints if term.name == "contact:left")  # the sole does not accelerate
    solution = HierarchicalQP().solve(stack.build(state))
    check_constraint(rigid, huron, solution=solution)
    moved = solution.x.copy()
    moved[solution.layout.slice("qdd")] += 1.0
    with pytest.raises(CheckFailed, match=r"solution violates \d row\(s\)"):
        check_constraint(rigid, huron, solution=dataclasses.replace(solution, x=moved))


def test_a_solver_that_trades_priorities_is_caught(huron):
    stack, state = _standing(huron)
    stack.add(PostureTask(PD(50.0), np.zeros(huron.na), name="straight"), priority=2, weight=1e3)  # conflicts with the CoM
    check_priorities(stack, state)  # the cascade keeps them
    with pytest.raises(PriorityDegraded, match=r"com \(priority 1\): residual"):
        check_priorities(stack, state, WeightedQP)  # one weighted objective does not


def test_random_states_are_reproducible_and_within_the_limits(wbc_robot):
    a, b = random_states(wbc_robot, 4, seed=2), random_states(wbc_robot, 4, seed=2)
    model = wbc_robot.model
    for (q, v), (q2, v2) in zip(a, b):
        assert np.array_equal(q, q2) and np.array_equal(v, v2)
        assert np.all(q[7:] >= model.lowerPositionLimit[7:]) and np.all(q[7:] <= model.upperPositionLimit[7:])
        assert abs(np.linalg.norm(q[3:7]) - 1.0) < 1e-12


def test_a_user_task_in_a_few_lines(wbc_robot, random_state):
    """What a user writes: a task of their own, checked on every built-in robot."""
    task = ComTask(ZERO, np.zeros(3), axes="z", name="height")
    assert check_task(task, wbc_robot, lambda q: _com(wbc_robot)(q)[[2]]) == 5
    q, v = random_state
    assert q.shape == (wbc_robot.nq,) and v.shape == (wbc_robot.nv,)


def test_every_built_in_constraint_through_the_kit(huron):
    """The joint limits' rows against finite differences of the joint positions (an inequality's
    Jacobian: its bounds are no drift), and every hard term of a standing stack (the dynamics, both
    soles' rigid contact and wrench cone, torque and joint limits) met by the cascade's solution."""
    from tasks import JointPositionLimits, JointVelocityLimits

    for limits in (JointPositionLimits(horizon=0.05), JointVelocityLimits()):
        assert check_constraint(limits, huron, lambda q: q[7:], order=2) == 5 * huron.na
    stack, state = _standing(huron)
    stack.add_constraint(JointPositionLimits(horizon=0.05))
    solution = HierarchicalQP().solve(stack.build(state))
    assert check_solution(solution, horizon=0.05).joint_excess == 0.0
    knee = solution.x.copy()
    knee[solution.layout.slice("qdd")][6 + huron.joint_index("l_knee")] -= 1e4  # towards the knee's stop
    with pytest.raises(SolutionCheckFailed, match="joint l_knee past its limit"):
        check_solution(dataclasses.replace(solution, x=knee), horizon=0.05)
    names = []
    for term in stack.constraints:
        check_constraint(term, huron, solution=solution)
        names.append(term.name)
    assert names == ["dynamics", "contact:left", "friction:left", "contact:right", "friction:right", "torque_limits",
                     "joint_position_limits"]
