"""Solvers: solutions against the equations of motion and the friction pyramid, strict
priorities on random stacks, null space vs cascade, infeasibility and the fallback."""

import numpy as np
import pytest

from conftest import random_state
from tasks import (AsConstraint, ComTask, ForceRegularizationTask, FramePositionTask, PlanarContact, PointContact, PostureTask,
                   TorqueLimits, TorqueRegularizationTask)
from wbc import PD, HierarchicalQP, InfeasibleError, ModelState, NullspaceSolver, Stack, WeightedQP
from wbc.errors import FormulationError, ParameterError, SolverError
from wbc.solvers.qp import DaqpBackend, ProxQPWorkspace, QpsolversBackend, QuadprogBackend, sense_vector
from wbc.testing import check_priorities, check_solution

MU = 0.9


def standing_stack(robot, solver_tasks=True, mu=MU, f_min=1.0):
    state = ModelState(robot)
    q = robot.nominal_configuration()
    state.update(q, np.zeros(robot.nv))
    contacts = [PlanarContact(robot, "left", mu=mu, f_min=f_min), PlanarContact(robot, "right", mu=mu, f_min=f_min)]
    stack = Stack(robot, contacts)
    stack.add_constraint(TorqueLimits())
    if solver_tasks:
        stack.add(ComTask(PD(50.0), state.com + np.array([0.02, 0.01, -0.01])), priority=1)
        stack.add(PostureTask(PD(10.0), q[7:]), priority=2, weight=1.0)
        stack.add(TorqueRegularizationTask(), priority=3, weight=1e-3)
    return stack, state, contacts


@pytest.mark.parametrize("solver", [WeightedQP(), HierarchicalQP(), HierarchicalQP(backend="quadprog")],
                         ids=["weighted", "cascade", "cascade-quadprog"])
def test_solution_satisfies_dynamics_and_friction(huron_bent, rng, solver):
    huron = huron_bent
    stack, state, contacts = standing_stack(huron)
    for _ in range(5):
        _, v = random_state(huron, rng, v_scale=0.05)
        state.update(huron.nominal_configuration(), v)
        solution = solver.solve(stack.build(state))
        assert solution.ok
        check_solution(solution)
        for contact in contacts:  # rigid contact: the sole does not accelerate
            f = state.frame(contact.frame_id)
            assert np.allclose(f.jacobian @ solution.qdd + f.drift, 0.0, atol=1e-6)


def test_talos_and_point_contacts(talos):
    """Nothing is HURON-specific; point contacts work the same way."""
    state = ModelState(talos)
    q = talos.nominal_configuration()
    state.update(q, np.zeros(talos.nv))
    contacts = [PointContact(talos, f, mu=MU) for f in talos.corner_frames("left") + talos.corner_frames("right")]
    stack = Stack(talos, contacts)
    stack.add(ComTask(PD(30.0), state.com + np.array([0.0, 0.02, 0.0])), priority=1)
    stack.add(PostureTask(PD(5.0), q[7:]), priority=2)
    for contact in contacts:
        stack.add(ForceRegularizationTask(contact.name), priority=3, weight=1e-4)
    solution = HierarchicalQP().solve(stack.build(state))
    check_solution(solution)


def _random_stack(robot, rng, levels):
    stack, state, contacts = standing_stack(robot, solver_tasks=False)
    frames = [robot.foot("left").sole_frame, "l_hip_roll_link" if robot.name == "huron" else "leg_left_2_link"]
    names = list(robot.joint_names)
    for priority in range(1, levels + 1):
        kind = rng.integers(3)
        if kind == 0:
            axes = "".join(sorted(rng.choice(list("xyz"), size=rng.integers(1, 4), replace=False)))
            task = ComTask(PD(rng.uniform(5, 50)), state.com + rng.normal(0, 0.03, 3), axes=axes, name=f"com{priority}")
        elif kind == 1:
            joints = list(rng.choice(names, size=rng.integers(2, 8), replace=False))
            task = PostureTask(PD(rng.uniform(1, 30)), rng.normal(0, 0.2, len(joints)), joints=joints, name=f"posture{priority}")
        else:
            task = FramePositionTask("pelvis" if robot.name == "huron" else "base_link", PD(rng.uniform(5, 50)),
                                     state.frame(robot.frame_id(frames[0])).position + rng.normal(0, 0.05, 3) + [0, 0, 1.0],
                                     name=f"pelvis{priority}")
        stack.add(task, priority=priority)
    return stack, state


