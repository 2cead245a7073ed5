"""The nonadaptive transpose-Jacobian composite law (Section VI):

    τ = J(q)ᵀ [K_p e_pos + K_d e_vel] + K_v (q̇ − q̇_m)

the slow term of eq. (39) with constant gains plus the fast term of eq. (38), where
e = y_m − y_p and y_m is what ``NonadaptiveSettings.tracks`` names (the paper: the command).
Settings g = [K_p, K_d, K_v, K_n, G_c] (scalars times identity, declared once as the fields
of ``NonadaptiveSettings``);
K_n damps the self-motion of a redundant arm (n > 2, ``composite.null_space_term``), G_c
is the compensated fraction of gravity (``composite.gravity_term``), both beyond the paper.

Examples
--------
>>> NONADAPTIVE.name, NonadaptiveSettings().pack().tolist()
('nonadaptive', [7.0, 10.0, 35.0, 10.0, 1.0])
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca

from ..core.choices import Range
from ..deprecation import renamed
from .composite import GAIN_NAMES, GAIN_UNITS, tracking_error, transpose_jacobian_torque
from .law import Composite, Law, LawExpressions, register
from .settings import DeclaredSettings, Tracks, declared_settings, preset, setting

__all__ = ["NonadaptiveSettings", "NONADAPTIVE", "NONADAPTIVE_SETTINGS"]

#: the names before 0.3 (one release): NonadaptiveGains
__getattr__ = renamed(__name__, {"NonadaptiveGains": "NonadaptiveSettings"},
                      "a law has settings, not only gains")


@dataclass(frozen=True)
class NonadaptiveSettings(DeclaredSettings):
    """Transpose-Jacobian composite law, Section VI: K_p = diag(7), K_d = diag(10),
    K_v = diag(35) N·m·s/rad, tracking the command. Beyond the paper: ``kn``, the
    null-space damping of a redundant arm (n > 2), and ``gravity_compensation``, the
    fraction G_c of gravity compensated (an arm under gravity).

    Parameters
    ----------
    kp : float, optional
        K_p [N/m] on the task error (default 7).
    kd : float, optional
        K_d [N·s/m] on its rate (default 10).
    kv : float, optional
        K_v [N·m·s/rad], the fast term (default 35).
    tracks : Tracks, optional
        The signal tracked (default the command).
    kn : float, optional
        Null-space damping [N·m·s/rad] of a redundant arm.
    gravity_compensation : float, optional
        G_c ∈ [0, 1].
    """

    kp: float = setting("nonadaptive.kp", "K_p", Range(0, 1e6, unit="N/m"),
                        "proportional gain on the task error, eq. (44)", aliases=("Kp",))
    kd: float = setting("nonadaptive.kd", "K_d", Range(0, 1e6, unit="N·s/m"),
                        "derivative gain on the task error's rate", aliases=("Kd",))
    kv: float = setting("nonadaptive.kv", "K_v", Range(0, 1e6, unit="N·m·s/rad"),
                        "the fast term on q̇ − q̇_m", aliases=("Kv",))
    tracks: Tracks = preset("nonadaptive.tracks")
    kn: float = setting("nonadaptive.kn", "K_n", Range(0, 1e6, unit="N·m·s/rad"),
                        "null-space damping of a redundant arm (n > 2)", aliases=("Kn",))
    gravity_compensation: float = setting("nonadaptive.gravity_compensation", "G_c", Range(0, 1),
                                          "the compensated fraction of gravity",
                                          aliases=("Gc",))

    @property
    def law(self) -> Law:
        return NONADAPTIVE


def _expressions(s, z, g) -> LawExpressions:
    e, J = tracking_error(s)
    ke = ca.vertcat(g[0], g[0], g[1], g[1])
    return LawExpressions(transpose_jacobian_torque(s, e, J, ke, g[2], g[3], g[4]), ke, ca.SX(0, 1))


def _hint(gains: NonadaptiveSettings, reason: str) -> str | None:
    if gains.kv == 0:
        return "no joint damping (K_v = 0): the elastic modes of the joints are undamped"
    return None


#: packed settings g, with their ranges (read from the declarations)
NONADAPTIVE_SETTINGS = tuple((s.name, s.range) for s in declared_settings(NonadaptiveSettings))

NONADAPTIVE = register(Law(
    name="nonadaptive", title="nonadaptive transpose-Jacobian composite law",
    state=(), monitor=GAIN_NAMES,
    expressions=_expressions, settings_type=NonadaptiveSettings,
    divergence_hint=_hint, composite=Composite(), monitor_units=GAIN_UNITS))
