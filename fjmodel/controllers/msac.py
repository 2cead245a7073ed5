"""The MSAC direct adaptive composite law, eqs. (39)–(44), decentralized (Section IV):

    K_pe = [[x_e² Γ_pp, 0, ẋ_e² Γ_dp, 0], [0, y_e² Γ_pp, 0, ẏ_e² Γ_dp]]          eq. (42)
    K̇_Ie = [[x_e² Γ_pi − σ_p K_Ie11, 0, ẋ_e² Γ_di − σ_d K_Ie13, 0],
            [0, y_e² Γ_pi − σ_p K_Ie22, 0, ẏ_e² Γ_di − σ_d K_Ie24]]              eq. (43)
    K_e = [K_p  K_d] = K_pe + K_Ie                                               eq. (41)
    τ = J(q)ᵀ K_e e_y + K_v (q̇ − q̇_m)                                           eq. (44)

The four non-zero entries of K_Ie are the controller state k_I = [K_Ie11, K_Ie22,
K_Ie13, K_Ie24] (``gains.MSAC_GAIN_STATE``), integrated with the plant. Settings
g = [Γ_pp, Γ_pi, Γ_dp, Γ_di, σ_p, σ_d, K_v, K̄_Ip, K̄_Id] (``gains.MSAC_SETTINGS``).

Beyond the paper, the optional projection: with bounds K̄_Ip (on K_Ie11, K_Ie22) and K̄_Id
(on K_Ie13, K_Ie24), a gain at or above its bound has its rate cut to min(rate, 0), so
K_Ie never leaves [0, K̄] once inside it. With infinite bounds (the paper) the rate is
eq. (43) exactly, bit for bit.
"""

from __future__ import annotations

from functools import lru_cache

import casadi as ca
import numpy as np

from ..gains import MSAC_SETTINGS, MsacGains
from ..params import ArmParameters
from .common import controller_symbols, fast_term, tracking_error

__all__ = ["msac_functions", "MsacController"]


@lru_cache(maxsize=None)
def msac_functions(n_links: int) -> dict[str, ca.Function]:
    """``fj_msac_torque(x, target, kI, g, p) -> (tau, Ke)``,
    ``fj_msac_gain_rate(x, target, kI, g, p) -> kI_dot`` and ``fj_msac_law`` giving all
    three; Ke = [K_p11, K_p22, K_d11, K_d22]."""
    s = controller_symbols(n_links)
    kI, g = ca.SX.sym("kI", 4), ca.SX.sym("g", len(MSAC_SETTINGS))
    gpp, gpi, gdp, gdi, sp, sd, kv, kp_max, kd_max = (g[i] for i in range(len(MSAC_SETTINGS)))
    e, J = tracking_error(s)
    e2 = e * e
    kpe = ca.vertcat(e2[0] * gpp, e2[1] * gpp, e2[2] * gdp, e2[3] * gdp)       # eq. (42)
    ke = kpe + kI                                                              # eq. (41)
    force = ca.vertcat(ke[0] * e[0] + ke[2] * e[2], ke[1] * e[1] + ke[3] * e[3])
    tau = ca.mtimes(J.T, force) + fast_term(s, kv)                             # eq. (44)
    rate = [e2[0] * gpi - sp * kI[0], e2[1] * gpi - sp * kI[1],                 # eq. (43)
            e2[2] * gdi - sd * kI[2], e2[3] * gdi - sd * kI[3]]
    bound = [kp_max, kp_max, kd_max, kd_max]
    # the projection: at or above its bound a gain's rate is min(rate, 0)
    kI_dot = ca.vertcat(*[rate[i] - (kI[i] >= bound[i]) * ca.fmax(rate[i], 0)
                          for i in range(4)])
    args, names = [s.x, s.target, kI, g, s.p], ["x", "target", "kI", "g", "p"]
    return {
        "torque": ca.Function("fj_msac_torque", args, [tau, ke], names, ["tau", "Ke"],
                              {"cse": True}),
        "gain_rate": ca.Function("fj_msac_gain_rate", args, [kI_dot], names, ["kI_dot"],
                                 {"cse": True}),
        # both at once, sharing the kinematics: what one controller step evaluates
        "law": ca.Function("fj_msac_law", args, [tau, ke, kI_dot], names,
                           ["tau", "Ke", "kI_dot"], {"cse": True}),
    }


class MsacController:
    """numpy wrapper: τ, K_e and k̇_I for one arm parameter set and one set of gains."""

    def __init__(self, params: ArmParameters, gains: MsacGains = MsacGains()):
        self.p, self.g = params.pack(), gains.pack()
        self.functions = msac_functions(params.n_links)

    def torque(self, x, target, k_integral) -> tuple[np.ndarray, np.ndarray]:
        """(τ [N·m], K_e = [K_p11, K_p22, K_d11, K_d22]), eqs. (41), (44)."""
        tau, ke = self.functions["torque"](x, target, k_integral, self.g, self.p)
        return np.asarray(tau, dtype=float).ravel(), np.asarray(ke, dtype=float).ravel()

    def gain_rate(self, x, target, k_integral) -> np.ndarray:
        """k̇_I, eq. (43)."""
        return np.asarray(self.functions["gain_rate"](x, target, k_integral, self.g, self.p),
                          dtype=float).ravel()
