"""Dense QP back ends, each a persistent workspace re-used across control steps.

Every back end solves  min ½ zᵀHz + gᵀz  s.t.  lower ≤ K z ≤ upper, where the
rows marked ``EQUALITY`` in ``sense`` are equalities (lower = upper). ``K`` is
the stack's own preallocated buffer: the DAQP back end reads it in place.
"""

from __future__ import annotations

from ctypes import c_int
from dataclasses import dataclass

import numpy as np
import proxsuite

from ..errors import ParameterError, SolverError

EQUALITY = 5  # DAQP's sense of an equality row (0: an inequality)
INFINITY = 1e30  # DAQP's "no bound"

_SOLVED = proxsuite.proxqp.QPSolverOutput.PROXQP_SOLVED
_STATUS = {value: name for name, value in proxsuite.proxqp.QPSolverOutput.__members__.items()}


@dataclass(slots=True)
class QPResult:
    z: np.ndarray
    solved: bool
    status: str
    iterations: int


def sense_vector(equalities: np.ndarray) -> np.ndarray:
    """DAQP's sense array from a boolean mask of equality rows."""
    return np.where(equalities, EQUALITY, 0).astype(c_int)


class DaqpBackend:
    """DAQP (Arnström et al.), a dual active-set method with an iteration limit and
    cycling detection: on a degenerate problem it reports a failure instead of
    looping. One ``daqp.Model`` workspace is set up once per problem size and
    sense, then ``update``d in place and warm-started from the previous active
    set every control step; after a failure the next solve starts cold. DAQP
    eliminates the equality rows itself before the active-set iterations
    (``eq_reduction`` on: a warm HURON standing solve takes 19 µs instead of 27).
    Linearly dependent equality rows are accepted when they are consistent
    (pinned priority levels often are dependent)."""

    def __init__(self, iteration_limit: int = 2000) -> None:
        import daqp

        self._daqp = daqp
        self.iteration_limit = iteration_limit
        self._model = None
        self._sense: np.ndarray | None = None  # the sense array and shape the workspace was set up for
        self._shape: tuple = ()
        self.setups = 0
        self.updates = 0

    def reset(self) -> None:
        """Forget the workspace: the next solve sets one up (a new layout)."""
        self._sense = None

    def solve(self, H, g, K, lower, upper, sense) -> QPResult:
        m, n = K.shape
        if not m:
            return QPResult(np.linalg.solve(H, -g), True, "DAQP_UNCONSTRAINED", 0)
        fresh = sense is not self._sense or K.shape != self._shape  # callers never modify a sense array
        if fresh:
            self._upper, self._lower = np.empty(m), np.empty(m)
        np.minimum(upper, INFINITY, out=self._upper)  # ±inf bounds as DAQP's own infinity
        np.maximum(lower, -INFINITY, out=self._lower)
        if fresh:
            model = self._daqp.Model()
            model.settings = {"iter_limit": self.iteration_limit, "eq_reduction": 1}
            exitflag, _ = model.setup(H, g, K, self._upper, self._lower, sense)
            self.setups += 1
            if exitflag < 0:
                return QPResult(np.zeros(n), False, _status(exitflag), 0)
            self._model, self._sense, self._shape = model, sense, K.shape
        else:
            self._model.update(H, g, K, self._upper, self._lower)
            self.updates += 1
        x, _, exitflag, info = self._model.solve()
        if exitflag < 1:
            self._sense = None  # start cold next time
            # z = 0 (the caller's point so far), so that the caller can name the rows it violates
            return QPResult(np.zeros(n), False, _status(exitflag), info["iterations"])
        return QPResult(x, True, _status(exitflag), info["iterations"])


def _status(exitflag: int) -> str:
    return _DAQP_STATUS.get(exitflag) or f"DAQP_EXIT_{exitflag}"


_DAQP_STATUS = {1: "DAQP_SOLVED", 2: "DAQP_SOFT_SOLVED", -1: "DAQP_INFEASIBLE", -2: "DAQP_CYCLING",
                -3: "DAQP_UNBOUNDED", -4: "DAQP_ITERATION_LIMIT", -5: "DAQP_NONCONVEX",
                -6: "DAQP_OVERDETERMINED_INITIAL_SET"}


