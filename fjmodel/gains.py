"""Controller settings (paper Sections IV and VI): gains, the reference model, the
tracked signal, with the paper's values as defaults, validated like ``params.py``.

Also fixes the order of the controller-side packed vectors: the MSAC integral-gain state
``k_I`` (``MSAC_GAIN_STATE``) and the task-space signals (``TASK_SIGNAL``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import presets
from .params import Choice, check_range

__all__ = ["Tracks", "ReferenceForm", "ReferenceStart", "ReferenceSettings",
           "NonadaptiveGains", "MsacGains", "MSAC_GAIN_STATE", "MSAC_SETTINGS",
           "NONADAPTIVE_SETTINGS", "TASK_SIGNAL", "ClosedLoopLayout"]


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
    ``fjm calibrate`` found (``presets``)."""

    form: ReferenceForm = ReferenceForm(presets.PAPER_REFERENCE_FORM)
    wn: float = presets.PAPER_REFERENCE_WN
    xi: float = presets.PAPER_REFERENCE_XI
    initial: ReferenceStart = ReferenceStart(presets.PAPER_REFERENCE_INITIAL)

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        set_(self, "form", ReferenceForm.parse(self.form))
        set_(self, "initial", ReferenceStart.parse(self.initial))
        set_(self, "wn", check_range("ReferenceSettings", "wn", self.wn, low=0, low_open=True,
                                unit="rad/s"))
        set_(self, "xi", check_range("ReferenceSettings", "xi", self.xi, low=0, low_open=True))

    def pack(self) -> np.ndarray:
        """``[ω_n, ξ]``."""
        return np.array([self.wn, self.xi])


@dataclass(frozen=True)
class NonadaptiveGains:
    """Transpose-Jacobian composite law, Section VI: K_p = diag(7), K_d = diag(10),
    K_v = diag(35) N·m·s/rad."""

    kp: float = presets.PAPER_KP
    kd: float = presets.PAPER_KD
    kv: float = presets.PAPER_KV
    tracks: Tracks = Tracks(presets.PAPER_NONADAPTIVE_TRACKS)

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        for name, unit in (("kp", "N/m"), ("kd", "N·s/m"), ("kv", "N·m·s/rad")):
            set_(self, name, check_range("NonadaptiveGains", name, getattr(self, name), low=0,
                                    unit=unit))
        set_(self, "tracks", Tracks.parse(self.tracks))

    def pack(self) -> np.ndarray:
        """``[K_p, K_d, K_v]``."""
        return np.array([self.kp, self.kd, self.kv])


@dataclass(frozen=True)
class MsacGains:
    """MSAC adaptation, eqs. (42)–(43), Section VI: Γ_pp = Γ_pi = 150, Γ_dp = Γ_di = 25,
    σ_p = 0.008, σ_d = 0.023, K_v = diag(35), K_Ie(0) = 0, tracking the reference
    model's position with the command's velocity (``presets``).

    ``kp_integral_max``, ``kd_integral_max`` (beyond the paper; off, i.e. infinite, by
    default): bounds on the integral gains K_Ie11, K_Ie22 and K_Ie13, K_Ie24. With a
    finite bound eq. (43) is projected: a gain at its bound stops growing (its rate is
    cut to min(rate, 0)), so the adaptation stays bounded forever; ``analysis`` derives
    a bound from the constant-gain stability map (``msac_integral_bound``).
    """

    gamma_pp: float = presets.PAPER_GAMMA_PP
    gamma_pi: float = presets.PAPER_GAMMA_PI
    gamma_dp: float = presets.PAPER_GAMMA_DP
    gamma_di: float = presets.PAPER_GAMMA_DI
    sigma_p: float = presets.PAPER_SIGMA_P
    sigma_d: float = presets.PAPER_SIGMA_D
    kv: float = presets.PAPER_KV
    tracks: Tracks = Tracks(presets.PAPER_MSAC_TRACKS)
    kp_integral_max: float = math.inf
    kd_integral_max: float = math.inf

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        for name in ("gamma_pp", "gamma_pi", "gamma_dp", "gamma_di", "kv"):
            set_(self, name, check_range("MsacGains", name, getattr(self, name), low=0))
        for name in ("kp_integral_max", "kd_integral_max"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and value == math.inf):
                value = check_range("MsacGains", name, value, low=0, low_open=True,
                                    unit="N/m or N·s/m (inf: no bound)")
            set_(self, name, float(value))
        for name in ("sigma_p", "sigma_d"):
            v = check_range("MsacGains", name, getattr(self, name), low=0, high=1)
            if v == 1:
                raise ValueError(f"MsacGains.{name} = 1 is out of range; allowed range [0, 1)")
            set_(self, name, v)
        set_(self, "tracks", Tracks.parse(self.tracks))

    @property
    def bounded(self) -> bool:
        """True when the integral gains are projected onto a bound."""
        return math.isfinite(self.kp_integral_max) or math.isfinite(self.kd_integral_max)

    def pack(self) -> np.ndarray:
        """``MSAC_SETTINGS`` order: [Γ_pp, Γ_pi, Γ_dp, Γ_di, σ_p, σ_d, K_v, K̄_Ip, K̄_Id]."""
        return np.array([self.gamma_pp, self.gamma_pi, self.gamma_dp, self.gamma_di,
                         self.sigma_p, self.sigma_d, self.kv, self.kp_integral_max,
                         self.kd_integral_max])


#: order of the MSAC integral-gain state k_I (the non-zero entries of K_Ie, eq. 43)
MSAC_GAIN_STATE = ("KIe11", "KIe22", "KIe13", "KIe24")
#: order of the packed MSAC settings g (``MsacGains.pack``)
MSAC_SETTINGS = ("gamma_pp", "gamma_pi", "gamma_dp", "gamma_di", "sigma_p", "sigma_d", "Kv",
                 "KIp_max", "KId_max")
#: order of the packed nonadaptive settings g (``NonadaptiveGains.pack``)
NONADAPTIVE_SETTINGS = ("Kp", "Kd", "Kv")
#: order of the task-space signals u_m, y_m, y_p, e_y (eqs. 48–50)
TASK_SIGNAL = ("x", "y", "xdot", "ydot")


@dataclass(frozen=True)
class ClosedLoopLayout:
    """Order of the closed-loop state X = [x, x_m, k_I]: the plant state
    (``params.StateLayout``), the reference-model state x_m = [x_m, y_m, ẋ_m, ẏ_m]
    (eq. 49) and, for MSAC only, the integral gains k_I (``MSAC_GAIN_STATE``)."""

    n_plant: int
    adaptive: bool

    @property
    def plant(self) -> slice:
        return slice(0, self.n_plant)

    @property
    def reference(self) -> slice:
        return slice(self.n_plant, self.n_plant + 4)

    @property
    def gains(self) -> slice:
        if not self.adaptive:
            raise ValueError("the nonadaptive law has no gain state")
        return slice(self.n_plant + 4, self.n_plant + 8)

    @property
    def size(self) -> int:
        return self.n_plant + (8 if self.adaptive else 4)
