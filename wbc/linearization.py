"""Linear model of a standing robot about a static posture, its soles held still,
and the LQR on it (the joint-space LQR of the thesis's Sec. 5.3 comparison).

Free motion. With both soles fixed, the velocities that keep them still are
v = N ż, N an orthonormal basis of the null space of the stacked sole Jacobians
(six columns for a biped with six joints per leg: the legs follow the base).
A fixed-base model has no soles to hold: N = I and ż = q̇. Projecting
M v̇ + h = Sᵀτ + J_cᵀ f on N removes the contact forces (Nᵀ J_cᵀ = 0):

    Nᵀ M N z̈ + Nᵀ (G(q) − J_c(q)ᵀ f_eq) = Nᵀ Sᵀ τ      (at rest, to first order)

so about the static equilibrium (τ_eq, f_eq) the model is M_r δz̈ + K_r δz = B_r δτ,
with M_r = Nᵀ M N, B_r = Nᵀ Sᵀ and K_r = Nᵀ ∂(G − J_cᵀ f_eq)/∂q N, the gravity
and contact-geometry stiffness along the free motion (central differences).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin
import scipy.linalg

from robots import Robot

from .errors import DimensionError, ParameterError


@dataclass(frozen=True)
class StandingModel:
    """M_r δz̈ + K_r δz = B_r δτ about (q0, τ_eq); N maps ż to v, T = N's joint rows."""

    q0: np.ndarray
    N: np.ndarray
    M_r: np.ndarray
    K_r: np.ndarray
    B_r: np.ndarray
    tau_eq: np.ndarray

    @property
    def T(self) -> np.ndarray:
        return self.N[self.N.shape[0] - self.B_r.shape[1] :]

    def state_space(self) -> tuple[np.ndarray, np.ndarray]:
        """(A, B) of ẋ = A x + B u, x = (δz, ż), u the generalized force on z (u = B_r δτ)."""
        n = self.M_r.shape[0]
        Minv = np.linalg.inv(self.M_r)
        A = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ self.K_r, np.zeros((n, n))]])
        return A, np.vstack([np.zeros((n, n)), Minv])

    def coordinates(self, q: np.ndarray, v: np.ndarray, model: pin.Model) -> np.ndarray:
        """x = (δz, ż) of a measured state (projected on the free motion)."""
        return np.concatenate([self.N.T @ pin.difference(model, self.q0, q), self.N.T @ v])


def _sole_jacobian(robot: Robot, data, q: np.ndarray) -> np.ndarray:
    model = robot.model
    pin.computeJointJacobians(model, data, q)
    pin.updateFramePlacements(model, data)
    rows = [pin.getFrameJacobian(model, data, robot.frame_id(f.sole_frame), pin.LOCAL) for f in robot.feet.values()]
    return np.vstack(rows) if rows else np.zeros((0, model.nv))


def linearize_standing(robot: Robot, q0: np.ndarray, eps: float = 1e-6) -> StandingModel:
    """Linearize ``robot`` about the static posture ``q0`` with every sole held still.

    The equilibrium sole wrenches f_eq are the least-norm ones that balance gravity (a
    welded foot could also take internal wrenches that a real sole cannot: CoPs off the
    sole, feet pulling apart); the equilibrium torques τ_eq follow from the joint rows.
    """
    model = robot.model
    q0 = np.asarray(q0, float)
    if q0.shape != (model.nq,):
        raise DimensionError(f"q0 must have {model.nq} values, got shape {q0.shape}")
    data = model.createData()
    S_T = np.zeros((model.nv, robot.na))
    S_T[model.nv - robot.na :] = np.eye(robot.na)
    if robot.floating_base:
        J_c = _sole_jacobian(robot, data, q0)
        N = scipy.linalg.null_space(J_c)
    else:
        J_c, N = np.zeros((0, model.nv)), np.eye(model.nv)
    if N.shape[1] == 0:
        raise ParameterError(f"{robot.name}: no free motion with the soles held still")
    G0 = pin.computeGeneralizedGravity(model, data, q0).copy()
    B_r = N.T @ S_T
    n_base = model.nv - robot.na
    # the least-norm sole wrenches that hold the robot up (the base rows have no torque): equal
    # normal forces, no tangential ones, each CoP under the CoM as far as the total asks
    f_eq = np.linalg.pinv(J_c[:, :n_base].T) @ G0[:n_base] if len(J_c) else np.zeros(0)
    tau_eq = (G0 - J_c.T @ f_eq)[n_base:]

    def residual(q):
        r = pin.computeGeneralizedGravity(model, data, q).copy()
        if len(f_eq):
            r -= _sole_jacobian(robot, data, q).T @ f_eq
        return r

    K_r = N.T @ free_motion_derivative(model, q0, N, residual, eps)
    M = pin.crba(model, data, q0)
    M = np.triu(M) + np.triu(M, 1).T
    return StandingModel(q0.copy(), N, N.T @ M @ N, 0.5 * (K_r + K_r.T), B_r, tau_eq)


def free_motion_derivative(model: pin.Model, q0: np.ndarray, N: np.ndarray, fn, eps: float = 1e-6) -> np.ndarray:
    """∂fn/∂z at z = 0 for q(z) = q0 ⊕ N z, by central differences (one column per column of N)."""
    columns = [(np.asarray(fn(pin.integrate(model, q0, eps * n))) - np.asarray(fn(pin.integrate(model, q0, -eps * n))))
               / (2 * eps) for n in N.T]
    return np.column_stack(columns)


def lqr_gain(model: StandingModel, joint_weight: np.ndarray, velocity_weight: np.ndarray,
             torque_weight: float, dt: float | None = None) -> np.ndarray:
    """Gain K of u = −K x minimising ∫ δq_jᵀ Q_q δq_j + q̇_jᵀ Q_v q̇_j + r ‖δτ‖² over the free motion.

    Costs are written on the joints (δq_j = T δz, q̇_j = T ż: a joint-space LQR, as in the
    thesis's Sec. 5.3) and on the least-norm torques δτ = B_r⁺ u. Riccati: scipy. With a
    control period ``dt`` the gain is the discrete-time one for the zero-order-hold model:
    the legs' light directions give continuous closed-loop poles above 1000 rad/s, which a
    1 kHz loop with the continuous gain does not hold.
    """
    T = model.T
    na = T.shape[0]
    qw, vw = (np.broadcast_to(np.asarray(w, float), (na,)) for w in (joint_weight, velocity_weight))
    if np.any(qw < 0) or np.any(vw < 0) or torque_weight <= 0:
        raise ParameterError("LQR weights must be non-negative (torque weight positive)")
    A, B = model.state_space()
    Q = scipy.linalg.block_diag(T.T @ np.diag(qw) @ T, T.T @ np.diag(vw) @ T)
    Bp = np.linalg.pinv(model.B_r)
    R = torque_weight * Bp.T @ Bp
    if dt is None:
        P = scipy.linalg.solve_continuous_are(A, B, Q, R)
        return np.linalg.solve(R, B.T @ P)
    if dt <= 0:
        raise ParameterError(f"control period must be positive, got {dt}")
    n, m = A.shape[0], B.shape[1]
    Phi = scipy.linalg.expm(np.block([[A, B], [np.zeros((m, n + m))]]) * dt)
    Ad, Bd = Phi[:n, :n], Phi[:n, n:]
    P = scipy.linalg.solve_discrete_are(Ad, Bd, Q * dt, R * dt)
    return np.linalg.solve(R * dt + Bd.T @ P @ Bd, Bd.T @ P @ Ad)
