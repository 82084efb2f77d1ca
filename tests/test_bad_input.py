"""Bad input gets a named error before anything runs (issue 13, item 4): scenarios and pushes
validate every field at construction; the CLI says it in one line with exit code 2; an output
that cannot be written loses none of the others; a user's own robot description runs."""

import json
import math

import numpy as np
import pytest

import robots
from robots.huron import huron_description
from scenarios import Push, Scenario, run
from scenarios.cli import main
from scenarios.metrics import compute_metrics
from wbc.errors import ParameterError


@pytest.mark.parametrize("fields, message", [
    ({"duration": 0.0005}, "shorter than two control periods"),
    ({"duration": math.nan}, "duration must be a positive number"),
    ({"approach": 3}, "approach must be 1 or 2, got 3"),
    ({"solver": "foo"}, "solver must be 'nullspace' or 'hqp', got 'foo'"),
    ({"robot": "nosuch"}, "robot must be one of .* got 'nosuch'"),
    ({"mu": -0.5}, "mu must be a positive number, got -0.5"),
    ({"control_period": 0.0}, "control_period must be a positive number"),
    ({"pushes": Push((80, 0, 0), 1.0, 0.1)}, r"pushes must be a tuple of Push \(one push: pushes=\(push,\)\)"),
    ({"pushes": ((80, 0, 0),)}, "pushes must be a tuple of Push"),
    ({"pushes": (Push((80, 0, 0), 5.0, 0.1),), "duration": 4.0}, "starts at 5.0 s, after the run ends at 4.0 s"),
    ({"ft_noise": (-5.0, 0.0)}, "ft_noise must be two finite standard deviations"),
    ({"ft_noise": (math.nan, math.nan)}, "ft_noise must be two finite standard deviations"),
    ({"ft_noise": (math.inf, 0.0)}, "ft_noise must be two finite standard deviations"),
    ({"controller": "pid"}, "controller must be one of"),
])
def test_a_scenario_names_the_bad_field_and_value(fields, message):
    with pytest.raises(ParameterError, match=message):
        Scenario("bad", **fields)


@pytest.mark.parametrize("fields, message", [
    ({"duration": math.nan}, "push duration must be 1 finite number, got nan"),
    ({"start": math.nan}, "push start must be 1 finite number"),
    ({"height": math.nan}, "push height must be 1 finite number, got nan"),
    ({"force": 80}, "push force must be 3 finite numbers, got 80"),
    ({"force": (80, 0, math.inf)}, "push force must be 3 finite numbers"),
    ({"force": ("a", 0, 0)}, "push force must be numbers"),
    ({"duration": 0.0}, "start >= 0 and duration > 0"),
    ({"point": (0.1, 0.0)}, "push point must be 3 finite numbers"),
])
def test_a_push_names_the_bad_field_and_value(fields, message):
    kwargs = {"force": (80.0, 0.0, 0.0), "start": 1.0, "duration": 0.1, **fields}
    with pytest.raises(ParameterError, match=message):
        Push(**kwargs)


@pytest.mark.parametrize("argv, message", [
    (["--ft-noise", "abc"], "--ft-noise takes FORCE,TORQUE standard deviations (finite, >= 0), got 'abc'"),
    (["--ft-noise=-5,0"], "got '-5,0'"),
    (["--ft-noise=nan,nan"], "got 'nan,nan'"),
    (["--ft-noise=inf,0"], "got 'inf,0'"),
    (["--record", "/etc/passwd/x/run.html"], "--record: cannot write into '/etc/passwd/x'"),
    (["--out", "/etc/passwd/out"], "--out: cannot write into '/etc/passwd/out'"),
    (["--dropout", "left,1"], "--dropout takes FOOT,START,DURATION[,freeze|zero], got 'left,1'"),
    (["--dropout", "left,1,0.1,flicker"], "dropout mode must be one of"),
    (["--mass-scale", "-1"], "faults: mass_scale must be a positive number, got -1.0"),
    (["--sensor-delay", "-2"], "faults: sensor_delay must be a whole number >= 0, got -2"),
    (["--weight-estimate", "nan"], "weight_estimate_hz must be a cut-off >= 0 [Hz] (0: off), got nan"),
    (["--thesis-gains", "--momentum-capture", "--quiet-feet"],
     "--thesis-gains is the thesis's Table 3 alone; it does not combine with --momentum-capture, --quiet-feet"),
    (["--momentum-capture", "--approach", "1"], "--approach 1: quiet-standing's standing controller"),
])
def test_the_cli_says_what_is_wrong_in_one_line_before_the_run(argv, message, capsys):
    assert main(["run", "quiet-standing", *argv]) == 2
    captured = capsys.readouterr()
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("wbc: error: ") and message in lines[0]
    assert "Traceback" not in captured.err and "recovered" not in captured.out  # nothing ran


def test_an_output_that_cannot_be_written_loses_none_of_the_others(tmp_path, capsys):
    record = tmp_path / "a-folder.html"
    record.mkdir()  # the recording's path is a folder: writing it fails after the run
    assert main(["run", "quiet-standing", "--out", str(tmp_path / "out"), "--record", str(record)]) == 2
    captured = capsys.readouterr()
    assert "could not write the recording" in captured.err and "Traceback" not in captured.err
    metrics = json.loads((tmp_path / "out" / "quiet-standing" / "metrics.json").read_text())
    assert metrics["fell"] is False  # the metrics, log and plots are there


def test_a_fallen_run_reports_no_peaks_and_an_empty_log_no_numbers():
    fell = run(Scenario("slippery", mu=0.1, pushes=(Push((80.0, 0.0, 0.0), 0.2, 0.1),), duration=2.0)).metrics
    assert fell["fell"] and fell["fell_at_s"] > 0.2
    for key in ("cop_peak_m", "com_peak_m", "recovery_time_s", "cop_peak_y_m", "steady_state_com_error_m"):
        assert fell[key] is None
    empty = {k: np.zeros((0, 3)) for k in ("com", "cop", "cop_contacts", "tau", "time_us")}
    empty.update({"t": np.zeros(0), "violation": np.zeros(0), "qp_ok": np.zeros(0), "qp_partial": np.zeros(0),
                  "qp_relaxed": np.zeros(0), "ankle_x": np.array(0.0), "sole_x": np.zeros(2)})
    metrics = compute_metrics(empty, (), ["j"], True, "controller failed at once", 0.01)
    assert metrics["fell"] and metrics["cop_peak_m"] is None and metrics["sim_seconds"] == 0.0


def test_a_users_own_robot_description_runs():
    description = huron_description(bent_knees=True)
    result = run(Scenario("mine", robot=description, duration=0.3))
    assert not result.metrics["fell"] and result.metrics["robot"] == robots.load("huron_bent").name
    broken = huron_description()
    object.__setattr__(broken, "urdf", "/nonexistent/robot.urdf")
    with pytest.raises(robots.UrdfError):
        run(Scenario("broken", robot=broken, duration=0.3))
