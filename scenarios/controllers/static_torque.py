"""Abdallah and Goswami's recovery phase (thesis Sec. 5.3): move to a statically
stable posture by driving the static joint torques G(q) to zero,
q̈ = −k(q̇ + J⁻¹G) with Ġ = J q̇ (a Newton flow on G).

With both feet down the robot moves along the free motion of
:mod:`wbc.linearization` (the motions that keep the soles still): G becomes
its generalized gravity g = Nᵀ G(q), N the home basis projected on the
motions that keep the soles still at q, and J = ∂g/∂z is taken at the home
posture by central differences (the thesis evaluates J at q). A fixed-base
model has N = I.
"""

from __future__ import annotations

import numpy as np

from robots import Robot
from wbc import ModelState
from wbc.linearization import free_motion_derivative, linearize_standing


class StaticTorqueDescent:
    """The velocity reference q̇_ref = −N J⁻¹ g(q) of the recovery phase."""

    def __init__(self, robot: Robot, q_home: np.ndarray, eps: float = 1e-6) -> None:
        self.robot = robot
        self.N0 = linearize_standing(robot, q_home).N
        scratch, zero = ModelState(robot), np.zeros(robot.nv)
        self.J = free_motion_derivative(robot.model, q_home, self.N0,
                                        lambda q: self._gravity(scratch.update(q, zero))[1], eps)

    def _gravity(self, state: ModelState) -> tuple[np.ndarray, np.ndarray]:
        """(N, Nᵀ G(q)) at the state's configuration."""
        N = self.N0
        if self.robot.floating_base:
            J = np.vstack([state.frame(foot.sole_frame).jacobian for foot in self.robot.feet.values()])
            N = N - np.linalg.pinv(J) @ (J @ N)
        return N, N.T @ state.gravity

    def velocity(self, state: ModelState) -> np.ndarray:
        """q̇_ref (nv): the Newton step towards zero static torque at the state's configuration."""
        N, g = self._gravity(state)
        return -N @ np.linalg.solve(self.J, g)
