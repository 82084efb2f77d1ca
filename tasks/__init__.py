"""The task and constraint library. Each term is a small object of the per-step state.

Depends on ``wbc`` (state, expressions, protocols) and ``robots``.
"""

from wbc.dynamics import DynamicsConstraint

from .contact import PlanarContact, PointContact, RigidContact
from .frame import FrameOrientationTask, FramePositionTask, FrameTask
from .friction import FrictionPyramid
from .hard import AsConstraint, AsTask
from .limits import JointPositionLimits, JointVelocityLimits, TorqueLimits
from .momentum import AngularMomentumTask, CentroidalMomentumTask, ComTask, LinearMomentumTask
from .posture import JointTrackingTask, PostureTask
from .regularization import ForceRegularizationTask, TorqueRegularizationTask
from .support import WeldedFootLimits
from .wrench_cone import WrenchCone

__all__ = [
    "AsConstraint", "AsTask", "DynamicsConstraint", "PlanarContact", "PointContact", "RigidContact", "FrameTask", "FramePositionTask",
    "FrameOrientationTask", "FrictionPyramid", "JointPositionLimits", "JointVelocityLimits", "TorqueLimits",
    "AngularMomentumTask", "CentroidalMomentumTask", "ComTask", "LinearMomentumTask", "JointTrackingTask",
    "PostureTask", "ForceRegularizationTask", "TorqueRegularizationTask", "WeldedFootLimits", "WrenchCone",
]