def _split(K, lower, upper, sense):
    """Equality rows (A, b) and inequality rows (C, l, u), as copies."""
    eq = sense == EQUALITY
    return K[eq], lower[eq], K[~eq], lower[~eq], upper[~eq]


def _row_norms(M: np.ndarray) -> np.ndarray:
    norms = np.linalg.norm(M, axis=1)
    norms[norms < 1e-12] = 1.0
    return norms


class ProxQPWorkspace:
    """One ProxQP dense workspace, re-used across control steps.

    The first solve, or one whose dimensions changed, calls ``init``; every
    other solve calls ``update`` in place (preconditioner kept) and warm-starts
    from the previous primal and dual solution. ProxQP 0.8 misreports tiny or
    badly scaled problems as primal infeasible, so rows are normalised and the
    objective brought to unit scale (no minimiser changes). Warm-started from a
    distant solution it also reported PRIMAL_INFEASIBLE on feasible problems
    (HURON standing stacks at random velocities, torques not eliminated: 9 of 300
    and up to 191 of 300 with larger velocities; a cold start solved all), so a
    failed warm-started solve is retried once cold before it is reported.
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
        self.cold_retries = 0

    def reset(self) -> None:
        """Forget the workspace: the next solve calls ``init`` (a new layout, a new preconditioner)."""
        self._dims = None

    def solve(self, H, g, K, lower, upper, sense) -> QPResult:
        A, b, C, l, u = _split(K, lower, upper, sense)
        scale = 1.0 / max(float(H.diagonal().max(initial=0.0)), 1e-12)
        eq_norm, in_norm = _row_norms(A), _row_norms(C)
        dims = (H.shape[0], A.shape[0], C.shape[0])
        args = (H * scale, g * scale, A / eq_norm[:, None] if dims[1] else None, b / eq_norm if dims[1] else None,
                C / in_norm[:, None] if dims[2] else None, l / in_norm if dims[2] else None,
                u / in_norm if dims[2] else None)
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
            if self._qp.results.info.status != _SOLVED:
                self.cold_retries += 1
                self._qp.settings.initial_guess = proxsuite.proxqp.InitialGuess.NO_INITIAL_GUESS
                self._qp.solve()
                self._qp.settings.initial_guess = proxsuite.proxqp.InitialGuess.WARM_START_WITH_PREVIOUS_RESULT
        info = self._qp.results.info
        status = info.status
        return QPResult(self._qp.results.x.copy(), status == _SOLVED, _STATUS.get(status, str(status)), info.iter)


class QuadprogBackend:
    """Goldfarb–Idnani dual active set (the ``quadprog`` package), exact and robust
    on small dense problems. It needs a positive-definite H: callers regularise."""

    def __init__(self) -> None:
        import quadprog

        self._solve = quadprog.solve_qp

    def reset(self) -> None:
        """Nothing persists between solves."""

    def solve(self, H, g, K, lower, upper, sense) -> QPResult:
        A, b, C, l, u = _split(K, lower, upper, sense)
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


class QpsolversBackend:
    """Any solver known to ``qpsolvers`` (fresh problem every call, for comparison)."""

    def __init__(self, solver: str) -> None:
        import qpsolvers

        if solver not in qpsolvers.available_solvers:
            raise ParameterError(f"qpsolvers back end {solver!r} is not installed; available: {qpsolvers.available_solvers}")
        self.solver = solver

    def reset(self) -> None:
        """Nothing persists between solves."""

    def solve(self, H, g, K, lower, upper, sense) -> QPResult:
        import qpsolvers

        A, b, C, l, u = _split(K, lower, upper, sense)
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
    """``"daqp"`` (persistent, warm-started), ``"proxqp"`` (persistent, warm-started),
    ``"quadprog"`` or any qpsolvers solver name; ``"qpsolvers:NAME"`` goes through qpsolvers
    even for a solver with a back end of its own here (to compare the two)."""
    if name.startswith("qpsolvers:"):
        return QpsolversBackend(name.split(":", 1)[1])
    if name == "daqp":
        return DaqpBackend()
    if name == "proxqp":
        return ProxQPWorkspace(eps_abs)
    if name == "quadprog":
        return QuadprogBackend()
    return QpsolversBackend(name)
