"""Energies and non-conservative forces of a planar flexible-joint chain (paper Section II).

Everything the models know about the physics is written here, as scalar CasADi
expressions; ``lagrange.py`` differentiates them.

* links: kinetic energy from the velocity of each centre of mass and each link's angular
  velocity, T_r of eq. (3) (never typed as a mass matrix);
* rotors: Spong's own-rotation energy, eq. (8), and the coupled variants of eq. (15)
  (``RotorCoupling``);
* springs: the linear potential of eq. (9) and the nonlinear one whose derivative is
  eq. (18);
* gravity: U_g = Σ m_i g y_ci(q), y along the base frame's y axis (g acts along −y);
* non-conservative forces as dissipative elements: a velocity v(ż) linear in the
  generalized velocities and a force law f(v), giving Q = −Σ f(v) ∂v/∂ż
  (``dissipative_forces``): Makkar friction, eq. (14), on the link velocity, the joint
  damping d (q̇_m − q̇) (a Rayleigh function D = ½ d (q̇_m − q̇)²), motor friction on the
  rotor's rate N q̇_m.

Gears (``params``): q_m is the rotor angle over the gear ratio N, so the rotor's own rate
is N q̇_m; its inertia J_m is the rotor's own (N² J_m as seen from the link side).
"""

from __future__ import annotations


import casadi as ca

from .kinematics import absolute_angles
from .choices import Choice

__all__ = [
    "RotorCoupling",
    "PAPER_ROTOR_COUPLING",
    "link_kinetic_energy",
    "rotor_kinetic_energy",
    "rigid_rotor_kinetic_energy",
    "linear_spring_potential",
    "nonlinear_spring_potential",
    "gravity_potential",
    "makkar_friction",
    "dissipative_forces",
]


class RotorCoupling(Choice):
    """How the rotor of joint i ≥ 2 feels the rotation of the links before it.

    * ``NONE``: Spong's assumption, own rotation only: T_e = ½ q̇_mᵀ J_m q̇_m (eq. 8).
    * ``AS_PRINTED``: the energy that yields eq. (16)–(17) exactly,
      T_e = ½ q̇_mᵀ J_m q̇_m + q̇ᵀ S q̇_m, S strictly upper triangular, S_ji = J_mi (j < i);
      for two links S = [[0, J_m2], [0, 0]] as in Section VI. Physically incomplete: it
      drops the ½ J_m2 q̇_1² that the cross term comes with.
    * ``ENERGY``: the rotor's true angular velocity, T_e = Σ ½ J_mi (θ̇_{i−1} + q̇_mi)²
      with θ_{i−1} the absolute angle of the link carrying rotor i. Gives the same S and
      also adds J_m2 to M_11, which eq. (16) omits.
    * ``EQ15_AS_PRINTED``: eq. (15) exactly, T_e2 = ½ J_m2 (q̇_1² + q̇_m2²). Adds J_m2 to
      M_11 but yields no S at all: eq. (15) cannot be the source of eq. (16).
    """

    NONE = "none"
    AS_PRINTED = "as_printed"
    ENERGY = "energy"
    EQ15_AS_PRINTED = "eq15_as_printed"
    label = classmethod(lambda cls: "rotor_coupling")


#: the rotor coupling of the paper's nonlinear model (its numbers use eq. (16) as printed);
#: ``control.presets.PAPER_NONLINEAR_COUPLING`` reads it (core may not read control)
PAPER_ROTOR_COUPLING = RotorCoupling.AS_PRINTED


def link_kinetic_energy(q, dq, lengths, masses, coms, inertias) -> ca.SX:
    """Σ_i ½ m_i |v_ci|² + ½ I_i θ̇_i², the rigid chain's T_r (eq. 3).

    Recursively, as rigid-body algorithms do: v_i is the velocity of joint i in link i's
    frame, θ̇_i the link's angular velocity, and |v_ci|² is built from invariants,

        |v_ci|² = |v_i|² + 2 θ̇_i l_ci v_i,y + θ̇_i² l_ci²,   (centre of mass at l_ci x̂_i)

    so that no rotated component is ever squared: the same number as in the base frame,
    but M(q) comes out in q_2, …, q_n only, with no sin² + cos² left for the compiler.
    """
    n = q.shape[0]
    vx, vy, v2 = 0, 0, 0   # velocity of joint i in frame i, and its squared norm
    omega = 0              # θ̇_i
    energy = 0
    for i in range(n):
        if i > 0:          # joint i = tip of link i-1: v + θ̇_{i-1} l_{i-1} ŷ, into frame i
            tip_y = vy + omega * lengths[i - 1]
            v2 = v2 + 2 * omega * lengths[i - 1] * vy + (omega * lengths[i - 1]) ** 2
            c, s = ca.cos(q[i]), ca.sin(q[i])
            vx, vy = c * vx + s * tip_y, -s * vx + c * tip_y
        omega = omega + dq[i]
        vc2 = v2 + 2 * omega * coms[i] * vy + (omega * coms[i]) ** 2
        energy = energy + 0.5 * masses[i] * vc2 + 0.5 * inertias[i] * omega**2
    return energy


