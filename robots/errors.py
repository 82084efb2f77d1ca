"""Errors raised while describing and loading robots.

The root of the project's exception hierarchy, :class:`WbcError`, lives here,
in the bottom layer, so that every package above can derive from it;
``wbc.errors`` re-exports it.
"""


class WbcError(Exception):
    """Root of every error this project raises on purpose."""


class RobotDescriptionError(WbcError, ValueError):
    """A robot description is inconsistent (unknown joint, bad sole, ...)."""


class UrdfError(RobotDescriptionError):
    """A URDF file is missing or does not parse."""

    def __init__(self, path: str, reason: str) -> None:
        super().__init__(f"cannot load URDF {path!r}: {reason}")
        self.path = path
        self.reason = reason


class FrameNotFoundError(WbcError, KeyError):
    """A frame named by a description or a task does not exist in the model."""

    def __init__(self, frame: str, robot: str) -> None:
        super().__init__(f"frame {frame!r} does not exist in robot {robot!r}")
        self.frame = frame
        self.robot = robot

    def __str__(self) -> str:
        return str(self.args[0])
