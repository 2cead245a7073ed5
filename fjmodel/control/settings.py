"""A law's settings, what the laws compare, and the reference model they run beside
(paper Sections IV, VI): the declaration of a setting (``Setting``, ``setting``,
``DeclaredSettings``), the tracked signal, the form and settings of eq. (49), and the
order of the task-space signals (``TASK_SIGNAL``). The paper's values are the defaults
(``presets``).

A law declares each of its settings once, as a field of its settings dataclass::

    kv: float = setting(35.0, "K_v", Range(0, 1e6, unit="N·m·s/rad"), "the fast term")

Its name is the field's (the keyword, the gains file's key, the C index
``FJ_<LAW>_G_<NAME>``, the FMU's parameter), and its symbol, unit, range and default are
read from there by the law (``Law.settings``, ``Law.settings_ranges``), the validation,
``pack()``, the gains files, the generated C, the FMU, ``fjm laws`` and the docs.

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

import dataclasses
from dataclasses import dataclass
from enum import Enum

import numpy as np

from ..core.choices import Choice, Range
from . import presets

__all__ = ["Setting", "setting", "declared_settings", "DeclaredSettings", "Tracks",
           "ReferenceForm", "ReferenceStart", "ReferenceSettings", "TASK_SIGNAL",
           "REFERENCE_SETTINGS"]

_KEY = "fjmodel.setting"


@dataclass(frozen=True)
class Setting:
    """One declared setting of a law: ``name`` (its field), the paper's ``symbol``, its
    allowed ``range`` (with the unit), ``default``, what it does (``doc``) and the names
    it had before (``aliases``: the C keeps them as deprecated macros)."""

    name: str
    symbol: str
    range: Range
    default: float
    doc: str
    aliases: tuple[str, ...] = ()

    @property
    def unit(self) -> str:
        return self.range.unit


def setting(default: float, symbol: str, range_: Range, doc: str, aliases=()):
    """A settings dataclass field declaring one setting (``Setting``): its default, the
    paper's symbol, its range with unit, what it does, and former names."""
    return dataclasses.field(default=default,
                             metadata={_KEY: (symbol, range_, doc, tuple(aliases))})


def declared_settings(settings_type) -> tuple[Setting, ...]:
    """The settings ``settings_type`` (a dataclass or an instance) declares with
    ``setting``, in field order: the packed order g."""
    if not dataclasses.is_dataclass(settings_type):
        return ()
    return tuple(Setting(f.name, *f.metadata[_KEY][:2], f.default, *f.metadata[_KEY][2:])
                 for f in dataclasses.fields(settings_type) if _KEY in f.metadata)


class DeclaredSettings:
    """Base of a law's settings dataclass whose settings are declared with ``setting``:
    each is checked against its range (one line naming the class, field and range), the
    tracked signal parsed, and ``pack()`` is g in the declared order."""

    def __post_init__(self) -> None:
        owner = type(self).__name__
        for s in declared_settings(type(self)):
            object.__setattr__(self, s.name, s.range.check(owner, s.name, getattr(self, s.name)))
        if hasattr(self, "tracks"):
            object.__setattr__(self, "tracks", Tracks.parse(self.tracks))

    def pack(self) -> np.ndarray:
        """The packed settings g, in the declared order (``Law.settings``)."""
        return np.array([getattr(self, s.name) for s in declared_settings(type(self))])

    def as_dict(self) -> dict:
        """Every field, JSON- and TOML-ready (a choice by its value), in field order: what
        a record or a file of these settings holds (``from_dict`` reads it back)."""
        return {f.name: getattr(self, f.name).value if isinstance(getattr(self, f.name), Enum)
                else getattr(self, f.name) for f in dataclasses.fields(self)}

    @classmethod
    def from_dict(cls, d: dict):
        """The settings of an ``as_dict`` mapping (the checks as the constructor's).

        Parameters
        ----------
        d : dict
            ``as_dict``'s mapping (or a subset: the rest keep their defaults).
        """
        return cls(**d)

#: order of the task-space signals u_m, y_m, y_p, e_y (eqs. 48–50)
TASK_SIGNAL = ("x", "y", "xdot", "ydot")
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
class ReferenceSettings(DeclaredSettings):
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
    wn: float = setting(presets.PAPER_REFERENCE_WN, "ω_n",
                        Range(0, 1e4, low_open=True, unit="rad/s"),
                        "the reference model's natural frequency, eq. (49)")
    xi: float = setting(presets.PAPER_REFERENCE_XI, "ξ", Range(0, 100, low_open=True),
                        "the reference model's damping ratio, eq. (49)")
    initial: ReferenceStart = ReferenceStart(presets.PAPER_REFERENCE_INITIAL)

    def __post_init__(self) -> None:
        object.__setattr__(self, "form", ReferenceForm.parse(self.form))
        object.__setattr__(self, "initial", ReferenceStart.parse(self.initial))
        super().__post_init__()


#: order of the packed reference settings r = [ω_n, ξ], and their ranges (declared above)
REFERENCE_SETTINGS = tuple((s.name, s.range) for s in declared_settings(ReferenceSettings))
