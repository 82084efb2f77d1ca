"""Strict priorities as a cascade of QPs, and the weighted QP.

Level k solves, over x (and slacks w_k of its inequality tasks),

    min  Σ w_i ‖A_i x − b_i‖² + ‖w_k‖² + ε‖x − x*_{k−1}‖²
    s.t. hard constraints,
         A_j x = A_j x*_j              for every higher level j (its optimum),
         l_j + w*_j ≤ C_j x ≤ u_j + w*_j  for every higher level j,
         l_k ≤ C_k x − w_k ≤ u_k.

The least-squares objective is strictly convex in (A_k x, w_k), so the level's
optimal task values are unique and pinning them is exact: no lower level can
change a higher level's residual (OpenSoT's iHQP, Kanoun et al. 2011). The
pinned rows are handed to the back end as equalities, also when they depend on
one another or on the hard equalities (DAQP accepts consistent dependent
equalities; a second posture level pins more rows than there are degrees of
freedom left), so no null-space basis is computed: each level costs one warm
QP on the stack's own buffers. Each level keeps its own persistent back-end
workspace across control steps.

ε is relative to the level objective's scale (default 1e-8): it makes each
level strictly convex, keeps its solution bounded where the tasks leave
freedom (the force distribution between the feet, where no task decides), and
biases the tasks by a negligible amount. It is not smaller because quadprog
(0.1.14) cycled for ever on a level whose Hessian had eigenvalues at 1e-10
next to ones near 10 (HURON after a 144 N push), nor larger because at 1e-6
HURON's steady CoM offset after the 80 N push grew from 0.11 to 0.19 mm and its
recovery time moved by 2 %. Because every level carries the same ε whether or
not lower levels exist, a level's solution does not depend on the levels
below it. The weighted QP regularises ε‖x‖².
"""

from __future__ import annotations

import math
from collections import defaultdict

import numpy as np

from ..errors import InfeasibleError, SolverError
from ..problem import Level, Problem, Rows
from .base import Solution, Solver, log
from .qp import make_backend, sense_vector


