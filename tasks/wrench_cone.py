"""The contact wrench cone of a rectangular sole, and corner forces for a wrench.

Caron, Pham and Nakamura (2015), "Stability of surface contacts for humanoid
robots: closed-form formulae of the contact wrench cone for rectangular
support areas": with the rectangle's half-lengths X (along x) and Y (along y),
a friction pyramid |f_x|, |f_y| ≤ μ f_z at each corner and the wrench
(f, τ) taken about the rectangle's centre in the sole frame, the wrenches the
four corners can produce are exactly those with

    |f_x| ≤ μ f_z,   |f_y| ≤ μ f_z,   |τ_x| ≤ Y f_z,   |τ_y| ≤ X f_z,
    τ_min ≤ τ_z ≤ τ_max,
    τ_min = −μ(X + Y) f_z + |Y f_x − μ τ_x| + |X f_y − μ τ_y|,
    τ_max = +μ(X + Y) f_z − |Y f_x + μ τ_x| − |X f_y + μ τ_y|,

16 linear rows once the absolute values are expanded (f_z ≥ 0 follows). The
thesis writes its contacts as corner forces (Eq. 65); this is the same set of
wrenches with 6 variables instead of 12. A minimum corner force f_min shifts
the cone by the wrench of four corners at f_min: every wrench admitted then has
corner forces of at least f_min in their pyramids, but not every such wrench
is admitted (the shifted cone gives the f_min part no friction), so with
f_min > 0 the rows are a slightly conservative inner approximation; exact at
f_min = 0, the default. The test suite checks both by linear programming.
"""

from __future__ import annotations

from functools import lru_cache
from typing import TYPE_CHECKING

import numpy as np

from robots.description import SoleRectangle
from wbc.expression import RowBlock
from wbc.state import ModelState
from wbc.task import Constraint

if TYPE_CHECKING:  # pragma: no cover
    from .contact import PlanarContact


def cone_rows(sole: SoleRectangle, mu: float) -> tuple[np.ndarray, list[str]]:
    """The 16 rows C (16 x 6) with C w ≤ 0 for a wrench w = [f, τ] about the sole-frame origin."""
    X, Y = (sole.front + sole.back) / 2.0, sole.half_width
    rows, names = [], []
    for s, sign in ((1, "+"), (-1, "-")):
        rows += [[s, 0, -mu, 0, 0, 0], [0, s, -mu, 0, 0, 0], [0, 0, -Y, s, 0, 0], [0, 0, -X, 0, s, 0]]
        names += [f"{sign}fx<=mu*fz", f"{sign}fy<=mu*fz", f"{sign}tx<=Y*fz", f"{sign}ty<=X*fz"]
    for s1, a in ((1, "+"), (-1, "-")):
        for s2, b in ((1, "+"), (-1, "-")):
            rows.append([s1 * Y, s2 * X, -mu * (X + Y), -s1 * mu, -s2 * mu, -1.0])
            names.append(f"tz>=min{a}{b}")
            rows.append([s1 * Y, s2 * X, -mu * (X + Y), s1 * mu, s2 * mu, 1.0])
            names.append(f"tz<=max{a}{b}")
    centre = sole.centre
    to_centre = np.eye(6)  # τ_centre = τ_origin − c × f
    to_centre[3:, :3] = -_skew(centre)
    return np.array(rows, float) @ to_centre, names


