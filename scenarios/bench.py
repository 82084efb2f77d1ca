"""Benchmark of one control step: state update + build + solve, beside PlaCo in the same process.

HURON (bent-knee stance) in double support: two sole contacts (one wrench and
its cone each), torque limits, a CoM task swaying 2 cm at 0.5 Hz, a posture
task and a force regularisation (:func:`~scenarios.stacks.double_support`).
Each step integrates the solved accelerations over 1 ms, so every problem
differs from the last as in a real loop. The configurations run interleaved,
``rounds`` slices each, so that machine noise falls on all of them alike:

* ``weighted``: one QP (:class:`~wbc.WeightedQP`);
* ``cascade-2`` / ``cascade-3``: strict priorities (CoM; posture; force
  regularisation on a third level), as the standing controller runs them;
* ``cascade-2-every-level`` / ``cascade-3-every-level``: the same, solving
  every level's QP (no shortcut for a level that meets its targets);
* ``placo`` (``peer="placo"``): PlaCo's DynamicsSolver on the same problem.
"""

from __future__ import annotations

import platform
import time
from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

import robots
from wbc import HierarchicalQP, WeightedQP

from .peers import PlacoPeer, problem_description
from .stacks import double_support

CONFIGS = ("weighted", "cascade-2", "cascade-3", "cascade-2-every-level", "cascade-3-every-level")
DT = 1e-3


def _reference(home: np.ndarray, k: int) -> tuple[np.ndarray, np.ndarray]:
    t = k * DT
    return home + [0.02 * np.sin(np.pi * t), 0.0, 0.0], np.array([0.02 * np.pi * np.cos(np.pi * t), 0.0, 0.0])


@dataclass
class _Runner:
    """One configuration's loop: its own stack, solver, state and clock."""

    name: str
    setup: object
    solver: object
    k: int = 0
    times: list = field(default_factory=list)

    def __post_init__(self) -> None:
        self.q, self.v = self.setup.state.q.copy(), self.setup.state.v.copy()
        self.home = self.setup.com.position.copy()

    def run(self, steps: int, record: bool) -> None:
        setup, solver, model = self.setup, self.solver, self.setup.robot.model
        state, stack = setup.state, setup.stack
        for _ in range(steps):
            setup.com.set_reference(*_reference(self.home, self.k))
            t0 = time.perf_counter()
            state.update(self.q, self.v)
            t1 = time.perf_counter()
            problem = stack.build(state)
            t2 = time.perf_counter()
            solution = solver.solve(problem)
            t3 = time.perf_counter()
            if record:
                self.times.append((t3 - t0, t1 - t0, t2 - t1, t3 - t2))
            self.v = self.v + solution.qdd * DT
            self.q = pin.integrate(model, self.q, self.v * DT)
            self.k += 1
        self.problem = problem


@dataclass
class _PeerRunner:
    name: str
    peer: PlacoPeer
    k: int = 0
    times: list = field(default_factory=list)

    def run(self, steps: int, record: bool) -> None:
        for _ in range(steps):
            self.peer.set_com_reference(*_reference(self.peer.home, self.k))
            t0 = time.perf_counter()
            self.peer.step()
            t1 = time.perf_counter()
            if record:
                self.times.append((t1 - t0,))
            self.peer.integrate()
            self.k += 1


def _stats(values) -> dict:
    us = np.array(values) * 1e6
    return {"median_us": round(float(np.median(us)), 1), "p99_us": round(float(np.percentile(us, 99)), 1)}


def run_benchmark(steps: int = 3000, backend: str | None = None, peer: str | None = None, rounds: int = 6,
                  warmup: int = 200, configs=CONFIGS) -> dict:
    """Time ``steps`` control steps of each configuration (and of the peer); figures in µs."""
    robot = robots.load("huron", bent_knees=True)
    kwargs = {} if backend is None else {"backend": backend}
    runners = []
    for name in configs:
        levels = 3 if name.startswith("cascade-3") else 2
        if name == "weighted":
            solver = WeightedQP(**kwargs)
        else:
            solver = HierarchicalQP(shortcut=not name.endswith("every-level"), **kwargs)
        runners.append(_Runner(name, double_support(robot, levels=levels), solver))
    if peer == "placo":
        runners.append(_PeerRunner("placo", PlacoPeer(robot, problem_description(runners[0].setup))))
    elif peer is not None:
        raise ValueError(f"unknown peer {peer!r} (placo; TSID runs in its own venv: ../shared/peers)")
    for runner in runners:
        runner.run(warmup, record=False)
    for r in range(rounds):
        for runner in runners:
            runner.run(steps // rounds + (r < steps % rounds), record=True)
    report = {"scenario": "huron double support: 2 sole wrenches (contact wrench cone), torque limits, "
                          "CoM (2 cm sway) + posture + force regularisation",
              "steps": steps, "rounds": rounds, "backend": backend or "daqp", "configs": {},
              "machine": f"{platform.machine()}, {platform.python_implementation()} {platform.python_version()}"}
    for runner in runners:
        times = np.array(runner.times)
        entry = {"step": _stats(times[:, 0])}
        if isinstance(runner, _Runner):
            problem = runner.problem
            entry.update({"state_update": _stats(times[:, 1]), "build": _stats(times[:, 2]),
                          "solve": _stats(times[:, 3]), "decision_variables": problem.n,
                          "equality_rows": problem.n_eq, "inequality_rows": problem.hard.rows - problem.n_eq,
                          "levels": len(problem.levels)})
        report["configs"][runner.name] = entry
    weighted = report["configs"].get("weighted", {}).get("step", {}).get("median_us")
    if weighted:
        report["ratio_to_weighted"] = {name: round(entry["step"]["median_us"] / weighted, 2)
                                       for name, entry in report["configs"].items() if name != "weighted"}
    return report


def format_report(report: dict) -> str:
    lines = [report["scenario"], f"{report['steps']} steps per configuration, {report['rounds']} interleaved rounds, "
             f"back end {report['backend']}, {report['machine']}"]
    for name, entry in report["configs"].items():
        ratio = report.get("ratio_to_weighted", {}).get(name)
        shape = (f"   {entry['decision_variables']} vars, {entry['equality_rows']} eq, {entry['inequality_rows']} ineq"
                 if "decision_variables" in entry else "")
        lines.append(f"  {name:22s} median {entry['step']['median_us']:7.1f} us   p99 {entry['step']['p99_us']:7.1f} us"
                     + (f"   x{ratio:.2f} weighted" if ratio else "") + shape)
        if "state_update" in entry:
            lines.append("  " + " " * 22 + "   ".join(f"{part} {entry[part]['median_us']:.1f}"
                                                      for part in ("state_update", "build", "solve")))
    return "\n".join(lines)
