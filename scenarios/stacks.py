"""Ready-made stacks that scenarios, the demo and the benchmark share."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from robots import Robot
from tasks import ComTask, PlanarContact, PostureTask, TorqueLimits
from wbc import PD, ModelState, Stack


@dataclass
class DoubleSupport:
    """HURON-style standing stack: two four-corner sole contacts (friction pyramid),
    torque limits, a CoM task (priority 1) and a posture task (priority 2)."""

    robot: Robot
    state: ModelState
    stack: Stack
    com: ComTask
    posture: PostureTask


def double_support(robot: Robot, com_gain: float = 40.0, posture_gain: float = 10.0, mu: float = 0.9,
                   posture_weight: float = 1e-2) -> DoubleSupport:
    state = ModelState(robot)
    q = robot.nominal_configuration()
    state.update(q, np.zeros(robot.nv))
    contacts = [PlanarContact(robot, side, mu=mu) for side in ("left", "right")]
    stack = Stack(robot, contacts)
    stack.add_constraint(TorqueLimits())
    com = stack.add(ComTask(PD(com_gain), state.com.copy()), priority=1)
    posture = stack.add(PostureTask(PD(posture_gain), q[robot.nq - robot.na :]), priority=2, weight=posture_weight)
    return DoubleSupport(robot, state, stack, com, posture)
