"""Plausibility limits of a controller's inputs and outputs (the embedded API's checks).

A measurement, command or step outside these is refused with its own status, before the
controller's state is touched; the next plausible sample is served normally. The limits
are configurable (``fj_msac_params_t.limits`` in C); the defaults bound what the paper's
class of arm can physically do, far from any nominal run, so they only catch faults
(a sensor glitch, a corrupted command, a wrong time base). The simulator's
``DivergenceBounds`` take their rate, torsion and gain bounds from here (the same keys of
the defaults table).

Examples
--------
>>> OperatingLimits().pack().tolist()[:3]
[0.05, 50.0, 100.0]
"""

from __future__ import annotations

from dataclasses import dataclass

from ..core.choices import Range
from .settings import DeclaredSettings, declared_settings, setting

__all__ = ["OperatingLimits", "DivergenceBounds", "LIMITS", "WORKSPACE_MARGIN"]

#: how close to the reach limit (and to the inner limit |l1 − l2|) a command may come [m]
WORKSPACE_MARGIN = 0.05

def _limit(name: str, unit: str, doc: str, default: float, low_open: bool = True):
    """One limit: a setting of the defaults table ``limits.<name>`` (``settings.setting``)."""
    return setting(f"limits.{name}", name, Range(0, 1e12, low_open=low_open, unit=unit), doc,
                   default=default)


@dataclass(frozen=True)
class OperatingLimits(DeclaredSettings):
    """The plausibility limits (module docstring), each a key ``limits.<name>`` of the
    defaults table (``set_defaults({"limits.max_torque": 500.0})``); ``pack()`` is the
    ``LIMITS`` order the C takes.

    Parameters
    ----------
    max_dt, max_rate, max_angle, max_torsion, command_margin, max_command_speed, max_torque, max_gain : float, optional
        ``LIMITS`` gives each one's unit and meaning.
    """

    max_dt: float = _limit("max_dt", "s", "largest time step (and RK4 stability of the "
                           "reference model)", 0.05)
    max_rate: float = _limit("max_rate", "rad/s", "|dq|, |dqm|", 50.0)
    max_angle: float = _limit("max_angle", "rad", "|q|, |qm| (unwrapped)", 100.0)
    max_torsion: float = _limit("max_torsion", "rad", "|qm - q|", 1.0)
    command_margin: float = _limit("command_margin", "m", "the command stays this far inside "
                                   "the workspace annulus", WORKSPACE_MARGIN, low_open=False)
    max_command_speed: float = _limit("max_command_speed", "m/s", "|(xdot_d, ydot_d)|", 10.0)
    max_torque: float = _limit("max_torque", "N*m", "|tau| of every joint", 1e4)
    max_gain: float = _limit("max_gain", "1", "|K_e| entries (K_pe + K_Ie)", 1e6)

    @staticmethod
    def ranges() -> tuple[Range, ...]:
        """The allowed range of each packed limit (``LIMITS`` order)."""
        return tuple(d.range for d in declared_settings(OperatingLimits))


#: packed order, unit and meaning of the limits (read from their declarations)
LIMITS = tuple((d.name, d.unit, d.doc) for d in declared_settings(OperatingLimits))


def _bound(unit: str) -> Range:
    return Range(0, 1e12, low_open=True, unit=unit)


@dataclass(frozen=True)
class DivergenceBounds(DeclaredSettings):
    """Past any of these the run is declared diverged (checked at every output sample):
    the rate, torsion and gain bounds are the plausibility limits' (the defaults table's
    ``limits.max_rate``, ``limits.max_torsion``, ``limits.max_gain``), the error bound its
    ``divergence.max_error``.

    Parameters
    ----------
    max_rate : float, optional
        |q̇|, |q̇_m| [rad/s].
    max_torsion : float, optional
        |q_m − q| [rad].
    max_error : float, optional
        The end effector's distance from the target [m].
    max_gain : float, optional
        |monitor| (the laws' K_e).
    """

    max_rate: float = setting("limits.max_rate", "max_rate", _bound("rad/s"), "|q̇|, |q̇_m|")
    max_torsion: float = setting("limits.max_torsion", "max_torsion", _bound("rad"),
                                 "|q_m − q|")
    max_error: float = setting("divergence.max_error", "max_error", _bound("m"),
                               "the end effector's distance from the target", default=5.0)
    max_gain: float = setting("limits.max_gain", "max_gain", _bound("1"),
                              "|monitor| (the laws' K_e)")
