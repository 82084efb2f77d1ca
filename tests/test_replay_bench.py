"""The replay benchmark: a run's recorded controller inputs given to fresh controllers make the
run's torques again, and the timings are split by the stepping controller's phases."""

import json

import numpy as np
import pytest

from scenarios import Scenario, run
from scenarios.cli import main
from scenarios.controllers import StandingGains, SteppingGains
from scenarios.replay_bench import format_replay, replay_benchmark
from scenarios.step_metrics import phase_times
from wbc.errors import ParameterError
from wbc.sim import Push


def test_phase_times_split_the_controller_times_by_phase():
    phase = np.array([0, 0, 1, 1, 1, 2, 0], float)
    times = np.array([10.0, 30.0, 100.0, 200.0, 300.0, 50.0, 20.0])
    out = phase_times(phase, times)
    assert out["standing"]["median"] == 20.0 and out["standing"]["steps"] == 3
    assert out["single_support"]["median"] == 200.0 and out["single_support"]["p99"] == pytest.approx(298.0)
    assert out["double_support"] == {"median": 50.0, "p99": 50.0, "steps": 1}


def test_a_stepping_replay_makes_the_runs_torques_in_every_phase():
    scenario = Scenario("replay-step", robot="huron_bent", controller="stepping", duration=1.0,
                        pushes=(Push((150.0, 0.0, 0.0), start=0.2, duration=0.1),))
    report = replay_benchmark(scenario, rounds=2)
    assert report["torque_deviation"] == 0.0 and not report["fell"] and report["control_steps"] == 1000
    phases = report["phases"]
    assert set(phases) == {"standing", "single_support", "double_support"}
    assert sum(p["steps"] for p in phases.values()) == 1000
    for entry in phases.values():
        assert len(entry["round_medians_us"]) == 2 and 0 < entry["best_median_us"] <= entry["p99_us"]
        assert entry["best_p99_us"] <= entry["best_max_us"]
    # the slowest step of each stepping phase is one of that phase's steps, after the push at 0.2 s
    # (the run's first control step, which compiles the first layout, is a standing one)
    assert phases["single_support"]["best_max_t"] > 0.2 and phases["double_support"]["best_max_t"] > 0.2
    assert "single support" in format_replay(report)
    with pytest.raises(ParameterError, match="rounds"):
        replay_benchmark(scenario, rounds=0)


def test_a_controller_without_phases_is_timed_as_one():
    report = replay_benchmark(Scenario("replay-quiet", duration=0.2), rounds=1)
    assert report["torque_deviation"] == 0.0 and set(report["phases"]) == {"all"}
    assert report["phases"]["all"]["steps"] == 200


class _Collector:
    """A viewer that keeps the markers of every frame it is shown."""

    def __init__(self):
        self.markers, self.polygon = [], None

    def set_support_polygon(self, polygon):
        self.polygon = polygon

    def due(self, t):
        return True

    def show(self, t, frame):
        self.markers.append(set(frame.markers))


def test_the_stepping_markers_reach_a_viewer_in_every_phase_and_the_label_names_the_standing_phases():
    scenario = Scenario("markers", robot="huron_bent", controller="stepping", duration=0.8,
                        pushes=(Push((150.0, 0.0, 0.0), start=0.2, duration=0.1),))
    assert scenario.label().startswith("stepping, standing phases solver hqp, L_x by the capture-point law with")
    thesis = scenario.with_options(stepping=SteppingGains(standing=StandingGains()))
    assert thesis.label() == "stepping, standing phases approach 2, solver hqp"
    viewer = _Collector()
    run(scenario, viewer=viewer)
    assert viewer.polygon is not None and len(viewer.polygon) >= 4  # the initial support, both soles
    kinds = {frozenset(m) for m in viewer.markers}
    assert frozenset({"capture"}) in kinds  # standing
    assert frozenset({"capture", "foothold", "cop_target", "swing_path"}) in kinds  # stepping


def test_the_replay_command_prints_its_figures(capsys):
    assert main(["bench", "--replay", "quiet-standing", "--rounds", "1", "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["scenario"] == "quiet-standing" and report["torque_deviation"] == 0.0
    assert report["phases"]["all"]["steps"] == 3000
    assert main(["bench", "--replay", "quiet-standing", "--rounds", "0"]) == 2
    assert "rounds must be at least 1" in capsys.readouterr().err
