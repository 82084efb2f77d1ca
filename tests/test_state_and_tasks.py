"""Jacobians and drift terms of the per-step state and of every task, against finite differences.

For a quantity x(q) the Jacobian is checked by ẋ ≈ (x(q ⊕ εv) − x(q ⊖ εv)) / 2ε, and
the drift by the second difference along q(t) = q ⊕ (t v + ½ t² a), whose
velocity is v + t a + O(t²): ẍ(0) = J a + J̇ v.
"""

import numpy as np
import pinocchio as pin
import pytest

from conftest import random_state
from tasks import (AngularMomentumTask, CentroidalMomentumTask, ComTask, FrameOrientationTask, FramePositionTask,
                   FrameTask, LinearMomentumTask, PostureTask)
from wbc import PD, FormulationError, ModelState, Stack, StateError
from wbc.testing import check_task, measured_rate

def second_difference(f, model, q, v, a):
    return measured_rate(f, 2, model, q, v, a)


def first_difference(f, model, q, v):
    return measured_rate(lambda qq, vv: f(qq), 1, model, q, v, np.zeros(model.nv))


@pytest.fixture(params=["huron", "talos"])
def robot(request, huron, talos):
    return {"huron": huron, "talos": talos}[request.param]


def test_state_matches_pinocchio(robot, rng):
    q, v = random_state(robot, rng)
    s = ModelState(robot).update(q, v)
    data = robot.model.createData()
    M = pin.crba(robot.model, data, q)
    assert np.allclose(s.M, np.triu(M) + np.triu(M, 1).T)
    assert np.allclose(s.h, pin.rnea(robot.model, data, q, v, np.zeros(robot.nv)))
    assert np.allclose(s.gravity, pin.computeGeneralizedGravity(robot.model, data, q))
    assert np.allclose(s.com, pin.centerOfMass(robot.model, data, q))


def test_frame_jacobian_and_drift(robot, rng):
    model = robot.model
    state = ModelState(robot)
    for _ in range(3):
        q, v = random_state(robot, rng)
        a = rng.standard_normal(robot.nv)
        for frame in (robot.foot("left").sole_frame, robot.corner_frames("right")[2]):
            fid = robot.frame_id(frame)

            def position(qq):
                data = model.createData()
                pin.framesForwardKinematics(model, data, qq)
                return data.oMf[fid].translation.copy()

            f = state.update(q, v).frame(fid)
            assert np.allclose(f.jacobian[:3] @ v, first_difference(position, model, q, v), atol=1e-6)
            assert np.allclose(f.velocity, f.jacobian @ v, atol=1e-9)
            accel = f.jacobian[:3] @ a + f.drift[:3]
            assert np.allclose(accel, second_difference(position, model, q, v, a), atol=2e-4 * (1 + np.abs(accel).max()))

            def omega(qq, vv):  # world angular velocity at (q, v)
                data = model.createData()
                pin.forwardKinematics(model, data, qq, vv)
                pin.updateFramePlacements(model, data)
                return pin.getFrameVelocity(model, data, fid, pin.LOCAL_WORLD_ALIGNED).angular.copy()

            domega = measured_rate(omega, 1, model, q, v, a)
            assert np.allclose(f.jacobian[3:] @ a + f.drift[3:], domega, atol=1e-5 * (1 + np.abs(domega).max()))


def test_centroidal_momentum_and_com(robot, rng):
    model = robot.model
    state = ModelState(robot)
    q, v = random_state(robot, rng)
    a = rng.standard_normal(robot.nv)
    state.update(q, v)

    def com(qq):
        return pin.centerOfMass(model, model.createData(), qq).copy()

    assert np.allclose(state.J_com @ v, first_difference(com, model, q, v), atol=1e-6)
    assert np.allclose(state.com_velocity, state.J_com @ v)
    acc = state.J_com @ a + state.com_drift
    assert np.allclose(acc, second_difference(com, model, q, v, a), atol=1e-4 * (1 + np.abs(acc).max()))

    def momentum(qq, vv):
        return pin.computeCentroidalMomentum(model, model.createData(), qq, vv).vector.copy()

    rate = measured_rate(momentum, 1, model, q, v, a)
    assert np.allclose(state.Ag @ a + state.Ag_drift, rate, atol=1e-4 * (1 + np.abs(rate).max()))


ZERO = PD(0.0, 0.0)


