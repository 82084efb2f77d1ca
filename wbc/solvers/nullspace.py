"""The thesis's acceleration-level null-space projection, for equality-only stacks.

Level by level (hard equalities first, then priority 1, 2, ...), with the
stacked, weighted rows (A_k, b_k) of the level and N_0 = I:

    x_k = x_{k−1} + (A_k N_{k−1})⁺ (b_k − A_k x_{k−1})
    N_k = N_{k−1} − (A_k N_{k−1})⁺ (A_k N_{k−1})

For two levels, a main task J and a joint-space task q̈ = φ_N, this is exactly
the thesis's Eq. 50/54, q̈ = J⁺(ẍ_r − J̇q̇) + (I − J⁺J) φ_N, with Eq. 43 (the
momentum tasks stacked under one pseudo-inverse) as the first level:
(I − J⁺J) is symmetric idempotent, so ((I − J⁺J))⁺ = I − J⁺J and
(I − J⁺J) J⁺ = 0. Pseudo-inverses are Moore–Penrose with a relative
singular-value cut-off ``rcond`` (singular directions, e.g. straight knees,
are dropped instead of amplified).
"""

from __future__ import annotations

import numpy as np

from ..errors import FormulationError, ParameterError
from ..formulation import Problem
from .base import Solution, Solver


class NullspaceSolver(Solver):
    """Strict priorities by null-space projection; equalities only.

    Args:
        rcond: relative singular-value cut-off of the pseudo-inverses.
        inequalities: ``"raise"`` if the problem holds inequality rows, or
            ``"ignore"`` to solve without them (the solution's
            :meth:`~wbc.solvers.base.Solution.violations` then tells which
            were violated, e.g. the friction pyramid).
    """

    def __init__(self, rcond: float = 1e-6, inequalities: str = "raise", on_failure: str = "raise",
                 tolerance: float = 1e-6) -> None:
        super().__init__(on_failure, tolerance)
        if inequalities not in ("raise", "ignore"):
            raise ParameterError(f"inequalities must be 'raise' or 'ignore', got {inequalities!r}")
        if not 0 < rcond < 1:
            raise ParameterError(f"rcond must be in (0, 1), got {rcond}")
        self.rcond = rcond
        self.inequalities = inequalities

    def _solve(self, problem: Problem) -> Solution:
        if self.inequalities == "raise":
            names = problem.inequalities.names + [n for lvl in problem.levels for n in lvl.inequalities.names]
            if names:
                raise FormulationError(
                    f"the null-space solver takes equality-only stacks; inequality rows: {names[:6]}"
                    f"{' ...' if len(names) > 6 else ''} (pass inequalities='ignore' to drop them)"
                )
        n = problem.n
        x = np.zeros(n)
        N = np.eye(n)
        stages = [(problem.equalities.A, problem.equalities.lower)]
        for level in problem.levels:
            rows = level.equalities
            sqrt_w = np.sqrt(rows.weights)
            stages.append((rows.A * sqrt_w[:, None], rows.lower * sqrt_w))
        for A, b in stages:
            if not A.shape[0]:
                continue
            AN = A @ N
            AN_pinv = np.linalg.pinv(AN, rcond=self.rcond)
            x = x + AN_pinv @ (b - A @ x)
            N = N - AN_pinv @ AN
        self._check_hard(problem, x, ["nullspace"], 0, inequalities=self.inequalities == "raise")
        return Solution(x, problem.layout, problem, True, ["nullspace"], [len(stages)])
