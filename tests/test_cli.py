"""The ``wbc`` command line: list, run (metrics.json keys, log, plots), maxpush, bench, errors."""

import json

import numpy as np
import pytest

from scenarios.cli import main

KEYS = ("fell", "cop_peak_m", "com_peak_m", "recovery_time_s", "steady_state_cop_error_m",
        "steady_state_com_error_m", "peak_torque_nm", "chattering_index", "sim_seconds", "wall_seconds")


def test_list_names_the_thesis_scenarios(capsys):
    assert main(["list"]) == 0
    out = capsys.readouterr().out
    for name in ("thesis-80N-approach1", "thesis-80N-approach2", "thesis-80N-0.2m", "thesis-two-60N",
                 "thesis-45N", "thesis-75N"):
        assert name in out


def test_a_stepping_run_reports_its_steps_not_peaks_from_an_ankle_that_moved(tmp_path, capsys):
    assert main(["run", "step-forward-150N", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "recovered" in out and "1 step(s): left" in out and "settled over the new support" in out
    assert "from the ankle" not in out and "steady-state CoM error" not in out  # not standing results
    assert "smallest CoP margin to the support of the moment" in out
    assert "controller by phase (median, us): standing" in out and "single support" in out and "double support" in out
    metrics = json.loads(next(tmp_path.glob("*/metrics.json")).read_text())
    phases = metrics["controller_time_by_phase_us"]
    assert set(phases) == {"standing", "single_support", "double_support"}
    assert sum(p["steps"] for p in phases.values()) == 3900  # every control step after the metrics' first 0.1 s
    assert 0.2 < phases["single_support"]["steps"] * 1e-3 < 0.4  # the 0.27 s step


def test_the_capture_law_flag_names_itself_in_the_summary(tmp_path, capsys):
    assert main(["run", "quiet-standing", "--capture-law", "--out", str(tmp_path)]) == 0
    assert "approach 2, solver hqp, L_x by the capture-point law: recovered" in capsys.readouterr().out
    metrics = json.loads((tmp_path / "quiet-standing" / "metrics.json").read_text())
    assert metrics["steady_state_com_error_m"] < 1e-3


def test_the_momentum_capture_flag_names_itself_in_the_summary(tmp_path, capsys):
    assert main(["run", "quiet-standing", "--momentum-capture", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert ("on huron, solver hqp, L_x and L_y by the capture-point laws with the angular momentum, sole corners "
            "loaded to 0.75 % of the weight, forces pulled to the last step's, weight estimated at 0.5 Hz: "
            "recovered") in out
    assert main(["run", "quiet-standing", "--momentum-capture", "--weight-estimate", "0", "--out", str(tmp_path)]) == 0
    assert "forces pulled to the last step's: recovered" in capsys.readouterr().out
    metrics = json.loads((tmp_path / "quiet-standing" / "metrics.json").read_text())
    assert metrics["steady_state_com_error_m"] < 1e-3


def test_the_soak_scales_its_pushes_by_the_maxima_of_the_controller_it_soaks(tmp_path, capsys):
    assert main(["soak", "--duration", "4.5", "--thesis-gains", "--out", str(tmp_path)]) == 0
    assert "below 70% of approach2's standing maximum" in capsys.readouterr().out
    assert main(["soak", "--duration", "4.5", "--out", str(tmp_path)]) == 0
    assert "below 70% of momentum-capture's standing maximum" in capsys.readouterr().out


def test_the_thesis_gains_flag_gives_a_default_scenario_table_3(tmp_path, capsys):
    """``standing-left-60N`` has the default, momentum_capture(); the flag runs the thesis's controller on
    it, whose far foot lifts (test_capture_law measures it); ``--weight-estimate`` applies after it."""
    assert main(["run", "standing-left-60N", "--thesis-gains", "--weight-estimate", "0.5", "--out", str(tmp_path)]) == 0
    assert "standing-left-60N on huron, approach 2, solver hqp, weight estimated at 0.5 Hz: recovered" in \
        capsys.readouterr().out
    thesis = json.loads((tmp_path / "standing-left-60N" / "metrics.json").read_text())
    assert main(["run", "standing-left-60N", "--out", str(tmp_path)]) == 0
    assert "by the capture-point laws with the angular momentum" in capsys.readouterr().out
    default = json.loads((tmp_path / "standing-left-60N" / "metrics.json").read_text())
    assert thesis["sole_tilt_m"] > 5e-3 > 0.5e-3 > default["sole_tilt_m"]  # 13.3 and 0.0 mm (0.9 mm before the corners' load)


def test_the_quiet_feet_flag_names_itself_in_the_summary(tmp_path, capsys):
    assert main(["run", "quiet-standing", "--quiet-feet", "--out", str(tmp_path)]) == 0
    assert ("approach 2, solver hqp, sole corners loaded to 4 % of the weight, forces pulled to the last step's: "
            "recovered") in capsys.readouterr().out
    metrics = json.loads((tmp_path / "quiet-standing" / "metrics.json").read_text())
    assert metrics["steady_state_com_error_m"] < 1e-3


def test_run_writes_metrics_log_and_plots(tmp_path, capsys):
    assert main(["run", "quiet-standing", "--out", str(tmp_path)]) == 0
    folder = tmp_path / "quiet-standing"
    metrics = json.loads((folder / "metrics.json").read_text())
    for key in KEYS:
        assert key in metrics
    assert metrics["fell"] is False and metrics["sim_seconds"] == pytest.approx(3.0, abs=2e-3)
    assert set(metrics["peak_torque_nm"]) >= {"l_knee", "r_ankle_pitch"}
    times = metrics["step_time_us"]
    assert set(times) == {"read_sensors", "controller", "solve", "sim_step"}
    assert 0 < times["solve"] < times["controller"] and times["sim_step"] > 0
    log = np.load(folder / "log.npz")
    assert log["tau"].shape == (3000, 12) and log["cop"].shape == (3000, 3)
    for plot in ("torques.png", "joint_angles.png", "cop.png", "com.png"):
        assert (folder / plot).stat().st_size > 10_000
    assert "recovered" in capsys.readouterr().out


def test_run_selects_the_controller_and_its_period(tmp_path, capsys):
    assert main(["run", "quiet-standing", "--controller", "lqr", "--control-period", "0.002", "--out", str(tmp_path)]) == 0
    metrics = json.loads((tmp_path / "quiet-standing" / "metrics.json").read_text())
    assert metrics["controller"] == "lqr" and metrics["control_period_s"] == 0.002 and not metrics["fell"]
    assert np.load(tmp_path / "quiet-standing" / "log.npz")["tau"].shape == (1500, 12)
    assert "joint-space LQR: recovered" in capsys.readouterr().out


def test_bench_prints_json_with_every_configuration_and_placo(capsys):
    assert main(["bench", "--steps", "60", "--rounds", "3", "--peer", "placo", "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    configs = report["configs"]
    assert set(configs) == {"weighted", "cascade-2", "cascade-3", "cascade-2-every-level", "cascade-3-every-level",
                            "placo"}
    for entry in configs.values():
        assert entry["step"]["median_us"] > 0 and entry["step"]["p99_us"] >= entry["step"]["median_us"]
    assert configs["weighted"]["decision_variables"] == 30 and configs["cascade-3"]["levels"] == 3
    assert report["ratio_to_weighted"]["placo"] > 0


def test_bench_exports_the_problem_for_the_peers(tmp_path, capsys):
    path = tmp_path / "problem.json"
    assert main(["bench", "--export-problem", str(path)]) == 0
    problem = json.loads(path.read_text())
    for key in ("urdf", "q", "joint_names", "com", "effort_limit", "sole_frames", "corner_frames", "sole_corners_local",
                "mu", "mu_facet", "com_kp", "com_kd", "posture_kp", "posture_kd", "posture_weight", "mass"):
        assert key in problem
    assert len(problem["q"]) == 19 and problem["mu_facet"] == pytest.approx(0.9 / np.sqrt(2))
    assert problem["com_kd"] == pytest.approx(2 * np.sqrt(40.0)) and len(problem["corner_frames"]["left"]) == 4
    assert main(["bench", "--steps", "2", "--rounds", "3"]) == 2
    assert "--steps 2 must be at least --rounds 3" in capsys.readouterr().err


def test_unknown_scenario_is_a_clear_error(capsys):
    assert main(["run", "no-such-push"]) == 2
    assert "unknown scenario 'no-such-push'" in capsys.readouterr().err


def test_maxpush_writes_the_robust_maximum_and_its_trials(tmp_path, capsys):
    # the coarse grid 100-130 N brackets the thesis controller's first fall, then a 2 N grid finds its edge
    code = main(["maxpush", "thesis-80N-approach2", "--low", "100", "--high", "130", "--coarse", "10",
                 "--fine", "2", "--settle", "1.0", "--out", str(tmp_path)])
    assert code == 0
    report = json.loads((tmp_path / "thesis-80N-approach2" / "maxpush.json").read_text())
    forces = [t["force_n"] for t in report["trials"]]
    assert forces[0] == 100.0 and forces[-1] == 130.0 and report["trials"][0]["outcome"] in ("feet flat", "feet rocked")
    fall = report["first_fall_n"]
    assert fall is not None and all(t["outcome"] != "fell" for t in report["trials"] if t["force_n"] < fall)
    # the edge is on the fine grid: the last survivor below the fall is at most 2 N from it
    assert fall - report["robust_maximum_n"] <= 2.0 + 1e-9
    assert report["first_fall_n"] == next(t["force_n"] for t in report["trials"] if t["outcome"] == "fell")
    assert report["robust_maximum_n"] == max(t["force_n"] for t in report["trials"] if t["force_n"] < report["first_fall_n"])
    out = capsys.readouterr().out
    assert f"robust maximum {report['robust_maximum_n']:g} N" in out
    from scenarios.bounds import ankle_bound_ns
    assert report["ankle_bound_ns"] == pytest.approx(ankle_bound_ns("huron", 0.0)) and "step_bound_ns" not in report
    impulse = report["robust_maximum_n"] * 0.1
    assert f"{impulse:.1f} N s: {impulse / report['ankle_bound_ns']:.2f} of the LIPM ankle bound" in out


def test_maxpush_takes_the_standing_presets(tmp_path, capsys):
    """``--momentum-capture`` on maxpush as on run: 180 N forward is absorbed with the feet flat,
    190 N falls (the README's sweep and 10 N grid)."""
    code = main(["maxpush", "thesis-80N-approach2", "--momentum-capture", "--low", "180", "--high", "190",
                 "--coarse", "10", "--fine", "2", "--out", str(tmp_path)])
    assert code == 0
    assert "with the angular momentum" in capsys.readouterr().out
    report = json.loads((tmp_path / "thesis-80N-approach2" / "maxpush.json").read_text())
    outcomes = dict((t["force_n"], t["outcome"]) for t in report["trials"])
    assert outcomes[180.0] == "feet flat" and outcomes[190.0] == "fell"
    assert 180.0 <= report["robust_maximum_n"] < 190.0 and report["flat_maximum_n"] >= 180.0


def test_soak_takes_the_standing_presets(tmp_path, capsys):
    assert main(["soak", "--duration", "6", "--seed", "1", "--momentum-capture", "--out", str(tmp_path)]) == 0
    assert "soak on huron, solver hqp, L_x and L_y by the capture-point laws with the angular momentum" in \
        capsys.readouterr().out
    report = json.loads((tmp_path / "soak" / "soak.json").read_text())
    assert not report["fell"] and report["pushes"] == report["recovered"] == 1


def test_demo_balances_the_model_and_prints_its_figures(capsys):
    assert main(["demo", "--duration", "0.3", "--solver", "cascade"]) == 0
    result = json.loads(capsys.readouterr().out)
    assert result["steps"] == 300 and result["solver"] == "cascade"
    assert result["worst_hard_constraint_violation"] < 1e-6
    assert abs(result["mean_normal_force_n"] - result["weight_n"]) < 0.05 * result["weight_n"]
    assert result["max_com_error_m"] < 0.035  # the reference steps 3 cm forward at the start
