"""The thesis's reference controllers, built from ``tasks`` on the ``wbc`` core."""

from .lqr import JointSpaceLQR, LqrGains
from .standing import StandingGains, StandingPushRecovery

__all__ = ["JointSpaceLQR", "LqrGains", "StandingGains", "StandingPushRecovery"]
