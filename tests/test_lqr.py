"""The standing linearization against Pinocchio's dynamics, the LQR gains, and the
Sec. 5.3 comparison controllers (joint-space LQR, Stephens) in closed loop."""

import numpy as np
import pinocchio as pin
import pytest

import robots
from scenarios import Push, Scenario, run
from scenarios.controllers.lqr import ankle_pitch_joints
from wbc.errors import DimensionError, ParameterError
from wbc.linearization import linearize_standing, lqr_gain


@pytest.fixture(scope="module")
def sagittal():
    return robots.load("huron_sagittal")


def test_fixed_base_stiffness_is_the_gravity_derivative(sagittal):
    model = sagittal.model
    q0 = pin.neutral(model)
    lin = linearize_standing(sagittal, q0)
    dG = pin.computeGeneralizedGravityDerivatives(model, model.createData(), q0)
    assert np.allclose(lin.K_r, dG, atol=1e-5)
    assert np.allclose(lin.tau_eq, pin.computeGeneralizedGravity(model, model.createData(), q0))


def test_fixed_base_model_predicts_forward_dynamics(sagittal, rng):
    model = sagittal.model
    lin = linearize_standing(sagittal, pin.neutral(model))
    A, B = lin.state_space()
    dq, dtau = rng.normal(0, 1e-3, 3), rng.normal(0, 0.5, 3)
    exact = pin.aba(model, model.createData(), dq, np.zeros(3), lin.tau_eq + dtau)
    linear = (A @ np.concatenate([dq, np.zeros(3)]) + B @ (lin.B_r @ dtau))[3:]
    assert np.allclose(linear, exact, rtol=1e-2, atol=1e-3)


@pytest.mark.parametrize("name", ["huron", "talos_legs"])
def test_floating_base_model_predicts_constrained_dynamics(name, rng):
    """Soles held still: Pinocchio's contact-constrained forward dynamics, projected on
    the free motion, against M_r δz̈ = B_r δτ − K_r δz; and τ_eq holds the robot up with
    equal normal forces."""
    robot = robots.load(name)
    model, data = robot.model, robot.model.createData()
    q0 = robot.nominal_configuration()
    lin = linearize_standing(robot, q0)
    assert lin.N.shape == (robot.nv, 6)

    def constrained(q, tau):
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        J = np.vstack([pin.getFrameJacobian(model, data, robot.frame_id(f.sole_frame), pin.LOCAL)
                       for f in robot.feet.values()])
        v = np.zeros(robot.nv)
        a = pin.forwardDynamics(model, data, q, v, np.concatenate([np.zeros(6), tau]), J, np.zeros(12))
        return a, data.lambda_c.copy()

    a, forces = constrained(q0, lin.tau_eq)
    assert np.abs(a).max() < 1e-6
    assert np.isclose(forces[2], forces[8], rtol=1e-2) and np.isclose(forces[2] + forces[8], robot.mass * 9.81, rtol=1e-3)
    dz, dtau = rng.normal(0, 1e-4, 6), rng.normal(0, 0.5, robot.na)
    for q, tau, predicted in ((pin.integrate(model, q0, lin.N @ dz), lin.tau_eq, -lin.K_r @ dz),  # stiffness alone
                              (q0, lin.tau_eq + dtau, lin.B_r @ dtau)):  # actuation alone
        a, _ = constrained(q, tau)
        assert np.allclose(lin.M_r @ (lin.N.T @ a), predicted, rtol=2e-2, atol=2e-2 * np.abs(predicted).max())


