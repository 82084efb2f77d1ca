"""Soak: a long run of random pushes on the standing controller (issue 13, item 6).

Pushes of 0.1 s at 0.1 m above the hip, every 3–5 s (seeded), in random horizontal directions,
their magnitudes uniform between 30 % and ``fraction`` (70 % by default) of the robust standing
maximum in that direction of the controller soaked (:data:`STANDING_MAX_N`, interpolated in
angle). :func:`soak_report` says whether the robot stayed up, how long the CoM took to come back within 2 mm of its
reference after each push (and whether it did before the next one), how far the soles crept
over the run, and the memory: the log streams to memory-mapped files (:mod:`.run_log`), and the
process's own resident memory, sampled along the run, must stay flat.
"""

from __future__ import annotations

import math
import os

import numpy as np

from wbc.errors import ParameterError
from wbc.sim import Push

from .scenario import RunResult, Scenario, run

#: The largest push (0.1 s, 0.1 m above the hip) that a standing controller (the sweep's names:
#: approach 2, the capture law, the capture laws with the angular momentum) survives together with
#: every smaller one, per robot and push direction [deg from +x, towards +y]. HURON's approach 2:
#: on a 10 N grid from 20 N, ``wbc sweep --directions 8 --forces 20:160:10`` on 2026-12-15, the
#: soles friction-anchored (the next 10 N fell); the others on a 20 N grid, HURON's from the
#: sweep of 2026-12-18 in docs/standing.md (``--forces 20:240:20``), Talos's from ``wbc sweep
#: --robots talos_legs --forces 20:280:20`` on 2026-12-20, its soles boxes (the next 20 N fell);
#: ``momentum-capture``'s (the default's) from the reruns with its sole corners loaded, 2026-12-21.
STANDING_MAX_N = {
    "huron": {"approach2": {0: 110, 45: 140, 90: 110, 135: 70, 180: 50, 225: 80, 270: 100, 315: 140},
              "capture": {0: 160, 45: 140, 90: 100, 135: 60, 180: 40, 225: 60, 270: 100, 315: 140},
              "momentum-capture": {0: 180, 45: 120, 90: 100, 135: 60, 180: 40, 225: 60, 270: 100, 315: 120}},
    "talos_legs": {"approach2": {0: 120, 45: 180, 90: 240, 135: 200, 180: 140, 225: 200, 270: 240, 315: 180},
                   "capture": {0: 120, 45: 180, 90: 240, 135: 240, 180: 160, 225: 240, 270: 260, 315: 180},
                   "momentum-capture": {0: 120, 45: 180, 90: 220, 135: 240, 180: 180, 225: 240, 270: 220,
                                        315: 180}},
}

RECOVERED_M = 2e-3  # the CoM back within this of its reference [m]


def standing_max(robot: str, angle: float, controller: str = "momentum-capture") -> float:
    """The robust standing maximum [N] of ``controller`` in a push direction [rad], linear in angle
    between the measured directions."""
    if robot not in STANDING_MAX_N:
        raise ParameterError(f"no standing maxima measured for {robot!r}; soak knows {sorted(STANDING_MAX_N)}")
    if controller not in STANDING_MAX_N[robot]:
        raise ParameterError(f"no standing maxima measured for {controller!r} on {robot}; soak knows "
                             f"{sorted(STANDING_MAX_N[robot])}")
    table = STANDING_MAX_N[robot][controller]
    angles = sorted(table)
    degrees = math.degrees(angle) % 360.0
    ring = angles + [angles[0] + 360.0]
    values = [table[a] for a in angles] + [table[angles[0]]]
    return float(np.interp(degrees, ring, values))


def soak_scenario(duration: float = 60.0, seed: int = 0, fraction: float = 0.7, robot: str = "huron",
                  gap: tuple[float, float] = (3.0, 5.0), maxima: str = "momentum-capture") -> Scenario:
    """The random pushes of the module docstring, the first at 2 s, none in the last 2 s, scaled by the
    standing maxima of the controller ``maxima`` (by default the default's, :attr:`Scenario.standing_gains`;
    the scenario's controller is left to the caller)."""
    if not (0.3 < fraction <= 1.0):
        raise ParameterError(f"fraction must be in (0.3, 1], got {fraction!r}")
    if not (duration > 4.0):
        raise ParameterError(f"a soak needs more than 4 s, got {duration!r}")
    rng = np.random.default_rng(seed)
    pushes, start = [], 2.0
    while start + 2.0 < duration:
        angle = rng.uniform(0.0, 2.0 * math.pi)
        magnitude = rng.uniform(0.3, fraction) * standing_max(robot, angle, maxima)
        pushes.append(Push((magnitude * math.cos(angle), magnitude * math.sin(angle), 0.0), start, 0.1, height=0.1))
        start += rng.uniform(*gap)
    return Scenario("soak", robot=robot, pushes=tuple(pushes), duration=duration,
                    description=f"{len(pushes)} random pushes below {fraction:.0%} of {maxima}'s standing maximum, "
                                f"seed {seed}")


