"""Strict priorities as a cascade of QPs, and the weighted QP as its one-level case.

Level k solves, over x and slacks w_k of its inequality tasks,

    min  Σ w_i ‖A_i x − b_i‖² + ‖w_k‖² + ε‖x − x*_{k−1}‖²
    s.t. hard constraints,
         A_j x = A_j x*_j              for every higher level j (its optimum),
         l_j + w*_j ≤ C_j x ≤ u_j + w*_j  for every higher level j,
         l_k ≤ C_k x − w_k ≤ u_k.

The least-squares objective is strictly convex in (A_k x, w_k), so the level's
optimal task values are unique and pinning them is exact: no lower level can
change a higher level's residual (OpenSoT's iHQP, Kanoun et al. 2011). Each
level keeps its own persistent ProxQP workspace across control steps.

ε is relative to the level objective's scale (default 1e-8): it makes each
level strictly convex, keeps its solution bounded where the tasks leave
freedom, and biases the tasks by a negligible amount. It is not smaller
because quadprog (0.1.14) can cycle for ever on a level whose Hessian has
eigenvalues at ε = 1e-10 next to ones near 10 (seen on HURON after a 144 N
push; the same QP solves at once with ε = 1e-9). Because every level
carries the same ε whether or not lower levels exist, a level's solution does
not depend on the levels below it. The weighted QP regularises ε‖x‖².
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import lapack, solve_triangular

from ..errors import InfeasibleError, SolverError
from ..formulation import Problem, Rows, stack_rows
from .base import Solution, Solver, log
from .qp import make_backend
from .reduction import TorqueElimination


#: Slack on each inequality row, per unit of row norm and of ‖x*‖∞; far below
#: the tolerance the final solution is checked against.
FEASIBILITY_SLACK = 1e-9


def _row_norms(M: np.ndarray) -> np.ndarray:
    norms = np.linalg.norm(M, axis=1)
    norms[norms < 1e-12] = 1.0
    return norms


class LevelQP:
    """Builds and solves one level's QP on a back end."""

    def __init__(self, backend: str, eps_abs: float) -> None:
        self.backend = make_backend(backend, eps_abs)

    def solve(self, n: int, objective: Rows, soft: Rows, eq: Rows, ineq: Rows, regularization: float):
        ms = soft.rows
        nz = n + ms
        WA = objective.A * objective.weights[:, None]
        if ms:  # slack variables w for the soft inequality rows
            H = np.zeros((nz, nz))
            g = np.zeros(nz)
            H[:n, :n] = objective.A.T @ WA
            g[:n] = -WA.T @ objective.lower
            H.flat[n * (nz + 1) :: nz + 1] = soft.weights
            A = np.hstack([eq.A, np.zeros((eq.rows, ms))])
            C = np.block([[ineq.A, np.zeros((ineq.rows, ms))], [soft.A, -np.eye(ms)]])
            l = np.concatenate([ineq.lower, soft.lower])
            u = np.concatenate([ineq.upper, soft.upper])
        else:
            H = objective.A.T @ WA
            g = -WA.T @ objective.lower
            A, C, l, u = eq.A, ineq.A, ineq.lower, ineq.upper
        # ProxQP 0.8 misreports tiny-scale or badly scaled problems as primal
        # infeasible; unit-norm rows and a unit-scale objective avoid it and
        # change no minimiser. H is semi-definite, so its largest entry is on the diagonal.
        scale = 1.0 / max(float(H.diagonal().max(initial=0.0)), 1e-12)
        H = H * scale
        H.flat[: n * (nz + 1) : nz + 1] += regularization
        eq_norm = _row_norms(A)
        in_norm = _row_norms(C)
        result = self.backend.solve(H, g * scale, A / eq_norm[:, None], eq.lower / eq_norm,
                                    C / in_norm[:, None], l / in_norm, u / in_norm)
        return result, result.z[:n], result.z[n:]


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
                R = np.triu(factor[:m, :m])
                x = Q[:, :m] @ solve_triangular(R, b, trans="T", check_finite=False)
                return x, Q[:, m:]
    U, sigma, Vt = np.linalg.svd(A, full_matrices=True)
    rank = int(np.sum(sigma > rcond * max(sigma[0], 1.0))) if sigma.size else 0
    x = Vt[:rank].T @ ((U[:, :rank].T @ b) / sigma[:rank])
    return x, Vt[rank:].T


