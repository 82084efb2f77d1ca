"""Talos legs (PAL Robotics) from ``example-robot-data``: 12 DoF, about 48.7 kg.

The full Talos URDF is cut at ``torso_1_joint`` (everything above the pelvis
goes, as in example-robot-data's own ``talos_legs`` loader), mesh paths are
made absolute, and the result is written to a cache file so that Pinocchio and
pybullet load the same description. Nothing is downloaded: the meshes ship with
the ``example-robot-data`` wheel.

The ankle's collision mesh is replaced by a box of the sole rectangle, as
HURON's soles are boxes. The mesh is a low-resolution shell whose underside is
warped: its vertices within 0.2 mm of the lowest span only y -0.043 .. 0.044 m,
and it curves up 2 mm towards the rectangle's edges. A foot on it stood on a
few vertices and rolled onto the curve whenever the QP put the CoP near the
rectangle's edge (heels lifting 35 mm at 80 N forward with the contact CoP 4 mm
short of the edge), so the simulator's foot was not the foot the controller was
given. The visual mesh is kept.
"""

from __future__ import annotations

import os
import tempfile

from .description import FootDescription, RobotDescription, SoleRectangle
from .errors import RobotDescriptionError
from .urdf_tools import prune_subtree, replace_collision, resolve_packages

#: Sole rectangle: the ankle collision mesh's underside within 2 mm of its lowest point
#: (x -0.108 .. 0.097, y +-0.062 in the sole frame), rounded out to whole millimetres.
SOLE = SoleRectangle(front=0.10, back=0.11, half_width=0.062)
#: The sole frame's height below the ankle link (the URDF's ``leg_*_sole_fix_joint``).
SOLE_DEPTH = 0.107
#: Thickness of the box that replaces the ankle's collision mesh.
SOLE_THICKNESS = 0.03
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
    box = (SOLE.front + SOLE.back, 2.0 * SOLE.half_width, SOLE_THICKNESS)
    center = ((SOLE.front - SOLE.back) / 2.0, 0.0, -SOLE_DEPTH + SOLE_THICKNESS / 2.0)
    for side in ("left", "right"):
        text = replace_collision(text, f"leg_{side}_6_link", box, center)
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
