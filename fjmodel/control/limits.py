"""Plausibility limits of a controller's inputs and outputs (the embedded API's checks).

A measurement, command or step outside these is refused with its own status, before the
controller's state is touched; the next plausible sample is served normally. The limits
are configurable (``fj_msac_params_t.limits`` in C); the defaults bound what the paper's
class of arm can physically do, far from any nominal run, so they only catch faults
(a sensor glitch, a corrupted command, a wrong time base). ``DivergenceBounds`` of the
simulator take their rate, torsion and gain bounds from here.

Examples
--------
>>> OperatingLimits().pack().tolist()[:3]
[0.05, 50.0, 100.0]
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from ..core.choices import Range

__all__ = ["OperatingLimits", "LIMITS", "WORKSPACE_MARGIN"]

#: how close to the reach limit (and to the inner limit |l1 − l2|) a command may come [m]
WORKSPACE_MARGIN = 0.05

#: packed order and meaning of the limits
LIMITS = (("max_dt", "s", "largest time step (and RK4 stability of the reference model)"),
          ("max_rate", "rad/s", "|dq|, |dqm|"),
          ("max_angle", "rad", "|q|, |qm| (unwrapped)"),
          ("max_torsion", "rad", "|qm - q|"),
          ("command_margin", "m", "the command stays this far inside the workspace annulus"),
          ("max_command_speed", "m/s", "|(xdot_d, ydot_d)|"),
          ("max_torque", "N*m", "|tau| of every joint"),
          ("max_gain", "1", "|K_e| entries (K_pe + K_Ie)"))


@dataclass(frozen=True)
class OperatingLimits:
    max_dt: float = 0.05
    max_rate: float = 50.0
    max_angle: float = 100.0
    max_torsion: float = 1.0
    command_margin: float = WORKSPACE_MARGIN
    max_command_speed: float = 10.0
    max_torque: float = 1e4
    max_gain: float = 1e6

    def __post_init__(self) -> None:
        for f, rng in zip(dataclasses.fields(self), self.ranges()):
            object.__setattr__(self, f.name, rng.check("OperatingLimits", f.name,
                                                       getattr(self, f.name)))

    def pack(self) -> np.ndarray:
        """``LIMITS`` order."""
        return np.array([getattr(self, name) for name, _, _ in LIMITS])

    @staticmethod
    def ranges() -> tuple[Range, ...]:
        """The allowed range of each packed limit (``LIMITS`` order)."""
        return tuple(Range(0, 1e12, unit=u) if n == "command_margin" else
                     Range(0, 1e12, low_open=True, unit=u) for n, u, _ in LIMITS)
