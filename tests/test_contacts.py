"""Contacts: the sole's wrench cone against its corner pyramids, the wrench formulation against
the corner formulation, contacts that come and go (with force ramps), and what the contact forces
add up to (their world wrench, CoP and centroidal moment pivot)."""

import numpy as np
import pinocchio as pin
import pytest

from conftest import random_state
from test_solvers import MU, normal_accelerations
from wbc.testing import check_solution, corners_can_produce
from tasks import (ComTask, ForceRegularizationTask, PlanarContact, PointContact, PostureTask, TorqueLimits,
                   WrenchCone)
from tasks.wrench_cone import corner_distribution, corner_generator, least_norm_corner_map
from wbc import PD, HierarchicalQP, ModelState, Stack, WeightedQP
from wbc.balance import centroidal_moment_pivot, ground_reaction
from wbc.cop import cop_from_wrenches
from wbc.errors import FormulationError, ParameterError
from wbc.task import Contact


def _random_wrench(rng):
    fz = rng.uniform(20, 200)
    return np.r_[rng.normal(0, 0.5 * fz, 2), fz, rng.normal(0, 0.06 * fz, 2), rng.normal(0, 0.03 * fz)]


def test_wrench_cone_is_exactly_the_corner_pyramids(huron, rng):
    """A wrench meets the 16 cone rows if and only if four corner forces in their pyramids produce it
    (checked by linear programming), for HURON's off-centre sole. With a minimum corner force the
    rows are sufficient (every wrench they admit has corner forces of at least f_min)."""
    contact = PlanarContact(huron, "left", mu=MU)
    mu = contact.mu_facet
    cone = WrenchCone(contact)
    inside = outside = 0
    for _ in range(300):
        wrench = _random_wrench(rng)
        meets = bool(np.all(cone.C @ wrench <= 1e-9))
        assert meets == corners_can_produce(contact.corners, wrench, mu), wrench
        inside += meets
        outside += not meets
    assert inside > 30 and outside > 30  # both sides of the boundary were tried
    f_min, admitted = 5.0, 0
    for _ in range(300):
        wrench = _random_wrench(rng)
        if np.all(cone.C @ wrench <= f_min * cone._unit_minimum + 1e-9):
            admitted += 1
            assert corners_can_produce(contact.corners, wrench, mu, f_min), wrench
    assert admitted > 10


def test_corner_distribution_reproduces_the_wrench(huron, rng):
    contact = PlanarContact(huron, "right")
    G = corner_generator(contact.corners)
    for _ in range(50):
        fz = rng.uniform(50, 300)
        cop = [rng.uniform(-contact.sole.back, contact.sole.front), rng.uniform(-0.05, 0.05) * 0]
        wrench = np.r_[rng.normal(0, 0.2 * fz, 2), fz, cop[1] * fz, -cop[0] * fz, rng.normal(0, 2.0)]
        corners = corner_distribution(contact.sole, wrench)
        assert np.allclose(G @ corners.reshape(-1), wrench, atol=1e-9)
        assert np.all(corners[:, 2] >= -1e-12)


def _stacks(robot, state, wrench: bool, weight=1e-3):
    """The same standing problem with one wrench per sole or with four point contacts per sole."""
    if wrench:
        contacts = [PlanarContact(robot, side, mu=MU) for side in ("left", "right")]
    else:
        contacts = [PointContact(robot, f, mu=MU) for side in ("left", "right") for f in robot.corner_frames(side)]
    stack = Stack(robot, contacts)
    stack.add_constraint(TorqueLimits())
    stack.add(ComTask(PD(50.0), state.com + np.array([0.01, 0.005, -0.005])), priority=1)
    stack.add(PostureTask(PD(10.0), robot.nominal_configuration()[7:]), priority=1, weight=0.1)
    for contact in contacts:
        stack.add(ForceRegularizationTask(contact.name), priority=1, weight=weight)
    return stack, contacts