def rotor_kinetic_energy(dq, dqm, rotor_inertias, coupling: RotorCoupling,
                         gear_ratios=None) -> ca.SX:
    """Kinetic energy of the rotors, eq. (8) or a variant of eq. (15) (``RotorCoupling``);
    with ``gear_ratios`` N the rotor's own rate is N q̇_m (None: N = 1, the paper)."""
    n = dqm.shape[0]
    theta_dot = absolute_angles(dq)          # θ̇_i = q̇_1 + … + q̇_i
    energy = 0
    for i in range(n):
        jm = rotor_inertias[i]
        own = dqm[i] if gear_ratios is None else gear_ratios[i] * dqm[i]
        carrier = theta_dot[i - 1] if i > 0 else 0     # θ̇ of the link carrying rotor i
        if coupling is RotorCoupling.NONE:
            energy = energy + 0.5 * jm * own ** 2
        elif coupling is RotorCoupling.AS_PRINTED:
            energy = energy + 0.5 * jm * own ** 2 + jm * carrier * own
        elif coupling is RotorCoupling.ENERGY:
            energy = energy + 0.5 * jm * (carrier + own) ** 2
        elif coupling is RotorCoupling.EQ15_AS_PRINTED:
            energy = energy + 0.5 * jm * (carrier**2 + own ** 2)
        else:  # pragma: no cover - the Enum is closed
            raise ValueError(f"unknown rotor coupling {coupling!r}")
    return energy


def rigid_rotor_kinetic_energy(dq, rotor_inertias, gear_ratios=None) -> ca.SX:
    """½ Σ N² J_m q̇²: rotors locked to their links (k → ∞), giving H = M + N² J_m of
    eq. (37) (N = 1 without ``gear_ratios``)."""
    if gear_ratios is None:
        return sum(0.5 * jm * dq[i] ** 2 for i, jm in enumerate(rotor_inertias))
    return sum(0.5 * jm * (gear_ratios[i] * dq[i]) ** 2 for i, jm in enumerate(rotor_inertias))


def gravity_potential(q, lengths, masses, coms, g) -> ca.SX:
    """U_g = Σ m_i g y_ci: the height of each link's centre of mass in the base frame
    (θ_i = q_1 + … + q_i; gravity along −y)."""
    theta = absolute_angles(q)
    energy, y_joint = 0, 0
    for i in range(q.shape[0]):
        energy = energy + masses[i] * g * (y_joint + coms[i] * ca.sin(theta[i]))
        y_joint = y_joint + lengths[i] * ca.sin(theta[i])
    return energy


def dissipative_forces(dz: ca.SX, elements) -> ca.SX:
    """Q = −Σ f(v) ∂v/∂ż over the elements (v, f(v)), each v linear in ż: the generalized
    forces of friction and damping; their power ż·Q = −Σ v f(v) ≤ 0 for dissipative f."""
    Q = ca.SX.zeros(dz.shape[0])
    for v, f in elements:
        Q = Q - f * ca.jacobian(v, dz).T
    return Q


def linear_spring_potential(q, qm, stiffness) -> ca.SX:
    """U_e = ½ (q − q_m)ᵀ k (q − q_m), eq. (9), k diagonal."""
    return sum(0.5 * k * (qm[i] - q[i]) ** 2 for i, k in enumerate(stiffness))


def nonlinear_spring_potential(q, qm, a1, a2, k_sw, a_sw) -> ca.SX:
    """Σ a1 δ⁴/4 + a2 δ²/2 + (k_sw / 2a_sw) e^(−a_sw δ²), δ = q_m − q.

    Its derivative ∂U/∂q_m = a1 δ³ + a2 δ − k_sw e^(−a_sw δ²) δ is the joint torque
    k(q, q_m)(q_m − q) of eq. (18) (cubic stiffness, eq. 12, with soft-windup, eq. 13).
    """
    energy = 0
    for i in range(q.shape[0]):
        d = qm[i] - q[i]
        energy = (energy + a1[i] * d**4 / 4 + a2[i] * d**2 / 2
                  + k_sw[i] / (2 * a_sw[i]) * ca.exp(-a_sw[i] * d**2))
    return energy


def makkar_friction(dq, gammas) -> ca.SX:
    """f(q̇) of eq. (14), per joint: γ1[tanh(γ2 q̇) − tanh(γ3 q̇)] + γ4 tanh(γ5 q̇) + γ6 q̇.

    ``gammas[j]`` is the list of γ_{j+1} of every joint.
    """
    g1, g2, g3, g4, g5, g6 = gammas
    return ca.vertcat(*[
        g1[i] * (ca.tanh(g2[i] * dq[i]) - ca.tanh(g3[i] * dq[i]))
        + g4[i] * ca.tanh(g5[i] * dq[i]) + g6[i] * dq[i]
        for i in range(dq.shape[0])])
