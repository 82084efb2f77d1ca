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
equalities give x_0 and Z_0 (QR). The problem's variables are q̈ and the
contact forces, the torques being substituted from the equations of motion
(:mod:`wbc.layout`); without that the least-norm choice, where no task or
constraint decides, would be over (q̈, τ, f) instead of (q̈, f).
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import lapack

from ..errors import FormulationError, ParameterError
from ..problem import Problem
from .base import Solution, Solver


def affine_nullspace(A: np.ndarray, b: np.ndarray, rcond: float) -> tuple[np.ndarray, np.ndarray]:
    """Least-norm solution of A x = b and an orthonormal basis of null(A).

    A QR factorisation of Aᵀ (LAPACK, about 5× cheaper than an SVD here) when A
    has full row rank; an SVD with the relative cut-off ``rcond`` otherwise.
    """
    m, n = A.shape
    if m == 0:
        return np.zeros(n), np.eye(n)
    if m < n:
        factor, tau, _, info = lapack.dgeqrf(np.asfortranarray(A.T))
        diagonal = np.abs(np.diag(factor[:m, :m]))
        if info == 0 and diagonal.min() > rcond * max(diagonal.max(), 1.0) * 10:
            full = np.zeros((n, n), order="F")
            full[:, :m] = factor
            Q, _, info = lapack.dorgqr(full, tau)
            if info == 0:
                y, info = lapack.dtrtrs(factor[:m, :m], b, lower=0, trans=1)  # Rᵀ y = b
                if info == 0:
                    return Q[:, :m] @ y, Q[:, m:]
    U, sigma, Vt = np.linalg.svd(A, full_matrices=True)
    rank = int(np.sum(sigma > rcond * max(sigma[0], 1.0))) if sigma.size else 0
    x = Vt[:rank].T @ ((U[:, :rank].T @ b) / sigma[:rank])
    return x, Vt[rank:].T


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
                 tolerance: float = 1e-6, verify: bool = False) -> None:
        super().__init__(on_failure, tolerance, verify)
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
        x, Z = affine_nullspace(problem.equalities.A, problem.equalities.lower, self.rcond)
        self._check_hard(problem, x, ["nullspace"], 0, inequalities=False)
        stages = 1
        for level in problem.levels:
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
        return Solution(x, problem.tau(x), problem.layout, problem, True, ["nullspace"], [stages])
