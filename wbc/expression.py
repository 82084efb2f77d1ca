"""Affine expressions over named blocks of decision variables.

The decision vector x is a stack of named blocks, e.g. ``qdd`` (nv joint
accelerations), ``tau`` (na actuated torques) and ``f:left`` (the stacked
contact-point forces of contact ``left``). Tasks and constraints never index
into x; they return an :class:`Affine` (``Σ_b A_b x_b`` compared with a
target) or an :class:`Inequality` keyed by block name, and the formulation
places the blocks.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping, Sequence

import numpy as np

from .errors import DimensionError, FormulationError


class VariableLayout:
    """Ordered named blocks of the decision vector."""

    def __init__(self, blocks: Sequence[tuple[str, int]]) -> None:
        self.slices: dict[str, slice] = {}
        start = 0
        for name, size in blocks:
            if name in self.slices:
                raise FormulationError(f"decision block {name!r} declared twice")
            if size < 0:
                raise FormulationError(f"decision block {name!r} has negative size {size}")
            self.slices[name] = slice(start, start + size)
            start += size
        self.size = start

    def __contains__(self, name: str) -> bool:
        return name in self.slices

    def slice(self, name: str) -> slice:
        try:
            return self.slices[name]
        except KeyError:
            raise FormulationError(f"unknown decision block {name!r}; blocks: {list(self.slices)}") from None

    def dim(self, name: str) -> int:
        s = self.slice(name)
        return s.stop - s.start

    def split(self, x: np.ndarray) -> dict[str, np.ndarray]:
        """View x as a dict of blocks."""
        return {name: x[s] for name, s in self.slices.items()}

    def __repr__(self) -> str:
        inner = ", ".join(f"{n}[{s.stop - s.start}]" for n, s in self.slices.items())
        return f"VariableLayout({inner})"


@dataclass
class Affine:
    """``Σ_b terms[b] @ x_b`` to be made equal to ``target`` (one name per row).

    For a task the residual is ``Σ_b terms[b] x_b − target``; for a constraint
    it must vanish.
    """

    terms: Mapping[str, np.ndarray]
    target: np.ndarray
    names: Sequence[str]

    def __post_init__(self) -> None:
        rows = len(self.names)
        if self.target.shape != (rows,):
            raise DimensionError(f"target has shape {self.target.shape} for {rows} named rows")

    @property
    def rows(self) -> int:
        return len(self.names)

    def dense(self, layout: VariableLayout) -> np.ndarray:
        """The full-width matrix of this expression."""
        out = np.zeros((self.rows, layout.size))
        place(out, self.terms, layout)
        return out


@dataclass
class Inequality:
    """``lower ≤ Σ_b terms[b] @ x_b ≤ upper`` row-wise (±inf for one-sided rows)."""

    terms: Mapping[str, np.ndarray]
    lower: np.ndarray
    upper: np.ndarray
    names: Sequence[str]

    def __post_init__(self) -> None:
        rows = len(self.names)
        if self.lower.shape != (rows,) or self.upper.shape != (rows,):
            raise DimensionError(
                f"bounds have shapes {self.lower.shape}, {self.upper.shape} for {rows} named rows"
            )

    @property
    def rows(self) -> int:
        return len(self.names)


def place(out: np.ndarray, terms: Mapping[str, np.ndarray], layout: VariableLayout) -> None:
    """Write each block matrix into its columns of ``out`` (rows already sliced).

    Raises :class:`DimensionError` when a block's shape does not match its rows and columns.
    """
    for block, matrix in terms.items():
        cols = layout.slice(block)
        if matrix.shape != (out.shape[0], cols.stop - cols.start):
            raise DimensionError(
                f"block {block!r} has shape {getattr(matrix, 'shape', None)}, expected "
                f"({out.shape[0]}, {cols.stop - cols.start}) from the rows and the layout"
            )
        out[:, cols] = matrix
