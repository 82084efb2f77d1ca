"""Replay benchmark: a scenario's controller timed on the inputs of one closed-loop run.

The scenario runs once in pybullet while every control step's inputs (t, q, v, measurement) are
recorded; then fresh controllers take those inputs again, ``rounds`` times, each step timed alone.
A controller is a function of its inputs, so every round makes the run's decisions again (the
replay's torques are checked against the run's), with no simulator in the timing and the same
steps in every round; the figures are per phase of the stepping controller (its ``phase`` value:
standing, single support, double support) or, for a controller without phases, for all steps:
the median and 99th percentile over every round's steps, and over each step's fastest round (on a
machine whose speed drifts from minute to minute, the figure that moves least), and the slowest
step's fastest round (a phase switch, which builds a stack or compiles a layout, is one such step).
``wbc bench --replay SCENARIO``; the Core v2 issue's closed-loop goal is for
``thesis-80N-approach2`` (the standing controller, median ≤ 200 µs and p99 ≤ 600 µs on the
machine of that issue), the stepping issue asks for single support within the same goals.
"""

from __future__ import annotations

import time

import numpy as np

import robots
from wbc.errors import ParameterError

from .controllers import build_controller
from .scenario import Scenario, run
from .step_metrics import phase_masks


def replay_benchmark(scenario: Scenario, rounds: int = 6) -> dict:
    """Time the controller of ``scenario`` on its recorded inputs, ``rounds`` times; figures in µs."""
    if rounds < 1:
        raise ParameterError(f"rounds must be at least 1, got {rounds}")
    inputs: list = []
    result = run(scenario, on_control=lambda t, q, v, m: inputs.append((t, q.copy(), v.copy(), m)))
    inputs = inputs[:len(result.log["t"])]  # a step whose controller raised is in no log: not replayed
    robot = (robots.load(scenario.robot) if isinstance(scenario.robot, str) else robots.load_robot(scenario.robot))
    delay = scenario.faults.control_delay  # the log's torques are the commands that many steps late
    logged = result.log["tau"][delay:]
    times = np.empty((rounds, len(inputs)))
    phases = np.zeros(len(inputs))
    deviation = 0.0
    for r in range(rounds):
        controller = build_controller(scenario, robot, scenario.control_period)
        for k, (t, q, v, measurement) in enumerate(inputs):
            start = time.perf_counter()
            tau, info = controller.step(t, q, v, measurement)
            times[r, k] = time.perf_counter() - start
            if r == 0:
                phases[k] = info.values.get("phase", 0.0)
                if k < len(logged):
                    deviation = max(deviation, float(np.max(np.abs(tau - logged[k]))))
    masks = phase_masks(phases) if "phase" in controller.log_names else {"all": np.ones(len(inputs), bool)}
    report = {"scenario": scenario.name, "robot": result.metrics["robot"], "controller": scenario.label(),
              "control_steps": len(inputs), "rounds": rounds, "fell": result.metrics["fell"],
              "torque_deviation": deviation, "phases": {}}
    for name, mask in masks.items():
        selected = times[:, mask] * 1e6
        best = selected.min(axis=0)  # each step's fastest round: what is left of the machine's noise
        report["phases"][name] = {
            "steps": int(selected.shape[1]), "median_us": round(float(np.median(selected)), 1),
            "p99_us": round(float(np.percentile(selected, 99)), 1),
            "best_median_us": round(float(np.median(best)), 1), "best_p99_us": round(float(np.percentile(best, 99)), 1),
            "best_max_us": round(float(best.max()), 1), "best_max_t": round(float(inputs[np.flatnonzero(mask)[best.argmax()]][0]), 3),
            "round_medians_us": [round(float(m), 1) for m in np.median(selected, axis=1)]}
    return report


def format_replay(report: dict) -> str:
    lines = [f"replay of {report['scenario']} on {report['robot']}, {report['controller']}: "
             f"{report['control_steps']} control steps x {report['rounds']} rounds"
             f"{' (the run fell)' if report['fell'] else ''}; the replay's torques differ from the run's by "
             f"{report['torque_deviation']:.1e} N m at most"]
    for name, entry in report["phases"].items():
        medians = ", ".join(f"{m:.0f}" for m in entry["round_medians_us"])
        lines.append(f"  {name.replace('_', ' '):15s} {entry['steps']:5d} steps   median {entry['median_us']:7.1f} us   "
                     f"p99 {entry['p99_us']:7.1f} us   each step's fastest round: median {entry['best_median_us']:7.1f} "
                     f"us, p99 {entry['best_p99_us']:7.1f} us, max {entry['best_max_us']:7.1f} us at {entry['best_max_t']:.3f} s   "
                     f"(round medians: {medians})")
    return "\n".join(lines)