def _skew(v: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def corner_generator(corners: np.ndarray) -> np.ndarray:
    """G (6 x 3k): the wrench about the origin of forces at the corners, w = G [f_0; f_1; ...]."""
    G = np.zeros((6, 3 * len(corners)))
    for i, p in enumerate(corners):
        G[:3, 3 * i : 3 * i + 3] = np.eye(3)
        G[3:, 3 * i : 3 * i + 3] = _skew(p)
    return G


def least_norm_corner_map(corners: np.ndarray) -> np.ndarray:
    """G⁺ (3k x 6): the corner forces of least norm that produce a wrench. ‖G⁺ w‖² is the
    corner formulation's force regularisation ‖f‖² at its optimum for that wrench. (Computed once
    per set of corners: the stepping controller builds its stacks' contacts in the control loop.)"""
    return _least_norm(tuple(map(tuple, np.asarray(corners, float).tolist()))).copy()


@lru_cache(maxsize=64)
def _least_norm(corners: tuple) -> np.ndarray:
    return np.linalg.pinv(corner_generator(np.array(corners)))


def corner_distribution(sole: SoleRectangle, wrench: np.ndarray) -> np.ndarray:
    """Corner forces (4 x 3, sole frame, the order of :meth:`SoleRectangle.corners`) that produce ``wrench``.

    Normal forces by bilinear interpolation of the centre of pressure (all ≥ 0
    when it is in the sole), tangential forces in proportion to them, and a
    tangential twist about the centre for the remaining yaw torque. Exact for
    every wrench with its CoP in the sole; for display and metrics (the QP's
    variable is the wrench).
    """
    X, Y = (sole.front + sole.back) / 2.0, sole.half_width
    centre = sole.centre
    f = np.asarray(wrench[:3], float)
    tau = np.asarray(wrench[3:], float) - np.cross(centre, f)
    out = np.zeros((4, 3))
    if f[2] <= 0.0:
        return out
    px = np.clip(-tau[1] / f[2], -X, X)
    py = np.clip(tau[0] / f[2], -Y, Y)
    signs = np.array([[1.0, 1.0], [1.0, -1.0], [-1.0, -1.0], [-1.0, 1.0]])
    share = 0.25 * (1.0 + signs[:, 0] * px / X) * (1.0 + signs[:, 1] * py / Y)
    out[:, 2] = share * f[2]
    out[:, :2] = share[:, None] * f[:2]
    twist = (tau[2] - (f[1] * px - f[0] * py)) / (4.0 * (X * X + Y * Y))
    relative = signs * [X, Y]
    out[:, 0] -= twist * relative[:, 1]
    out[:, 1] += twist * relative[:, 0]
    return out


class WrenchCone(Constraint):
    """The sole's contact wrench cone, and the bounds on its normal force.

    Rows: the 16 cone rows (corner pyramids with μ' = μ/√2, the inner pyramid,
    by default; the thesis's |f_x| ≤ μ f_z with ``inner_pyramid=False``), each
    corner at least ``f_min`` (see the module docstring); then ``fz``:
    4 f_min ≤ f_z ≤ the contact's ``max_normal_force`` (lowered by contact
    transitions, which also lower the corners' minimum so that the bounds stay
    consistent).
    """

    inequality = True

    def __init__(self, contact: "PlanarContact") -> None:
        self.contact = contact
        self.name = f"friction:{contact.name}"
        self.blocks = (contact.block,)
        self.C, names = cone_rows(contact.sole, contact.mu_facet)
        self.row_names = names + ["fz"]
        minimum = np.zeros(6)  # the wrench of four corners at unit normal force
        minimum[2] = 4.0
        minimum[3:] = np.cross(contact.corners.sum(axis=0) / 4.0, [0.0, 0.0, 4.0])
        self._unit_minimum = self.C @ minimum
        self._written: tuple[RowBlock, float] | None = None  # the rows last written and their bound

    def setup(self, rows: RowBlock) -> None:
        A = rows.A[self.contact.block]
        A[:16] = self.C
        A[16, 2] = 1.0
        rows.lower[:16] = -np.inf

    def write(self, state: ModelState, rows: RowBlock) -> None:
        bound = self.contact.max_normal_force
        if self._written is not None and self._written[0] is rows and self._written[1] == bound:
            return  # the bounds change only while the contact ramps
        f_min = min(self.contact.f_min, bound / 4.0)
        rows.upper[:16] = f_min * self._unit_minimum
        rows.lower[16] = 4.0 * f_min
        rows.upper[16] = bound
        self._written = (rows, bound)
