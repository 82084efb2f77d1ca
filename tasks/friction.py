"""Linearised Coulomb friction: a pyramid per contact point."""

from __future__ import annotations

import numpy as np

from wbc.expression import Inequality
from wbc.state import ModelState
from wbc.task import Constraint, Contact


class FrictionPyramid(Constraint):
    """Per point: four facets ±f_t1, ±f_t2 ≤ μ' f_n, and f_n ≥ f_min.

    Tangents and normal come from the contact frame. The thesis (Eq. 65 and
    below) writes |f_x| ≤ μ f_z, which is the *outer* pyramid (its facets touch
    the cone, its edges reach outside it, so a corner force may slip). By
    default this is the *inner* pyramid, μ' = μ/√2, whose edges lie on the
    cone: every force it admits is inside the true friction cone. Pass
    ``inner=False`` for the thesis's form. The printed "0 ≤ μ f_z" is the
    unilateral condition f_z ≥ 0 (here f_z ≥ f_min ≥ 0).
    """

    def __init__(self, contact: Contact, inner: bool = True) -> None:
        self.contact = contact
        self.inner = inner
        self.name = f"friction:{contact.name}"
        self.mu_facet = contact.mu / np.sqrt(2.0) if inner else contact.mu
        k = len(contact.point_frames)
        self.row_names = [f"p{i}.{row}" for i in range(k) for row in ("+t1", "-t1", "+t2", "-t2", "fn>=fmin")]
        mu = self.mu_facet
        # rows in the contact frame (t1, t2, n): ±t1 − μ'n, ±t2 − μ'n, n
        self._local = np.array([[1, 0, -mu], [-1, 0, -mu], [0, 1, -mu], [0, -1, -mu], [0, 0, 1.0]])
        self._lower = np.tile([-np.inf] * 4 + [contact.f_min], k)
        self._upper = np.tile([0.0] * 4 + [np.inf], k)
        self._rows = np.zeros((5 * k, 3 * k))
        blocks = self._rows.reshape(k, 5, k, 3)  # a view: blocks[i, :, j, :] is point i's rows, point j's columns
        s0, s1, s2, s3 = blocks.strides
        self._diagonal = np.lib.stride_tricks.as_strided(blocks, (k, 5, 3), (s0 + s2, s1, s3))

    def facets(self, rotation: np.ndarray) -> np.ndarray:
        """The 5 x 3 rows of one point's pyramid, world axes, for a contact frame rotation."""
        return self._local @ rotation.T

    def compute(self, state: ModelState) -> Inequality:
        self._diagonal[...] = self.facets(self.contact.normal_rotation(state))  # same block for every point
        return Inequality({self.contact.block: self._rows}, self._lower, self._upper, self.row_names)
