"""The composite (singular-perturbation) structure both laws of the paper share (Section IV):
the task-space error of eq. (50), the transpose-Jacobian slow term of eq. (39) and the
fast term of eq. (38),

    τ = J(q)ᵀ [K_p (x_e, y_e) + K_d (ẋ_e, ẏ_e)] + K_v (q̇ − q̇_m),   e_y = y_m − y_p,

with diagonal K_p = diag(K_p11, K_p22), K_d = diag(K_d11, K_d22), packed as
K_e = [K_p11, K_p22, K_d11, K_d22] (eq. 41).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import casadi as ca

from ..core.kinematics import jacobian, task_output
from ..core.params import ParameterLayout
from .settings import Tracks

__all__ = ["ControllerSymbols", "controller_symbols", "tracked_signal", "tracking_error",
           "fast_term", "transpose_jacobian_torque", "GAIN_NAMES"]

#: the packed order of K_e (eq. 41)
GAIN_NAMES = ("Kp11", "Kp22", "Kd11", "Kd22")


@dataclass(frozen=True)
class ControllerSymbols:
    n_links: int
    x: ca.SX        #: plant state [q, q̇, q_m, q̇_m]
    target: ca.SX   #: tracked signal y_m, [x, y, ẋ, ẏ]
    p: ca.SX        #: packed arm parameters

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
def controller_symbols(n_links: int) -> ControllerSymbols:
    layout = ParameterLayout(n_links)
    return ControllerSymbols(n_links, ca.SX.sym("x", 4 * n_links), ca.SX.sym("target", 4),
                             ca.vertcat(*[ca.SX.sym(name) for name in layout.names]))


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


def transpose_jacobian_torque(s: ControllerSymbols, e, J, ke, kv) -> ca.SX:
    """τ = J(q)ᵀ [K_p e_pos + K_d e_vel] + K_v (q̇ − q̇_m), eqs. (39)/(40), (44), with the
    diagonal gains ke = K_e = [K_p11, K_p22, K_d11, K_d22]."""
    force = ca.vertcat(ke[0] * e[0] + ke[2] * e[2], ke[1] * e[1] + ke[3] * e[3])
    return ca.mtimes(J.T, force) + fast_term(s, kv)