@pytest.mark.parametrize("shortcut", [False, True], ids=["every-level", "shortcut"])
def test_lower_levels_never_change_higher_residuals(huron_bent, rng, shortcut):
    """Random stacks (:func:`wbc.testing.check_priorities`): a level's residual with all lower levels
    present equals its residual alone (solving every level). With the shortcut, a level whose
    targets can all be met is pinned at them, so its residual is never larger than alone (alone it
    carries the ε-regularisation's bias); the levels below it then start from exact targets rather
    than biased ones, and move by up to 2e-5 of their residual, either way."""
    for trial in range(6):
        levels = int(rng.integers(2, 5))
        stack, state = _random_stack(huron_bent, rng, levels)
        _, v = random_state(huron_bent, rng, v_scale=0.3)
        state.update(huron_bent.nominal_configuration(), v)
        alone = check_priorities(stack, state, lambda: HierarchicalQP(shortcut=shortcut), tol=1e-4 if shortcut else 1e-6,
                                 at_most=shortcut)
        assert sorted(alone) == list(range(1, levels))


def test_the_shortcut_gives_the_cascade_solution(huron_bent):
    """Standing stack whose priority 1 meets its targets: the shortcut skips that level's QP
    (status 'met') and returns the same solution as solving every level, to the ε bias."""
    stack, state, contacts = standing_stack(huron_bent)
    full, short = HierarchicalQP(shortcut=False), HierarchicalQP()
    for _ in range(3):
        a, b = full.solve(stack.build(state)), short.solve(stack.build(state))
    assert b.status[0] == "met" and a.status[0] != "met"
    assert np.allclose(a.qdd, b.qdd, atol=1e-3) and np.allclose(a.tau, b.tau, atol=1e-2)
    assert b.residuals()["com"] <= a.residuals()["com"] + 1e-9
    check_solution(b)


def test_nullspace_and_cascade_agree_on_equality_only_stacks(huron, rng):
    for _ in range(4):
        stack = Stack(huron, dynamics=False)
        state = ModelState(huron)
        q, v = random_state(huron, rng, v_scale=0.3)
        state.update(q, v)
        stack.add(ComTask(PD(20.0), state.com + rng.normal(0, 0.02, 3), axes="xz"), priority=1)
        stack.add(FramePositionTask("l_sole", PD(10.0), rng.normal(0, 0.1, 3)), priority=2)
        stack.add(PostureTask(PD(5.0), rng.normal(0, 0.1, huron.na)), priority=3)
        problem = stack.build(state)
        a = NullspaceSolver().solve(problem)
        b = HierarchicalQP(regularization=1e-12).solve(problem)
        for name, r in a.residuals().items():
            assert r == pytest.approx(b.residuals()[name], abs=1e-5)
        for level in problem.levels:  # every task quantity agrees, not only the residual norms
            A = level.equalities.A
            assert np.allclose(A @ a.x, A @ b.x, atol=1e-5 * (1 + np.abs(A @ a.x).max()))


def test_nullspace_is_the_thesis_eq_50(rng):
    """Two levels on a fixed-base robot: x = J⁺(b − ·) + (I − J⁺J) φ_N exactly (Eq. 43, 50, 54)."""
    import robots

    planar = robots.load("huron_sagittal")
    state = ModelState(planar).update(rng.uniform(-0.3, 0.3, 3), rng.normal(0, 0.3, 3))
    stack = Stack(planar, dynamics=False)
    stack.add(ComTask(PD(30.0), state.com + [0.01, 0, 0], axes="x"), priority=1)
    posture = stack.add(PostureTask(PD(4.0), np.zeros(3)), priority=2)
    problem = stack.build(state)
    qdd = NullspaceSolver().solve(problem).qdd
    J = problem.levels[0].equalities.A
    b = problem.levels[0].equalities.b
    phi = posture.compute(state).target
    Jp = np.linalg.pinv(J)
    assert np.allclose(qdd, Jp @ b + (np.eye(3) - Jp @ J) @ phi, atol=1e-10)


