"""A solution against physics recomputed independently of the stack that produced it.

The equations of motion from Pinocchio's own data (RNEA for M q̈ + h, each contact's frame
Jacobian for Jᵀ f), each contact's force in its friction pyramid (a sole's wrench by a
feasibility linear programme over its corner pyramids, independent of the wrench cone's rows),
the torque limits; and a constraint's own rows at the solution, by name.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin


@dataclass
class SolutionReport:
    """Each residual of :func:`check_solution`: ``dynamics`` [N or N m], the largest row of
    M q̈ + h − Sᵀτ − Σ Jᵀf; ``friction`` per contact, whether its force is in its pyramid;
    ``torque_excess`` [N m], the largest |τ| beyond its limit (0: within); ``joint_excess`` [rad],
    the largest overshoot of a joint limit by q + q̇ T + ½ q̈ T² over the horizon T given (None: not
    checked); ``failures``, one line per failed check (empty: the solution is physical)."""

    dynamics: float
    friction: dict[str, bool]
    torque_excess: float
    joint_excess: float | None = None
    failures: list[str] = field(default_factory=list)

    @property
    def ok(self) -> bool:
        return not self.failures


class SolutionCheckFailed(AssertionError):
    """A solution that breaks the physics; ``report`` holds every residual."""

    def __init__(self, report: SolutionReport) -> None:
        self.report = report
        super().__init__("; ".join(report.failures))


def corners_can_produce(corners: np.ndarray, wrench: np.ndarray, mu: float, f_min: float = 0.0,
                        slack: float = 0.0) -> bool:
    """Whether forces at ``corners`` (k x 3, in the sole frame), each with |f_t| ≤ μ f_n per axis and
    f_n ≥ f_min, sum to ``wrench`` (about the sole frame's origin), to ``slack`` per equation."""
    from scipy.optimize import linprog

    k = len(corners)
    G = np.zeros((6, 3 * k))
    for i, p in enumerate(corners):
        G[:3, 3 * i : 3 * i + 3] = np.eye(3)
        G[3:, 3 * i : 3 * i + 3] = [[0, -p[2], p[1]], [p[2], 0, -p[0]], [-p[1], p[0], 0]]
    pyramid = np.array([[1, 0, -mu], [-1, 0, -mu], [0, 1, -mu], [0, -1, -mu], [0, 0, -1.0]])
    A_ub = np.vstack([np.kron(np.eye(k), pyramid), G, -G])
    b_ub = np.concatenate([np.tile([0, 0, 0, 0, -f_min], k), wrench + slack, -wrench + slack])
    result = linprog(np.zeros(3 * k), A_ub=A_ub, b_ub=b_ub, bounds=[(None, None)] * (3 * k), method="highs")
    return result.status == 0


def in_pyramid(contact, value: np.ndarray, tol: float = 1e-6) -> bool:
    """A contact's force block in its friction pyramid: a point's force directly, a sole's wrench by
    :func:`corners_can_produce` (the inner pyramid's μ/√2 where the contact uses it)."""
    mu = contact.mu / np.sqrt(2) if contact.inner_pyramid else contact.mu
    scale = tol * (1.0 + np.abs(value).max())
    if contact.force_dim == 3:
        return bool(value[2] >= contact.f_min - scale and abs(value[0]) <= mu * value[2] + scale
                    and abs(value[1]) <= mu * value[2] + scale)
    return corners_can_produce(contact.corners, value, mu, contact.f_min, slack=scale)


def check_solution(solution, tol: float = 1e-6, horizon: float | None = None,
                   raise_on_failure: bool = True) -> SolutionReport:
    """The equations of motion, every contact's friction pyramid and the torque limits at the state
    the solution's problem was built at, and with a ``horizon`` T [s] the joint limits (no joint
    past its limit at q + q̇ T + ½ q̈ T²); raises :class:`SolutionCheckFailed` (or returns the
    report with ``raise_on_failure=False``)."""
    problem = solution.problem
    state = problem.state
    robot = state.robot
    model, data = robot.model, robot.model.createData()
    q, v = state.q, state.v
    generalized = np.r_[np.zeros(robot.n_base), solution.tau] if solution.tau.size else np.zeros(robot.nv)
    pin.computeJointJacobians(model, data, q)
    pin.updateFramePlacements(model, data)
    friction = {}
    for name, contact in problem.contacts.items():
        value = solution.force(name)
        J = pin.getFrameJacobian(model, data, contact.frame_id, pin.LOCAL)[: contact.force_dim]
        generalized = generalized + J.T @ value
        friction[name] = in_pyramid(contact, value, tol)
    failures = [] if solution.ok else [f"the solution is a fallback, not a solve ({solution.error})"]
    dynamics = float("nan")
    if solution.tau.size:  # a stack with torques: the equations of motion hold
        residual = pin.rnea(model, data, q, v, solution.qdd) - generalized
        dynamics = float(np.abs(residual).max())
        if not dynamics <= tol * (1.0 + np.abs(generalized).max()):  # NaN fails too
            worst = int(np.argmax(np.abs(residual)))
            failures.append(f"equations of motion off by {dynamics:.3g} in velocity row {worst} "
                            f"({_velocity_name(model, worst)})")
    failures += [f"contact {name!r}: force {np.round(solution.force(name), 3).tolist()} outside its friction pyramid"
                 for name, ok in friction.items() if not ok]
    excess = float(np.max(np.abs(solution.tau) - robot.effort_limit, initial=0.0)) if solution.tau.size else 0.0
    if not excess <= tol:
        worst = int(np.argmax(np.abs(solution.tau) - robot.effort_limit))
        failures.append(f"torque of {robot.joint_names[worst]} beyond its limit by {excess:.3g} N m")
    joint_excess = None
    if horizon is not None:
        lo, hi = robot.n_base, robot.nv
        iq = [model.joints[j].idx_q for j in range(1, model.njoints) if model.joints[j].idx_v >= lo]
        reach = q[iq] + v[lo:hi] * horizon + 0.5 * solution.qdd[lo:hi] * horizon**2
        over = np.maximum(model.lowerPositionLimit[iq] - reach, reach - model.upperPositionLimit[iq])
        joint_excess = float(max(over.max(initial=0.0), 0.0))
        if not joint_excess <= tol:
            failures.append(f"joint {robot.joint_names[int(np.argmax(over))]} past its limit by {joint_excess:.3g} rad "
                            f"within {horizon} s")
    report = SolutionReport(dynamics, friction, max(excess, 0.0), joint_excess, failures)
    if failures and raise_on_failure:
        raise SolutionCheckFailed(report)
    return report


def _velocity_name(model, index: int) -> str:
    for joint in range(1, model.njoints):
        start, width = model.joints[joint].idx_v, model.joints[joint].nv
        if start <= index < start + width:
            return model.names[joint]
    return "?"


def constraint_violations(constraint, solution, tol: float = 1e-6) -> list[tuple[str, float]]:
    """The rows of ``constraint`` (named) that ``solution`` violates by more than ``tol``, worst first,
    from the constraint's own rows at the solution's state."""
    expression = constraint.compute(solution.problem.state)
    layout = solution.layout
    # the torques are substituted in the decision vector (τ = T x + t): a row on them reads the solution's
    value = sum(A @ (solution.tau if block == "tau" else solution.x[layout.slice(block)])
                for block, A in expression.terms.items())
    if hasattr(expression, "target"):
        amount = np.abs(value - expression.target)
    else:
        amount = np.maximum(expression.lower - value, value - expression.upper).clip(min=0.0)
    scale = tol * (1.0 + np.abs(value))  # per row
    found = [(expression.names[i], float(amount[i])) for i in np.flatnonzero(~(amount <= scale))]
    return sorted(found, key=lambda item: -item[1])
