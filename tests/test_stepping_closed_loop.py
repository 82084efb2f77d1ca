"""Closed-loop stepping in pybullet: pushes it steps for (most beyond what the standing controller
survives), and the robot standing still afterwards with the standing controller back in charge; a
sideways push it absorbs without a step; and the metrics that hold when the feet move, on
hand-built logs."""

import numpy as np
import pytest

from scenarios import Push, Scenario, run
from scenarios.controllers import SteppingGains
from scenarios.step_metrics import foot_slip, settling_times, step_records, support_margins


def _after_touchdown(result) -> float:
    steps = result.metrics["steps"]
    return float(result.log["t"][-1] - max(step["t"] + step["duration_s"] for step in steps))


@pytest.mark.parametrize("robot, force, duration, swing, second", [
    # each also stands 10 N either side (README, "Stepping"): none sits on the edge of what it survives
    ("talos_legs", (125.0, 0.0, 0.0), 3.4, "frame", None),  # it steps (Table 3 alone stands it, feet rocking)
    ("huron_bent", (150.0, 0.0, 0.0), 3.4, "frame", None),  # Table 3 alone falls at 136 N
    # 1.87 times the standing maximum (112.5 N, HURON, Table 3); every push to 222 N stands
    ("huron_bent", (210.0, 0.0, 0.0), 4.2, "frame", None),
    ("huron_bent", (-112.0, 0.0, 0.0), 4.0, "frame", None),  # Table 3 alone falls at 77 N; it steps from 88 N, 128 N falls
    ("talos_legs", (150.0, 0.0, 0.0), 3.4, "ik", None),  # the swing leg's joints on inverse-kinematics references
    ("huron_bent", (150.0, 0.0, 0.0), 3.4, "frame", 40.0),  # and 40 N more at 1.2 s, during the swing
    # 170 N 20 deg to the left of forward: the left foot steps forward and out (standing alone falls at 180 N)
    ("huron_bent", (159.7, 58.1, 0.0), 3.4, "frame", None),
], ids=["talos-forward-125N", "huron-bent-forward-150N", "huron-bent-forward-210N", "huron-bent-backward-112N", "talos-forward-150N-ik",
        "huron-bent-forward-150N-then-40N-in-the-swing", "huron-bent-170N-forward-left"])
