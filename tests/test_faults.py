"""Faults applied to the simulator only (issue 13, item 3): model error in the simulator's URDF,
ground friction apart from the controller's μ, joint losses, torque saturation, sensor dropout,
sensor and control delays; every knob validated."""

import xml.etree.ElementTree as ET

import numpy as np
import pytest

import robots
from scenarios import Dropout, Faults, Push, Scenario, run
from scenarios.controllers import register_controller
from wbc import ModelState
from wbc.controller import Controller, StepInfo
from wbc.errors import ParameterError
from wbc.sim import PybulletSim


@pytest.mark.parametrize("fields, message", [
    ({"mass_scale": 0.0}, "mass_scale must be a positive number"),
    ({"link_mass_scale": {"pelvis": -1.0}}, r"link_mass_scale\['pelvis'\] must be a positive number"),
    ({"com_offset": {"pelvis": (0.0, 0.1)}}, "com_offset"),
    ({"ground_mu": 0.0}, "ground_mu must be a positive number"),
    ({"joint_damping": -0.1}, "joint_damping must be a number >= 0"),
    ({"sensor_delay": 1.5}, "sensor_delay must be a whole number >= 0"),
    ({"control_delay": -1}, "control_delay must be a whole number >= 0"),
    ({"dropout": Dropout("left", 1.0, 0.1)}, "dropout must be a tuple of Dropout"),
])
def test_every_fault_knob_is_checked(fields, message):
    with pytest.raises(ParameterError, match=message):
        Faults(**fields)
    with pytest.raises(ParameterError, match="mode"):
        Dropout("left", 1.0, 0.1, mode="flicker")


def test_model_error_is_written_into_the_simulators_urdf_only():
    robot = robots.load("huron")
    text = open(robot.description.urdf).read()
    faulty = Faults(mass_scale=1.1, link_mass_scale={"pelvis": 2.0}, com_offset={"pelvis": (0.02, 0.0, 0.0)})
    before, after = ET.fromstring(text), ET.fromstring(faulty.apply_to_urdf(text))
    masses = lambda root: {l.get("name"): float(l.find("inertial/mass").get("value"))  # noqa: E731
                           for l in root.findall("link") if l.find("inertial") is not None}
    old, new = masses(before), masses(after)
    assert new["pelvis"] == pytest.approx(2.2 * old["pelvis"]) and new["l_foot"] == pytest.approx(1.1 * old["l_foot"])
    origin = lambda root: [float(x) for x in root.find("link[@name='pelvis']/inertial/origin").get("xyz").split()]  # noqa: E731
    assert np.allclose(np.subtract(origin(after), origin(before)), [0.02, 0.0, 0.0])
    with pytest.raises(ParameterError, match="links the robot does not have"):
        Faults(link_mass_scale={"tail": 2.0}).apply_to_urdf(text)
    assert Faults().apply_to_urdf(text) == text
    # the simulated robot weighs 10 % more: the feet carry it, the controller's model does not know
    with PybulletSim(robot, faults=Faults(mass_scale=1.1)) as sim:
        sim.reset(robot.nominal_configuration())
        for _ in range(300):
            sim.step(np.zeros(robot.na))
        weight = robot.mass * 9.81
        assert sim.measurement().normal_force == pytest.approx(1.1 * weight, rel=0.03)


def test_saturation_clips_the_torques_and_losses_oppose_the_motion():
    robot = robots.load("huron")
    knee = robot.joint_index("l_knee")

    def after(faults, torque):  # the joint velocities one step after a knee torque
        with PybulletSim(robot, faults=faults) as sim:
            sim.reset(robot.nominal_configuration())
            tau = np.zeros(robot.na)
            tau[knee] = torque
            sim.step(tau)
            return sim.state()[1][6:]

    limit = robot.effort_limit[knee]
    assert np.allclose(after(Faults(saturate=True), 1000.0), after(Faults(), limit))  # 1000 N m acts as the limit
    assert not np.allclose(after(Faults(), 1000.0), after(Faults(), limit))  # which pybullet alone does not apply
    losses = Faults(joint_damping=0.5, joint_friction=0.2).joint_losses(np.array([2.0, -2.0, 0.0]))
    assert np.allclose(losses, [1.0 + 0.2, -1.0 - 0.2, 0.0], atol=1e-6)


def test_a_dropped_out_sensor_freezes_or_reads_zero_for_its_window():
    robot = robots.load("huron")
    faults = Faults(dropout=(Dropout("left", 0.05, 0.05, "freeze"), Dropout("right", 0.05, 0.05, "zero")))
    with PybulletSim(robot, faults=faults) as sim:
        sim.reset(robot.nominal_configuration())
        readings = []
        for k in range(150):
            tau = np.zeros(robot.na)
            tau[robot.joint_index("l_knee")] = 5.0 * np.sin(k / 10)  # something that changes the readings
            sim.step(tau)
            readings.append((sim.time, sim.ft_sensors()))
    inside = [r for t, r in readings if 0.0505 < t < 0.0995]
    assert all(np.allclose(r["left"].force, inside[0]["left"].force) for r in inside)  # frozen
    assert all(not np.any(r["right"].force) for r in inside)  # zero
    after = [r for t, r in readings if t > 0.11]
    assert not np.allclose(after[-1]["left"].force, inside[0]["left"].force) and np.any(after[-1]["right"].force)


def test_a_sensor_that_reads_zero_is_no_contact():
    """A zeroed sensor's reading, the foot's weight removed, would read as some 18 N of contact on
    HURON: it is none, from the first step (before a good reading exists to bridge it)."""
    robot = robots.load("huron")
    with PybulletSim(robot, faults=Faults(dropout=(Dropout("left", 0.0, 0.05, "zero"),))) as sim:
        sim.reset(robot.nominal_configuration())
        sim.step(np.zeros(robot.na))
        feet = sim.measurement().feet
    assert not feet["left"].contact and feet["left"].normal_force > 10.0  # the weight it would have read
    assert feet["right"].contact


class _Recorder(Controller):
    """Zero torques, and a record of the base heights it was given."""

    log_names = ()

    def __init__(self, robot):
        self.state = ModelState(robot)
        self.seen = []

    def step(self, t, q, v, measurement):
        self.state.update(q, v)
        self.seen.append(q[2])
        return np.zeros(len(q) - 7), StepInfo(None, {})


def test_the_controller_reads_the_sensors_and_acts_late_by_the_delays():
    recorders = []

    def factory(scenario, robot, dt):
        recorders.append(_Recorder(robot))
        return recorders[-1]

    register_controller("recorder", factory)
    truth = run(Scenario("free", controller="recorder", duration=0.05))
    late = run(Scenario("late", controller="recorder", duration=0.05, faults=Faults(sensor_delay=3)))
    assert np.allclose(recorders[1].seen[3:], recorders[0].seen[:-3])  # the same fall, read 3 ms late
    assert np.allclose(recorders[1].seen[:3], recorders[0].seen[0])  # the first reading until then
    held = run(Scenario("held", controller="recorder", duration=0.05, faults=Faults(control_delay=2)))
    assert np.allclose(held.log["q"], truth.log["q"])  # zero torques, late or not
    with pytest.raises(ParameterError, match="faults must be a Faults"):
        Scenario("bad", faults={"mass_scale": 1.1})
    with pytest.raises(ParameterError, match=r"dropout of feet \['tail'\]"):
        run(Scenario("no-such-foot", duration=0.05, faults=Faults(dropout=(Dropout("tail", 0.0, 0.01),))))
