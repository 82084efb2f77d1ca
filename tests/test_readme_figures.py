"""The README's Ch. 5 figures, regression-tested (issue 13, item 5): each within 10 % of what the
README prints, so that a change that moves one by more fails here before the README lies. The
runs are deterministic (pybullet and the solvers, on one machine); the 10 % is room for another
machine's floating point, not for noise. (Talos's 80 N CoP peak moved by 10 % between two machines
while its soles were the ankle's collision mesh and its CoPs chattered on the cones' toe rows; with
box soles it chatters no more.)"""

import dataclasses

import numpy as np
import pytest

from scenarios import Push, Scenario, run
from scenarios.controllers import StandingGains
from scenarios.thesis import THESIS, get

REL = 0.10

# scenario, robot, the README's figures (metrics key: value); peak torques of the left ankle
# pitch / knee / hip pitch where the README gives them
FIGURES = [
    ("thesis-80N-approach2", "huron", {"cop_peak_m": 0.112, "com_peak_m": 0.034, "recovery_time_s": 1.62,
                                       "l_ankle_pitch": 16.5, "l_knee": 17.0, "l_hip_pitch": 3.7}),
    ("thesis-80N-approach1", "huron", {"cop_peak_m": 0.132, "recovery_time_s": 1.82,
                                       "l_ankle_pitch": 21.9, "l_knee": 18.1, "l_hip_pitch": 3.5}),
    ("thesis-80N-0.2m", "huron", {"cop_peak_m": 0.137, "com_peak_m": 0.032, "recovery_time_s": 1.71}),
    ("thesis-two-60N", "huron", {"cop_peak_m": 0.086}),
    ("thesis-45N", "huron", {"cop_peak_m": 0.063}),
    ("thesis-75N", "huron", {"cop_peak_m": 0.104}),
    ("thesis-80N-approach2", "talos_legs", {"cop_peak_m": 0.087, "recovery_time_s": 1.79, "leg_left_5_joint": 19.2,
                                             "leg_left_4_joint": 25.5, "leg_left_3_joint": 3.4}),
    ("thesis-80N-approach1", "talos_legs", {"cop_peak_m": 0.088, "recovery_time_s": 1.79}),
    ("thesis-two-60N", "talos_legs", {"cop_peak_m": 0.072}),
    ("thesis-45N", "talos_legs", {"cop_peak_m": 0.054}),
    ("thesis-75N", "talos_legs", {"cop_peak_m": 0.082}),
]


@pytest.mark.parametrize("name, robot, figures", FIGURES, ids=[f"{n}-{r}" for n, r, _ in FIGURES])
def test_the_readme_figures_hold_to_10_percent(name, robot, figures):
    m = _assert_figures(run(get(name).with_options(robot=robot)).metrics, figures, f"{name} on {robot}")
    assert m["steady_state_com_error_m"] < 1e-3  # README: 0.1-0.5 mm
    assert m["cop_at_edge_s"] == 0.0  # the feet stay flat


def _assert_figures(m, figures, where):
    """Not fallen, and each figure (a metrics key, or a joint's peak torque) within REL of the README's."""
    assert not m["fell"], m["fall_reason"]
    for key, expected in figures.items():
        value = m["peak_torque_nm"][key] if key in m["peak_torque_nm"] else m[key]
        assert value == pytest.approx(expected, rel=REL), f"{where}: {key} {value:.4g}, README {expected}"
    return m


# the default standing controller's figures (README, "The default standing controller"): scenario,
# robot, figures; the thesis-* scenarios pin Table 3, so their gains are set back to the default's
DEFAULT_FIGURES = [
    ("thesis-80N-approach2", "huron", {"cop_peak_m": 0.125, "recovery_time_s": 1.95}),
    ("thesis-80N-approach2", "talos_legs", {"cop_peak_m": 0.093, "recovery_time_s": 1.45}),
    ("standing-forward-170N", "huron", {"cop_peak_m": 0.165, "recovery_time_s": 3.09}),
]


@pytest.mark.parametrize("name, robot, figures", DEFAULT_FIGURES, ids=[f"{n}-{r}" for n, r, _ in DEFAULT_FIGURES])
def test_the_default_controllers_readme_figures_hold_to_10_percent(name, robot, figures):
    scenario = dataclasses.replace(get(name).with_options(robot=robot), gains=None)
    assert scenario.standing_gains == StandingGains.momentum_capture()
    m = _assert_figures(run(scenario).metrics, figures, f"{name} on {robot}, the default")
    assert m["steady_state_com_error_m"] < 1e-3  # README: 0.77 mm at 4 s (HURON), 0.13 mm (Talos), 0.41 mm at 6 s
    assert m["cop_at_edge_s"] == 0.0 and m["sole_tilt_m"] < 1e-3  # the feet stay flat


def test_quiet_standing_holds_the_com_to_a_fraction_of_a_millimetre_and_the_soles_do_not_creep():
    result = run(get("quiet-standing"))
    m, soles = result.metrics, result.log["soles"]
    assert not m["fell"]
    assert np.abs(soles[-1, :, :2] - soles[0, :, :2]).max() < 1e-5  # 0.67 mm in 30 s without the friction anchor
    assert m["steady_state_com_error_m"] < 0.2e-3  # README: 0.1 mm
    assert m["com_excursion_m"] < 0.5e-3 and m["chattering_index"] < 0.05


@pytest.mark.parametrize("force", [(80.0, 0.0), (0.0, 60.0), (0.0, -80.0)],
                         ids=["80N-forward", "60N-left", "80N-right"])
def test_talos_keeps_its_soles_flat_and_its_torques_quiet(force):
    """The quality issue's goal on Talos legs with the thesis's controller, on its box soles (README:
    chattering 0.0048 / 0.0087 / 0.0086, no sole tilted; on the mesh soles 0.41 at 80 N forward)."""
    push = (Push((*force, 0.0), 1.0, 0.1, height=0.1),)
    m = run(Scenario("talos-quality", robot="talos_legs", pushes=push, duration=3.0, gains=THESIS)).metrics
    assert not m["fell"]
    assert m["chattering_index"] < 0.05 and m["sole_tilt_m"] < 1e-3 and m["cop_at_edge_s"] == 0.0


def test_the_lqr_rocks_on_its_toes_for_half_a_second_at_150N():
    """No CoP control: the toes carry the robot for half a second, the feet rock forward and
    back, and pybullet's robot still stands."""
    m = run(Scenario("c150", controller="lqr", pushes=(Push((150.0, 0.0, 0.0), 0.3, 0.1, height=0.1),),
                     duration=1.5)).metrics
    assert not m["fell"]
    assert m["cop_at_edge_s"] == pytest.approx(0.49, rel=REL)  # README: 0.49 s on the toe edge
