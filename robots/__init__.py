"""Robot descriptions and their loaders. Depends on nothing else of this project.

>>> from robots import load
>>> huron = load("huron")          # floating-base Pinocchio model + feet, sensors, posture
>>> talos = load("talos_legs")
>>> planar = load("huron_sagittal")

Any other URDF biped: write a :class:`RobotDescription` and call :func:`load_robot`.
"""

from __future__ import annotations

from typing import Callable

from .description import FootDescription, Robot, RobotDescription, SoleRectangle, load_robot
from .errors import FrameNotFoundError, RobotDescriptionError, UrdfError, WbcError
from .huron import huron_description
from .sagittal import sagittal_robot
from .talos import talos_legs_description

_LOADERS: dict[str, Callable[..., Robot]] = {
    "huron": lambda with_geometry=False, **kw: load_robot(huron_description(**kw), with_geometry),
    "huron_bent": lambda with_geometry=False, **kw: load_robot(huron_description(bent_knees=True, **kw), with_geometry),
    "talos_legs": lambda with_geometry=False: load_robot(talos_legs_description(), with_geometry),
    "huron_sagittal": lambda with_geometry=False, **kw: sagittal_robot(**kw),
}


_PLANAR = {"huron_sagittal"}


def floating_base(name: str) -> bool:
    """Whether the known robot ``name`` has a free-flyer base (all but the thesis's planar model)."""
    if name not in _LOADERS:
        raise RobotDescriptionError(f"unknown robot {name!r}; known robots: {', '.join(available())}")
    return name not in _PLANAR


def available() -> list[str]:
    """Names accepted by :func:`load`."""
    return sorted(_LOADERS)


def load(name: str, with_geometry: bool = False, **options) -> Robot:
    """Load a known robot by name; ``options`` go to its description function."""
    if name not in _LOADERS:
        raise RobotDescriptionError(f"unknown robot {name!r}; known robots: {', '.join(available())}")
    return _LOADERS[name](with_geometry=with_geometry, **options)


__all__ = [
    "FootDescription", "Robot", "RobotDescription", "SoleRectangle", "load_robot", "load", "available", "floating_base",
    "FrameNotFoundError", "RobotDescriptionError", "UrdfError", "WbcError",
]
