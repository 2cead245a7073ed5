"""A law's settings, what the laws compare, and the reference model they run beside
(paper Sections IV, VI): the declaration of a setting (``Setting``, ``setting``,
``DeclaredSettings``), the tracked signal, the form and settings of eq. (49), and the
order of the task-space signals (``TASK_SIGNAL``). The paper's values are the defaults
(``presets``).

A law declares each of its settings once, as a field of its settings dataclass::

    kv: float = setting("msac.kv", "K_v", Range(0, 1e6, unit="N·m·s/rad"), "the fast term")

whose default is the key's in the one defaults table (``presets.defaults``, read when an
object is built: the paper's set-up, ``presets.PAPER``, until ``set_defaults`` changes it;
``reset_defaults`` or ``use_preset("paper")`` restores it; python-control's
``config.defaults`` is the model).

Its name is the field's (the keyword, the settings file's key, the C index
``FJ_<LAW>_G_<NAME>``, the FMU's parameter), and its symbol, unit, range and default are
read from there by the law (``Law.settings``, ``Law.settings_ranges``), the validation,
``pack()``, the settings files, the generated C, the FMU, ``fjm laws`` and the docs.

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
from contextlib import contextmanager
from dataclasses import dataclass
from enum import Enum
from functools import lru_cache

import numpy as np

from ..core.choices import Choice, Range, vector
from . import presets

__all__ = ["Setting", "setting", "given", "preset", "declared_settings", "set_defaults",
           "reset_defaults", "use_preset", "defaults_as", "checked_defaults", "DeclaredSettings", "Tracks",
           "ReferenceForm", "ReferenceStart", "ReferenceSettings", "Tolerances", "tolerances",
           "TASK_SIGNAL",
           "REFERENCE_SETTINGS"]

_KEY = "fjmodel.setting"
_PER = "fjmodel.setting.per"


@dataclass(frozen=True)
class Setting:
    """One declared setting of a law: ``name`` (its field), the paper's ``symbol``, its
    allowed ``range`` (with the unit), ``default``, what it does (``doc``) and the names
    it had before (``aliases``: the C keeps them as deprecated macros)."""

    name: str
    symbol: str
    range: Range
    #: None for a setting with no default (``given``: the user or a rule gives it); ()
    #: for an optional one given per joint or axis (none)
    default: float | tuple | None
    doc: str
    aliases: tuple[str, ...] = ()
    #: None: one number; ``"joint"``: one per joint; ``"axis"``: one per axis (3)
    per: str | None = None

    @property
    def unit(self) -> str:
        return self.range.unit


def setting(key: str, symbol: str, range_: Range, doc: str, aliases=(), default=None):
    """A settings dataclass field declaring one setting (``Setting``): the key of its
    default in the defaults table (``presets.defaults``, read when an object is built),
    the paper's symbol, its range with unit, what it does, former names; ``default``: a
    law beyond the paper's brings its own default into the table (a key the paper's
    preset lacks; a second declaration of that key, another class's field reading the
    same default, gives none)."""
    if key not in presets.PAPER and (default is not None or key not in _OWN):
        if default is None:
            raise ValueError(f"setting {key!r}: not a key of presets.PAPER; give its "
                             "default=")
        _OWN[key] = range_.check("setting", key, default)
        presets.defaults.setdefault(key, _OWN[key])
    _RANGES[key] = range_
    return dataclasses.field(default_factory=lambda: presets.defaults[key],
                             metadata={_KEY: (symbol, range_, doc, tuple(aliases), key)})


def given(symbol: str, range_: Range, doc: str, per: str | None = None,
          optional: bool = False):
    """A settings dataclass field declaring a setting with no default: the user or a rule
    gives it (a robot's gains, from ``joint_gains``). ``per``: ``"joint"`` (a tuple of one
    number per joint, as many as the settings' other per-joint fields) or ``"axis"`` (one
    per axis of the frame's position, 3); ``optional``: empty by default (none: MSAC's
    ceilings).

    Parameters
    ----------
    symbol : str
        The symbol (the paper's, or the law's).
    range_ : Range
        Each number's allowed range, with the unit.
    doc : str
        What it does.
    per : {None, "joint", "axis"}, optional
        One number, or one per joint or axis.
    optional : bool, optional
        Empty by default (only with ``per``).
    """
    if per not in (None, "joint", "axis") or (optional and per is None):
        raise ValueError(f"given {symbol!r}: per must be None, 'joint' or 'axis' (optional "
                         "only with per)")
    meta = {_KEY: (symbol, range_, doc, (), None), _PER: per}
    return dataclasses.field(default=(), metadata=meta) if optional else \
        dataclasses.field(metadata=meta)


def preset(key: str):
    """A settings dataclass field (not a number: a choice) whose default is the defaults
    table's ``key``, read when an object is built."""
    if key not in presets.PAPER:
        raise ValueError(f"field {key!r}: no default of that key in presets.PAPER")
    return dataclasses.field(default_factory=lambda: presets.defaults[key])


