"""The thesis's reference controllers, built from ``tasks`` on the ``wbc`` core."""

from .standing import StandingGains, StandingPushRecovery

__all__ = ["StandingGains", "StandingPushRecovery"]
