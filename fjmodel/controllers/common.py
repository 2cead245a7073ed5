"""Symbols and terms shared by the composite laws: the task-space error of eq. (50) and
the fast term of eq. (38)."""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca

from ..gains import Tracks
from ..kinematics import jacobian, task_output
from ..params import ParameterLayout

__all__ = ["ControllerSymbols", "controller_symbols", "tracked_signal", "tracking_error",
           "fast_term"]


@dataclass(frozen=True)
class ControllerSymbols:
    n_links: int
    x: ca.SX        #: plant state [q, q̇, q_m, q̇_m]
    target: ca.SX   #: compared signal (u_m or y_m), [x, y, ẋ, ẏ]
    p: ca.SX        #: packed arm parameters

    @property
    def q(self):
        return self.x[:self.n_links]

    @property
    def dq(self):
        return self.x[self.n_links:2 * self.n_links]

    @property
    def dqm(self):
        return self.x[3 * self.n_links:]


def controller_symbols(n_links: int) -> ControllerSymbols:
    layout = ParameterLayout(n_links)
    return ControllerSymbols(n_links, ca.SX.sym("x", 4 * n_links), ca.SX.sym("target", 4),
                             ca.vertcat(*[ca.SX.sym(name) for name in layout.names]))


def tracked_signal(tracks: Tracks, xm, um):
    """What the law compares y_p with (``gains.Tracks``): u_m, x_m or [x_m, y_m, ẋ_d, ẏ_d]."""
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
