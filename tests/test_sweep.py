"""Sweeps (issue 11, items 2–3): the grid, a rerun that resumes, a crashed trial retried once and
recorded, and a 2-worker dask LocalCluster giving the single-process table."""

import numpy as np
import pytest

from scenarios.sweep import KEY, Trial, attempt, grid, sweep


def _fake(calls):
    def runner(trial, timeout_s):
        calls.append(trial.key)
        return {**{name: getattr(trial, name) for name in KEY}, "status": "ok", "error": "", "fell": trial.force_n > 100,
                "outcome": "fell" if trial.force_n > 100 else "feet flat", "cop_peak_m": None, "cop_peak_y_m": None,
                "recovery_time_s": None, "steps_taken": 0, "attempts": 1, "wall_s": 0.0}

    return runner


def test_the_grid_has_every_combination():
    trials = grid(["approach2", "lqr"], ["huron"], 16, [40.0, 80.0], heights=(0.1, 0.2), faults=("none", "delay2"))
    assert len(trials) == 2 * 16 * 2 * 2 * 2 and len({t.key for t in trials}) == len(trials)
    assert sorted({t.direction_deg for t in trials})[:3] == [0.0, 22.5, 45.0]
    with pytest.raises(Exception, match="unknown controller 'best'"):
        Trial("best", "huron", "none", 0.0, 0.1, 0.1, 40.0).scenario()


def test_a_rerun_runs_only_the_trials_not_in_the_table(tmp_path):
    table = str(tmp_path / "table.parquet")
    calls = []
    first = grid(["approach2"], ["huron"], [0.0, 90.0], [40.0])
    sweep(first, table, workers=0, runner=_fake(calls), progress=False)
    assert len(calls) == 2
    more = grid(["approach2"], ["huron"], [0.0, 90.0], [40.0, 120.0])
    out = sweep(more, table, workers=0, runner=_fake(calls), progress=False)
    assert len(calls) == 4 and set(calls[2:]) == {t.key for t in more} - {t.key for t in first}
    assert len(out) == 4 and list(out["force_n"]) == [40.0, 120.0, 40.0, 120.0]  # sorted by the key
    assert list(out["fell"]) == [False, True, False, True]

    def broken(trial, timeout_s):
        raise RuntimeError("down")

    failing = grid(["approach2"], ["huron"], [180.0], [40.0])
    out = sweep(failing, table, workers=0, runner=broken, progress=False)
    assert (out["status"] == "failed").sum() == 1 and len(out) == 5
    out = sweep(failing, table, workers=0, runner=_fake(calls), progress=False)  # a failed trial is tried again
    assert (out["status"] == "ok").all() and len(out) == 5 and calls[-1] == failing[0].key


def test_a_crashed_trial_is_retried_once_and_then_recorded():
    trial = Trial("approach2", "huron", "none", 0.0, 0.1, 0.1, 40.0)
    failures = []

    def flaky(t, timeout_s):
        if not failures:
            failures.append(1)
            raise RuntimeError("the simulator crashed")
        return _fake([])(t, timeout_s)

    row = attempt(trial, flaky)
    assert row["status"] == "ok" and row["attempts"] == 2

    def broken(t, timeout_s):
        raise RuntimeError("the simulator crashed again")

    row = attempt(trial, broken)
    assert row["status"] == "failed" and row["attempts"] == 2 and "crashed again" in row["error"]
    # a real trial that cannot run: named in its row
    row = attempt(Trial("approach2", "nosuch", "none", 0.0, 0.1, 0.1, 40.0))
    assert row["status"] == "failed" and "nosuch" in row["error"]


def test_two_dask_workers_give_the_single_process_table(tmp_path):
    trials = grid(["approach2"], ["huron"], [0.0, 180.0], [40.0])  # 50 N is the backward maximum
    alone = sweep(trials, str(tmp_path / "alone.parquet"), workers=0, progress=False)
    cluster = sweep(trials, str(tmp_path / "cluster.parquet"), workers=2, progress=False)
    assert list(alone["status"]) == ["ok", "ok"]
    columns = [c for c in alone.columns if c != "wall_s"]  # the wall time is the machine's, not the result
    assert alone[columns].equals(cluster[columns])
    assert not alone["fell"].any() and np.all(alone["cop_peak_m"] > 0)


def test_the_cli_sweeps_resumes_and_names_a_bad_controller(tmp_path, capsys):
    from scenarios.cli import main

    argv = ["sweep", "--controllers", "approach2", "--directions", "0.0", "--forces", "40", "--workers", "0",
            "--out", str(tmp_path)]
    assert main(argv) == 0
    assert "0.0 deg: robust maximum 40 N (first fall n/a N)" in capsys.readouterr().out
    assert main(argv) == 0 and "1 trials in the table" in capsys.readouterr().out  # nothing rerun
    assert (tmp_path / "sweep" / "maxima.csv").exists()
    assert main(["sweep", "--controllers", "best", "--out", str(tmp_path)]) == 2
    assert "unknown controller 'best'" in capsys.readouterr().err


