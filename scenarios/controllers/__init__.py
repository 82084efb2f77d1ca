"""The thesis's reference controllers, built from ``tasks`` on the ``wbc`` core, and their registry.

``Scenario(controller=...)`` names one of :data:`CONTROLLERS`; a user adds their own with
:func:`register_controller`.
"""

from .lqr import JointSpaceLQR, LqrGains
from .registry import CONTROLLERS, build_controller, controller_names, register_controller
from .standing import StandingGains, StandingPushRecovery
from .stepping import STANDING_SOLVER, SteppingGains, SteppingRecovery


def _home(robot):
    """The home posture: the robot's nominal joints (HURON: all zero, the thesis's upright)."""
    return robot.nominal_configuration()[robot.nq - robot.na :]


def _momentum(scenario, robot, dt):
    return StandingPushRecovery(robot, scenario.approach, scenario.solver, scenario.standing_gains, scenario.mu,
                                home=_home(robot), dt=dt)


def _lqr(scenario, robot, dt, stephens=False):
    gains = scenario.lqr_gains or (LqrGains.stephens() if stephens else LqrGains())
    return JointSpaceLQR(robot, _home(robot), gains, cop_control=stephens, dt=dt)


def _momentum_label(scenario) -> str:
    return _standing_label(scenario.standing_gains, scenario.approach, scenario.solver)


def _stepping_label(scenario) -> str:
    gains = scenario.stepping or SteppingGains()
    return f"stepping, standing phases {_standing_label(gains.standing, scenario.approach, STANDING_SOLVER)}"


def _standing_label(g: StandingGains, approach: int, solver: str) -> str:
    """The standing controller's gains in words (the run's summary names its controller so)."""
    axes = [name for name, law in (("L_x", g.linear), ("L_y", g.lateral)) if law == "capture"]
    law = ", L_x damped" if g.linear == "damping" else ""
    if axes:
        law = f", {' and '.join(axes)} by the capture-point law{'s' if len(axes) > 1 else ''}"
        law += " with the angular momentum" if g.capture_momentum else ""
    feet = f", sole corners loaded to {100 * g.min_corner_load:g} % of the weight" if g.min_corner_load > 0 else ""
    feet += ", forces pulled to the last step's" if g.force_rate_weight > 0 else ""
    feet += f", weight estimated at {g.weight_estimate_hz:g} Hz" if g.weight_estimate_hz > 0 else ""
    approach = f"approach {approach}, " if g.uses_approach else ""
    return f"{approach}solver {solver}{law}{feet}"


register_controller("momentum", _momentum, _momentum_label)
register_controller("lqr", _lqr, "joint-space LQR")
register_controller("stephens", lambda s, r, dt: _lqr(s, r, dt, stephens=True), "Stephens integral CoP control")
register_controller("stepping", lambda s, r, dt: SteppingRecovery(r, s.stepping, s.approach, s.mu, dt),
                    _stepping_label)

__all__ = ["CONTROLLERS", "JointSpaceLQR", "LqrGains", "StandingGains", "StandingPushRecovery", "SteppingGains",
           "SteppingRecovery", "build_controller", "controller_names", "register_controller"]
