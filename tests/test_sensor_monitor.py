"""A failed F/T sensor detected and bridged (issue 13, item 3): a reading that repeats to the bit
or is exactly zero is a failure, the foot gets its last good reading, the CoP is recomputed, and
in closed loop a dropout of the left sensor during the 80 N push is counted and survived."""

import numpy as np
import pytest

from scenarios import Dropout, Faults, Push, Scenario, run
from wbc.controller import FootReading, Measurement
from wbc.sensor_monitor import SensorMonitor


def _foot(x: float, fz: float, raw_scale: float = 1.0) -> FootReading:
    force, torque = np.array([0.0, 0.0, fz]), np.array([0.0, -0.01 * fz, 0.0])
    return FootReading(np.array([x, 0.0, 0.1]), force, torque, fz > 10.0, raw=raw_scale * np.r_[force, torque])


def _measurement(left: FootReading, right: FootReading) -> Measurement:
    return Measurement.from_feet({"left": left, "right": right}, np.zeros(3))


def test_frozen_and_zero_readings_are_replaced_by_the_last_good_one():
    monitor = SensorMonitor()
    good = _measurement(_foot(0.0, 200.0), _foot(0.2, 300.0))
    assert monitor.check(good) is good  # a first reading has nothing to compare with
    moved = _measurement(_foot(0.0, 210.0), _foot(0.2, 290.0))
    assert monitor.check(moved) is moved and moved.substituted == ()
    frozen = _measurement(_foot(0.0, 210.0), _foot(0.2, 250.0))  # the left sensor repeats itself
    checked = monitor.check(frozen)
    assert checked.substituted == ("left",) and checked.feet["left"] is moved.feet["left"]
    zero = _measurement(FootReading(np.array([0.0, 0.0, 0.1]), np.array([0.0, 0.0, 3.0]), np.zeros(3), False,
                                    raw=np.zeros(6)), _foot(0.2, 260.0))  # zero raw: only the weight correction left
    checked = monitor.check(zero)
    assert checked.substituted == ("left",)
    # the CoP and normal force of the good left reading and the new right one
    expected = _measurement(moved.feet["left"], zero.feet["right"])
    np.testing.assert_allclose(checked.cop, expected.cop)
    assert checked.normal_force == pytest.approx(210.0 + 260.0)
    assert monitor.substituted_steps == {"left": 2}


def test_a_reading_without_a_raw_sensor_value_is_passed_through():
    monitor = SensorMonitor()
    welded = Measurement(np.zeros(3), 100.0, {"welded": FootReading(np.zeros(3), np.zeros(3), np.zeros(3), True)})
    assert monitor.check(welded) is welded and monitor.check(welded) is welded


@pytest.mark.parametrize("mode", ["freeze", "zero"])
def test_a_sensor_dropout_during_the_push_is_counted_and_survived(mode):
    push = (Push((80.0, 0.0, 0.0), 1.0, 0.1, height=0.1),)
    faults = Faults(dropout=(Dropout("left", 1.0, 0.2, mode),))
    m = run(Scenario("dropout", duration=2.5, pushes=push, faults=faults)).metrics
    assert not m["fell"]
    assert 195 <= m["sensor_substituted_steps"] <= 201  # the 0.2 s window, at 1 kHz
    assert m["cop_peak_y_m"] < 5e-3  # read as zero, the left foot would move the CoP 64 mm sideways
    clean = run(Scenario("clean", duration=2.5, pushes=push)).metrics
    assert clean["sensor_substituted_steps"] == 0
