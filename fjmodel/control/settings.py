"""What the laws compare, and the reference model they run beside (paper Sections IV, VI):
the tracked signal, the form and settings of eq. (49), and the order of the task-space
signals (``TASK_SIGNAL``). The paper's values are the defaults (``presets``).

Examples
--------
>>> ReferenceSettings().form.value, Tracks.parse("command")
('second_order', <Tracks.COMMAND: 'command'>)
>>> ReferenceSettings(wn=0.0)
Traceback (most recent call last):
...
ValueError: ReferenceSettings.wn = 0 is out of range; allowed range (0, 10000] rad/s
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..core.choices import Choice, Range
from . import presets

__all__ = ["Tracks", "ReferenceForm", "ReferenceStart", "ReferenceSettings", "TASK_SIGNAL",
           "REFERENCE_SETTINGS"]

#: order of the task-space signals u_m, y_m, y_p, e_y (eqs. 48–50)
TASK_SIGNAL = ("x", "y", "xdot", "ydot")
#: order of the packed reference settings r, and their ranges
REFERENCE_SETTINGS = (("wn", Range(0, 1e4, low_open=True, unit="rad/s")),
                      ("xi", Range(0, 100, low_open=True)))


class Tracks(Choice):
    """The signal a law compares the end effector with (its "y_m" in eq. 50):

    * ``COMMAND``: the raw command u_m = [x_d, y_d, ẋ_d, ẏ_d];
    * ``REFERENCE``: the reference-model output [x_m, y_m, ẋ_m, ẏ_m] (eq. 49's state);
    * ``REFERENCE_POSITION``: the reference model's position with the command's velocity,
      [x_m, y_m, ẋ_d, ẏ_d]: what eq. (49)'s B routes into the velocity rows, and the
      reading the paper's MSAC numbers pin (``fjm calibrate``; ``presets``).
    """

    COMMAND = "command"
    REFERENCE = "reference"
    REFERENCE_POSITION = "reference_position"
    label = classmethod(lambda cls: "tracked signal")


class ReferenceForm(Choice):
    """``SECOND_ORDER``: ẍ_m = ω_n²(x_d − x_m) − 2ξω_n ẋ_m, the filter eq. (49) means.
    ``FEEDFORWARD``: ẍ_m = ω_n²(x_d − x_m) + 2ξω_n(ẋ_d − ẋ_m), the same filter also fed
    the commanded velocity (eq. 49's B has velocity inputs; one reading of them).
    ``PRINTED``: eq. (49) as printed: position states integrate ẋ_d, velocity states
    decay (ẍ_m = ω_n²(x_d − x_m) − 2ξω_n ẋ_m with x_m ≡ x_d)."""

    SECOND_ORDER = "second_order"
    FEEDFORWARD = "feedforward"
    PRINTED = "printed"
    label = classmethod(lambda cls: "reference form")


class ReferenceStart(Choice):
    """Initial reference state: ``AT_REST`` at the first command point with zero velocity,
    or ``ON_COMMAND``, x_m(0) = u_m(0) (the command's initial velocity included)."""

    AT_REST = "at_rest"
    ON_COMMAND = "on_command"
    label = classmethod(lambda cls: "reference initial")


@dataclass(frozen=True)
class ReferenceSettings:
    """The ideal model of eq. (49): form, natural frequency ω_n [rad/s], damping ξ and
    initial state. The paper gives neither ω_n nor ξ; the defaults are the reading
    ``fjm calibrate`` found (``presets``).

    Parameters
    ----------
    form : ReferenceForm or str, optional
        ``second_order``, ``feedforward`` or ``printed`` (eq. 49 as printed).
    wn : float, optional
        ω_n [rad/s].
    xi : float, optional
        ξ.
    initial : ReferenceStart or str, optional
        Where the reference model starts (on the command, or at rest).
    """

    form: ReferenceForm = ReferenceForm(presets.PAPER_REFERENCE_FORM)
    wn: float = presets.PAPER_REFERENCE_WN
    xi: float = presets.PAPER_REFERENCE_XI
    initial: ReferenceStart = ReferenceStart(presets.PAPER_REFERENCE_INITIAL)

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        set_(self, "form", ReferenceForm.parse(self.form))
        set_(self, "initial", ReferenceStart.parse(self.initial))
        for name, rng in REFERENCE_SETTINGS:
            set_(self, name, rng.check("ReferenceSettings", name, getattr(self, name)))

    def pack(self) -> np.ndarray:
        """``[ω_n, ξ]`` (``REFERENCE_SETTINGS`` order)."""
        return np.array([self.wn, self.xi])