def test_the_ankle_bound_and_the_pictures(tmp_path):
    from scenarios.sweep import maxima
    from scenarios.bounds import ankle_bound_ns, push_bound_ns, step_bound_ns, step_push_bound_ns
    from scenarios.sweep_plots import fig41, polar_plot, survival_maps, with_bounds
    from wbc.balance import distance_to_edge

    square = np.array([[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]])
    assert distance_to_edge(np.zeros(2), np.array([1.0, 0.0]), square) == pytest.approx(1.0)
    assert distance_to_edge(np.zeros(2), np.array([1.0, 1.0]), square) == pytest.approx(np.sqrt(2))
    assert distance_to_edge(np.array([0.5, 0.0]), np.array([-1.0, 0.0]), square) == pytest.approx(1.5)
    with pytest.raises(Exception, match="outside the polygon"):
        distance_to_edge(np.array([3.0, 0.0]), np.array([-1.0, 0.0]), square)
    assert ankle_bound_ns("huron", 0.0) == pytest.approx(24.0, rel=0.05)  # the m ω (x_toe − x_CoM)
    calls = []
    trials = grid(["approach2"], ["huron"], 4, [40.0, 80.0, 120.0])
    table = sweep(trials, str(tmp_path / "t.parquet"), workers=0, runner=_fake(calls), progress=False)
    summary = with_bounds(maxima(table))
    assert list(summary["robust_maximum_n"]) == [80.0] * 4 and list(summary["first_fall_n"]) == [120.0] * 4
    assert np.allclose(summary["robust_impulse_ns"], 8.0)
    assert summary["of_bound"].iloc[0] == pytest.approx(8.0 / ankle_bound_ns("huron", 0.0))
    assert summary["of_push_bound"].iloc[0] == pytest.approx(8.0 / push_bound_ns("huron", 0.0, 0.1, 0.1))
    other = maxima(table).assign(height_m=0.2, duration_s=0.15)  # height and duration not swapped
    assert with_bounds(other)["push_bound_ns"].iloc[0] == pytest.approx(push_bound_ns("huron", 0.0, 0.2, 0.15))
    assert push_bound_ns("huron", 0.0, 0.2, 0.15) != pytest.approx(push_bound_ns("huron", 0.0, 0.15, 0.2))
    paths = [polar_plot(summary, str(tmp_path / "polar.png")), fig41(summary, str(tmp_path / "fig41.png"))]
    paths += survival_maps(table, str(tmp_path))
    assert all((tmp_path / p.split("/")[-1]).stat().st_size > 1000 for p in paths) and len(paths) == 3
    assert fig41(summary[summary["direction_deg"] != 0.0], str(tmp_path / "none.png")) is None
    assert summary["chattering_max"].isna().all()  # the fake rows have no chattering index
    assert summary["step_bound_ns"].isna().all() and summary["of_step_bound"].isna().all()  # not stepping
    stepping = with_bounds(maxima(table).assign(controller="stepping", robot="huron_bent"))
    assert stepping["step_bound_ns"].iloc[0] == pytest.approx(step_bound_ns("huron_bent", 0.0))
    assert stepping["of_step_push_bound"].iloc[0] == pytest.approx(8.0 / step_push_bound_ns("huron_bent", 0.0, 0.1, 0.1))
    longer = with_bounds(maxima(table).assign(controller="stepping", robot="huron_bent", duration_s=0.5))
    assert longer["step_push_bound_ns"].isna().all() and longer["step_bound_ns"].notna().all()  # outlasts the step
    assert polar_plot(stepping, str(tmp_path / "stepping.png")).endswith("stepping.png")


def test_the_push_bound_is_where_the_pendulum_with_the_push_moment_stops_being_captured():
    """push_bound_ns against the moment balance about the support's edge, integrated: a point mass
    at constant height, its CoP on the edge P from the push's start, d/dt (m z_c ċ) = F z_p − m g d.
    Just under the bound the CoM stops short of P; just over it, it passes P."""
    from scenarios.bounds import _stance, ankle_bound_ns, push_bound_ns

    mass, com, _, hip = _stance("huron")
    height, duration, zc = 0.1, 0.1, com[2]
    zp = hip + height
    d0 = ankle_bound_ns("huron", 0.0) / (mass * np.sqrt(9.81 / zc))  # the CoM's distance to the toe edge
    bound = push_bound_ns("huron", 0.0, height, duration)
    assert 0.5 * ankle_bound_ns("huron", 0.0) < bound < ankle_bound_ns("huron", 0.0)

    def passes_the_edge(impulse: float) -> bool:
        force, dt = impulse / duration, 1e-5
        x, v = -d0, 0.0  # P at the origin
        for k in range(int(3.0 / dt)):
            moment = (force * zp if k * dt < duration else 0.0) + mass * 9.81 * x  # about P
            v += moment / (mass * zc) * dt
            x += v * dt
            if x > 0.0:
                return True
            if v < 0.0:
                return False  # stopped short of the edge, falling back
        return False

    assert not passes_the_edge(0.99 * bound) and passes_the_edge(1.01 * bound)


def test_quality_is_the_worst_chattering_well_inside_the_robust_maximum():
    import pandas as pd

    from scenarios.sweep import KEY, QUALITY_SHARE, maxima

    forces = [20.0, 40.0, 60.0, 80.0, 100.0, 120.0]
    rows = [{**{name: getattr(trial, name) for name in KEY}, "status": "ok", "fell": trial.force_n > 100,
             "chattering_index": trial.force_n / 1000}  # worse with the force: 0.02 ... 0.12
            for trial in grid(["approach2"], ["huron"], 1, forces)]
    summary = maxima(pd.DataFrame(rows))
    assert summary["robust_maximum_n"].iloc[0] == 100.0
    assert summary["chattering_max"].iloc[0] == pytest.approx(60.0 / 1000)  # the largest push <= 60 % of 100 N
    assert QUALITY_SHARE == 0.6