def test_wrench_formulation_equals_corner_formulation(huron_bent, rng):
    """With the corner formulation's force regularisation (least-norm corner forces), one wrench per
    sole gives the same accelerations, torques and sole wrenches as four point contacts per sole,
    on random states, with 18 fewer force variables."""
    robot = huron_bent
    state = ModelState(robot)
    q0 = robot.nominal_configuration()
    state.update(q0, np.zeros(robot.nv))
    wrench, soles = _stacks(robot, state, True)
    corner, points = _stacks(robot, state, False)
    a, b = WeightedQP(), WeightedQP()
    feet = np.vstack([state.frame(robot.foot(side).sole_frame).jacobian for side in ("left", "right")])
    still = np.linalg.svd(feet)[2][12:].T  # velocities that keep both soles still, as in contact
    for _ in range(10):
        v = still @ rng.normal(0, 0.3, still.shape[1])
        state.update(q0, v)
        x = a.solve(wrench.build(state))
        y = b.solve(corner.build(state))
        assert x.x.size + 12 == y.x.size
        assert np.allclose(x.qdd, y.qdd, atol=1e-5 * (1 + np.abs(y.qdd).max()))
        assert np.allclose(x.tau, y.tau, atol=1e-4 * (1 + np.abs(y.tau).max()))
        for k, sole in enumerate(soles):
            forces = [y.force(p.name) for p in points[4 * k : 4 * k + 4]]
            total = corner_generator(sole.corners) @ np.concatenate(forces)
            assert np.allclose(x.force(sole.name), total, atol=1e-4 * (1 + np.abs(total).max()))
        check_solution(x)
        check_solution(y)


def _standing(robot, state, solver_tasks=True):
    contacts = [PlanarContact(robot, side, mu=MU) for side in ("left", "right")]
    stack = Stack(robot, contacts)
    stack.add_constraint(TorqueLimits())
    stack.add(ComTask(PD(20.0), state.com.copy()), priority=1)
    stack.add(PostureTask(PD(5.0), robot.nominal_configuration()[7:]), priority=2, weight=0.1)
    for contact in contacts:
        stack.add(ForceRegularizationTask(contact.name), priority=2, weight=1e-4)
    return stack, contacts


def test_a_removed_contact_takes_its_force_and_rows_with_it(huron_bent):
    """Removing a contact mid-run removes its force block, its rigid-contact and cone rows, its Jᵀf
    in the dynamics and the tasks on its force; the dynamics balance with the remaining contact.
    Removing only its motion constraint (the bug that left 182 N on a free foot) is refused."""
    robot = huron_bent
    state = ModelState(robot).update(robot.nominal_configuration(), np.zeros(robot.nv))
    stack, (left, right) = _standing(robot, state)
    solver = HierarchicalQP()
    both = solver.solve(stack.build(state))
    assert both.normal_force("left") > 100 and both.normal_force("right") > 100
    with pytest.raises(FormulationError, match="remove_contact"):
        stack.remove("contact:left")
    removed = stack.remove_contact("left")
    assert set(removed) == {"contact:left", "friction:left", "force_reg:left"}
    problem = stack.build(state)
    assert "f:left" not in problem.layout and not any("left" in name for name in problem.hard.names)
    assert list(problem.contacts) == ["right"]
    one = solver.solve(problem)
    check_solution(one)
    stack.add_contact(left)
    stack.add(ForceRegularizationTask("left"), priority=2, weight=1e-4)
    again = solver.solve(stack.build(state))
    check_solution(again)
    assert np.allclose(again.tau, both.tau, atol=1e-6)


def test_force_ramps_bound_the_normal_force(huron_bent):
    """Lift-off: the normal-force bound falls linearly to zero over the ramp, the solution keeps
    under it, then the contact is removed. Touchdown: the bound rises from zero."""
    robot = huron_bent
    state = ModelState(robot).update(robot.nominal_configuration(), np.zeros(robot.nv))
    stack, _ = _standing(robot, state)
    solver = WeightedQP()
    start = solver.solve(stack.build(state, t=0.0)).normal_force("left")
    ramp, dt = 0.05, 0.005
    stack.remove_contact("left", ramp=ramp, from_force=start)
    assert stack.transitions() == {"left": "lift-off"}
    forces = []
    for k in range(20):
        t = k * dt
        problem = stack.build(state, t)
        if "left" not in problem.contacts:
            break
        solution = solver.solve(problem)
        bound = start * max(0.0, 1.0 - t / ramp)
        assert solution.normal_force("left") <= bound + 1e-6
        forces.append(solution.normal_force("left"))
    assert len(forces) == int(round(ramp / dt))
    assert forces[0] == pytest.approx(start, rel=1e-6) and forces[-1] <= start * dt / ramp + 1e-6
    assert np.all(np.diff(forces) < 0)
    assert "left" not in stack.contacts and stack.transitions() == {}
    with pytest.raises(FormulationError, match="pass the time"):
        stack.add_contact(PlanarContact(robot, "left", mu=MU), ramp=0.02)
        stack.build(state)
    touchdown = [solver.solve(stack.build(state, t)).normal_force("left") for t in np.arange(0.0, 0.03, 0.005)]
    weight = robot.mass * 9.81
    assert touchdown[0] <= 1e-6
    assert all(f <= weight * min(1.0, k * 0.005 / 0.02) + 1e-6 for k, f in enumerate(touchdown))
    assert touchdown[-1] > 100 and stack.transitions() == {}