class HierarchicalQP(Solver):
    """Strict priorities over any number of levels, inequalities allowed at each.

    Equalities are never handed to the QP back end: the hard equalities and,
    after each level, the pinned task values are eliminated by a null-space
    basis (SVD, rank cut-off ``rcond``), so each level is a QP in the remaining
    freedom z (x = x* + Z z) with inequalities only, and z = 0 is feasible.
    Redundant or dependent rows therefore cost nothing and cannot make a level
    look infeasible.

    A level whose QP fails after a higher one was solved does not fail the
    step: the higher levels' optimum, which meets every hard constraint, is
    returned with ``unsolved_priority`` set and a warning logged (the levels
    below are left out for that step). DAQP reported a pinned level of HURON's
    standing stack infeasible after a 45 N backward push although z = 0 met
    every row (quadprog solved it; DAQP needed 1e-4 regularisation, and a
    retry at 1e-4 made a 60 N backward push fall that this rule survives);
    holding the previous step's solution instead, as before, let the robot fall.

    The default back end is DAQP (dual active set, with an iteration limit
    and cycling detection). On pinned levels the optimum sits on many active,
    nearly degenerate rows: there ProxQP 0.8 reports PRIMAL_INFEASIBLE although
    z = 0 is feasible (seen on HURON standing stacks), and quadprog 0.1.14,
    which has no iteration limit, looped for ever once (after a 144 N push on
    HURON), which no control loop can recover from. DAQP and quadprog agree to
    5e-8 N m on the torques of a pushed HURON run; DAQP costs about 10 % more.

    Args:
        backend: ``"daqp"``, ``"quadprog"``, ``"proxqp"`` (persistent dense
            workspaces, warm-started) or a qpsolvers solver name.
        regularization: ε, relative to each level objective's scale.
        eps_abs: back-end accuracy (ProxQP).
        rcond: relative singular-value cut-off of the null-space bases.
        eliminate_torques: substitute τ from the equations of motion before
            solving (:mod:`wbc.solvers.reduction`); τ is recovered exactly.
        on_failure, tolerance: see :class:`~wbc.solvers.base.Solver`.
    """

    def __init__(self, backend: str = "daqp", regularization: float = 1e-8, eps_abs: float = 1e-9,
                 rcond: float = 1e-9, eliminate_torques: bool = True, on_failure: str = "raise",
                 tolerance: float = 1e-6) -> None:
        super().__init__(on_failure, tolerance)
        self.eliminate_torques = eliminate_torques
        self._reduction = TorqueElimination()
        self.backend = backend
        self.regularization = regularization
        self.eps_abs = eps_abs
        self.rcond = rcond
        self._levels: list[LevelQP] = []

    def _level(self, k: int) -> LevelQP:
        while len(self._levels) <= k:
            self._levels.append(LevelQP(self.backend, self.eps_abs))
        return self._levels[k]

    def _solve(self, problem: Problem) -> Solution:
        reduced = self._reduction.reduce(problem) if self.eliminate_torques else None
        if reduced is not None:
            x, status, iterations, unsolved = self._cascade(reduced)
            x = self._reduction.expand(x)
        else:
            x, status, iterations, unsolved = self._cascade(problem)
        self._check_hard(problem, x, status, 0)
        return Solution(x, problem.layout, problem, True, status, iterations, unsolved_priority=unsolved)

    def _cascade(self, problem: Problem) -> tuple[np.ndarray, list[str], list[int], int | None]:
        """(x, status and iterations per level, the first unsolved priority or None)."""
        n = problem.n
        x, Z = affine_nullspace(problem.equalities.A, problem.equalities.lower, self.rcond)
        status, iterations, unsolved = [], [], None
        self._check_hard(problem, x, ["equalities"], 0, inequalities=False)
        ineq = problem.inequalities
        stages = [(lvl.priority, lvl.equalities, lvl.inequalities) for lvl in problem.levels]
        stages = stages or [(0, Rows.empty(n), Rows.empty(n))]
        for k, (priority, objective, soft) in enumerate(stages):
            last = k + 1 == len(stages)
            nz = Z.shape[1]
            if nz == 0:  # no freedom left: the higher levels decided everything
                status.append("no freedom")
                iterations.append(0)
                continue

            def reduced(rows: Rows, drop_fixed: bool = False) -> Rows:  # the rows in terms of z, x = x* + Z z
                # drop_fixed: an inequality set; from the second level on x* is feasible, so rows z
                # cannot move are dropped and round-off may not make z = 0 infeasible.
                AZ = rows.A @ Z
                Ax = rows.A @ x
                if drop_fixed and k > 0:
                    full = np.linalg.norm(rows.A, axis=1)
                    keep = np.linalg.norm(AZ, axis=1) > self.rcond * full
                    slack = FEASIBILITY_SLACK * full[keep] * (1.0 + np.abs(x).max())
                    lower = np.minimum((rows.lower - Ax)[keep], 0.0) - slack
                    upper = np.maximum((rows.upper - Ax)[keep], 0.0) + slack
                    return Rows(AZ[keep], lower, upper, [r for r, k in zip(rows.names, keep) if k])
                return Rows(AZ, rows.lower - Ax, rows.upper - Ax, rows.names, weights=rows.weights)

            result, z, w = self._level(k).solve(nz, reduced(objective), reduced(soft), Rows.empty(nz),
                                                reduced(ineq, True), self.regularization)
            status.append(result.status)
            iterations.append(result.iterations)
            candidate = x + Z @ z
            if not result.solved or not np.all(np.isfinite(candidate)):
                if k == 0:
                    self._raise_failure(problem, ineq, candidate, status, priority)
                log.warning("priority %s unsolved [%s]: keeping the levels above", priority, ",".join(status))
                unsolved = priority
                break
            x = candidate
            if last:
                continue
            ineq = stack_rows([ineq, Rows(soft.A, soft.lower + w, soft.upper + w, [f"fixed:{r}" for r in soft.names])], n)
            if objective.rows:
                _, N = affine_nullspace(objective.A @ Z, np.zeros(objective.rows), self.rcond)
                Z = Z @ N
        return x, status, iterations, unsolved

    def _raise_failure(self, problem, ineq, x, status, priority) -> None:
        if not np.all(np.isfinite(x)):
            raise SolverError(f"back end returned a non-finite solution at priority {priority} [{','.join(status)}]")
        fixed = Problem(problem.layout, problem.equalities, ineq, [])
        violated = fixed.violations(x, self.tolerance * (1.0 + float(np.max(np.abs(x), initial=0.0))))
        if violated:
            hard_only = all(not name.startswith("fixed:") for name, _ in violated)
            raise InfeasibleError(violated, 0 if hard_only else priority, ",".join(status))
        raise SolverError(f"back end did not converge at priority {priority} [{','.join(status)}]")


