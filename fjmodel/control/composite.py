"""The composite (singular-perturbation) structure both laws of the paper share (Section IV):
the task-space error of eq. (50), the transpose-Jacobian slow term of eq. (39) and the
fast term of eq. (38),

    τ = J(q)ᵀ [K_p (x_e, y_e) + K_d (ẋ_e, ẏ_e)] + K_v (q̇ − q̇_m),   e_y = y_m − y_p,

with diagonal K_p = diag(K_p11, K_p22), K_d = diag(K_d11, K_d22), packed as
K_e = [K_p11, K_p22, K_d11, K_d22] (eq. 41).

Beyond the paper, for n > 2 links (a redundant arm: the 2-D task leaves n − 2 directions
of self-motion that J(q)ᵀ never acts on) a null-space damping term is added,

    τ_N = −K_n (I − J⁺J) q̇_m,   J⁺ = Jᵀ (J Jᵀ)⁻¹,

on the motor rates: I − J⁺J is the orthogonal projector onto the self-motion, so the
term only removes energy (its power −K_n q̇_mᵀ(I − J⁺J)q̇_m ≤ 0, collocated with τ) and
leaves the task-space force untouched. It damps the self-motion; it does not hold a
posture (under gravity the self-motion settles where gravity's projection vanishes).
For n ≤ 2 the term is not in the graph (I − J⁺J = 0 away from singularities).

For an arm under gravity, gravity compensation on the link angles (beyond the paper),

    τ_G = G_c ∂U_g/∂q (q),

with U_g the arm's gravity potential (``core.energies.gravity_potential``, the model's own
energy) and G_c ∈ [0, 1] the compensated fraction (1: all of it, the usual choice; 0: the
paper's law, which then holds the arm against gravity only through a tracking error).
Without gravity the term is not in the graph.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import casadi as ca

from ..core import energies
from ..core.kinematics import jacobian, task_output
from ..core.models import saturated_torque
from ..core.params import ParameterLayout
from .settings import Tracks

__all__ = ["ControllerSymbols", "controller_symbols", "tracked_signal", "tracking_error",
           "fast_term", "null_space_term", "gravity_term", "transpose_jacobian_torque",
           "saturated", "GAIN_NAMES", "GAIN_UNITS"]

#: the packed order of K_e (eq. 41), and the units of its entries
GAIN_NAMES = ("Kp11", "Kp22", "Kd11", "Kd22")
GAIN_UNITS = ("N/m", "N/m", "N*s/m", "N*s/m")


@dataclass(frozen=True)
class ControllerSymbols:
    """The symbols a law is built from, and the arm's effects its graph must handle:
    ``gravity`` (an arm under gravity: the laws may compensate it) and ``torque_limits``
    (the torque is saturated at ±τ_max, ``Rotor.torque_limit``)."""

    n_links: int
    x: ca.SX        #: plant state [q, q̇, q_m, q̇_m]
    target: ca.SX   #: tracked signal y_m, [x, y, ẋ, ẏ]
    p: ca.SX        #: packed arm parameters
    gravity: bool = False
    torque_limits: bool = False

    @property
    def q(self):
        return self.x[:self.n_links]

    @property
    def dq(self):
        return self.x[self.n_links:2 * self.n_links]

    @property
    def qm(self):
        return self.x[2 * self.n_links:3 * self.n_links]

    @property
    def dqm(self):
        return self.x[3 * self.n_links:]


@lru_cache(maxsize=None)
def controller_symbols(n_links: int, gravity: bool = False,
                       torque_limits: bool = False) -> ControllerSymbols:
    layout = ParameterLayout(n_links)
    return ControllerSymbols(n_links, ca.SX.sym("x", 4 * n_links), ca.SX.sym("target", 4),
                             ca.vertcat(*[ca.SX.sym(name) for name in layout.names]),
                             bool(gravity), bool(torque_limits))


def tracked_signal(tracks: Tracks, xm, um):
    """What the law compares y_p with (``settings.Tracks``): u_m, x_m or
    [x_m, y_m, ẋ_d, ẏ_d]."""
    if tracks is Tracks.COMMAND:
        return um
    if tracks is Tracks.REFERENCE:
        return xm
    return ca.vertcat(xm[:2], um[2:])


def tracking_error(s: ControllerSymbols) -> tuple[ca.SX, ca.SX]:
    """(e_y = target − y_p, J(q)), eqs. (48), (50)."""
    lengths = ParameterLayout(s.n_links).split(s.p)["l"]
    return s.target - task_output(s.q, s.dq, lengths), jacobian(s.q, lengths)


def fast_term(s: ControllerSymbols, kv) -> ca.SX:
    """τ_f = K_v (q̇ − q̇_m), eq. (38)."""
    return kv * (s.dq - s.dqm)


def null_space_term(s: ControllerSymbols, J, kn) -> ca.SX:
    """τ_N = −K_n (I − J⁺J) q̇_m for a redundant arm (n > 2); zero for n ≤ 2."""
    n = s.n_links
    if n <= 2:
        return ca.SX.zeros(n)
    JJt = ca.mtimes(J, J.T)
    projector = ca.SX.eye(n) - ca.mtimes(J.T, ca.solve(JJt, J))
    return -kn * ca.mtimes(projector, s.dqm)


def gravity_term(s: ControllerSymbols, gc) -> ca.SX:
    """τ_G = G_c ∂U_g/∂q at the link angles (zero for an arm without gravity)."""
    if not s.gravity:
        return ca.SX.zeros(s.n_links)
    par = ParameterLayout(s.n_links).split(s.p)
    U = energies.gravity_potential(s.q, par["l"], par["m"], par["lc"], par["gravity"])
    return gc * ca.gradient(U, s.q)


def transpose_jacobian_torque(s: ControllerSymbols, e, J, ke, kv, kn, gc) -> ca.SX:
    """τ = J(q)ᵀ [K_p e_pos + K_d e_vel] + K_v (q̇ − q̇_m) (+ τ_N for n > 2, + τ_G under
    gravity), eqs. (39)/(40), (44), with the diagonal gains ke = K_e = [K_p11, K_p22,
    K_d11, K_d22]."""
    force = ca.vertcat(ke[0] * e[0] + ke[2] * e[2], ke[1] * e[1] + ke[3] * e[3])
    tau = ca.mtimes(J.T, force) + fast_term(s, kv)
    if s.n_links > 2:
        tau = tau + null_space_term(s, J, kn)
    if s.gravity:
        tau = tau + gravity_term(s, gc)
    return tau


def saturated(s: ControllerSymbols, tau) -> ca.SX:
    """τ limited to ±τ_max per joint (``Rotor.torque_limit``) on an arm with torque
    limits; ``tau`` itself otherwise."""
    if not s.torque_limits:
        return tau
    return saturated_torque(tau, ParameterLayout(s.n_links).split(s.p)["taumax"])
