"""The MSAC direct adaptive composite law, eqs. (39)–(44), decentralized (Section IV):

    K_pe = [[x_e² Γ_pp, 0, ẋ_e² Γ_dp, 0], [0, y_e² Γ_pp, 0, ẏ_e² Γ_dp]]          eq. (42)
    K̇_Ie = [[x_e² Γ_pi − σ_p K_Ie11, 0, ẋ_e² Γ_di − σ_d K_Ie13, 0],
            [0, y_e² Γ_pi − σ_p K_Ie22, 0, ẏ_e² Γ_di − σ_d K_Ie24]]              eq. (43)
    K_e = [K_p  K_d] = K_pe + K_Ie                                               eq. (41)
    τ = J(q)ᵀ K_e e_y + K_v (q̇ − q̇_m)                                           eq. (44)

The four non-zero entries of K_Ie are the law's state z = k_I = [K_Ie11, K_Ie22, K_Ie13,
K_Ie24] (``MSAC_GAIN_STATE``), integrated with the plant. Settings g = [Γ_pp, Γ_pi, Γ_dp,
Γ_di, σ_p, σ_d, K_v, K̄_Ip, K̄_Id, K_n, G_c], declared once as the fields of ``MsacSettings``. The law reports K_e.
K_n damps the self-motion of a redundant arm (n > 2, ``composite.null_space_term``), G_c
is the compensated fraction of gravity (``composite.gravity_term``), both beyond the paper.

Beyond the paper, the optional projection: with bounds K̄_Ip (on K_Ie11, K_Ie22) and K̄_Id
(on K_Ie13, K_Ie24), a gain at or above its bound has its rate cut to min(rate, 0), so
K_Ie never leaves [0, K̄] once inside it. With infinite bounds (the paper) the rate is
eq. (43) exactly, bit for bit.

Examples
--------
>>> MSAC.name, MSAC.state
('msac', ('KIe11', 'KIe22', 'KIe13', 'KIe24'))
>>> MsacSettings(sigma_p=1.0)
Traceback (most recent call last):
...
ValueError: MsacSettings.sigma_p = 1 is out of range; allowed range [0, 1)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import casadi as ca

from ..core.choices import Range
from ..deprecation import renamed
from .composite import GAIN_NAMES, GAIN_UNITS, tracking_error, transpose_jacobian_torque
from .law import Composite, Law, LawExpressions, register
from .settings import DeclaredSettings, Tracks, declared_settings, preset, setting

__all__ = ["MsacSettings", "MSAC", "MSAC_GAIN_STATE", "MSAC_SETTINGS"]

#: the names before 0.3 (one release): MsacGains
__getattr__ = renamed(__name__, {"MsacGains": "MsacSettings"},
                      "a law has settings, not only gains")

#: the law state k_I: the non-zero entries of K_Ie, eq. (43)
MSAC_GAIN_STATE = ("KIe11", "KIe22", "KIe13", "KIe24")
_RATE = Range(0, 1e6)
_SIGMA = Range(0, 1, high_open=True)
_BOUND = Range(0, math.inf, low_open=True, unit="N/m or N·s/m", inf_ok=True)
_DAMPING = Range(0, 1e6, unit="N·m·s/rad")


@dataclass(frozen=True)
class MsacSettings(DeclaredSettings):
    """MSAC adaptation, eqs. (42)–(43), Section VI: Γ_pp = Γ_pi = 150, Γ_dp = Γ_di = 25,
    σ_p = 0.008, σ_d = 0.023, K_v = diag(35), K_Ie(0) = 0, tracking the reference
    model's position with the command's velocity (``presets``).

    ``kp_integral_max``, ``kd_integral_max`` (beyond the paper; off, i.e. infinite, by
    default): bounds on the integral gains K_Ie11, K_Ie22 and K_Ie13, K_Ie24. With a
    finite bound eq. (43) is projected, so the adaptation stays bounded forever;
    ``analysis.msac_integral_bound`` derives a bound from the stability map. ``kn``: the
    null-space damping of a redundant arm (n > 2); ``gravity_compensation``: the fraction
    G_c of gravity compensated (an arm under gravity); both beyond the paper.

    Parameters
    ----------
    gamma_pp, gamma_pi : float, optional
        Γ_pp, Γ_pi of the proportional gains, eqs. (42)–(43) (default 150 each).
    gamma_dp, gamma_di : float, optional
        Γ_dp, Γ_di of the derivative gains (default 25 each).
    sigma_p, sigma_d : float, optional
        The σ-modification's leakage (default 0.008, 0.023).
    kv : float, optional
        K_v [N·m·s/rad], the fast term on q̇ − q̇_m (default 35).
    tracks : Tracks, optional
        The signal the law tracks (default the paper's reading, ``presets``).
    kp_integral_max, kd_integral_max : float, optional
        Bounds on the integral gains (default inf: the paper's law).
    kn : float, optional
        Null-space damping [N·m·s/rad] of a redundant arm.
    gravity_compensation : float, optional
        G_c ∈ [0, 1].

    Examples
    --------
    >>> MsacSettings().gamma_pp, MsacSettings(kv=20.0).kv
    (150.0, 20.0)
    """

    gamma_pp: float = setting("msac.gamma_pp", "Γ_pp", _RATE,
                              "adaptation rate of the proportional gains, eq. (42)")
    gamma_pi: float = setting("msac.gamma_pi", "Γ_pi", _RATE,
                              "adaptation rate of their integral part, eq. (43)")
    gamma_dp: float = setting("msac.gamma_dp", "Γ_dp", _RATE,
                              "adaptation rate of the derivative gains, eq. (42)")
    gamma_di: float = setting("msac.gamma_di", "Γ_di", _RATE,
                              "adaptation rate of their integral part, eq. (43)")
    sigma_p: float = setting("msac.sigma_p", "σ_p", _SIGMA,
                             "σ-modification leakage of the proportional gains, eq. (43)")
    sigma_d: float = setting("msac.sigma_d", "σ_d", _SIGMA,
                             "σ-modification leakage of the derivative gains, eq. (43)")
    kv: float = setting("msac.kv", "K_v", _DAMPING, "the fast term on q̇ − q̇_m, "
                        "eq. (44)", aliases=("Kv",))
    tracks: Tracks = preset("msac.tracks")
    kp_integral_max: float = setting("msac.kp_integral_max", "K̄_Ip", _BOUND, "bound of K_Ie11, K_Ie22 "
                                     "(inf: none, the paper)", aliases=("KIp_max",))
    kd_integral_max: float = setting("msac.kd_integral_max", "K̄_Id", _BOUND, "bound of K_Ie13, K_Ie24 "
                                     "(inf: none, the paper)", aliases=("KId_max",))
    kn: float = setting("msac.kn", "K_n", _DAMPING,
                        "null-space damping of a redundant arm (n > 2)", aliases=("Kn",))
    gravity_compensation: float = setting("msac.gravity_compensation", "G_c", Range(0, 1),
                                          "the compensated fraction of gravity",
                                          aliases=("Gc",))

    @property
    def law(self) -> Law:
        return MSAC

    @property
    def bounded(self) -> bool:
        """True when the integral gains are projected onto a bound."""
        return math.isfinite(self.kp_integral_max) or math.isfinite(self.kd_integral_max)

def _expressions(s, kI, g) -> LawExpressions:
    gpp, gpi, gdp, gdi, sp, sd, kv, kp_max, kd_max, kn, gc = (g[i] for i in
                                                              range(len(MSAC.settings)))
    e, J = tracking_error(s)
    e2 = e * e
    kpe = ca.vertcat(e2[0] * gpp, e2[1] * gpp, e2[2] * gdp, e2[3] * gdp)       # eq. (42)
    ke = kpe + kI                                                              # eq. (41)
    tau = transpose_jacobian_torque(s, e, J, ke, kv, kn, gc)                      # eq. (44)
    rate = [e2[0] * gpi - sp * kI[0], e2[1] * gpi - sp * kI[1],                 # eq. (43)
            e2[2] * gdi - sd * kI[2], e2[3] * gdi - sd * kI[3]]
    bound = [kp_max, kp_max, kd_max, kd_max]
    # the projection: at or above its bound a gain's rate is min(rate, 0)
    kI_dot = ca.vertcat(*[rate[i] - (kI[i] >= bound[i]) * ca.fmax(rate[i], 0)
                          for i in range(4)])
    return LawExpressions(tau, ke, kI_dot)


def _hint(gains: MsacSettings, reason: str) -> str | None:
    if gains.kv == 0:
        return "no joint damping (K_v = 0): the elastic modes of the joints are undamped"
    if "gain" in reason:
        return "adaptive gains ran away (sigma too small or Gamma too large)"
    return None


#: packed settings g, with their ranges (read from the declarations)
MSAC_SETTINGS = tuple((s.name, s.range) for s in declared_settings(MsacSettings))

MSAC = register(Law(
    name="msac", title="MSAC direct adaptive composite law",
    state=MSAC_GAIN_STATE, monitor=GAIN_NAMES,
    expressions=_expressions, settings_type=MsacSettings,
    divergence_hint=_hint, composite=Composite(integral_gains=lambda z: z),
    state_ceilings=("kp_integral_max", "kp_integral_max", "kd_integral_max", "kd_integral_max"), monitor_units=GAIN_UNITS,
    state_units=GAIN_UNITS))
