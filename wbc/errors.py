"""The project's typed errors. Every error derives from :class:`WbcError`."""

from __future__ import annotations

from typing import Sequence

from robots.errors import FrameNotFoundError, RobotDescriptionError, UrdfError, WbcError


class StateError(WbcError, ValueError):
    """A robot state is unusable: wrong size, NaN or infinite entries, bad quaternion."""


class DimensionError(WbcError, ValueError):
    """Matrices or vectors handed to the framework have mismatched dimensions."""


class ParameterError(WbcError, ValueError):
    """A gain or option is out of its valid range."""


class FormulationError(WbcError, ValueError):
    """A stack of tasks and constraints cannot be formulated (unknown block, duplicate name...)."""


class SolverError(WbcError, RuntimeError):
    """A QP solver failed for a reason other than infeasibility."""


class InfeasibleError(SolverError):
    """The constraints of a problem could not all be met.

    Attributes:
        violated: names of the constraint rows violated at the solver's best
            point, worst first, with their violations.
        level: priority level at which the failure happened (0: hard constraints).
    """

    def __init__(self, violated: Sequence[tuple[str, float]], level: int = 0, status: str = "") -> None:
        self.violated = list(violated)
        self.level = level
        self.status = status
        shown = ", ".join(f"{name} (by {amount:.3g})" for name, amount in self.violated[:8])
        more = f" and {len(self.violated) - 8} more" if len(self.violated) > 8 else ""
        where = "hard constraints" if level == 0 else f"priority level {level}"
        super().__init__(f"infeasible {where} [{status}]: could not meet {shown or 'unknown rows'}{more}")


__all__ = [
    "WbcError", "RobotDescriptionError", "UrdfError", "FrameNotFoundError", "StateError",
    "DimensionError", "ParameterError", "FormulationError", "SolverError", "InfeasibleError",
]
