"""The largest push a controller survives, defined so that it means something (issue 11, item 1).

Survival is not monotonic in the force: the thesis's controller on HURON recovers 110 N, falls at
114 and 120 N, and recovers 130–170 N on its toes. A bisection assumes monotonicity and answers
whatever its bracket leads it to (112.5 N from 40–200 N, 174.1 N from 40–260 N). The *robust
maximum* is the largest F such that every push on a grid in [low, F] survives: an ascending
coarse grid from ``low`` to ``high`` maps survival over the magnitude (islands above the first
fall included), and a fine grid (``fine`` ≤ 2 N) between the last coarse survivor below the
first fall and that fall locates the edge. Each trial says how the robot survived: feet flat,
feet rocked (the contact CoP on a sole edge, or a sole tilted on the ground), or a step taken.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Callable

import numpy as np

from wbc.errors import ParameterError

from .scenario import Scenario, run

FLAT, ROCKED, STEPPED, FELL = "feet flat", "feet rocked", "stepped", "fell"


@dataclass
class Trial:
    force_n: float
    outcome: str  # FLAT, ROCKED, STEPPED or FELL

    @property
    def survived(self) -> bool:
        return self.outcome != FELL


@dataclass
class RobustMaximum:
    """``maximum`` [N]: every trial up to it survived (None: ``low`` already fell); ``first_fall`` [N]:
    the smallest force that fell (None: none up to ``high``); ``trials``: every trial, by force;
    ``islands``: coarse forces above the first fall that survived (survival is not monotonic)."""

    maximum: float | None
    first_fall: float | None
    trials: list[Trial] = field(default_factory=list)

    @property
    def flat_maximum(self) -> float | None:
        """The largest force up to which every trial survived with the feet flat (None: none)."""
        flat = None
        for t in self.trials:
            if t.outcome != FLAT:
                break
            flat = t.force_n
        return flat

    @property
    def islands(self) -> list[float]:
        if self.first_fall is None:
            return []
        return [t.force_n for t in self.trials if t.survived and t.force_n > self.first_fall]


def robust_maximum(outcome: Callable[[float], str], low: float, high: float, coarse: float = 10.0,
                   fine: float = 2.0, log=lambda line: None) -> RobustMaximum:
    """The robust maximum of the module docstring for ``outcome(force) -> FLAT | ROCKED | STEPPED |
    FELL`` (any callable: a simulation, or a synthetic survival function in a test)."""
    if not (0 < low < high and coarse > 0 and 0 < fine <= 2.0 and fine <= coarse):
        raise ParameterError(f"need 0 < low < high, coarse > 0 and 0 < fine <= min(2 N, coarse); got low={low}, "
                             f"high={high}, coarse={coarse}, fine={fine}")
    done: dict[float, str] = {}

    def trial(force: float) -> str:
        force = round(float(force), 6)
        if force not in done:
            done[force] = outcome(force)
            log(f"  {force:7.1f} N: {done[force]}")
        return done[force]

    grid = list(np.arange(low, high + 1e-9, coarse))
    if grid[-1] < high:
        grid.append(high)
    for force in grid:  # the map over the whole range
        trial(force)
    forces = sorted(done)
    first_fall = next((f for f in forces if done[f] == FELL), None)
    if first_fall is not None:
        below = [f for f in forces if f < first_fall]
        if below:  # refine the first edge on the fine grid
            for force in np.arange(below[-1] + fine, first_fall - 1e-9, fine):
                trial(force)
    forces = sorted(done)
    first_fall = next((f for f in forces if done[f] == FELL), None)
    survived = [f for f in forces if first_fall is None or f < first_fall]
    return RobustMaximum(survived[-1] if survived else None, first_fall,
                         [Trial(f, done[f]) for f in sorted(done)])


def push_outcome(scenario: Scenario, settle: float = 2.0) -> Callable[[float], str]:
    """``outcome(force)`` for a one-push scenario: its push scaled to ``force`` [N] (direction, point,
    start and duration kept), run until ``settle`` seconds after the push."""
    if len(scenario.pushes) != 1:
        raise ParameterError(f"{scenario.name}: the search needs a scenario with one push, it has {len(scenario.pushes)}")
    push = scenario.pushes[0]
    direction = np.asarray(push.force, float)
    if not np.linalg.norm(direction) > 0:
        raise ParameterError(f"{scenario.name}: the push has no force to scale")
    direction = direction / np.linalg.norm(direction)
    duration = push.start + push.duration + settle

    def outcome(force: float) -> str:
        trial = replace(scenario, pushes=(replace(push, force=tuple(force * direction)),), duration=duration)
        return outcome_of(run(trial).metrics)

    return outcome


#: [m] the corners' height difference above which a sole counts as rocked (``sole_tilt_m``): 1 mm,
#: 0.26° on HURON's 0.22 m sole (box soles read 0 when flat).
ROCKING_TILT = 1e-3


def outcome_of(metrics: dict) -> str:
    """How a run survived its push: FELL, STEPPED (a step taken), ROCKED (the contact CoP on a sole's
    front or back edge, or a sole tilted on the ground by more than ``ROCKING_TILT``) or FLAT."""
    if metrics["fell"]:
        return FELL
    if metrics.get("steps_taken"):
        return STEPPED
    rocked = metrics["cop_at_edge_s"] > 0 or (metrics.get("sole_tilt_m") or 0.0) > ROCKING_TILT
    return ROCKED if rocked else FLAT


__all__ = ["FELL", "FLAT", "ROCKED", "STEPPED", "RobustMaximum", "Trial", "outcome_of", "push_outcome",
           "robust_maximum"]