def test_a_step_recovers_and_the_robot_stands_still(robot, force, duration, swing, second):
    pushes = (Push(force, 1.0, 0.1, height=0.1),) + (() if second is None else (Push((second, 0, 0), 1.2, 0.1, height=0.1),))
    result = run(Scenario("step", robot=robot, controller="stepping", duration=duration, pushes=pushes,
                          stepping=SteppingGains(swing=swing)))
    m, log = result.metrics, result.log
    assert not m["fell"], m["fall_reason"]
    assert m["qp_relaxed_steps"] == m["qp_fallbacks"]  # a failed QP is solved again, released: no torques held
    assert m["steps_taken"] >= 1 and len(m["steps"]) == m["steps_taken"]  # every step landed
    first = m["steps"][0]
    assert np.sign(first["length_x_m"]) == np.sign(force[0]) and abs(first["length_x_m"]) > 0.1  # along the push
    if force[1]:  # the foot on the side the push goes to steps, and out to that side
        assert first["swing"] == ("left" if force[1] > 0 else "right") and first["length_y_m"] * force[1] > 0.05 * abs(force[1])
    # touchdown is where the sole meets the ground, a few cm short of the foothold when the swing lags
    # its reference; the bound catches a sole that lands nowhere near its plan
    assert abs(first["touchdown_error_x_m"]) < 0.25 and abs(first["touchdown_error_y_m"]) < 0.1
    assert _after_touchdown(result) >= 2.0
    # the swing foot is off the ground in the middle of its swing (the simulator's contact; the ankle
    # sensor reads its inertia as 10-15 N of load there), and no sole slides far while it is down
    single = np.flatnonzero(log["phase"] == 1.0)
    swing = single[: np.argmax(np.diff(single) > 1)] if np.any(np.diff(single) > 1) else single
    middle = swing[len(swing) // 4 : -len(swing) // 4]
    side = ["left", "right"].index(first["swing"])  # both robots list their feet left, right
    assert not log["foot_on_ground"][middle, side].any()
    assert m["foot_slip_m"] < 0.05
    tail = log["t"] >= log["t"][-1] - 0.5
    assert np.all(log["phase"][tail] == 0.0)  # the standing controller is back in charge
    assert np.all(log["foot_on_ground"][tail] > 0.5)  # both soles on the ground...
    assert np.all(np.abs(log["sole_corners"][tail][..., 2]) < 0.005)  # ...and flat on it: every corner
    assert np.all(np.linalg.norm(log["com_velocity"][tail][:, :2], axis=1) < 0.05)
    assert m["settled_x_s"] is not None and m["settled_y_s"] is not None  # settled over the new support


def test_a_sideways_push_that_standing_absorbs_takes_no_step():
    """125 N to the left on bent-knee HURON (it stands up to 136 N sideways, 2 N grid): the planner
    does not step, since one sideways step from double support captures less than the feet do
    (StepPlanner.worth_stepping); the standing controller stays in charge and the robot stands still."""
    result = run(Scenario("step", robot="huron_bent", controller="stepping", duration=3.0,
                          pushes=(Push((0.0, 125.0, 0.0), 1.0, 0.1, height=0.1),)))
    m, log = result.metrics, result.log
    assert not m["fell"], m["fall_reason"]
    assert m["steps_taken"] == 0 and np.all(log["phase"] == 0.0)
    assert m["com_travel_y_m"] > 0.005  # the push moved it to the left; it comes to rest on both feet
    tail = log["t"] >= log["t"][-1] - 0.3
    assert np.all(log["foot_on_ground"][tail] > 0.5)
    assert np.all(np.linalg.norm(log["com_velocity"][tail][:, :2], axis=1) < 0.05)


def test_support_margins_follow_the_feet_on_the_ground():
    square = np.array([[0.1, 0.05, 0.0], [0.1, -0.05, 0.0], [-0.1, -0.05, 0.0], [-0.1, 0.05, 0.0]])
    corners = np.array([[square + [0, 0.1, 0], square + [0, -0.1, 0]]] * 3)  # left, right soles, 3 samples
    log = {"sole_corners": corners, "foot_on_ground": np.array([[1, 1], [1, 0], [0, 0]], float),
           "cop": np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]]),
           "com": np.array([[0.0, 0.12, 0.6], [0.0, 0.12, 0.6], [0.0, 0.0, 0.6]])}
    cop_margin, com_margin = support_margins(log)
    assert cop_margin[0] == pytest.approx(0.1)  # both soles: 0.1 m inside their hull's front edge
    assert cop_margin[1] == pytest.approx(-0.05)  # the left sole alone: 5 cm outside its inner edge
    assert com_margin[1] == pytest.approx(0.03)
    assert np.isnan(cop_margin[2]) and np.isnan(com_margin[2])  # no foot on the ground


def test_the_support_margin_leaves_out_impacts_and_what_the_sensors_disagree_on():
    from scenarios.step_metrics import MIN_CONTACT, steady_contacts

    t = np.arange(0.0, 0.2, 0.001)
    ground = np.ones((t.size, 2))
    ground[t < 0.1, 0] = 0.0  # the left foot lands at 0.1 s
    sensed = ground.copy()
    sensed[(t >= 0.15) & (t < 0.16), 1] = 0.0  # the right sensor misses its contact for 10 ms
    ok = steady_contacts(t, ground, sensed)
    assert ok[t < 0.1].all()  # single support, both agree, no change yet
    assert np.count_nonzero(~ok[(t >= 0.1) & (t < 0.15)]) == 20  # the impact's 20 ms, 20 samples
    assert ok[(t >= 0.1 + MIN_CONTACT - 1e-9) & (t < 0.15)].all()
    assert not ok[(t >= 0.15) & (t < 0.16)].any() and ok[t >= 0.16].all()


