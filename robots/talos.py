"""Talos legs (PAL Robotics) from ``example-robot-data``: 12 DoF, about 48.7 kg.

The full Talos URDF is cut at ``torso_1_joint`` (everything above the pelvis
goes, as in example-robot-data's own ``talos_legs`` loader), mesh paths are
made absolute, and the result is written to a cache file so that Pinocchio and
pybullet load the same description. Nothing is downloaded: the meshes ship with
the ``example-robot-data`` wheel.
"""

from __future__ import annotations

import os
import tempfile

from .description import FootDescription, RobotDescription, SoleRectangle
from .errors import RobotDescriptionError
from .urdf_tools import prune_subtree, resolve_packages

#: Sole rectangle measured from the ankle collision mesh (x -0.116 .. 0.105, y +-0.067), kept 5 mm inside.
SOLE = SoleRectangle(front=0.10, back=0.11, half_width=0.062)
#: example-robot-data's "half sitting" leg posture.
HALF_SITTING = {"1": 0.0, "2": 0.0, "3": -0.411354, "4": 0.859395, "5": -0.448041, "6": -0.001708}


def _talos_urdf() -> str:
    try:
        import example_robot_data
    except ImportError as exc:  # pragma: no cover - a declared dependency
        raise RobotDescriptionError("Talos needs the example-robot-data package") from exc
    share = example_robot_data.getModelPath("talos_data/robots/talos_reduced.urdf")
    with open(os.path.join(share, "talos_data", "robots", "talos_reduced.urdf")) as f:
        text = prune_subtree(f.read(), "torso_1_joint")
    text = resolve_packages(text, {"example-robot-data": os.path.dirname(share)})
    cache = os.path.join(tempfile.gettempdir(), "wbc-robots")
    os.makedirs(cache, exist_ok=True)
    path = os.path.join(cache, "talos_legs.urdf")
    with open(path, "w") as f:
        f.write(text)
    return path


def talos_legs_description() -> RobotDescription:
    """Talos legs in example-robot-data's half-sitting posture."""
    posture = {f"leg_{side}_{i}_joint": a for side in ("left", "right") for i, a in HALF_SITTING.items()}
    return RobotDescription(
        name="talos_legs",
        urdf=_talos_urdf(),
        feet={
            "left": FootDescription("left_sole_link", SOLE, ft_frame="leg_left_6_link"),
            "right": FootDescription("right_sole_link", SOLE, ft_frame="leg_right_6_link"),
        },
        nominal_posture=posture,
        hip_pitch_joint="leg_left_3_joint",
    )