def _own_memory() -> int:
    """The process's resident memory that is its own [bytes]: resident less file-backed pages
    (a memory-mapped log's pages belong to its files; the kernel writes them back and frees them)."""
    with open("/proc/self/statm") as f:
        fields = f.read().split()
    return (int(fields[1]) - int(fields[2])) * os.sysconf("SC_PAGE_SIZE")


def run_soak(scenario: Scenario, log_dir: str, sample_every: float = 5.0) -> tuple[RunResult, list[tuple[float, int]]]:
    """Run the soak with its log streamed to ``log_dir``, sampling the process's own resident
    memory every ``sample_every`` simulated seconds."""
    samples: list[tuple[float, int]] = []

    def probe(t: float) -> None:
        if not samples or t - samples[-1][0] >= sample_every:
            samples.append((t, _own_memory()))

    result = run(scenario, on_step=probe, log_dir=log_dir)
    return result, samples


def soak_report(result: RunResult, memory: list[tuple[float, int]]) -> dict:
    """The figures of the module docstring."""
    log, pushes = result.log, result.scenario.pushes
    t = log["t"]
    error = np.linalg.norm(log["com"][:, :2] - log["com_reference"][:, :2], axis=1)
    recoveries = []
    for i, push in enumerate(pushes):
        end = pushes[i + 1].start if i + 1 < len(pushes) else t[-1] + 1.0
        window = (t >= push.start) & (t < end)
        if not window.any():
            break
        outside = np.flatnonzero(error[window] > RECOVERED_M)
        last = t[window][outside[-1]] if outside.size else push.start
        back = outside.size == 0 or outside[-1] + 1 < window.sum()
        recoveries.append({"t": push.start, "force_n": float(np.linalg.norm(push.force)),
                           "direction_deg": float(math.degrees(math.atan2(push.force[1], push.force[0])) % 360),
                           "recovered": bool(back), "recovery_s": float(last - push.start) if back else None,
                           "com_error_before_next_mm": float(error[window][-1] * 1e3)})
    soles = log["soles"]
    creep = np.linalg.norm(soles[-1, :, :2] - soles[0, :, :2], axis=1) if soles.size else np.zeros(0)
    corners = log["sole_corners"]
    yaw = [float(np.degrees(_heading(corners[-1, k]) - _heading(corners[0, k]))) for k in range(corners.shape[1])]
    times = [s for s, _ in memory]
    return {
        "fell": result.metrics["fell"], "fall_reason": result.metrics["fall_reason"],
        "sim_seconds": result.metrics["sim_seconds"], "pushes": len(recoveries), "pushes_scheduled": len(pushes),
        "recovered": sum(r["recovered"] for r in recoveries),
        "recovery_s_max": max((r["recovery_s"] for r in recoveries if r["recovered"]), default=None),
        "com_error_before_next_mm_max": max((r["com_error_before_next_mm"] for r in recoveries), default=None),
        "sole_creep_mm": [float(c * 1e3) for c in creep], "sole_yaw_deg": yaw,
        "log_mb": sum(a.nbytes for a in log.values() if isinstance(a, np.ndarray)) / 1e6,
        "own_memory_mb": [(float(s), b / 1e6) for s, b in memory],
        # from the second sample (the first is before the log's columns exist) to the last
        "own_memory_growth_mb": (memory[-1][1] - memory[1][1]) / 1e6 if len(times) > 2 else None,
        "wall_seconds": result.metrics["wall_seconds"], "push_list": recoveries,
    }


def _heading(corners: np.ndarray) -> float:
    """The sole's heading from its corners (first to second) [rad]."""
    d = corners[1, :2] - corners[0, :2]
    return math.atan2(d[1], d[0])
