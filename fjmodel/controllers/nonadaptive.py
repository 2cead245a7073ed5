"""The nonadaptive transpose-Jacobian composite law (Section VI):

    τ = J(q)ᵀ [K_p e_pos + K_d e_vel] + K_v (q̇ − q̇_m)

the slow term of eq. (39) with constant gains plus the fast term of eq. (38), where
e = target − y_p and the target is the command u_m or the reference output y_m
(``Tracks``). Gains g = [K_p, K_d, K_v] (scalars times identity).
"""

from __future__ import annotations

from functools import lru_cache

import casadi as ca
import numpy as np

from ..gains import NonadaptiveGains
from ..params import ArmParameters
from .common import controller_symbols, fast_term, tracking_error

__all__ = ["nonadaptive_functions", "NonadaptiveController"]


@lru_cache(maxsize=None)
def nonadaptive_functions(n_links: int) -> dict[str, ca.Function]:
    """``fj_nonadaptive_torque(x, target, g, p) -> tau``."""
    s = controller_symbols(n_links)
    g = ca.SX.sym("g", 3)
    e, J = tracking_error(s)
    force = ca.vertcat(g[0] * e[0] + g[1] * e[2], g[0] * e[1] + g[1] * e[3])
    tau = ca.mtimes(J.T, force) + fast_term(s, g[2])
    return {"torque": ca.Function("fj_nonadaptive_torque", [s.x, s.target, g, s.p], [tau],
                                  ["x", "target", "g", "p"], ["tau"], {"cse": True})}


class NonadaptiveController:
    """numpy wrapper: τ for one arm parameter set and one set of gains."""

    def __init__(self, params: ArmParameters, gains: NonadaptiveGains = NonadaptiveGains()):
        self.p, self.g = params.pack(), gains.pack()
        self.function = nonadaptive_functions(params.n_links)["torque"]

    def torque(self, x, target) -> np.ndarray:
        """τ [N·m] for plant state x and compared signal target = [x, y, ẋ, ẏ]."""
        return np.asarray(self.function(x, target, self.g, self.p), dtype=float).ravel()
