"""Standing-balance demo on the model: the QP loop closed on its own accelerations.

HURON stands in double support and its CoM reference shifts 3 cm forward and
back. Each step solves the stack and integrates the solved q̈ over 1 ms (no
physics engine: the pybullet push-recovery scenarios build on this loop).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

import robots
from wbc import HierarchicalQP, WeightedQP

from .stacks import double_support


def run_standing_demo(robot_name: str = "huron", duration: float = 2.0, solver: str = "weighted") -> dict:
    robot = robots.load(robot_name, bent_knees=True) if robot_name == "huron" else robots.load(robot_name)
    setup = double_support(robot)
    qp = WeightedQP() if solver == "weighted" else HierarchicalQP()
    state = setup.state
    q, v = state.q.copy(), state.v.copy()
    home = setup.com.position.copy()
    dt = 1e-3
    steps = int(round(duration / dt))
    errors, normal, worst_violation, solve_times = [], [], 0.0, []
    for k in range(steps):
        shift = 0.03 if (k * dt) % 2.0 < 1.0 else 0.0
        setup.com.set_reference(home + [shift, 0.0, 0.0])
        state.update(q, v)
        solution = qp.solve(setup.stack.build(state))
        solve_times.append(solution.solve_time)
        worst_violation = max(worst_violation, solution.problem.max_violation(solution.x))
        errors.append(np.linalg.norm(state.com - setup.com.position))
        normal.append(sum(solution.normal_force(c) for c in setup.stack.contacts))
        v = v + solution.qdd * dt
        q = pin.integrate(robot.model, q, v * dt)
    return {
        "robot": robot.name,
        "solver": solver,
        "steps": steps,
        "final_com_error_m": float(errors[-1]),
        "max_com_error_m": float(max(errors)),
        "mean_normal_force_n": float(np.mean(normal)),
        "weight_n": robot.mass * 9.81,
        "worst_hard_constraint_violation": worst_violation,
        "median_solve_us": float(np.median(solve_times) * 1e6),
    }