def test_released_rows_are_the_touching_points_normal_accelerations(huron_bent, rng):
    """What a released contact keeps, A_kept q̈ − lower, is the normal classical acceleration of each
    point it touches the ground with: a sole's four corners (their frames' own Jacobians and drifts,
    the centripetal term included, at a random state and q̈), a point contact's point."""
    robot = huron_bent
    q, v = random_state(robot, rng, v_scale=1.0)
    state = ModelState(robot).update(q, v)
    sole, point = PlanarContact(robot, "left", mu=MU, margin=0.02), PointContact(robot, robot.corner_frames("right")[0])
    stack = Stack(robot, [sole, point])
    problem = stack.build(state)
    qdd = rng.standard_normal(robot.nv)
    x = np.zeros(problem.n)
    x[problem.layout.slice("qdd")] = qdd
    for contact, corners in ((sole, robot.corner_frames("left")), (point, [point.frame])):
        term, rows = next((t, r) for t, r in problem.equalities.owners if t.name == f"contact:{contact.name}")
        A, lower = term.released(state, problem.equalities.A[rows], problem.equalities.lower[rows])
        assert np.allclose(A @ x - lower, normal_accelerations(robot, state, qdd, contact.frame, corners), atol=1e-9)


def test_a_held_contact_is_pulled_back_to_where_it_began(huron_bent, rng):
    """A contact with a ``hold`` law is anchored where it is at the stack's first build, and the QP's
    sole acceleration is the law's: J q̈ + J̇ q̇ = −kp e − kd J q̇ with e = log(M_anchor⁻¹ M), where
    a contact without one keeps Eq. 65's zero; added to the stack again, it is anchored anew.
    Lifted 2 cm with the whole robot, a held sole is pulled down at kp × 2 cm. A held point's
    rows are a PD on its world position."""
    robot = huron_bent
    q0 = robot.nominal_configuration()
    state = ModelState(robot).update(q0, np.zeros(robot.nv))
    law = PD(10.0)
    held, free = PlanarContact(robot, "left", mu=MU, hold=law), PlanarContact(robot, "right", mu=MU)
    stack = Stack(robot, [held, free])
    stack.add(ComTask(PD(20.0), state.com.copy()), priority=1)
    stack.add(PostureTask(PD(5.0), q0[7:]), priority=1, weight=0.1)
    for side in ("left", "right"):
        stack.add(ForceRegularizationTask(side), priority=1, weight=1e-4)
    solver = WeightedQP()
    check_solution(solver.solve(stack.build(state)))  # anchored here
    anchor = state.frame_placement(held.frame_id).copy()

    def sole_acceleration(solution, contact):
        J, drift = state.frame_local(contact.frame_id)
        return J @ solution.qdd + drift

    def moved():
        q = pin.integrate(robot.model, q0, rng.normal(0.0, 0.01, robot.nv))
        return q, rng.normal(0.0, 0.05, robot.nv)

    for _ in range(3):
        q, v = moved()
        state.update(q, v)
        solution = solver.solve(stack.build(state))
        check_solution(solution)
        J = state.frame_local(held.frame_id)[0]
        error = pin.log6(anchor.actInv(state.frame_placement(held.frame_id))).vector
        assert np.linalg.norm(error) > 1e-3
        np.testing.assert_allclose(sole_acceleration(solution, held), law(error, J @ v), atol=1e-6)
        np.testing.assert_allclose(sole_acceleration(solution, free), 0.0, atol=1e-6)
    stack.remove_contact("left")
    stack.add_contact(held)  # added again where it is now: no pull at rest there
    state.update(q, np.zeros(robot.nv))
    np.testing.assert_allclose(sole_acceleration(solver.solve(stack.build(state)), held), 0.0, atol=1e-6)
    stack.remove_contact("left")
    stack.add_contact(held)
    state.update(q0, np.zeros(robot.nv))
    solver.solve(stack.build(state))  # anchored on the ground again
    lifted = q0.copy()
    lifted[2] += 0.02
    state.update(lifted, np.zeros(robot.nv))
    solution = solver.solve(stack.build(state))
    world = state.frame_placement(held.frame_id).rotation @ sole_acceleration(solution, held)[:3]
    assert world[2] == pytest.approx(-10.0 * 0.02, rel=1e-3)
    with pytest.raises(ParameterError, match="hold must be a feedback law"):
        PlanarContact(robot, "left", hold=10.0)
    # a held point (a corner of the right sole, the sole otherwise free): p̈ = −kp (p − p_anchor) − kd ṗ
    # in world axes
    corners = [PointContact(robot, robot.corner_frames("right")[0], mu=MU, hold=law)]
    points = Stack(robot, [PlanarContact(robot, "left", mu=MU)] + corners)
    points.add(ComTask(PD(20.0), state.com.copy()), priority=1)
    points.add(PostureTask(PD(5.0), q0[7:]), priority=1, weight=0.1)
    state.update(q0, np.zeros(robot.nv))
    solver.solve(points.build(state))
    anchors = [state.frame_placement(c.frame_id).translation.copy() for c in corners]
    q, v = moved()
    q[5] += 0.1  # the base turned about z (quaternion x y z w, renormalised): the soles' axes are not the world's
    q[3:7] /= np.linalg.norm(q[3:7])
    state.update(q, v)
    solution = solver.solve(points.build(state))
    for corner, start in zip(corners, anchors):
        frame = state.frame(corner.frame_id)
        J, drift = state.frame_local(corner.frame_id)
        world = frame.rotation @ (J[:3] @ solution.qdd + drift[:3])
        expected = law(frame.position - start, frame.rotation @ (J[:3] @ v))
        assert np.linalg.norm(frame.rotation - np.eye(3)) > 0.05
        np.testing.assert_allclose(world, expected, atol=1e-6)