def test_nullspace_refuses_inequalities_unless_told(huron):
    stack, state, _ = standing_stack(huron)
    with pytest.raises(FormulationError, match="equality-only"):
        NullspaceSolver().solve(stack.build(state))
    solution = NullspaceSolver(inequalities="ignore").solve(stack.build(state))
    problem = solution.problem
    assert problem.violations(solution.x, inequalities=False) == []  # the equations of motion and contacts hold
    inequality_names = set(problem.inequalities.names)
    assert all(name in inequality_names for name, _ in solution.violations())  # only ignored rows may be off


def _hold_posture_with_weak_motors(stack, robot, state):
    """Joints held still as a hard constraint, torque limits too weak to do it."""
    stack.remove("torque_limits")
    stack.add_constraint(TorqueLimits(limits=0.5))
    stack.add_constraint(AsConstraint(PostureTask(PD(0.0, 0.0), state.q[7:], name="hold")))


@pytest.mark.parametrize("solver", [WeightedQP(), HierarchicalQP(), HierarchicalQP(backend="quadprog"),
                                    HierarchicalQP(backend="proxqp")],
                         ids=["weighted", "cascade", "cascade-quadprog", "cascade-proxqp"])
def test_infeasible_names_the_constraints(huron_bent, solver):
    stack, state, _ = standing_stack(huron_bent)
    _hold_posture_with_weak_motors(stack, huron_bent, state)
    with pytest.raises(InfeasibleError) as info:
        solver.solve(stack.build(state))
    names = [name for name, _ in info.value.violated]
    assert any(n.startswith(("torque_limits", "hold", "dynamics")) for n in names), names
    assert "infeasible" in str(info.value) and info.value.level == 0


def test_conflicting_equalities_are_named(huron_bent):
    stack, state, _ = standing_stack(huron_bent, solver_tasks=False)
    stack.add_constraint(AsConstraint(PostureTask(PD(0.0, 0.0), state.q[7:], name="hold")))
    knee = huron_bent.model.joints[huron_bent.model.getJointId("l_knee")].idx_q
    stack.add_constraint(AsConstraint(PostureTask(PD(0.0, 0.0), [state.q[knee]], joints=["l_knee"], name="kick"),
                                      offset=1.0))
    with pytest.raises(InfeasibleError) as info:
        HierarchicalQP().solve(stack.build(state))
    assert any("kick" in n or "hold" in n for n, _ in info.value.violated)


def test_a_failed_lower_level_keeps_the_levels_above(huron_bent, caplog):
    """If the QP of priority 2 fails, the step returns priority 1's optimum (it meets every hard
    constraint), marks priority 2 unsolved and says so: the same solution as the stack without
    the lower levels."""
    from wbc.solvers.qp import QPResult

    stack, state, contacts = standing_stack(huron_bent)
    solver = HierarchicalQP()
    level = solver._level(1)
    level.solve = lambda H, *rows: QPResult(np.zeros(H.shape[0]), False, "FORCED_FAILURE", 0)
    with caplog.at_level("WARNING", logger="wbc.solvers"):
        solution = solver.solve(stack.build(state))
    assert solution.ok and solution.unsolved_priority == 2
    assert "priority 2 unsolved" in caplog.text and "FORCED_FAILURE" in caplog.text
    check_solution(solution)
    stack.remove("posture")
    stack.remove("torque_reg")
    alone = HierarchicalQP().solve(stack.build(state))
    assert alone.unsolved_priority is None
    assert np.allclose(solution.x, alone.x, atol=1e-8)


@pytest.mark.parametrize("policy", ["previous", "release"])
def test_fallback_holds_the_previous_solution(huron_bent, caplog, policy):
    """The joints held still and 0.5 N m motors: nothing meets the rows. Released, the robot could
    only drop through the floor as one body, which the released soles may not: held too."""
    stack, state, _ = standing_stack(huron_bent)
    solver = WeightedQP(on_failure=policy)
    good = solver.solve(stack.build(state))
    _hold_posture_with_weak_motors(stack, huron_bent, state)
    with caplog.at_level("WARNING", logger="wbc.solvers"):
        held = solver.solve(stack.build(state))
    assert not held.ok and not held.relaxed and isinstance(held.error, InfeasibleError)
    assert np.array_equal(held.x, good.x)
    assert solver.failures == 1
    assert "holding the previous solution" in caplog.text
    assert ("so did its release" in caplog.text) == (policy == "release")


