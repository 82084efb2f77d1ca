"""The thesis's Chapter 5 experiments as scenarios (pushes 0.1 s long, at the
pelvis midline 0.1 m above the hip-pitch axis unless said, starting at 1 s), with its
Table 3 gains (:data:`THESIS`); the default standing controller beyond them
(``standing-*``); and Chapter 7's stepping recovery beyond the standing limits (``step-*``, on the
bent-knee HURON and the Talos legs; the README gives what each does today)."""

from __future__ import annotations

from wbc.sim import Push

from .controllers import StandingGains, SteppingGains
from .scenario import Scenario

#: The thesis's Table 3, which the Ch. 5 scenarios reproduce (a Scenario's default is the project's
#: strongest standing controller, :meth:`StandingGains.momentum_capture`).
THESIS = StandingGains()


def _push(force: float, start: float = 1.0, height: float = 0.1, lateral: float = 0.0) -> Push:
    return Push((force, lateral, 0.0), start=start, duration=0.1, height=height)


def _step(name: str, robot: str, pushes: tuple[Push, ...], description: str, duration: float = 4.0,
          stepping: SteppingGains | None = None) -> Scenario:
    return Scenario(name, robot=robot, controller="stepping", pushes=pushes, duration=duration,
                    description=description, stepping=stepping)


SCENARIOS: dict[str, Scenario] = {s.name: s for s in [
    Scenario("thesis-80N-approach1", approach=1, pushes=(_push(80),), duration=4.0, gains=THESIS,
             description="80 N x 0.1 s at 0.1 m above the hip, approach 1 (thesis Sec. 5.1, Fig. 19-23)"),
    Scenario("thesis-80N-approach2", approach=2, pushes=(_push(80),), duration=4.0, gains=THESIS,
             description="80 N x 0.1 s at 0.1 m above the hip, approach 2 (thesis Sec. 5.2, Fig. 24-29)"),
    Scenario("thesis-80N-0.2m", approach=2, pushes=(_push(80, height=0.2),), duration=4.0, gains=THESIS,
             description="80 N x 0.1 s at 0.2 m above the hip, approach 2 (thesis Fig. 30-32)"),
    Scenario("thesis-two-60N", approach=2, pushes=(_push(60, 1.0), _push(60, 2.0)), duration=5.0, gains=THESIS,
             description="two pushes of 60 N x 0.1 s, 1 s apart, approach 2 (thesis Fig. 33-35)"),
    Scenario("thesis-45N", approach=2, pushes=(_push(45),), duration=4.0, gains=THESIS,
             description="45 N x 0.1 s, approach 2 (thesis Sec. 5.3.1, Fig. 38)"),
    Scenario("thesis-45N-approach1", approach=1, pushes=(_push(45),), duration=4.0, gains=THESIS,
             description="45 N x 0.1 s, approach 1 (thesis Sec. 5.3.1)"),
    Scenario("thesis-45N-cprl", approach=1, pushes=(_push(45),), duration=4.0, gains=StandingGains.constant_power(),
             description="45 N x 0.1 s, approach 1, constant power reaching law with saturation (thesis Sec. 5.3.1)"),
    Scenario("thesis-45N-crl", approach=1, pushes=(_push(45),), duration=4.0, gains=StandingGains.constant_rate(),
             description="45 N x 0.1 s, approach 1, constant rate reaching law (thesis Sec. 5.3.1, Fig. 39)"),
    Scenario("thesis-45N-ag", approach=1, pushes=(_push(45),), duration=8.0, gains=StandingGains.abdallah_goswami(),
             description="45 N x 0.1 s, Abdallah-Goswami: reflex, then the static-torque recovery (thesis Sec. 5.3.1)"),
    Scenario("thesis-75N-ag", approach=1, pushes=(_push(75),), duration=8.0, gains=StandingGains.abdallah_goswami(),
             description="75 N x 0.1 s, Abdallah-Goswami: reflex, then the static-torque recovery (thesis Sec. 5.3.2)"),
    Scenario("thesis-75N", approach=2, pushes=(_push(75),), duration=4.0, gains=THESIS,
             description="75 N x 0.1 s, approach 2 (thesis Sec. 5.3.2, Fig. 40)"),
    Scenario("thesis-75N-approach1", approach=1, pushes=(_push(75),), duration=4.0, gains=THESIS,
             description="75 N x 0.1 s, approach 1 (thesis Sec. 5.3.2)"),
    Scenario("thesis-45N-lqr", controller="lqr", pushes=(_push(45),), duration=4.0,
             description="45 N x 0.1 s, joint-space LQR, no CoP control (thesis Sec. 5.3.1)"),
    Scenario("thesis-75N-lqr", controller="lqr", pushes=(_push(75),), duration=4.0,
             description="75 N x 0.1 s, joint-space LQR (the thesis's fails)"),
    Scenario("thesis-45N-stephens", controller="stephens", pushes=(_push(45),),
             duration=4.0, description="45 N x 0.1 s, Stephens's integral CoP control (thesis Sec. 5.3.1)"),
    Scenario("thesis-75N-stephens", controller="stephens", pushes=(_push(75),),
             duration=4.0, description="75 N x 0.1 s, Stephens's integral CoP control (the thesis's fails)"),
    Scenario("quiet-standing", approach=2, pushes=(), duration=3.0, gains=THESIS,
             description="no push: the controller must hold the robot still"),
    Scenario("standing-forward-170N", pushes=(_push(170),), duration=6.0,
             description="170 N forward, the default standing controller (momentum_capture()): the feet stay flat "
                         "(the thesis's approach 2 first falls at 112 N)"),
    Scenario("standing-left-60N", pushes=(_push(0, lateral=60),), duration=4.0,
             description="60 N to the left, the default standing controller: the far foot stays down (the thesis's lifts)"),
    _step("step-forward-150N", "huron_bent", (_push(150),),
          "150 N forward, bent-knee HURON (standing alone, Table 3, falls at 138 N): one step (thesis Ch. 7)"),
    _step("step-backward-100N", "huron_bent", (_push(-100),),
          "100 N backward, bent-knee HURON (standing alone, Table 3, falls at 77 N): steps back (thesis Ch. 7)"),
    _step("step-left-125N", "huron_bent", (_push(0, lateral=125),),
          "125 N to the left, bent-knee HURON: no step pays sideways, the standing controller keeps it"),
    _step("step-second-push", "huron_bent", (_push(150), _push(60, start=1.2)),
          "150 N forward, then 60 N more during the swing, bent-knee HURON: one step (it fell before the "
          "soles were held and the reach was 0.48 m; docs/stepping.md)"),
    _step("step-forward-225N", "huron_bent", (_push(225),),
          "225 N forward, bent-knee HURON, the stepping issue's goal: two steps, the first landing 10 cm short "
          "(every push to 224 N stands, 226 N falls; docs/stepping.md)"),
    _step("step-forward-200N-talos", "talos_legs", (_push(200),),
          "200 N forward, Talos legs (standing alone, Table 3, falls at 140 N): one step (thesis Ch. 7)", duration=6.0),
]}


def get(name: str) -> Scenario:
    from wbc.errors import ParameterError

    if name not in SCENARIOS:
        raise ParameterError(f"unknown scenario {name!r}; `wbc list` shows the {len(SCENARIOS)} known ones")
    return SCENARIOS[name]
