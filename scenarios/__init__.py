"""Scenarios, the way a user writes them, and the ``wbc`` command line.

The top layer: depends on ``tasks``, ``wbc`` and ``robots``; nothing imports it.
"""

from wbc.sim import Dropout, Faults, Push

from .scenario import RunResult, Scenario, run

__all__ = ["Dropout", "Faults", "Push", "RunResult", "Scenario", "run"]