@pytest.mark.parametrize("solver_class", [WeightedQP, HierarchicalQP])
def test_relaxed_fallback_keeps_the_equalities_and_gives_least_on_the_inequalities(huron_bent, caplog, monkeypatch,
                                                                                   solver_class):
    stack, state, _ = standing_stack(huron_bent)
    solver = solver_class(on_failure="relax")
    solver.solve(stack.build(state))
    _hold_posture_with_weak_motors(stack, huron_bent, state)
    problem = stack.build(state)
    with caplog.at_level("WARNING", logger="wbc.solvers"):
        relaxed = solver.solve(problem)
    assert not relaxed.ok and relaxed.relaxed and isinstance(relaxed.error, InfeasibleError)
    assert solver.failures == 1 and "inequalities relaxed (torque_limits" in caplog.text
    assert problem.violations(relaxed.x, 1e-6, inequalities=False) == []  # dynamics, contacts, the held posture

    def given(x, prefix=""):
        return np.linalg.norm([v for name, v in problem.violations(x, 0.0) if name.startswith(prefix)])

    # the held posture fixes q̈, so only the soles' share of the forces is free: it leaves less over
    # the torque limits than the least-norm x, and the friction pyramid is all but met
    eq = problem.equalities
    naive = np.linalg.lstsq(eq.A, eq.lower, rcond=None)[0]
    assert 0.0 < given(relaxed.x, "torque_limits") < given(naive, "torque_limits")
    assert given(relaxed.x, "torque_limits") == pytest.approx(given(relaxed.x), rel=0.05)
    # the next failed step updates the relaxed workspace in place; a feasible one is solved as usual
    again = solver.solve(stack.build(state))
    assert again.relaxed and solver._fallbacks["relax"].backend.setups == 1 and solver._fallbacks["relax"].backend.updates == 1
    stack.remove("hold")
    assert solver.solve(stack.build(state)).ok


def test_relaxed_fallbacks_slack_weight_puts_the_inequalities_first(huron_bent, monkeypatch):
    """With the CoM held still as a hard constraint and 0.5 N m motors, the posture and torque
    regularisation pull against the torque limits in the motion left free: the default weight
    gives up within 0.1 % of the least a 100 times stiffer one does, and a weight of 1 gives up more."""
    def given(relax_weight):
        monkeypatch.setattr("wbc.solvers.cascade.RELAX_WEIGHT", relax_weight)
        stack, state, _ = standing_stack(huron_bent)
        stack.remove("torque_limits")
        stack.add_constraint(TorqueLimits(limits=0.5))
        stack.add_constraint(AsConstraint(ComTask(PD(0.0, 0.0), state.com.copy(), name="still")))
        problem = stack.build(state)
        solution = WeightedQP(on_failure="relax").solve(problem)  # no previous solution is needed
        assert solution.relaxed
        return np.linalg.norm([amount for _, amount in problem.violations(solution.x, 0.0)])

    default = given(1e4)
    assert default == pytest.approx(given(1e6), rel=1e-3)
    assert given(1.0) > 1.02 * default


def test_relaxed_fallback_holds_the_previous_solution_when_the_equalities_conflict(huron_bent, caplog):
    stack, state, _ = standing_stack(huron_bent, solver_tasks=False)
    solver = WeightedQP(on_failure="relax")
    good = solver.solve(stack.build(state))
    stack.add_constraint(AsConstraint(PostureTask(PD(0.0, 0.0), state.q[7:], name="hold")))
    knee = huron_bent.model.joints[huron_bent.model.getJointId("l_knee")].idx_q
    stack.add_constraint(AsConstraint(PostureTask(PD(0.0, 0.0), [state.q[knee]], joints=["l_knee"], name="kick"),
                                      offset=1.0))
    with caplog.at_level("WARNING", logger="wbc.solvers"):
        held = solver.solve(stack.build(state))
    assert not held.ok and not held.relaxed and np.array_equal(held.tau, good.tau)
    assert "so did its relaxation" in caplog.text and "holding the previous solution" in caplog.text


