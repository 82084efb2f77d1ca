"""The controllers a scenario can name: a registry of factories, open to users' own."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Callable

from robots import Robot
from wbc.controller import Controller
from wbc.errors import ParameterError

if TYPE_CHECKING:  # pragma: no cover
    from ..scenario import Scenario

Factory = Callable[["Scenario", Robot, float], Controller]


@dataclass(frozen=True)
class Registered:
    factory: Factory
    label: Callable[["Scenario"], str]


CONTROLLERS: dict[str, Registered] = {}


def register_controller(name: str, factory: Factory, label: Callable[["Scenario"], str] | str | None = None) -> None:
    """Make ``Scenario(controller=name)`` build ``factory(scenario, robot, control_period)``.

    ``label`` describes the controller in the run's summary line (a string, or a function of the scenario).
    """
    if not name or not isinstance(name, str):
        raise ParameterError(f"a controller needs a name, got {name!r}")
    text = label if label is not None else name
    CONTROLLERS[name] = Registered(factory, text if callable(text) else (lambda scenario, text=text: text))


def controller_names() -> tuple[str, ...]:
    return tuple(CONTROLLERS)


def build_controller(scenario: "Scenario", robot: Robot, dt: float) -> Controller:
    """The scenario's controller for ``robot`` at control period ``dt``."""
    entry = CONTROLLERS.get(scenario.controller)
    if entry is None:
        raise ParameterError(f"unknown controller {scenario.controller!r}; known: {', '.join(CONTROLLERS)}")
    return entry.factory(scenario, robot, dt)