def test_the_fallback_holds_the_torques_across_a_change_of_contacts(huron_bent, caplog):
    """on_failure='previous' after a contact was removed: the last torques are held, the accelerations
    carried over, and the result is in the new layout."""
    from tasks import AsConstraint

    robot = huron_bent
    state = ModelState(robot).update(robot.nominal_configuration(), np.zeros(robot.nv))
    stack, _ = _standing(robot, state)
    solver = HierarchicalQP(on_failure="previous")
    good = solver.solve(stack.build(state))
    stack.remove_contact("left")
    stack.add_constraint(TorqueLimits(limits=0.5, name="weak"))
    stack.add_constraint(AsConstraint(PostureTask(PD(0.0, 0.0), state.q[7:], name="hold")))
    with caplog.at_level("WARNING", logger="wbc.solvers"):
        held = solver.solve(stack.build(state))
    assert not held.ok and "holding the previous solution" in caplog.text
    assert np.array_equal(held.tau, good.tau) and np.array_equal(held.qdd, good.qdd)
    assert "f:left" not in held.layout and np.array_equal(held.force("right"), good.force("right"))


def test_a_demand_beyond_friction_saturates_the_pyramid_and_the_physics_holds(huron_bent):
    """The CoM asked to accelerate at 10 m/s² forward on μ = 0.1 (so that friction, not the toe
    edge, limits it): the soles' corner forces push forward at the pyramid's edge (μ/√2 per axis,
    the inner pyramid), the task is left unmet, and the solution still satisfies the equations
    of motion and the cones."""
    robot = huron_bent
    state = ModelState(robot).update(robot.nominal_configuration(), np.zeros(robot.nv))
    contacts = [PlanarContact(robot, side, mu=0.1) for side in ("left", "right")]
    stack = Stack(robot, contacts)
    stack.add_constraint(TorqueLimits())
    com = stack.add(ComTask(PD(50.0, 0.0), state.com + np.array([0.2, 0.0, 0.0]), axes="x"), priority=1)
    stack.add(PostureTask(PD(10.0), robot.nominal_configuration()[7:]), priority=1, weight=1e-2)
    solution = WeightedQP().solve(stack.build(state))
    assert solution.ok
    check_solution(solution)
    facet = 0.1 / np.sqrt(2)
    for contact in contacts:
        _, forces = solution.point_forces(contact.name)
        assert forces[:, 0].sum() > 0  # the sole pushes forward...
        np.testing.assert_allclose(forces[:, 0], facet * forces[:, 2], rtol=1e-5, atol=1e-6)  # ...at the edge
    wrenches = [solution.force(c.name) for c in contacts]
    assert sum(w[0] for w in wrenches) == pytest.approx(facet * sum(w[2] for w in wrenches), rel=1e-5)
    assert solution.residuals()[com.name] > 1.0  # 10 m/s² asked, about μ/√2 g given