class WeightedQP(HierarchicalQP):
    """One weighted QP: every task of every priority in one objective, by weight.

    Args: as :class:`HierarchicalQP`, but the back end defaults to ``"proxqp"``
    and its accuracy to ``eps_abs = 1e-6`` on unit-norm rows (1 ProxQP
    iteration per warm-started control step instead of 3 at 1e-9; a friction
    facet is then met to 1e-6 N, a dynamics row to about 1e-6 × its norm).

    Priorities are ignored (give relative importance through weights); hard
    constraints stay hard. With ``backend="proxqp"`` a single ProxQP workspace
    is updated in place and warm-started each control step.
    """

    def __init__(self, backend: str = "proxqp", regularization: float = 1e-10, eps_abs: float = 1e-6,
                 eliminate_torques: bool = True, on_failure: str = "raise", tolerance: float = 1e-6) -> None:
        super().__init__(backend, regularization, eps_abs, eliminate_torques=eliminate_torques,
                         on_failure=on_failure, tolerance=tolerance)

    def _cascade(self, problem: Problem) -> tuple[np.ndarray, list[str], list[int], int | None]:
        n = problem.n
        objective, soft = problem.stacked()
        result, x, _ = self._level(0).solve(n, objective, soft, problem.equalities, problem.inequalities,
                                            self.regularization)
        status = [result.status]
        if not result.solved or not np.all(np.isfinite(x)):
            self._raise_failure(problem, problem.inequalities, x, status, 1)
        return x, status, [result.iterations], None
