"""Linearised Coulomb friction of a point contact: a pyramid, and the bounds on its normal force."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from wbc.expression import RowBlock
from wbc.state import ModelState
from wbc.task import Constraint

if TYPE_CHECKING:  # pragma: no cover
    from .contact import PointContact


class FrictionPyramid(Constraint):
    """Four facets ±f_t1, ±f_t2 ≤ μ' f_n, and f_min ≤ f_n ≤ the contact's ``max_normal_force``.

    The force is in the contact frame (t1, t2, n), so the rows are constant.
    The thesis (Eq. 65 and below) writes |f_x| ≤ μ f_z, which is the *outer*
    pyramid (its facets touch the cone, its edges reach outside it, so a force
    may slip). By default this is the *inner* pyramid, μ' = μ/√2, whose edges
    lie on the cone: every force it admits is inside the true friction cone.
    Pass ``inner_pyramid=False`` to the contact for the thesis's form. The
    printed "0 ≤ μ f_z" is the unilateral condition f_z ≥ 0 (here f_z ≥ f_min ≥ 0).
    """

    inequality = True

    def __init__(self, contact: "PointContact") -> None:
        self.contact = contact
        self.name = f"friction:{contact.name}"
        self.blocks = (contact.block,)
        self.row_names = ["+t1", "-t1", "+t2", "-t2", "fn"]
        mu = contact.mu_facet
        self.rows = np.array([[1, 0, -mu], [-1, 0, -mu], [0, 1, -mu], [0, -1, -mu], [0, 0, 1.0]])
        self._written: tuple[RowBlock, float] | None = None

    def setup(self, rows: RowBlock) -> None:
        rows.A[self.contact.block][:] = self.rows
        rows.lower[:4] = -np.inf
        rows.upper[:4] = 0.0

    def write(self, state: ModelState, rows: RowBlock) -> None:
        bound = self.contact.max_normal_force
        if self._written is not None and self._written[0] is rows and self._written[1] == bound:
            return
        rows.lower[4] = min(self.contact.f_min, bound)
        rows.upper[4] = bound
        self._written = (rows, bound)