def test_rotated_soles_carry_their_cones_and_corner_forces_with_them(huron_bent, rng):
    """Soles rolled and yawed (the base turned, the legs nominal): the wrench lives in the sole
    frame, its corner forces in world axes reproduce it about the sole, and each is in the
    pyramid about the sole's own normal; a transposed rotation anywhere would break one."""
    robot = huron_bent
    q = robot.nominal_configuration()
    q[3:7] = pin.Quaternion(pin.exp3(np.array([0.2, -0.1, 0.7]))).coeffs()  # roll, pitch, yaw
    state = ModelState(robot).update(q, rng.normal(0, 0.05, robot.nv))
    contacts = [PlanarContact(robot, side, mu=0.5) for side in ("left", "right")]
    stack = Stack(robot, contacts)
    stack.add_constraint(TorqueLimits())
    stack.add(ComTask(PD(50.0), state.com + np.array([0.02, -0.01, 0.0])), priority=1)
    stack.add(PostureTask(PD(10.0), q[7:]), priority=1, weight=1e-2)
    for contact in contacts:
        stack.add(ForceRegularizationTask(contact.name), priority=1, weight=1e-4)
    solution = WeightedQP().solve(stack.build(state))
    check_solution(solution)
    facet = 0.5 / np.sqrt(2)
    for contact in contacts:
        frame = state.frame(contact.frame_id)
        R, origin = frame.rotation, frame.position
        assert abs(R[2, 2]) < 0.99  # the sole's normal is not the world's z
        wrench = solution.force(contact.name)
        points, forces = solution.point_forces(contact.name)
        np.testing.assert_allclose(forces.sum(axis=0), R @ wrench[:3], atol=1e-8)
        np.testing.assert_allclose(np.cross(points - origin, forces).sum(axis=0), R @ wrench[3:], atol=1e-8)
        local = forces @ R  # each corner force in the sole's axes
        assert np.all(local[:, 2] >= -1e-9)
        assert np.all(np.abs(local[:, :2]) <= facet * local[:, 2:3] + 1e-8)


def test_the_qp_contact_resultant_is_the_momentum_rate_less_gravity(huron_bent):
    """The contacts' net force is ḣ_L − m g (Pinocchio's centroidal momentum rate at the QP's q̈), and
    their CMP is their CoP shifted by the angular momentum rate, CMP = CoP + (Ḣ_y, −Ḣ_x) / F_z."""
    robot = huron_bent
    q = robot.nominal_configuration()
    v = np.zeros(robot.nv)
    v[:3] = [0.6, 0.2, 0.0]  # the base is upright: local axes are world axes
    state = ModelState(robot).update(q, v)
    stack = Stack(robot, [PlanarContact(robot, side, mu=0.9, margin=0.015) for side in robot.feet])
    stack.add_constraint(TorqueLimits())
    stack.add(ComTask(PD(50.0), state.com + [0.05, -0.02, 0.0]), 1)
    stack.add(PostureTask(PD(50.0), q[7:]), 1, weight=1e-2)
    solution = WeightedQP().solve(stack.build(state))
    check_solution(solution)
    force, cop = solution.contact_resultant()
    rate = pin.computeCentroidalMomentumTimeVariation(robot.model, robot.model.createData(), q, v, solution.qdd)
    weight = robot.mass * 9.81
    np.testing.assert_allclose(force - [0.0, 0.0, weight], rate.linear, atol=1e-6 * weight)
    assert abs(rate.angular[:2]).max() > 1.0  # the rate is not zero: the shift is something to check
    cmp = centroidal_moment_pivot(state.com, force)
    np.testing.assert_allclose(cmp - cop[:2], [rate.angular[1] / force[2], -rate.angular[0] / force[2]], atol=1e-9)
    # the same force and CoP from the momentum rate alone (what the stepping controller logs)
    np.testing.assert_allclose(solution.momentum_rate(), rate.vector, atol=1e-9 * weight)
    for height in (0.0, 0.03):
        centroidal_force, centroidal_cop = ground_reaction(state.com, solution.momentum_rate(), robot.mass, height)
        resultant_force, resultant_cop = solution.contact_resultant(ground_height=height)
        np.testing.assert_allclose(centroidal_force, resultant_force, atol=1e-6 * weight)
        np.testing.assert_allclose(centroidal_cop, resultant_cop[:2], atol=1e-8)
    assert np.isnan(ground_reaction(state.com, [0.0, 0.0, -1.5 * weight, 0.0, 0.0, 0.0], robot.mass)[1]).all()  # F_z < 0
    moment = np.zeros(3)  # and the CoP is where the contact forces have no horizontal moment
    for name in solution.problem.contacts:
        points, forces = solution.point_forces(name)
        moment += np.cross(points - cop, forces).sum(axis=0)
    assert np.abs(moment[:2]).max() < 1e-6 * weight