def test_discrete_gain_stabilises_the_sampled_model_and_tends_to_the_continuous_one(sagittal):
    lin = linearize_standing(sagittal, pin.neutral(sagittal.model))
    A, B = lin.state_space()
    continuous = lqr_gain(lin, 400.0, 4.0, 1e-2)
    assert np.all(np.linalg.eigvals(A - B @ continuous).real < 0)
    fine = lqr_gain(lin, 400.0, 4.0, 1e-2, dt=1e-5)
    assert np.allclose(fine, continuous, rtol=2e-2, atol=1.0)
    import scipy.linalg

    dt = 1e-3
    K = lqr_gain(lin, 400.0, 4.0, 1e-2, dt=dt)
    Phi = scipy.linalg.expm(np.block([[A, B], [np.zeros((3, 9))]]) * dt)
    closed = Phi[:6, :6] - Phi[:6, 6:] @ K
    assert np.abs(np.linalg.eigvals(closed)).max() < 1.0


def test_bad_input_is_named(sagittal):
    with pytest.raises(DimensionError, match="q0 must have 3"):
        linearize_standing(sagittal, np.zeros(5))
    lin = linearize_standing(sagittal, pin.neutral(sagittal.model))
    with pytest.raises(ParameterError, match="non-negative"):
        lqr_gain(lin, -1.0, 1.0, 1.0)
    with pytest.raises(ParameterError, match="controller must be one of"):
        Scenario("x", controller="pid")


def test_ankle_pitch_joints_are_found(huron, talos, sagittal):
    assert [huron.joint_names[i - 6] for i in ankle_pitch_joints(huron, huron.nominal_configuration())] == [
        "l_ankle_pitch", "r_ankle_pitch"]
    assert [talos.joint_names[i - 6] for i in ankle_pitch_joints(talos, talos.nominal_configuration())] == [
        "leg_left_5_joint", "leg_right_5_joint"]
    assert ankle_pitch_joints(sagittal, pin.neutral(sagittal.model)) == [0]


def _push(force):
    return (Push((force, 0.0, 0.0), start=0.3, duration=0.1, height=0.1),)


@pytest.mark.parametrize("controller", ["lqr", "stephens"])
def test_comparison_controllers_on_the_planar_model(controller):
    """The thesis's pattern (Sec. 5.3) on its own 3-link model: both recover 45 N, fall at 75 N."""
    survived = run(Scenario("c45", robot="huron_sagittal", controller=controller, pushes=_push(45),
                            duration=1.5)).metrics
    assert not survived["fell"] and survived["cop_peak_m"] < 0.172
    fell = run(Scenario("c75", robot="huron_sagittal", controller=controller, pushes=_push(75),
                        duration=1.5)).metrics
    assert fell["fell"] and "left the sole" in fell["fall_reason"]


@pytest.mark.parametrize("controller", ["lqr", "stephens"])
def test_comparison_controllers_hold_huron_against_45N(controller):
    m = run(Scenario("c45", controller=controller, pushes=_push(45), duration=1.5)).metrics
    assert not m["fell"]
    assert m["cop_peak_m"] < 0.172
    assert m["steady_state_com_error_m"] < 5e-3


def test_stephens_defaults_to_his_locked_knees():
    from scenarios.controllers import build_controller as make_controller

    locked = make_controller(Scenario("s", controller="stephens"), robots.load("huron"), 1e-3).gains
    assert locked.locked == ("knee",) and make_controller(Scenario("l", controller="lqr"), robots.load("huron"),
                                                          1e-3).gains.locked == ()


def test_stephens_holds_its_ankle_torques_when_the_feet_carry_nothing():
    """No normal force, no CoP to follow: the integral loop holds (it divided by zero once)."""
    from scenarios.controllers import build_controller as make_controller

    robot = robots.load("huron")
    controller = make_controller(Scenario("s", controller="stephens"), robot, 1e-3)
    q = robot.nominal_configuration()
    before = controller.ankle_torque.copy()
    with np.errstate(all="raise"):
        tau, _ = controller.compute(q, np.zeros(robot.nv), np.array([np.nan, np.nan]), 0.0)
    assert np.all(np.isfinite(tau)) and np.array_equal(controller.ankle_torque, before)