def test_the_contact_motion_rows_are_the_rigid_contacts(huron_bent):
    stack, state, _ = standing_stack(huron_bent)
    problem = stack.build(state)
    mask = problem.contact_motion_rows()
    names = problem.equalities.names
    assert mask.sum() == 12 and all(names[i].startswith("contact:") == mask[i] for i in range(problem.n_eq))


def normal_accelerations(robot, state, qdd, contact_frame, points):
    """The classical accelerations of the frames ``points`` along the normal (z axis, world) of
    ``contact_frame``, from the points' own Jacobians and drifts."""
    normal = state.frame_placement(robot.frame_id(contact_frame)).rotation[:, 2]
    out = []
    for point in points:
        fid = robot.frame_id(point)
        J, drift = state.frame_local(fid)
        out.append(float(normal @ (state.frame_placement(fid).rotation @ (J @ qdd + drift)[:3])))
    return np.array(out)


@pytest.mark.parametrize("solver_class", [WeightedQP, HierarchicalQP])
def test_released_fallback_lets_a_sole_lift_and_none_sink(huron_bent, caplog, solver_class):
    """The left hip pitching at 3 rad/s with every joint's acceleration held at zero: no motion keeps
    both soles still. Released, only the contacts' rows give, and of them only upwards: every sole
    corner's normal acceleration (from the corner frames, not the released rows) is at least zero;
    the left sole lifts and the right one stays. (The lifting sole keeps a force: one QP cannot
    tell a contact that leaves from one that stays, which is a complementarity condition.)"""
    stack, state, _ = standing_stack(huron_bent)
    stack.add_constraint(AsConstraint(PostureTask(PD(0.0, 0.0), state.q[7:], name="hold")))
    v = np.zeros(huron_bent.nv)
    v[6 + huron_bent.joint_names.index("l_hip_pitch")] = 3.0
    state.update(state.q, v)
    problem = stack.build(state)
    with pytest.raises(InfeasibleError):
        solver_class().solve(problem)
    with caplog.at_level("WARNING", logger="wbc.solvers"):
        released = solver_class(on_failure="release").solve(problem)
    assert not released.ok and released.relaxed and isinstance(released.error, InfeasibleError)
    assert "contacts released (contact:" in caplog.text
    given = problem.violations(released.x, 1e-6)
    assert given and all(name.startswith("contact:") for name, _ in given)
    left, right = (normal_accelerations(huron_bent, state, released.qdd, huron_bent.foot(side).sole_frame,
                                        huron_bent.corner_frames(side)) for side in ("left", "right"))
    assert left.min() > 1.0 and np.all(right > -1e-6) and right.max() < 0.1


@pytest.mark.parametrize("policy", ["relax", "release"])
def test_only_the_qp_solvers_relax(policy):
    with pytest.raises(ParameterError, match=policy):
        NullspaceSolver(on_failure=policy)


@pytest.mark.parametrize("backend", ["daqp", "proxqp"])
def test_workspace_is_updated_in_place(huron, backend):
    """One back-end workspace per level, set up once per layout and updated in place."""
    stack, state, _ = standing_stack(huron)
    solver = WeightedQP(backend=backend)
    for _ in range(5):
        solver.solve(stack.build(state))
    workspace = solver._level(0)
    setups = workspace.setups if backend == "daqp" else workspace.inits
    assert setups == 1 and workspace.updates == 4
    stack.add(TorqueRegularizationTask(name="extra"), priority=3)  # a new layout: one new set-up
    solver.solve(stack.build(state))
    assert (workspace.setups if backend == "daqp" else workspace.inits) == 2


@pytest.mark.parametrize("backend", ["quadprog", "daqp", "proxqp"])
def test_qpsolvers_backends_agree(huron_bent, backend):
    huron = huron_bent
    import qpsolvers

    if backend not in qpsolvers.available_solvers:
        pytest.skip(f"{backend} not installed")
    stack, state, contacts = standing_stack(huron)
    reference = WeightedQP(regularization=1e-6).solve(stack.build(state))
    other = WeightedQP(backend=backend, regularization=1e-6).solve(stack.build(state))
    expected = {"proxqp": ProxQPWorkspace, "quadprog": QuadprogBackend, "daqp": DaqpBackend}.get(backend, QpsolversBackend)
    assert isinstance(WeightedQP(backend=backend)._level(0), expected)
    check_solution(other, tol=1e-5)
    assert np.allclose(other.qdd, reference.qdd, atol=1e-3)


