"""What the simulated robot does differently from the controller's model (issue 13, item 3).

Every fault is applied to the simulator only, and each is off by default:

* model error, written into the simulator's copy of the URDF: ``mass_scale`` (every link's mass
  and inertia), ``link_mass_scale`` (named links, on top), ``com_offset`` (a named link's centre
  of mass moved by a vector in its frame [m]);
* ``ground_mu``: the ground's friction, apart from the μ the controller assumes;
* ``joint_damping`` [N m s/rad] and ``joint_friction`` [N m]: unmodelled joint losses,
  τ_applied = τ − b q̇ − f tanh(q̇ / 0.01);
* ``saturate``: the simulator clips the torques at the URDF's effort limits (pybullet would
  apply 1000 N m on a knee rated 100 N m);
* ``sensor_delay`` and ``control_delay`` [control steps]: the controller sees the state and
  sensors that many steps late; its torques reach the joints that many steps late;
* ``dropout``: (foot, start [s], duration [s], ``"freeze"`` | ``"zero"``): that foot's ankle
  sensor holds its last reading, or reads zero, for the window;
* ``seed``: the F/T noise's seed (the noise itself is the scenario's ``ft_noise``).
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field

import numpy as np

from ..errors import ParameterError

DROPOUT_MODES = ("freeze", "zero")
TIME_TOLERANCE = 1e-9  # [s], far below any time step and far above the rounding of n·dt


def in_window(t: float, start: float, duration: float) -> bool:
    """Whether the simulator's time t (n·dt) is in [start, start + duration), the window's ends
    taken to within :data:`TIME_TOLERANCE`: a window of T seconds from a step lasts T/dt steps
    whatever the rounding of start + T (1.0 + 0.1 and 0.2 + 0.1 round on either side of 1100 and
    300 steps of 1 ms; compared exactly, the thesis's 0.1 s push from 1 s acted for 101 steps)."""
    return start - TIME_TOLERANCE <= t < start + duration - TIME_TOLERANCE


@dataclass(frozen=True)
class Dropout:
    """A foot's ankle sensor out from ``start`` for ``duration`` [s]: frozen at its last reading or zero."""

    foot: str
    start: float
    duration: float
    mode: str = "freeze"

    def __post_init__(self) -> None:
        if not (math.isfinite(self.start) and self.start >= 0 and math.isfinite(self.duration) and self.duration > 0):
            raise ParameterError(f"dropout needs start >= 0 and duration > 0, got {self.start}, {self.duration}")
        if self.mode not in DROPOUT_MODES:
            raise ParameterError(f"dropout mode must be one of {DROPOUT_MODES}, got {self.mode!r}")

    def active(self, t: float) -> bool:
        return in_window(t, self.start, self.duration)


@dataclass(frozen=True)
class Faults:
    """The simulator-only faults of the module docstring; ``Faults()`` is the faithful simulator."""

    mass_scale: float = 1.0
    link_mass_scale: dict[str, float] = field(default_factory=dict)
    com_offset: dict[str, tuple[float, float, float]] = field(default_factory=dict)
    ground_mu: float | None = None
    joint_damping: float = 0.0
    joint_friction: float = 0.0
    saturate: bool = False
    sensor_delay: int = 0
    control_delay: int = 0
    dropout: tuple[Dropout, ...] = ()
    seed: int = 0

    def __post_init__(self) -> None:
        def positive(name, value):
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not (math.isfinite(value) and value > 0):
                raise ParameterError(f"faults: {name} must be a positive number, got {value!r}")

        def at_least_zero(name, value):
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not (math.isfinite(value) and value >= 0):
                raise ParameterError(f"faults: {name} must be a number >= 0, got {value!r}")

        positive("mass_scale", self.mass_scale)
        for link, scale in self.link_mass_scale.items():
            positive(f"link_mass_scale[{link!r}]", scale)
        for link, offset in self.com_offset.items():
            if np.shape(offset) != (3,) or not np.all(np.isfinite(np.asarray(offset, float))):
                raise ParameterError(f"faults: com_offset[{link!r}] must be 3 finite numbers [m], got {offset!r}")
        if self.ground_mu is not None:
            positive("ground_mu", self.ground_mu)
        at_least_zero("joint_damping", self.joint_damping)
        at_least_zero("joint_friction", self.joint_friction)
        for name in ("sensor_delay", "control_delay", "seed"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 0:
                raise ParameterError(f"faults: {name} must be a whole number >= 0, got {value!r}")
        if isinstance(self.dropout, Dropout) or not all(isinstance(d, Dropout) for d in self.dropout):
            raise ParameterError(f"faults: dropout must be a tuple of Dropout, got {self.dropout!r}")

    @property
    def changes_model(self) -> bool:
        return self.mass_scale != 1.0 or bool(self.link_mass_scale) or bool(self.com_offset)

    def apply_to_urdf(self, urdf_text: str) -> str:
        """The URDF with the masses, inertias and centres of mass of the model-error faults."""
        if not self.changes_model:
            return urdf_text
        root = ET.fromstring(urdf_text)
        links = {link.get("name"): link for link in root.findall("link")}
        unknown = sorted((set(self.link_mass_scale) | set(self.com_offset)) - set(links))
        if unknown:
            raise ParameterError(f"faults name links the robot does not have: {unknown}; links: {sorted(links)}")
        for name, link in links.items():
            inertial = link.find("inertial")
            if inertial is None:
                continue
            scale = self.mass_scale * self.link_mass_scale.get(name, 1.0)
            mass = inertial.find("mass")
            if mass is not None:
                mass.set("value", repr(float(mass.get("value")) * scale))
            inertia = inertial.find("inertia")
            if inertia is not None:
                for key in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz"):
                    if inertia.get(key) is not None:
                        inertia.set(key, repr(float(inertia.get(key)) * scale))
            if name in self.com_offset:
                origin = inertial.find("origin")
                if origin is None:
                    origin = ET.SubElement(inertial, "origin", {"xyz": "0 0 0", "rpy": "0 0 0"})
                xyz = np.array([float(x) for x in origin.get("xyz", "0 0 0").split()]) + np.asarray(self.com_offset[name])
                origin.set("xyz", " ".join(repr(float(x)) for x in xyz))
        return ET.tostring(root, encoding="unicode")

    def joint_losses(self, velocity: np.ndarray) -> np.ndarray:
        """The unmodelled joint torques [N m] at joint velocities ``velocity`` (subtracted from τ)."""
        return self.joint_damping * velocity + self.joint_friction * np.tanh(velocity / 0.01)
