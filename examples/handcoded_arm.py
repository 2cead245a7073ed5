"""A hand-coded model of a planar flexible-joint arm, written the way an engineer would
write one without fjmodel: numpy, the centre-of-mass Jacobians, Spong's joint.

For n links in the vertical plane (gravity g along −y), geared rotors (the state on the
link side, rotor inertia N² J_m), linear joint springs k with viscous damping d on the
torsion rate, Makkar friction (eq. 14) on each link's rate q̇ and on each rotor's own rate
N q̇_m, and the drive's torque limit:

    M(q) q̈ + h(q, q̇) + G(q) + f(q̇) = k (q_m − q) + d (q̇_m − q̇)
    N² J_m q̈_m + k (q_m − q) + d (q̇_m − q̇) + N f_m(N q̇_m) = sat(τ)

with M = Σ m_i J_viᵀ J_vi + I_i J_ωiᵀ J_ωi, h = Σ m_i J_viᵀ (J̇_vi q̇) and
G = Σ m_i g J_viᵀ e_y. ``examples/check_my_model.py`` checks it against fjmodel's
energy-derived "linear" model: ``fjm compare --against examples/handcoded_arm.py:xdot``.
"""

import numpy as np


def _frames(q, params):
    """Absolute angles θ, unit vectors u(θ) and their normals u⊥(θ), per link."""
    theta = np.cumsum(q)
    u = np.column_stack([np.cos(theta), np.sin(theta)])
    return theta, u, np.column_stack([-u[:, 1], u[:, 0]])


def _com_jacobians(q, params):
    """J_vi (2 × n) of every link's centre of mass."""
    n = len(q)
    _, _, perp = _frames(q, params)
    lengths = [link.length for link in params.links]
    out = []
    for i in range(n):
        J = np.zeros((2, n))
        for j in range(i + 1):
            J[:, j] = sum(lengths[k] * perp[k] for k in range(j, i)) + \
                params.links[i].com * perp[i]
        out.append(J)
    return out


def mass_matrix(q, params):
    """M(q) [kg·m²]."""
    q = np.asarray(q, dtype=float)
    n = len(q)
    M = np.zeros((n, n))
    for i, J in enumerate(_com_jacobians(q, params)):
        Jw = np.r_[np.ones(i + 1), np.zeros(n - i - 1)]
        M += params.links[i].mass * J.T @ J + params.links[i].inertia * np.outer(Jw, Jw)
    return M


def _bias(q, dq, params):
    """h(q, q̇) + G(q): centripetal/Coriolis and gravity torques."""
    n = len(q)
    _, u, _ = _frames(q, params)
    dtheta = np.cumsum(dq)
    lengths = [link.length for link in params.links]
    out = np.zeros(n)
    for i, J in enumerate(_com_jacobians(q, params)):
        # the centre's acceleration at q̈ = 0: every joint's centripetal term
        a = -sum(lengths[k] * dtheta[k] ** 2 * u[k] for k in range(i)) \
            - params.links[i].com * dtheta[i] ** 2 * u[i]
        out += params.links[i].mass * J.T @ (a + np.array([0.0, params.gravity]))
    return out


def _makkar(v, f):
    return (f.gamma1 * (np.tanh(f.gamma2 * v) - np.tanh(f.gamma3 * v))
            + f.gamma4 * np.tanh(f.gamma5 * v) + f.gamma6 * v)


def xdot(x, tau, params):
    """d/dt of x = [q, q̇, q_m, q̇_m] under the motor torques τ [N·m]."""
    x = np.asarray(x, dtype=float)
    n = params.n_links
    q, dq, qm, dqm = x[:n], x[n:2 * n], x[2 * n:3 * n], x[3 * n:]
    k = np.array([j.stiffness for j in params.joints])
    d = np.array([j.damping for j in params.joints])
    N = np.array([r.gear_ratio for r in params.rotors])
    Jm = np.array([r.inertia for r in params.rotors])
    limit = np.array([r.torque_limit for r in params.rotors])
    applied = np.clip(np.asarray(tau, dtype=float), -limit, limit)
    spring = k * (qm - q) + d * (dqm - dq)
    link_friction = np.array([_makkar(dq[i], params.friction[i]) for i in range(n)])
    ddq = np.linalg.solve(mass_matrix(q, params), spring - _bias(q, dq, params) - link_friction)
    motor_friction = np.array([N[i] * _makkar(N[i] * dqm[i], params.motor_friction[i])
                               for i in range(n)])
    ddqm = (applied - spring - motor_friction) / (N ** 2 * Jm)
    return np.concatenate([dq, ddq, dqm, ddqm])
