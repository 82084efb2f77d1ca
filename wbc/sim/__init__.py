"""Simulation: pybullet for the 3D robots, Pinocchio forward dynamics for the planar model."""

from .faults import Dropout, Faults
from .planar import PlanarSim
from .pybullet_sim import Push, PybulletSim, SensorWrench

__all__ = ["Dropout", "Faults", "PlanarSim", "Push", "PybulletSim", "SensorWrench"]
