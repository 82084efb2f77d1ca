"""Benchmark of one control step: state update + build + solve.

HURON (bent-knee stance) in double support: two four-corner sole contacts with
friction pyramids, torque limits, a CoM task swaying 2 cm at 0.5 Hz and a
posture task. Each step integrates the solved accelerations over 1 ms, so every
problem differs from the last as in a real loop.
"""

from __future__ import annotations

import platform
import time

import numpy as np
import pinocchio as pin

import robots
from wbc import HierarchicalQP, WeightedQP

from .stacks import double_support

SOLVERS = {"weighted": WeightedQP, "cascade": HierarchicalQP}


def run_benchmark(steps: int = 3000, solver: str = "weighted", backend: str | None = None, warmup: int = 200) -> dict:
    """Time ``steps`` control steps; returns the figures in microseconds."""
    robot = robots.load("huron", bent_knees=True)
    setup = double_support(robot)
    kwargs = {} if backend is None else {"backend": backend}
    qp = SOLVERS[solver](**kwargs)
    state, stack = setup.state, setup.stack
    q, v = state.q.copy(), state.v.copy()
    home = setup.com.position.copy()
    dt = 1e-3
    times, update_t, build_t, solve_t = [], [], [], []
    for k in range(steps + warmup):
        t = k * dt
        setup.com.set_reference(home + [0.02 * np.sin(np.pi * t), 0.0, 0.0], [0.02 * np.pi * np.cos(np.pi * t), 0, 0])
        t0 = time.perf_counter()
        state.update(q, v)
        t1 = time.perf_counter()
        problem = stack.build(state)
        t2 = time.perf_counter()
        solution = qp.solve(problem)
        t3 = time.perf_counter()
        if k >= warmup:
            times.append(t3 - t0)
            update_t.append(t1 - t0)
            build_t.append(t2 - t1)
            solve_t.append(t3 - t2)
        v = v + solution.qdd * dt
        q = pin.integrate(robot.model, q, v * dt)

    def stats(values):
        us = np.array(values) * 1e6
        return {"median_us": round(float(np.median(us)), 1), "p99_us": round(float(np.percentile(us, 99)), 1)}

    return {
        "scenario": "huron double support: 2 x 4-corner contacts, friction pyramid, torque limits, CoM + posture",
        "solver": solver,
        "backend": backend or ("proxqp" if solver == "weighted" else "daqp"),
        "steps": steps,
        "decision_variables": problem.n,
        "equality_rows": problem.n_eq,
        "inequality_rows": problem.hard.rows - problem.n_eq,
        "step": stats(times),
        "state_update": stats(update_t),
        "build": stats(build_t),
        "solve": stats(solve_t),
        "machine": f"{platform.machine()}, {platform.python_implementation()} {platform.python_version()}",
    }


def format_report(report: dict) -> str:
    lines = [f"{report['scenario']}", f"solver {report['solver']} ({report['backend']}), {report['steps']} steps, "
             f"{report['decision_variables']} variables, {report['equality_rows']} equality and "
             f"{report['inequality_rows']} inequality rows"]
    for key in ("step", "state_update", "build", "solve"):
        lines.append(f"  {key:13s} median {report[key]['median_us']:8.1f} us   p99 {report[key]['p99_us']:8.1f} us")
    return "\n".join(lines)