class _Objective:
    """½‖A x − b‖²_W + ½ ε s ‖x − x_prev‖²_R as (H, g) in preallocated arrays: s the largest
    diagonal entry of AᵀWA, so that ε is relative, and R the problem's metric (the identity on
    q̈, a sole's least-norm corner forces on its wrench)."""

    def __init__(self, rows: Rows, metric: np.ndarray) -> None:
        n = metric.shape[0]
        self.rows = rows
        self.metric = metric
        self.minus_w = -rows.weights[:, None]  # the layout's weights are fixed
        self.WA = np.empty((rows.rows, n))
        self.H = np.empty((n, n))
        self.g = np.empty(n)
        self.scaled = np.empty((n, n))
        self.diagonal = self.H.reshape(-1)[:: n + 1]

    def compute(self, eps: float, x_prev: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        A = self.rows.A
        if not A.shape[0]:
            np.multiply(self.metric, eps, out=self.H)
            self.g[:] = 0.0 if x_prev is None else -self.H @ x_prev
            return self.H, self.g
        np.multiply(A, self.minus_w, out=self.WA)  # −W A
        np.matmul(self.WA.T, self.rows.lower, out=self.g)  # −Aᵀ W b
        np.matmul(A.T, self.WA, out=self.H)  # −Aᵀ W A
        reg = -eps * max(-self.diagonal.min(), 1e-12)
        np.multiply(self.metric, reg, out=self.scaled)
        np.add(self.H, self.scaled, out=self.H)  # −(AᵀWA + ε s R)
        np.negative(self.H, out=self.H)
        if x_prev is not None:
            self.g += self.scaled @ x_prev
        return self.H, self.g


class _Slacked:
    """The QP over (x, w) with a slack w per soft row: l ≤ S x − w ≤ u, ‖w‖²_W added; its matrices
    kept from one control step to the next, allocated again when a size or the hard rows' sense
    array changes (a new sense array is what tells the back end to set its workspace up again; with
    a fresh one every step, as before, DAQP was set up cold every step a soft row existed)."""

    def __init__(self) -> None:
        self._shape: tuple = ()
        self._sense_of: np.ndarray | None = None

    def __call__(self, H: np.ndarray, g: np.ndarray, K: np.ndarray, lower: np.ndarray, upper: np.ndarray,
                 sense: np.ndarray, soft: Rows):
        n, m, ms = H.shape[0], K.shape[0], soft.rows
        if self._shape != (n, m, ms) or self._sense_of is not sense:
            self._shape, self._sense_of = (n, m, ms), sense
            self.H, self.g = np.zeros((n + ms, n + ms)), np.zeros(n + ms)
            self.K = np.zeros((m + ms, n + ms))
            self.K[m:, n:] = -np.eye(ms)
            self.lower, self.upper = np.empty(m + ms), np.empty(m + ms)
            self.sense = np.concatenate([sense, np.zeros(ms, dtype=sense.dtype)])
            self._slack_weights = self.H.reshape(-1)[n * (n + ms + 1)::n + ms + 1]  # a view: the slacks' diagonal
        self.H[:n, :n] = H
        self._slack_weights[:] = soft.weights
        self.g[:n] = g
        self.K[:m, :n] = K
        self.K[m:, :n] = soft.A
        self.lower[:m], self.lower[m:] = lower, soft.lower
        self.upper[:m], self.upper[m:] = upper, soft.upper
        return self.H, self.g, self.K, self.lower, self.upper, self.sense


class _WeightedStep:
    """One weighted QP per control step: every task row in the objective (by weight), the rows given
    as hard kept hard (the first ``n_eq`` of them equalities), the soft rows given slacked; its
    objective, slack matrices and back-end workspace set up again only when the layout changes."""

    def __init__(self, backend) -> None:
        self.backend = backend
        self.version: int | None = None

    def solve(self, problem: Problem, hard: Rows, n_eq: int, soft: Rows, regularization: float):
        """The back end's result and x, or None for x if the QP failed."""
        if problem.version != self.version:
            self.version = problem.version
            self.objective = _Objective(problem.objective, problem.metric)
            self.sense = sense_vector(np.arange(hard.rows) < n_eq)
            self.slacked = _Slacked()
            self.backend.reset()
        H, g = self.objective.compute(regularization)
        K, lower, upper, sense = hard.A, hard.lower, hard.upper, self.sense
        if soft.rows:
            H, g, K, lower, upper, sense = self.slacked(H, g, K, lower, upper, sense, soft)
        result = self.backend.solve(H, g, K, lower, upper, sense)
        x = result.z[: problem.n]
        return result, (x if result.solved and math.isfinite(x @ x) else None)


NOT_CONVERGED = ("MAX_ITER", "ITERATION_LIMIT", "CYCLING")  # back-end statuses that say nothing of feasibility
RELAX_WEIGHT = 1e4  # a relaxed hard inequality's violation, relative to the largest task weight


class HierarchicalQP(Solver):
    """Strict priorities over any number of levels, inequalities allowed at each.

    It offers the ``on_failure="relax"`` and ``"release"`` fallbacks (:meth:`_relax`, :meth:`_release`),
    and so does :class:`WeightedQP`.

    A level whose QP fails after a higher one was solved does not fail the
    step: the higher levels' optimum, which meets every hard constraint, is
    returned with ``unsolved_priority`` set and a warning logged (the levels
    below are left out for that step). DAQP once reported a pinned level of
    HURON's standing stack infeasible after a 45 N backward push although the
    level above's optimum met every row; holding the previous step's solution
    instead, as before, let the robot fall.

    The default back end is DAQP (dual active set, with an iteration limit
    and cycling detection; persistent and warm-started per level). ProxQP 0.8
    reported pinned, nearly degenerate levels PRIMAL_INFEASIBLE, and quadprog
    0.1.14, which has no iteration limit, looped for ever once (after a 144 N
    push on HURON); both stay selectable.

    A level that can meet all its targets (the usual case of a momentum level
    with freedom to spare) needs no QP of its own: its optimal task values are
    then exactly its targets, the only optimum there is. With ``shortcut`` on,
    a level that met every target (to ``met_tolerance``, relative) at the last
    step has its targets pinned directly and the next level is solved at once;
    if that QP is infeasible (the targets cannot all be met any more) the level
    is solved as usual and ``shortcut_misses`` counts it. Strict priorities are
    kept either way; the status of a level skipped so reads ``"met"``.

    Args:
        backend: ``"daqp"``, ``"quadprog"``, ``"proxqp"`` or a qpsolvers solver name.
        regularization: ε, relative to each level objective's scale.
        eps_abs: back-end accuracy (ProxQP; as :class:`WeightedQP`'s: at 1e-9, with its relative
            accuracy off, ProxQP took some 1300 iterations on a cascade level of HURON standing still,
            past its 1000, and 4 at 1e-6).
        on_failure, tolerance, verify: see :class:`~wbc.solvers.base.Solver`.
        shortcut, met_tolerance: see above.
    """

    def __init__(self, backend: str = "daqp", regularization: float = 1e-8, eps_abs: float = 1e-6,
                 on_failure: str = "raise", tolerance: float = 1e-6, verify: bool = False,
                 shortcut: bool = True, met_tolerance: float = 1e-3) -> None:
        super().__init__(on_failure, tolerance, verify)
        self.backend = backend
        self.regularization = regularization
        self.eps_abs = eps_abs
        self.shortcut = shortcut
        self.met_tolerance = met_tolerance
        self.shortcut_misses = 0
        self._backends: list = []
        self._slacked: defaultdict[int, _Slacked] = defaultdict(_Slacked)  # per level: the slack QP's matrices
        self._version: int | None = None
        self._fallbacks: dict[str, _WeightedStep] = {}  # per fallback policy, its QP, made at its first use

    def _level(self, k: int):
        while len(self._backends) <= k:
            self._backends.append(make_backend(self.backend, self.eps_abs))
        return self._backends[k]

    def _prepare(self, problem: Problem, stages: list[Level]) -> None:
        """Buffers of this problem's structure: the hard rows followed by every pinned level."""
        if problem.version == self._version:
            return
        self._version = problem.version
        for backend in self._backends:
            backend.reset()
        hard, n = problem.hard, problem.n
        pinned = [lvl.equalities.rows + lvl.inequalities.rows for lvl in stages[:-1]]
        m = hard.rows + sum(pinned)
        self._K = np.zeros((m, n))
        self._lower, self._upper = np.zeros(m), np.zeros(m)
        equality = np.zeros(m, bool)
        equality[: problem.n_eq] = True
        self._ends = [hard.rows]
        for lvl in stages[:-1]:
            start = self._ends[-1]
            equality[start : start + lvl.equalities.rows] = True
            self._ends.append(start + lvl.equalities.rows + lvl.inequalities.rows)
        self._senses = [sense_vector(equality[:end]) for end in self._ends]
        self._objectives = [_Objective(lvl.equalities, problem.metric) for lvl in stages]
        self._met = [False] * len(stages)

    def _solve(self, problem: Problem) -> Solution:
        stages = [lvl for lvl in problem.levels if lvl.equalities.rows or lvl.inequalities.rows]
        stages = stages or [Level(0, Rows.empty(problem.n), Rows.empty(problem.n))]
        self._prepare(problem, stages)
        hard = problem.hard
        if len(stages) > 1:
            self._K[: hard.rows] = hard.A
            self._lower[: hard.rows] = hard.lower
            self._upper[: hard.rows] = hard.upper
        x, status, iterations, unsolved = None, [], [], None
        k, last = 0, len(stages) - 1
        while k <= last:
            level = stages[k]
            if self.shortcut and k < last and self._met[k]:
                # Last step this level met every target: pin them and go straight to the next level.
                self._pin(level, None, None, self._ends[k])
                result = self._qp(problem, k + 1, stages[k + 1], x)
                if result is not None:
                    x = result.z[: problem.n]
                    status += ["met", result.status]
                    iterations += [0, result.iterations]
                    self._after(stages, k + 1, x, result)
                    k += 2
                    continue
                self.shortcut_misses += 1
                self._met[k] = False
            result = self._qp(problem, k, level, x)
            if result is None:
                status.append(self._status)
                iterations.append(self._iterations)
                if k == 0:
                    self._raise_failure(problem, status, level.priority)
                log.warning("priority %s unsolved [%s]: keeping the levels above", level.priority, ",".join(status))
                unsolved = level.priority
                break
            x = result.z[: problem.n]
            status.append(result.status)
            iterations.append(result.iterations)
            self._after(stages, k, x, result)
            k += 1
        return Solution(x, problem.tau(x), problem.layout, problem, True, status, iterations, unsolved_priority=unsolved)

    def _qp(self, problem: Problem, k: int, level: Level, x_prev: np.ndarray | None):
        """Level k's QP over the hard rows and the pinned rows of the levels above; None if it failed."""
        end = self._ends[k]
        if k == 0:
            K, lower, upper = problem.hard.A, problem.hard.lower, problem.hard.upper
        else:
            K, lower, upper = self._K[:end], self._lower[:end], self._upper[:end]
        H, g = self._objectives[k].compute(self.regularization, x_prev)
        soft, sense = level.inequalities, self._senses[k]
        if soft.rows:
            H, g, K, lower, upper, sense = self._slacked[k](H, g, K, lower, upper, sense, soft)
        result = self._level(k).solve(H, g, K, lower, upper, sense)
        z = result.z[: problem.n]
        if not result.solved or not math.isfinite(z @ z):
            self._status, self._iterations = result.status, result.iterations
            return None
        return result

    def _after(self, stages: list[Level], k: int, x: np.ndarray, result) -> None:
        """Pin level k's optimum for the levels below, and note whether it met every target."""
        level = stages[k]
        if k + 1 < len(stages):
            self._pin(level, x, result.z[x.size:], self._ends[k])
        if self.shortcut and not level.inequalities.rows:
            eq = level.equalities
            miss = np.abs(eq.A @ x - eq.lower).max(initial=0.0)
            self._met[k] = bool(miss <= self.met_tolerance * (1.0 + np.abs(eq.lower).max(initial=0.0)))

    def _pin(self, level: Level, x: np.ndarray | None, slacks: np.ndarray | None, start: int) -> None:
        """Append level's optimum to the rows of the levels below: its task values as equalities
        (its targets when x is None), its soft rows shifted by their slacks."""
        eq, soft = level.equalities, level.inequalities
        stop = start + eq.rows
        self._K[start:stop] = eq.A
        if x is None:
            self._lower[start:stop] = eq.lower
        else:
            np.matmul(eq.A, x, out=self._lower[start:stop])
        self._upper[start:stop] = self._lower[start:stop]
        if soft.rows:
            end = stop + soft.rows
            self._K[stop:end] = soft.A
            np.add(soft.lower, slacks, out=self._lower[stop:end])
            np.add(soft.upper, slacks, out=self._upper[stop:end])

    def _relax(self, problem: Problem, error: Exception) -> Solution | None:
        """``on_failure="relax"``: one weighted QP over every task (priorities become weights, as in
        :class:`WeightedQP`) with the hard equalities kept and each hard inequality given a slack
        weighted ``RELAX_WEIGHT`` times the largest task weight (times 1 if every weight is below 1);
        None if that QP fails too."""
        return self._fallback(problem, error, "relax", problem.equalities, problem.n_eq, problem.inequalities,
                              "its inequalities relaxed", "relaxation")

    def _release(self, problem: Problem, error: Exception) -> Solution | None:
        """``on_failure="release"``: the same weighted QP, but with the equations of motion and every
        hard inequality kept (the friction pyramid or wrench cone, the normal-force bounds, torque and
        joint limits) and the contacts' motion rows (:meth:`.Problem.contact_motion_rows`, Eq. 65's
        J_c q̈ + J̇_c q̇ = 0 or its hold) given up, weighted as the relaxed inequalities are, but for
        what their terms keep (:meth:`.Term.released`: a contact may lift or tip, not sink): a sole
        that cannot be held (tipping onto an edge, lifted) moves as little as the rest allows, and
        the forces stay in their cones. Not modelled: a sole that lifts keeps the normal-force floor
        (``f_min``) of a contact, so a small force may act on it. None if that QP fails too."""
        mask = problem.contact_motion_rows()
        eq, ineq = problem.equalities, problem.inequalities
        keep = ~mask
        owners = [(term, rows) for term, rows in eq.owners if term.contact_motion]
        kept = [term.released(problem.state, eq.A[rows], eq.lower[rows]) for term, rows in owners]
        one_sided = np.vstack([np.zeros((0, problem.n))] + [A for A, _ in kept])
        floor = np.concatenate([np.zeros(0)] + [lower for _, lower in kept])
        names = [f"{term.name}[not sinking {i}]" for (term, _), (_, lower) in zip(owners, kept) for i in range(lower.size)]
        hard = Rows(np.vstack([eq.A[keep], ineq.A, one_sided]), np.concatenate([eq.lower[keep], ineq.lower, floor]),
                    np.concatenate([eq.upper[keep], ineq.upper, np.full(floor.size, np.inf)]),
                    [n for n, k in zip(eq.names, keep) if k] + ineq.names + names)
        motion = Rows(eq.A[mask], eq.lower[mask], eq.upper[mask], [n for n, m in zip(eq.names, mask) if m])
        return self._fallback(problem, error, "release", hard, int(keep.sum()), motion,
                              "its contacts released", "release")

    def _fallback(self, problem: Problem, error: Exception, policy: str, hard: Rows, n_eq: int, given: Rows,
                  done: str, what: str) -> Solution | None:
        """The weighted QP of a fallback: ``hard`` kept (its first ``n_eq`` rows equalities), the tasks'
        rows and the ``given`` rows in the objective, the latter weighted ``RELAX_WEIGHT`` times the
        largest task weight (times 1 if every weight is below 1). Each fallback ``policy`` has its own
        back-end workspace, so the regular QP's warm start is untouched."""
        step = self._fallbacks.get(policy)
        if step is None:
            step = self._fallbacks[policy] = _WeightedStep(make_backend(self.backend, self.eps_abs))
        soft = problem.soft
        heavy = RELAX_WEIGHT * max(1.0, float(problem.objective.weights.max(initial=0.0)),
                                   float(soft.weights.max(initial=0.0)))
        loose = Rows(np.vstack([soft.A, given.A]), np.concatenate([soft.lower, given.lower]),
                     np.concatenate([soft.upper, given.upper]), soft.names + given.names,
                     weights=np.concatenate([soft.weights, np.full(given.rows, heavy)]))
        try:
            result, x = step.solve(problem, hard, n_eq, loose, self.regularization)
            status = result.status
        except SolverError as exc:  # a qpsolvers back end raises where the others report
            x, status = None, str(exc)
        if x is None:
            log.warning("QP failed, and so did its %s [%s]: %s", what, status, error)
            return None
        gave = ", ".join(f"{name} by {amount:.3g}" for name, amount in problem.violations(x, self.tolerance)[:4])
        log.warning("QP failed, solved with %s (%s): %s", done, gave or "none given", error)
        return Solution(x, problem.tau(x), problem.layout, problem, False, [status], [result.iterations],
                        error=error, relaxed=True)

    def _raise_failure(self, problem: Problem, status: list[str], priority: int) -> None:
        """Name the hard rows that cannot be met: those violated at the least-squares
        solution of the hard equalities (or, that one being feasible, a back-end failure). A back end
        that says it did not converge (an iteration limit, cycling; :data:`NOT_CONVERGED`) is a
        :class:`SolverError`: the problem may well be feasible, and the least-squares point, which
        meets no inequality in particular, would name rows that are not at fault."""
        if any(marker in s.upper() for s in status for marker in NOT_CONVERGED):
            raise SolverError(f"back end did not converge at priority {priority} [{','.join(status)}]")
        eq = problem.equalities
        x = np.linalg.lstsq(eq.A, eq.lower, rcond=None)[0] if eq.rows else np.zeros(problem.n)
        violated = problem.violations(x, self.tolerance * (1.0 + float(np.max(np.abs(x), initial=0.0))))
        if violated:
            raise InfeasibleError(violated, 0, ",".join(status))
        raise SolverError(f"back end did not converge at priority {priority} [{','.join(status)}]")


class WeightedQP(HierarchicalQP):
    """One weighted QP: every task of every priority in one objective, by weight.

    Priorities are ignored (give relative importance through weights); hard
    constraints stay hard. With the default DAQP back end one workspace is
    updated in place on the stack's own buffers and warm-started each control
    step.

    Args: as :class:`HierarchicalQP`.
    """

    def __init__(self, backend: str = "daqp", regularization: float = 1e-8, eps_abs: float = 1e-6,
                 on_failure: str = "raise", tolerance: float = 1e-6, verify: bool = False) -> None:
        super().__init__(backend, regularization, eps_abs, on_failure=on_failure, tolerance=tolerance, verify=verify)
        self._step = _WeightedStep(self._level(0))

    def _solve(self, problem: Problem) -> Solution:
        result, x = self._step.solve(problem, problem.hard, problem.n_eq, problem.soft, self.regularization)
        status = [result.status]
        if x is None:
            self._raise_failure(problem, status, 1)
        return Solution(x, problem.tau(x), problem.layout, problem, True, status, [result.iterations])