def test_cascade_regularization_keeps_quadprog_from_cycling():
    """A HURON level QP (after a 144 N push) on which quadprog 0.1.14 loops for ever when the
    level's regularisation is 1e-10; with the cascade's default it solves, inside its bounds.
    Run in a subprocess so that a regression fails by timeout instead of hanging the suite."""
    import subprocess
    import sys
    from pathlib import Path

    data = Path(__file__).parent / "data" / "quadprog_cycling_level.npz"
    script = f"""
import numpy as np
from wbc.solvers.cascade import HierarchicalQP
from wbc.solvers.qp import QuadprogBackend
d = np.load({str(data)!r})
H = d["H"] + (HierarchicalQP().regularization - 1e-10) * np.eye(d["H"].shape[0])  # saved with 1e-10 added
K = np.vstack([d["A"], d["C"]])
sense = np.r_[np.full(d["A"].shape[0], 5), np.zeros(d["C"].shape[0])]
r = QuadprogBackend().solve(H, d["g"], K, np.r_[d["b"], d["l"]], np.r_[d["b"], d["u"]], sense)
Cz = d["C"] @ r.z
print(r.solved, float(np.max(np.maximum(d["l"] - Cz, 0) + np.maximum(Cz - d["u"], 0))))
"""
    out = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=60,
                         cwd=Path(__file__).parent.parent)
    solved, violation = out.stdout.split()
    assert solved == "True" and float(violation) < 1e-6
    d = np.load(data)  # the default back end, DAQP, solves it too (and cannot loop: it has an iteration limit)
    K = np.vstack([d["A"], d["C"]])
    sense = sense_vector(np.r_[np.ones(d["A"].shape[0], bool), np.zeros(d["C"].shape[0], bool)])
    result = DaqpBackend().solve(d["H"] + 1e-8 * np.eye(d["H"].shape[0]), d["g"], K, np.r_[d["b"], d["l"]],
                                 np.r_[d["b"], d["u"]], sense)
    Cz = d["C"] @ result.z
    assert result.solved and np.max(np.maximum(d["l"] - Cz, 0) + np.maximum(Cz - d["u"], 0)) < 1e-5


def test_structure_changes_never_reuse_stale_buffers(huron_bent, rng):
    """Regression (issue 9): toggling a torque task and a posture task at priority 2 every step used
    to reuse a torque-elimination cache keyed by id() of freed buffers (30 of 300 solves wrong).
    Each toggled solve must equal the same stack built from scratch."""
    robot = huron_bent
    q0 = robot.nominal_configuration()

    def stack_with(kind, state):
        stack, _, _ = standing_stack(robot, solver_tasks=False)
        stack.add(ComTask(PD(50.0), state.com + np.array([0.02, 0.01, -0.01])), priority=1)
        return stack, add_second(stack, kind)

    def add_second(stack, kind):
        if kind == 0:
            return stack.add(TorqueRegularizationTask(name="second"), priority=2, weight=0.3)
        return stack.add(PostureTask(PD(5.0), q0[7:] + 0.1, name="second"), priority=2)

    state = ModelState(robot).update(q0, np.zeros(robot.nv))
    toggled, _ = stack_with(0, state)
    solver = WeightedQP(backend="quadprog")
    for k in range(300):
        _, v = random_state(robot, rng, v_scale=0.05)
        state.update(q0, v)
        toggled.remove("second")
        add_second(toggled, k % 2)
        fresh, _ = stack_with(k % 2, ModelState(robot).update(q0, np.zeros(robot.nv)))
        a = solver.solve(toggled.build(state))
        b = WeightedQP(backend="quadprog").solve(fresh.build(state))
        assert np.allclose(a.x, b.x, atol=1e-9) and np.allclose(a.tau, b.tau, atol=1e-8), k