#: the range of each declared setting's default, by key (``set_defaults`` checks them)
_RANGES: dict[str, Range] = {}
#: the defaults of the settings beyond the paper's preset (laws registered later)
_OWN: dict[str, float] = {}


def declared_settings(settings_type) -> tuple[Setting, ...]:
    """The settings ``settings_type`` (a dataclass or an instance) declares with
    ``setting``, in field order: the packed order g, their defaults the table's now."""
    if not dataclasses.is_dataclass(settings_type):
        return ()
    cls = settings_type if isinstance(settings_type, type) else type(settings_type)
    return tuple(Setting(name, symbol, rng, presets.defaults[key] if key is not None
                         else default, doc, aliases, per)
                 for name, symbol, rng, doc, aliases, key, default, per in _declarations(cls))


@lru_cache(maxsize=None)
def _declarations(cls) -> tuple:
    """(name, symbol, range, doc, aliases, table key, default if no key, per) of each
    setting ``cls`` declares: read once per class (a sweep builds thousands of settings)."""
    out = []
    for f in dataclasses.fields(cls):
        if _KEY in f.metadata:
            symbol, rng, doc, aliases, key = f.metadata[_KEY]
            default = None if key is not None or f.default is dataclasses.MISSING else f.default
            out.append((f.name, symbol, rng, doc, aliases, key, default, f.metadata.get(_PER)))
    return tuple(out)


def checked_defaults(changes: dict, owner: str = "set_defaults") -> dict:
    """``changes`` checked against the defaults table (its keys, each setting's range, each
    choice's values): the checked values, or one line naming the bad key.

    Parameters
    ----------
    changes : dict
        key -> value.
    owner : str, optional
        What the error names.
    """
    if not isinstance(changes, dict):
        raise ValueError(f"{owner} takes a table of key -> value; got "
                         f"{type(changes).__name__}")
    from . import limits, task_space  # noqa: F401  (declaring limits.*, gain_rule.*, ...)
    choices = {"tracks": Tracks, "form": ReferenceForm, "initial": ReferenceStart}
    checked = {}
    for key, value in changes.items():
        if key not in presets.PAPER and key not in _OWN:
            raise ValueError(f"{owner}: unknown key {key!r}; allowed: "
                             f"{', '.join(sorted({**presets.PAPER, **_OWN}))}")
        field_name = key.split(".")[-1]
        if key in _RANGES:
            checked[key] = _RANGES[key].check("defaults", key, value)
        elif field_name in choices:
            checked[key] = choices[field_name].parse(value).value
        else:                            # a number the class checks (sli.prior_fraction)
            checked[key] = Range().check("defaults", key, value)
    return checked


def set_defaults(changes: dict) -> None:
    """Change defaults of the table (``{"msac.kv": 20.0, "reference.wn": 5.0}``): every
    settings object built afterwards takes them (a sweep made afterwards carries them to
    its workers); a key the table lacks or a value out of its setting's range is refused
    (one line), and nothing changes.

    Parameters
    ----------
    changes : dict
        key -> value; the keys are ``presets.PAPER``'s (``fjm laws`` lists a law's).
    """
    presets.defaults.update(checked_defaults(changes))


@contextmanager
def defaults_as(table: dict):
    """Within the block the defaults table is ``table`` (a sweep's, in its worker); the
    one before is restored after it.

    Parameters
    ----------
    table : dict
        key -> value (``presets.defaults``' keys).
    """
    saved = dict(presets.defaults)
    presets.defaults.clear()
    presets.defaults.update({**_OWN, **table})   # a key declared after the table was taken
    try:
        yield
    finally:
        presets.defaults.clear()
        # and a key declared within the block (a module first imported there: the
        # limits, a law) keeps its default after it
        presets.defaults.update({**_OWN, **saved})


def reset_defaults() -> None:
    """Restore the paper's defaults (``presets.PAPER``)."""
    use_preset("paper")


def use_preset(name: str) -> None:
    """Make the named preset (``presets.PRESETS``: ``"paper"``) the defaults (the laws
    beyond it keep their own).

    Parameters
    ----------
    name : str
        The preset.
    """
    if name not in presets.PRESETS:
        raise ValueError(f"preset {name!r}: allowed {', '.join(presets.PRESETS)}")
    presets.defaults.clear()
    presets.defaults.update({**_OWN, **presets.PRESETS[name]})


