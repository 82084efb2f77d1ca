"""HURON (WPI), 12-DoF biped, described from ``shared/huron.md``."""

from __future__ import annotations

from ..description import FootDescription, RobotDescription, SoleRectangle
from .urdf import EFFORT_LIMITS, SOLE_BACK, SOLE_FRONT, SOLE_HALF_WIDTH, URDF_PATH

SOLE = SoleRectangle(front=SOLE_FRONT, back=SOLE_BACK, half_width=SOLE_HALF_WIDTH)

#: The HURON team's bent-knee stance, per leg (huron.md).
BENT_KNEE_STANCE = {"hip_pitch": -0.3207, "knee": 0.7572, "ankle_pitch": -0.4365}


def huron_description(bent_knees: bool = False, effort_limits: dict[str, float] | None = None) -> RobotDescription:
    """HURON's description.

    Args:
        bent_knees: nominal posture is the team's bent-knee stance instead of the
            thesis's upright home posture (all joints zero).
        effort_limits: per-joint overrides of :data:`robots.huron.urdf.EFFORT_LIMITS` [N m].
    """
    posture = {}
    if bent_knees:
        posture = {f"{p}_{j}": a for p in "lr" for j, a in BENT_KNEE_STANCE.items()}
    return RobotDescription(
        name="huron",
        urdf=URDF_PATH,
        feet={
            "left": FootDescription("l_sole", SOLE, ft_frame="l_ankle_ft"),
            "right": FootDescription("r_sole", SOLE, ft_frame="r_ankle_ft"),
        },
        nominal_posture=posture,
        effort_limits=dict(effort_limits or {}),
        hip_pitch_joint="l_hip_pitch",
    )


__all__ = ["huron_description", "EFFORT_LIMITS", "SOLE", "BENT_KNEE_STANCE"]
