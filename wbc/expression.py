"""Named blocks of decision variables, the rows a term writes, and affine expressions.

The decision vector x is a stack of named blocks: ``qdd`` (nv joint
accelerations) and one block per contact (``f:left``: a 6-D wrench for a flat
sole, a 3-D force for a point). The torques are not decision variables: the
equations of motion define them, τ = T x + t, and a term that speaks of the
``tau`` block has it substituted when the stack is compiled
(:mod:`wbc.layout`). Tasks and constraints never index into x: each writes
its rows block by block into a :class:`RowBlock` of views, and
:meth:`~wbc.task.Term.compute` returns the same rows as an :class:`Affine` or
:class:`Inequality` for inspection.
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


class RowBlock:
    """The rows one term writes: a view per decision block, and its target or bounds.

    ``A[block]`` is an (m x dim) view into the stack's preallocated matrix;
    equality terms write ``target`` (m,), inequality terms ``lower`` and
    ``upper`` (m,; ±inf for one-sided rows). Entries a term never writes stay
    as set by its :meth:`~wbc.task.Term.setup` (zero otherwise).
    """

    __slots__ = ("A", "target", "lower", "upper")

    def __init__(self, A: dict[str, np.ndarray], target=None, lower=None, upper=None) -> None:
        self.A = A
        self.target = target
        self.lower = lower
        self.upper = upper

    @staticmethod
    def fresh(rows: int, dims: Mapping[str, int], inequality: bool) -> "RowBlock":
        """New zero buffers (for inspection, outside a compiled stack)."""
        A = {block: np.zeros((rows, dim)) for block, dim in dims.items()}
        if inequality:
            return RowBlock(A, lower=np.full(rows, -np.inf), upper=np.full(rows, np.inf))
        return RowBlock(A, target=np.zeros(rows))

    def expression(self, names: Sequence[str]) -> "Affine | Inequality":
        """Copies of the rows as an :class:`Affine` or :class:`Inequality`."""
        terms = {block: view.copy() for block, view in self.A.items()}
        if self.target is not None:
            return Affine(terms, self.target.copy(), list(names))
        return Inequality(terms, self.lower.copy(), self.upper.copy(), list(names))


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