def test_the_centroidal_moment_pivot_is_where_the_ground_force_line_meets_the_ground():
    com = np.array([0.05, -0.02, 0.6])
    pivot = np.array([0.15, 0.03, 0.01])
    force = 300.0 * (com - pivot) / np.linalg.norm(com - pivot)
    np.testing.assert_allclose(centroidal_moment_pivot(com, force, ground_height=pivot[2]), pivot[:2])
    np.testing.assert_allclose(centroidal_moment_pivot(com, [0.0, 0.0, 360.0]), com[:2])
    assert np.isnan(centroidal_moment_pivot(com, [10.0, 0.0, 0.0])).all()  # in flight there is none


def test_each_contacts_world_wrench_is_the_one_of_its_point_forces(huron_bent):
    """PlanarContact's and PointContact's direct world wrenches equal the generic one built from
    their corner or point forces (compared as moments about one point), on a sole yawed, rolled and
    pitched with the whole robot; and their CoP on the ground is the one of the corner forces."""
    robot = huron_bent
    q = robot.nominal_configuration()
    q[3:7] = pin.Quaternion(pin.utils.rpyToMatrix(0.12, -0.08, 0.7)).coeffs()  # (x, y, z, w)
    state = ModelState(robot).update(q, np.zeros(robot.nv))
    wrench = np.array([12.0, -7.0, 180.0, 3.1, -9.4, 0.8])
    planar = PlanarContact(robot, "left")
    point = PointContact(robot, robot.corner_frames("right")[0])
    somewhere = np.array([0.3, -0.2, 0.1])
    for contact, value in ((planar, wrench), (point, wrench[:3])):
        fast, generic = contact.world_wrench(state, value), Contact.world_wrench(contact, state, value)
        np.testing.assert_allclose(fast[1], generic[1], atol=1e-9)
        about = [w[2] + np.cross(w[0] - somewhere, w[1]) for w in (fast, generic)]
        np.testing.assert_allclose(about[0], about[1], atol=1e-9)
    origin, force, torque = planar.world_wrench(state, wrench)
    points, forces = planar.point_forces(state, wrench)
    np.testing.assert_allclose(cop_from_wrenches([origin], [force], [torque]),
                               cop_from_wrenches(points, forces, np.zeros_like(points)), atol=1e-9)


def test_the_least_norm_corner_map_is_the_generators_pseudo_inverse_and_the_callers_own(huron):
    corners = PlanarContact(huron, "left").corners
    G = corner_generator(corners)
    first = least_norm_corner_map(corners)
    np.testing.assert_allclose(G @ first, np.eye(6), atol=1e-12)
    first[:] = 0.0  # a caller's copy: the next caller gets the map, not this
    np.testing.assert_allclose(least_norm_corner_map(corners), np.linalg.pinv(G), atol=1e-15)
    shrunk = PlanarContact(huron, "left", margin=0.02).corners
    np.testing.assert_allclose(least_norm_corner_map(shrunk), np.linalg.pinv(corner_generator(shrunk)), atol=1e-15)