def test_every_task_matches_finite_differences_of_what_it_controls(robot):
    """Every built-in task, with its feedback off, against the kit's finite differences
    (:func:`wbc.testing.check_task`) on random states: the Jacobian, and the drift in the target."""
    model = robot.model
    sole = robot.foot("left").sole_frame
    fid = robot.frame_id(sole)

    def com(q):
        return pin.centerOfMass(model, model.createData(), q)

    def momentum(q, v):
        return pin.computeCentroidalMomentum(model, model.createData(), q, v).vector

    def sole_twist(q, v):  # the sole's world-aligned velocity: its rate is the classical acceleration
        data = model.createData()
        pin.forwardKinematics(model, data, q, v)
        pin.updateFramePlacements(model, data)
        return pin.getFrameVelocity(model, data, fid, pin.LOCAL_WORLD_ALIGNED).vector

    cases = [
        (ComTask(ZERO, np.zeros(3), axes="xz"), lambda q: com(q)[[0, 2]], 2),
        (LinearMomentumTask(ZERO, np.zeros(3)), lambda q, v: momentum(q, v)[:3], 1),
        (AngularMomentumTask(axes="y"), lambda q, v: momentum(q, v)[[4]], 1),
        (CentroidalMomentumTask(["Lx", "Hy"], name="cmm"), lambda q, v: momentum(q, v)[[0, 4]], 1),
        (FramePositionTask(sole, ZERO, components=("x", "z")), lambda q, v: sole_twist(q, v)[[0, 2]], 1),
        (FrameTask(sole, ZERO, pin.SE3.Identity(), name="pose"), sole_twist, 1),
        (FrameOrientationTask(sole, ZERO), lambda q, v: sole_twist(q, v)[3:], 1),
        (PostureTask(ZERO, joints=robot.joint_names[:3]), lambda q: q[7:10], 2),
    ]
    for task, quantity, order in cases:
        assert check_task(task, robot, quantity, order=order, states=3, seed=11) == 3 * len(task.row_names)


def test_task_feedback_enters_the_target(huron, rng):
    state = ModelState(huron).update(*random_state(huron, rng))
    law = PD(25.0)
    ref = state.com + np.array([0.02, 0.0, -0.01])
    task = ComTask(law, ref)
    Stack(huron, dynamics=False).add(task)
    expr = task.compute(state)
    desired = -25.0 * (state.com - ref) - 10.0 * state.com_velocity
    assert np.allclose(expr.target, desired - state.com_drift)
    lin = LinearMomentumTask(law, ref)
    Stack(huron, dynamics=False).add(lin)
    assert np.allclose(lin.compute(state).target, huron.mass * desired - state.Ag_drift[:3])


def test_frame_tasks_with_gains_pull_the_frame_towards_its_reference(robot, rng):
    """Non-zero gains, a rotated sole: the target is k_p times the displacement to the reference
    (world axes, rotation about the world axis), minus k_d times the frame's velocity, minus the
    drift, each from Pinocchio directly; a sign or a frame (local for world) would show."""
    model, data = robot.model, robot.model.createData()
    sole = robot.foot("left").sole_frame
    fid = robot.frame_id(sole)
    q, v = random_state(robot, rng)
    state = ModelState(robot).update(q, v)
    pin.forwardKinematics(model, data, q, v, np.zeros(robot.nv))
    pin.updateFramePlacements(model, data)
    placement = data.oMf[fid]
    assert abs(pin.log3(placement.rotation)).max() > 0.1  # the sole is rotated, not aligned with the world
    twist = pin.getFrameVelocity(model, data, fid, pin.LOCAL_WORLD_ALIGNED).vector
    drift = pin.getFrameClassicalAcceleration(model, data, fid, pin.LOCAL_WORLD_ALIGNED).vector
    move, turn = np.array([0.03, -0.02, 0.01]), np.array([0.05, -0.04, 0.08])  # world axes, small
    reference = pin.SE3(pin.exp3(turn) @ placement.rotation, placement.translation + move)
    kp, kd = 40.0, 9.0
    towards = np.r_[move, turn]
    pose = FrameTask(sole, PD(kp, kd), reference, name="pose")
    orientation = FrameOrientationTask(sole, PD(kp, kd), reference.rotation)
    stack = Stack(robot, dynamics=False)
    for task in (pose, orientation):
        stack.add(task)
    np.testing.assert_allclose(pose.compute(state).target, kp * towards - kd * twist - drift, atol=1e-9)
    np.testing.assert_allclose(orientation.compute(state).target, (kp * towards - kd * twist - drift)[3:], atol=1e-9)


def test_bad_references_are_rejected_by_name():
    """A task's reference must be finite and of its size; a float array of that size is taken as it is."""
    task = LinearMomentumTask(PD(10.0), np.zeros(3), name="L_xy")
    for bad, match in ((np.array([0.0, np.nan, 0.0]), "L_xy reference: non-finite"),
                       ([0.0, 0.0, np.inf], "L_xy reference: non-finite"),
                       (np.zeros(2), "L_xy reference: expected 3 values"),
                       (np.zeros(3, dtype=np.float32) + np.float32("nan"), "non-finite")):
        with pytest.raises(FormulationError, match=match):
            task.set_reference(bad)
    with pytest.raises(FormulationError, match="L_xy reference velocity: non-finite"):
        task.set_reference(np.zeros(3), np.array([np.nan, 0.0, 0.0]))
    huge = np.array([1e200, -1e200, 0.0])
    task.set_reference(huge, 2.5)
    assert task.position is huge and np.array_equal(task.velocity, np.full(3, 2.5))


def test_bad_state_is_rejected(huron):
    state = ModelState(huron)
    q = huron.nominal_configuration()
    v = np.zeros(huron.nv)
    with pytest.raises(StateError, match="non-finite"):
        state.update(np.where(np.arange(huron.nq) == 9, np.nan, q), v)
    with pytest.raises(StateError, match="shape"):
        state.update(q[:-1], v)
    with pytest.raises(StateError, match="quaternion"):
        state.update(np.r_[q[:3], 0, 0, 0, 2.0, q[7:]], v)
    with pytest.raises(StateError, match="non-finite"):
        state.update(q, np.full(huron.nv, np.inf))
