"""The paper's printed two-link equations, typed in by hand with numpy (comparison only).

Shares nothing with the symbolic side but the parameter objects: eqs. (5), (6) for the
rigid arm, (10)–(11) for Spong's linear joint, (14) and (16)–(18) for the nonlinear
joint with S = [[0, J_m2], [0, 0]] exactly as printed. ``compare.py`` sets these against
the energy-derived models.

State order as everywhere: x = [q1, q2, q̇1, q̇2, q_m1, q_m2, q̇_m1, q̇_m2]
(rigid: x = [q1, q2, q̇1, q̇2]).
"""

from __future__ import annotations

import numpy as np

from ..core.params import ArmParameters

__all__ = ["mass_matrix", "coriolis", "coupling_matrix", "rotor_inertia", "linear_stiffness",
           "nonlinear_stiffness", "friction", "rigid_forward_dynamics",
           "linear_forward_dynamics", "nonlinear_forward_dynamics"]


def _two_links(params: ArmParameters) -> None:
    if params.n_links != 2:
        raise ValueError(f"the hand-coded equations are for two links; got {params.n_links}")


def mass_matrix(q, params: ArmParameters) -> np.ndarray:
    """M(q), eq. (5)."""
    _two_links(params)
    (L1, L2) = params.links
    l1, m1, lc1, I1 = L1.length, L1.mass, L1.com, L1.inertia
    m2, lc2, I2 = L2.mass, L2.com, L2.inertia
    c2 = np.cos(q[1])
    m11 = m1 * lc1**2 + m2 * (l1**2 + lc2**2 + 2 * l1 * lc2 * c2) + I1 + I2
    m12 = m2 * (lc2**2 + l1 * lc2 * c2) + I2
    m22 = m2 * lc2**2 + I2
    return np.array([[m11, m12], [m12, m22]])


def coriolis(q, dq, params: ArmParameters) -> np.ndarray:
    """C(q, q̇), eq. (6)."""
    _two_links(params)
    h = -params.links[1].mass * params.links[0].length * params.links[1].com * np.sin(q[1])
    return h * np.array([[dq[1], dq[0] + dq[1]], [-dq[0], 0.0]])


def coupling_matrix(params: ArmParameters) -> np.ndarray:
    """S = [[0, J_m2], [0, 0]] (Section VI, eq. 16)."""
    _two_links(params)
    return np.array([[0.0, params.rotors[1].inertia], [0.0, 0.0]])


def rotor_inertia(params: ArmParameters) -> np.ndarray:
    """J_m, diagonal (eq. 8)."""
    return np.diag([r.inertia for r in params.rotors])


def linear_stiffness(q, qm, params: ArmParameters) -> np.ndarray:
    """k (q_m − q), eqs. (10)–(11)."""
    k = np.array([j.stiffness for j in params.joints])
    return k * (np.asarray(qm) - np.asarray(q))


def nonlinear_stiffness(q, qm, params: ArmParameters) -> np.ndarray:
    """k(q, q_m)(q_m − q), eq. (18)."""
    d = np.asarray(qm) - np.asarray(q)
    a1 = np.array([j.a1 for j in params.joints])
    a2 = np.array([j.a2 for j in params.joints])
    ksw = np.array([j.k_sw for j in params.joints])
    asw = np.array([j.a_sw for j in params.joints])
    return a1 * d**3 + a2 * d - ksw * np.exp(-asw * d**2) * d


def friction(dq, params: ArmParameters) -> np.ndarray:
    """f(q̇), eq. (14)."""
    g = np.array([f.gammas for f in params.friction]).T
    v = np.asarray(dq)
    return g[0] * (np.tanh(g[1] * v) - np.tanh(g[2] * v)) + g[3] * np.tanh(g[4] * v) + g[5] * v


def rigid_forward_dynamics(x, tau, params: ArmParameters) -> np.ndarray:
    """ẋ of eq. (4): M q̈ = τ − C q̇."""
    x = np.asarray(x, dtype=float)
    q, dq = x[:2], x[2:4]
    ddq = np.linalg.solve(mass_matrix(q, params), np.asarray(tau) - coriolis(q, dq, params) @ dq)
    return np.concatenate([dq, ddq])


def _flexible(x, tau, params, S, spring, fric) -> np.ndarray:
    x = np.asarray(x, dtype=float)
    q, dq, qm, dqm = x[0:2], x[2:4], x[4:6], x[6:8]
    M = mass_matrix(q, params)
    Jm = rotor_inertia(params)
    A = np.block([[M, S], [S.T, Jm]])
    tk = spring(q, qm, params)
    rhs = np.concatenate([tk - coriolis(q, dq, params) @ dq - fric, np.asarray(tau) - tk])
    acc = np.linalg.solve(A, rhs)
    return np.concatenate([dq, acc[:2], dqm, acc[2:]])


def linear_forward_dynamics(x, tau, params: ArmParameters) -> np.ndarray:
    """ẋ of Spong's model, eqs. (10)–(11)."""
    return _flexible(x, tau, params, np.zeros((2, 2)), linear_stiffness, np.zeros(2))


def nonlinear_forward_dynamics(x, tau, params: ArmParameters) -> np.ndarray:
    """ẋ of the nonlinear model, eqs. (16)–(18) with S as printed and f(q̇) of eq. (14)."""
    dq = np.asarray(x, dtype=float)[2:4]
    return _flexible(x, tau, params, coupling_matrix(params), nonlinear_stiffness,
                     friction(dq, params))
