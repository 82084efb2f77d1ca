"""Ready-made stacks that scenarios, the demo and the benchmark share."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from robots import Robot
from tasks import ComTask, ForceRegularizationTask, PlanarContact, PostureTask, TorqueLimits
from wbc import PD, ModelState, Stack
from wbc.errors import ParameterError


@dataclass
class DoubleSupport:
    """HURON-style standing stack: two sole contacts (wrench cone), torque limits, a CoM
    task, a posture task and a force regularisation per sole."""

    robot: Robot
    state: ModelState
    stack: Stack
    com: ComTask
    posture: PostureTask
    posture_weight: float


def double_support(robot: Robot, com_gain: float = 40.0, posture_gain: float = 10.0, mu: float = 0.9,
                   posture_weight: float = 1e-2, force_weight: float = 1e-5, levels: int = 2) -> DoubleSupport:
    """The stack at ``levels`` priorities: 2, the CoM above the posture and the force regularisation
    (which the weighted solver weighs 1, ``posture_weight`` and ``force_weight``); 3, the force
    regularisation on a third level of its own."""
    if levels not in (2, 3):
        raise ParameterError(f"levels must be 2 or 3, got {levels}")
    state = ModelState(robot)
    q = robot.nominal_configuration()
    state.update(q, np.zeros(robot.nv))
    contacts = [PlanarContact(robot, side, mu=mu) for side in ("left", "right")]
    stack = Stack(robot, contacts)
    stack.add_constraint(TorqueLimits())
    com = stack.add(ComTask(PD(com_gain), state.com.copy()), priority=1)
    posture = stack.add(PostureTask(PD(posture_gain), q[robot.nq - robot.na :]), priority=2, weight=posture_weight)
    for contact in contacts:
        stack.add(ForceRegularizationTask(contact.name), priority=levels, weight=force_weight)
    return DoubleSupport(robot, state, stack, com, posture, posture_weight)
