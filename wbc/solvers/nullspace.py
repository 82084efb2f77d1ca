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

Computed in a basis rather than with n × n projectors: with Z_k an
orthonormal basis of the remaining freedom (N_k = Z_k Z_kᵀ),
(A_k N_{k−1})⁺ = Z_{k−1} (A_k Z_{k−1})⁺, and one SVD of the small A_k Z_{k−1}
gives both its pseudo-inverse and the next basis, Z_k = Z_{k−1} V_⊥. The hard
equalities give x_0 and Z_0 (QR), after the torques are substituted from the
equations of motion (:mod:`wbc.solvers.reduction`): the same steps on a
problem of 42 instead of 54 variables for HURON.
"""

from __future__ import annotations

import numpy as np

from ..errors import FormulationError, ParameterError
from ..formulation import Problem
from .base import Solution, Solver
from .cascade import affine_nullspace
from .reduction import TorqueElimination


class NullspaceSolver(Solver):
    """Strict priorities by null-space projection; equalities only.

    Args:
        rcond: relative singular-value cut-off of the pseudo-inverses.
        inequalities: ``"raise"`` if the problem holds inequality rows, or
            ``"ignore"`` to solve without them (the solution's
            :meth:`~wbc.solvers.base.Solution.violations` then tells which
            were violated, e.g. the friction pyramid).
        eliminate_torques: substitute τ from the equations of motion first
            (it only changes which solution is picked where no task or
            constraint decides: the least-norm one over (q̈, f) instead of (q̈, τ, f)).
    """

    def __init__(self, rcond: float = 1e-6, inequalities: str = "raise", on_failure: str = "raise",
                 tolerance: float = 1e-6, eliminate_torques: bool = True) -> None:
        super().__init__(on_failure, tolerance)
        self.eliminate_torques = eliminate_torques
        self._reduction = TorqueElimination()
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
        reduced = self._reduction.reduce(problem) if self.eliminate_torques else None
        target = problem if reduced is None else reduced
        x, Z = affine_nullspace(target.equalities.A, target.equalities.lower, self.rcond)
        stages = 1
        for level in target.levels:
            rows = level.equalities
            if not rows.rows or not Z.shape[1]:
                continue
            stages += 1
            sqrt_w = np.sqrt(rows.weights)
            A, b = rows.A * sqrt_w[:, None], rows.lower * sqrt_w
            AZ = A @ Z
            U, sigma, Vt = np.linalg.svd(AZ, full_matrices=AZ.shape[0] < AZ.shape[1])  # Vt square either way
            rank = int(np.sum(sigma > self.rcond * sigma[0])) if sigma.size and sigma[0] > 0 else 0
            x = x + Z @ (Vt[:rank].T @ ((U[:, :rank].T @ (b - A @ x)) / sigma[:rank]))
            Z = Z @ Vt[rank:].T
        if reduced is not None:
            x = self._reduction.expand(x)
        self._check_hard(problem, x, ["nullspace"], 0, inequalities=self.inequalities == "raise")
        return Solution(x, problem.layout, problem, True, ["nullspace"], [stages])
