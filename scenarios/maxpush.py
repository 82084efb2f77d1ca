"""The largest push a controller survives (thesis Sec. 5.3: 117 N for its approach 2).

Bisection on the magnitude of a one-push scenario's force (direction, point,
start and duration kept): a trial survives when the run ends without a fall.
Each trial runs until ``settle`` seconds after the push ends, which is where
falls show (the robot either tips within about a second or recovers).
Survival is assumed monotonic in the force; the trials are all reported so
that a non-monotonic bracket can be seen.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from wbc.errors import ParameterError

from .scenario import Scenario, run


@dataclass
class MaxPushResult:
    """``survived``: largest force magnitude that did not fall [N] (None if even
    ``low`` fell); ``fell``: smallest that fell (None if even ``high`` survived);
    ``trials``: (force, fell) in the order they were run."""

    scenario: str
    survived: float | None
    fell: float | None
    trials: list[tuple[float, bool]] = field(default_factory=list)


def largest_push(scenario: Scenario, low: float = 40.0, high: float = 200.0, tolerance: float = 2.0,
                 settle: float = 2.0, log=print) -> MaxPushResult:
    """Bisect the push magnitude of ``scenario`` in [low, high] to within ``tolerance`` [N]."""
    if len(scenario.pushes) != 1:
        raise ParameterError(f"{scenario.name}: the search needs a scenario with one push, it has {len(scenario.pushes)}")
    if not 0 < low < high or not tolerance > 0:
        raise ParameterError(f"need 0 < low < high and tolerance > 0, got low={low}, high={high}, tolerance={tolerance}")
    push = scenario.pushes[0]
    direction = np.asarray(push.force, float)
    if not np.linalg.norm(direction) > 0:
        raise ParameterError(f"{scenario.name}: the push has no force to scale")
    direction = direction / np.linalg.norm(direction)
    duration = push.start + push.duration + settle
    result = MaxPushResult(scenario.name, None, None)

    def falls(force: float) -> bool:
        trial = replace(scenario, pushes=(replace(push, force=tuple(force * direction)),), duration=duration)
        fell = bool(run(trial).metrics["fell"])
        result.trials.append((force, fell))
        log(f"  {force:7.1f} N: {'fell' if fell else 'recovered'}")
        return fell

    if falls(low):
        result.fell = low
        return result
    if not falls(high):
        result.survived = high
        return result
    while high - low > tolerance:
        middle = 0.5 * (low + high)
        if falls(middle):
            high = middle
        else:
            low = middle
    result.survived, result.fell = low, high
    return result


__all__ = ["MaxPushResult", "largest_push"]
