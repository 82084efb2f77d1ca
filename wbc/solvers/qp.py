"""Dense QP back ends: a persistent ProxQP workspace and qpsolvers for comparison.

Every back end solves  min ½ zᵀHz + gᵀz  s.t.  A z = b,  l ≤ C z ≤ u.
"""

from __future__ import annotations

from ctypes import c_int
from dataclasses import dataclass

import numpy as np
import proxsuite

from ..errors import ParameterError, SolverError

_SOLVED = proxsuite.proxqp.QPSolverOutput.PROXQP_SOLVED
_STATUS = {value: name for name, value in proxsuite.proxqp.QPSolverOutput.__members__.items()}


@dataclass
class QPResult:
    z: np.ndarray
    solved: bool
    status: str
    iterations: int


class ProxQPWorkspace:
    """One ProxQP dense workspace, re-used across control steps.

    The first solve, or one whose dimensions changed, calls ``init``; every
    other solve calls ``update`` in place and warm-starts from the previous
    primal and dual solution (ProxQP's WARM_START_WITH_PREVIOUS_RESULT).
    """

    def __init__(self, eps_abs: float = 1e-9, max_iter: int = 1000) -> None:
        if not eps_abs > 0 or max_iter < 1:
            raise ParameterError(f"bad ProxQP settings eps_abs={eps_abs}, max_iter={max_iter}")
        self.eps_abs = eps_abs
        self.max_iter = max_iter
        self._qp = None
        self._dims: tuple[int, int, int] | None = None
        self.inits = 0
        self.updates = 0

    def solve(self, H, g, A, b, C, l, u) -> QPResult:
        dims = (H.shape[0], A.shape[0], C.shape[0])
        args = (H, g, A if dims[1] else None, b if dims[1] else None, C if dims[2] else None,
                l if dims[2] else None, u if dims[2] else None)
        if dims != self._dims:
            qp = proxsuite.proxqp.dense.QP(*dims)
            qp.settings.eps_abs = self.eps_abs
            qp.settings.eps_rel = 0.0
            qp.settings.max_iter = self.max_iter
            qp.settings.verbose = False
            qp.init(*args)
            qp.solve()
            # Only now: switching to warm start before a first solve crashes ProxQP 0.8.
            qp.settings.initial_guess = proxsuite.proxqp.InitialGuess.WARM_START_WITH_PREVIOUS_RESULT
            self._qp, self._dims = qp, dims
            self.inits += 1
        else:
            self._qp.update(*args, update_preconditioner=False)
            self._qp.solve()
            self.updates += 1
        info = self._qp.results.info
        status = info.status
        return QPResult(self._qp.results.x.copy(), status == _SOLVED, _STATUS.get(status, str(status)), info.iter)


class QuadprogBackend:
    """Goldfarb–Idnani dual active set (the ``quadprog`` package), exact and robust
    on small dense problems. It needs a positive-definite H: callers regularise."""

    def __init__(self) -> None:
        import quadprog

        self._solve = quadprog.solve_qp

    def solve(self, H, g, A, b, C, l, u) -> QPResult:
        n = H.shape[0]
        hi, lo = np.isfinite(u), np.isfinite(l)
        G = np.vstack([A, -C[hi], C[lo]]).T
        h = np.concatenate([b, -u[hi], l[lo]])
        if not h.size:  # unconstrained
            return QPResult(np.linalg.solve(H, -g), True, "QUADPROG_SOLVED", 0)
        try:
            z = self._solve(H, -g, G, h, A.shape[0])[0]
        except ValueError as exc:  # quadprog raises ValueError("constraints are inconsistent, no solution")
            return QPResult(np.full(n, np.nan) if "inconsistent" not in str(exc) else np.zeros(n), False, str(exc), -1)
        return QPResult(z, True, "QUADPROG_SOLVED", -1)


class DaqpBackend:
    """DAQP (Arnström et al.), a dual active-set method with an iteration limit and
    cycling detection: on a degenerate level it reports a failure instead of
    looping. Two-sided rows are passed as such; equality rows are marked
    immutable (DAQP's sense 5); infinite bounds become ±1e30, DAQP's infinity."""

    EQUALITY = 5
    INFINITY = 1e30

    def __init__(self, iteration_limit: int = 2000) -> None:
        import daqp

        self._solve = daqp.solve
        self.iteration_limit = iteration_limit

    def solve(self, H, g, A, b, C, l, u) -> QPResult:
        n = H.shape[0]
        M = np.vstack([A, C]) if A.size else C
        if not M.shape[0]:
            return QPResult(np.linalg.solve(H, -g), True, "DAQP_UNCONSTRAINED", 0)
        upper = np.minimum(np.concatenate([b, u]), self.INFINITY)
        lower = np.maximum(np.concatenate([b, l]), -self.INFINITY)
        sense = np.zeros(M.shape[0], dtype=c_int)
        sense[: A.shape[0]] = self.EQUALITY
        x, _, exitflag, info = self._solve(np.ascontiguousarray(H), np.asarray(g, float), np.ascontiguousarray(M),
                                           upper, lower, sense, iter_limit=self.iteration_limit)
        solved = exitflag >= 1
        # on failure z = 0 (the caller's point so far), so that the caller can name the rows it violates
        z = np.asarray(x, float) if solved else np.zeros(n)
        return QPResult(z, solved, _DAQP_STATUS.get(exitflag, f"DAQP_EXIT_{exitflag}"), int(info["iterations"]))


_DAQP_STATUS = {1: "DAQP_SOLVED", 2: "DAQP_SOFT_SOLVED", -1: "DAQP_INFEASIBLE", -2: "DAQP_CYCLING",
                -3: "DAQP_UNBOUNDED", -4: "DAQP_ITERATION_LIMIT", -5: "DAQP_NONCONVEX",
                -6: "DAQP_OVERDETERMINED_INITIAL_SET"}


class QpsolversBackend:
    """Any solver known to ``qpsolvers`` (fresh problem every call, for comparison)."""

    def __init__(self, solver: str) -> None:
        import qpsolvers

        if solver not in qpsolvers.available_solvers:
            raise ParameterError(f"qpsolvers back end {solver!r} is not installed; available: {qpsolvers.available_solvers}")
        self.solver = solver

    def solve(self, H, g, A, b, C, l, u) -> QPResult:
        import qpsolvers

        hi = np.isfinite(u)
        lo = np.isfinite(l)
        G = np.vstack([C[hi], -C[lo]])
        h = np.concatenate([u[hi], -l[lo]])
        problem = qpsolvers.Problem(H, g, G if G.size else None, h if G.size else None,
                                    A if A.size else None, b if A.size else None)
        try:
            solution = qpsolvers.solve_problem(problem, solver=self.solver)
        except Exception as exc:  # back ends raise their own types
            raise SolverError(f"{self.solver} failed: {exc}") from exc
        found = solution.x is not None and bool(solution.found)
        z = solution.x if solution.x is not None else np.full(H.shape[0], np.nan)
        return QPResult(np.asarray(z, float), found, "solved" if found else "failed", -1)


def make_backend(name: str, eps_abs: float = 1e-9):
    """``"proxqp"`` (persistent, warm-started), ``"quadprog"``, ``"daqp"`` or any qpsolvers solver name."""
    if name == "proxqp":
        return ProxQPWorkspace(eps_abs)
    if name == "quadprog":
        return QuadprogBackend()
    if name == "daqp":
        return DaqpBackend()
    return QpsolversBackend(name)