def test_settling_time_per_axis_and_foot_slip():
    t = np.arange(0, 3.0, 0.01)
    velocity = np.zeros((t.size, 3))
    velocity[t < 2.0, 0] = 0.2  # x settles at 2 s, y was never moving
    margin = np.where(t < 1.5, -0.01, 0.02)  # the CoM inside the support from 1.5 s
    times = settling_times(t, velocity, margin, onset=1.0)
    assert times["settled_x_s"] == pytest.approx(1.0) and times["settled_y_s"] == pytest.approx(0.5)
    soles = np.zeros((t.size, 2, 3))
    contact = np.ones((t.size, 2))
    soles[t >= 1.0, 0, 0] = 0.3  # the left foot stepped: lifted at 0.8 s, landed 0.3 m ahead at 1.0 s
    contact[(t >= 0.8) & (t < 1.0), 0] = 0
    soles[t >= 2.0, 1, 1] = 0.01  # the right foot slid 1 cm while in contact
    assert foot_slip(t, soles, contact) == pytest.approx(0.01)


def test_step_records_are_the_landed_steps():
    steps = [{"t": 1.0, "swing": "left", "start": np.zeros(3), "planned": np.array([0.3, 0.2, 0.0]),
              "touchdown_t": 1.32, "landed": np.array([0.28, 0.21, 0.0])},
             {"t": 2.0, "swing": "right", "start": np.zeros(3), "planned": np.ones(3)}]  # still in the air
    (record,) = step_records(steps)
    assert record["length_x_m"] == pytest.approx(0.28) and record["duration_s"] == pytest.approx(0.32)
    assert record["touchdown_error_x_m"] == pytest.approx(-0.02) and record["touchdown_error_y_m"] == pytest.approx(0.01)


def test_the_next_steps_stack_built_after_the_hand_over_changes_no_torque(monkeypatch):
    """The stepping stack for the next step is built in the standing phase's second control step
    (the hand-over builds the standing controller): the torques are those of building it in the
    hand-over itself, to the bit, through a step, the standing controller's return and a second step."""
    from scenarios.controllers.stepping import Standing

    pushes = (Push((150.0, 0.0, 0.0), 0.2, 0.1, height=0.1), Push((200.0, 0.0, 0.0), 1.1, 0.1, height=0.1))
    scenario = Scenario("two-steps", robot="huron_bent", controller="stepping", duration=1.5, pushes=pushes)
    later = run(scenario).log
    phase = later["phase"]
    switches = phase[np.flatnonzero(np.diff(phase)) + 1].tolist()
    assert switches[:4] == [1.0, 2.0, 0.0, 1.0]  # a step, the standing controller back, a second step
    built_in_the_hand_over = Standing.__init__

    def hand_over(self, ctrl, *args):
        built_in_the_hand_over(self, ctrl, *args)
        ctrl.renew_stack()

    monkeypatch.setattr(Standing, "__init__", hand_over)
    assert np.array_equal(run(scenario).log["tau"], later["tau"])


def test_the_swing_sole_always_has_its_contact_or_its_task(monkeypatch):
    """From lift-off to touchdown every QP holds the swing sole by its contact (while the force
    ramps out) or by the swing task: the step in which the ramp ends removes the contact and adds
    the task together (before, that one step had neither, and the momentum tasks swung the free
    foot as they pleased)."""
    from scenarios.controllers.stepping import SteppingStack

    seen = []
    solve = SteppingStack.solve

    def watched(self, t):
        solution = solve(self, t)
        free = set(self.robot.feet) - set(solution.problem.contacts)
        seen.append((sorted(free), any(term is self.swing_task for term, _ in solution.problem.objective.owners)))
        return solution

    monkeypatch.setattr(SteppingStack, "solve", watched)
    pushes = (Push((150.0, 0.0, 0.0), 0.2, 0.1, height=0.1),)
    result = run(Scenario("lift-off", robot="huron_bent", controller="stepping", duration=0.6, pushes=pushes))
    assert result.metrics["steps"], "it did not step"
    single_support = [tracked for free, tracked in seen if free]
    assert len(single_support) > 100 and all(single_support)