class DeclaredSettings:
    """Base of a law's settings dataclass whose settings are declared with ``setting``:
    each is checked against its range (one line naming the class, field and range), the
    tracked signal parsed, and ``pack()`` is g in the declared order."""

    def __post_init__(self) -> None:
        owner = type(self).__name__
        joints = None
        for name, _, rng, _, _, _, default, per in _declarations(type(self)):
            value = getattr(self, name)
            if per is None:
                object.__setattr__(self, name, rng.check(owner, name, value))
                continue
            if default == () and isinstance(value, (tuple, list)) and not value:
                object.__setattr__(self, name, ())
                continue                                 # optional, none given
            size = 3 if per == "axis" else joints
            v = vector(value, size if size is not None else len(np.atleast_1d(value)),
                       f"{owner}.{name}")
            if per == "joint":
                joints = len(v)
            object.__setattr__(self, name, tuple(
                rng.check(owner, f"{name}[{i}]", x) for i, x in enumerate(v)))
        if hasattr(self, "tracks"):
            object.__setattr__(self, "tracks", Tracks.parse(self.tracks))

    def pack(self) -> np.ndarray:
        """The packed settings g, in the declared order (``Law.settings``; a setting per
        joint or axis gives its numbers in turn)."""
        declared = _declarations(type(self))
        if all(d[-1] is None for d in declared):        # one number each: the planar laws
            return np.array([getattr(self, d[0]) for d in declared], dtype=float)
        return np.hstack([np.atleast_1d(getattr(self, d[0])) for d in declared]).astype(float)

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

    form: ReferenceForm = preset("reference.form")
    wn: float = setting("reference.wn", "ω_n",
                        Range(0, 1e4, low_open=True, unit="rad/s"),
                        "the reference model's natural frequency, eq. (49)")
    xi: float = setting("reference.xi", "ξ", Range(0, 100, low_open=True),
                        "the reference model's damping ratio, eq. (49)")
    initial: ReferenceStart = preset("reference.initial")

    def __post_init__(self) -> None:
        object.__setattr__(self, "form", ReferenceForm.parse(self.form))
        object.__setattr__(self, "initial", ReferenceStart.parse(self.initial))
        super().__post_init__()


#: order of the packed reference settings r = [ω_n, ξ], and their ranges (declared above)
REFERENCE_SETTINGS = tuple((s.name, s.range) for s in declared_settings(ReferenceSettings))


_TOLERANCE = Range(0, 0.1, low_open=True)


@dataclass(frozen=True)
class Tolerances(DeclaredSettings):
    """The adaptive integrators' tolerances when a call gives none, keys of the defaults
    table: a run's (``simulate``, ``simulate_robot``, a batch: ``simulate.rtol``,
    ``simulate.atol``) and a sweep's (``sweep.rtol``, ``sweep.atol``: looser, within 1e-6 m
    of the converged figures on the paper's arm).

    Parameters
    ----------
    rtol, atol, sweep_rtol, sweep_atol : float, optional
        In (0, 0.1].
    """

    rtol: float = setting("simulate.rtol", "rtol", _TOLERANCE, "a run's relative tolerance",
                          default=1e-8)
    atol: float = setting("simulate.atol", "atol", _TOLERANCE, "a run's absolute tolerance",
                          default=1e-10)
    sweep_rtol: float = setting("sweep.rtol", "rtol", _TOLERANCE,
                                "a sweep's relative tolerance", default=1e-7)
    sweep_atol: float = setting("sweep.atol", "atol", _TOLERANCE,
                                "a sweep's absolute tolerance", default=1e-9)


def tolerances(owner: str, rtol=None, atol=None, *, kind: str = "simulate",
               table: dict | None = None, range_: Range = _TOLERANCE) -> tuple[float, float]:
    """(rtol, atol): each the one given, else the defaults table's ``<kind>.rtol``,
    ``<kind>.atol`` (``Tolerances``), checked against ``range_`` (one line naming
    ``owner``).

    Parameters
    ----------
    owner : str
        What the error names (``simulate``, ``sweep``, ...).
    rtol, atol : float, optional
        Given tolerances (None: the table's).
    kind : {"simulate", "sweep"}, optional
        Whose defaults.
    table : dict, optional
        The defaults table (default the one in force; a sweep's own).
    range_ : Range, optional
        The allowed range (default (0, 0.1]).
    """
    table = presets.defaults if table is None else table
    return tuple(range_.check(owner, name, table[f"{kind}.{name}"] if v is None else v)
                 for name, v in (("rtol", rtol), ("atol", atol)))