def test_proxqp_warm_start_never_misreports_infeasibility(huron_bent, rng):
    """Regression (issue 9): ProxQP 0.8, warm-started from a distant solution, reported feasible
    standing problems PRIMAL_INFEASIBLE; a cold retry solves them. Consecutive problems at random
    velocities: every one solved, hard rows met, the CoM task as good as DAQP's to 5 %."""
    robot = huron_bent
    stack, state, _ = standing_stack(robot)
    proxqp, daqp = WeightedQP(backend="proxqp"), WeightedQP()
    for _ in range(150):
        _, v = random_state(robot, rng, v_scale=0.5)
        state.update(robot.nominal_configuration(), v)
        problem = stack.build(state)
        a, b = proxqp.solve(problem), daqp.solve(problem)
        assert problem.max_violation(a.x) < 1e-4
        assert a.residuals()["com"] <= 1.05 * b.residuals()["com"] + 1e-6
    assert proxqp._level(0).cold_retries > 0  # the misreport happened and was handled


def test_the_qpsolvers_back_end_gives_the_native_solution(huron_bent):
    """The same weighted problem through qpsolvers (a fresh problem each call) and through the
    persistent DAQP workspace: the same optimum, and the physics holds for both."""
    stack, state, contacts = standing_stack(huron_bent)
    native = WeightedQP(regularization=1e-6).solve(stack.build(state))
    through = WeightedQP(backend="qpsolvers:quadprog", regularization=1e-6).solve(stack.build(state))
    assert through.status == ["solved"]
    check_solution(through)
    np.testing.assert_allclose(through.x, native.x, atol=1e-5 * (1 + np.abs(native.x).max()))
    with pytest.raises(ParameterError, match="not installed"):
        WeightedQP(backend="qpsolvers:nosuch").solve(stack.build(state))


def test_the_weighted_qp_ignores_priorities_the_cascade_keeps(huron_bent):
    """Two conflicting tasks: the weighted QP returns the same trade-off whichever priorities they
    carry; the cascade meets the first fully whichever weights they carry."""
    def solve(solver, priorities, weights):
        stack, state, _ = standing_stack(huron_bent, solver_tasks=False)
        com = stack.add(ComTask(PD(50.0), state.com + np.array([0.03, 0.0, 0.0]), axes="x"), priorities[0],
                        weight=weights[0])
        stack.add(PostureTask(PD(50.0), state.q[7:]), priorities[1], weight=weights[1])  # holds the joints still
        solution = solver.solve(stack.build(state))
        return solution, solution.residuals()[com.name]

    flat, flat_residual = solve(WeightedQP(), (1, 1), (1.0, 1.0))
    ranked, ranked_residual = solve(WeightedQP(), (1, 2), (1.0, 1.0))
    np.testing.assert_allclose(ranked.x, flat.x, atol=1e-8)
    assert flat_residual > 0.1  # a trade-off: the CoM task is not met
    strict, strict_residual = solve(HierarchicalQP(), (1, 2), (1.0, 1e3))
    assert strict_residual < 1e-4 * 50.0 * 0.03 < flat_residual  # met but for the regularisation ε


def test_the_cascade_on_proxqp_solves_standing_still_as_daqp_does(huron_bent):
    """The cascade's levels on ProxQP meet the equations of motion and the wrench cone, and agree
    with DAQP's (at ProxQP's former 1e-9 accuracy, with its relative accuracy off, the first level
    ran past 1000 iterations on this stack at rest)."""
    stack, state, _ = standing_stack(huron_bent)
    reference = HierarchicalQP().solve(stack.build(state))
    solution = HierarchicalQP(backend="proxqp").solve(stack.build(state))
    assert all(s == "PROXQP_SOLVED" for s in solution.status)
    check_solution(solution, tol=1e-5)
    assert np.allclose(solution.tau, reference.tau, atol=1e-2)


def test_a_back_end_that_does_not_converge_is_no_infeasibility(huron_bent):
    """A back end that stops at its iteration limit says nothing of feasibility: a SolverError
    naming its status, not an InfeasibleError naming rows that are not at fault."""
    stack, state, _ = standing_stack(huron_bent)
    solver = HierarchicalQP(backend="proxqp")
    solver._backends.append(ProxQPWorkspace(1e-12, max_iter=1))  # the first level's workspace
    with pytest.raises(SolverError, match="did not converge at priority .*MAX_ITER"):
        solver.solve(stack.build(state))
