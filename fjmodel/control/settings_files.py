"""A law's gains (and the reference model beside it) in a TOML file.

    law = "msac"                      # a registered law: msac, nonadaptive, ...
    tracks = "reference_position"     # optional: command, reference, reference_position

    [gains]                           # the fields of the law's settings dataclass
    gamma_pp = 150.0                  # (MsacGains, NonadaptiveGains, ...): any left out
    kv = 35.0                         # keep their defaults; inf is "no bound"
    kp_integral_max = inf

    [reference]                       # optional: eq. (49), ReferenceSettings
    form = "second_order"             # second_order, feedforward, printed
    wn = 9.3991                       # rad/s
    xi = 0.8494
    initial = "at_rest"               # at_rest, on_command

``load_settings(path)`` returns ``(settings, reference)`` (reference None when the file has
no ``[reference]``); ``save_settings`` writes one back. A bad file is one line naming the
file, the key and what is allowed.

Examples
--------
>>> import tempfile, pathlib
>>> from fjmodel import MsacGains
>>> f = pathlib.Path(tempfile.mkdtemp()) / "gains.toml"
>>> _ = save_settings(MsacGains(kv=20.0), f)
>>> load_settings(f)[0] == MsacGains(kv=20.0)
True
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

from ..files import input_path, read_toml, write_text
from .law import law_named, registered_laws
from .settings import ReferenceForm, ReferenceSettings, ReferenceStart, Tracks

__all__ = ["load_settings", "save_settings", "settings_from_dict"]

_TOP = {"law", "tracks", "gains", "reference"}
_REFERENCE = {"form", "wn", "xi", "initial"}


def _gain_fields(settings_type) -> list[str]:
    return [f.name for f in dataclasses.fields(settings_type) if f.name != "tracks"
            and not f.name.startswith("_")]


def settings_from_dict(data: dict, source: str = "gains"):
    """(law settings, ReferenceSettings or None) from a parsed mapping."""
    def fail(message: str) -> ValueError:
        return ValueError(f"{source}: {message}")

    if not isinstance(data, dict):
        raise fail("expected a table at the top level")
    unknown = sorted(set(data) - _TOP)
    if unknown:
        raise fail(f"unknown key {unknown[0]!r}; allowed keys: {', '.join(sorted(_TOP))}")
    if "law" not in data:
        raise fail(f"missing key 'law'; allowed: {', '.join(l.name for l in registered_laws())}")
    try:
        law = law_named(data["law"])
    except ValueError as err:
        raise fail(f"law: {err}") from None
    if law.settings_type is None:
        raise fail(f"law {law.name!r} has no settings dataclass to read")
    gains = data.get("gains", {})
    if not isinstance(gains, dict):
        raise fail("[gains] must be a table")
    allowed = _gain_fields(law.settings_type)
    unknown = sorted(set(gains) - set(allowed))
    if unknown:
        raise fail(f"gains: unknown key {unknown[0]!r} for the {law.name} law; allowed keys: "
                   f"{', '.join(allowed)}")
    for key, value in gains.items():
        items = value if isinstance(value, list) else [value]
        if not items or any(isinstance(v, bool) or not isinstance(v, (int, float))
                            for v in items):
            raise fail(f"gains: {key} = {value!r} is not a number (or a list of numbers)")
    kwargs = dict(gains)
    if "tracks" in data:
        kwargs["tracks"] = data["tracks"]
    try:
        settings = law.settings_type(**kwargs)
    except ValueError as err:
        raise fail(str(err)) from None
    reference = None
    if "reference" in data:
        ref = data["reference"]
        if not isinstance(ref, dict):
            raise fail("[reference] must be a table")
        unknown = sorted(set(ref) - _REFERENCE)
        if unknown:
            raise fail(f"reference: unknown key {unknown[0]!r}; allowed keys: "
                       f"{', '.join(sorted(_REFERENCE))}")
        try:
            reference = ReferenceSettings(**ref)
        except ValueError as err:
            raise fail(f"reference: {err}") from None
    return settings, reference


def load_settings(path):
    """(settings, reference or None) of a gains file (schema above).

    Parameters
    ----------
    path : str or pathlib.Path
        The TOML file.

    Returns
    -------
    tuple
        (the law's settings, ``ReferenceSettings`` or None).

    Raises
    ------
    ValueError
        One line naming the file, the key and the allowed range.
    """
    path = input_path(path, "load_settings")
    data = read_toml(path)
    return settings_from_dict(data, str(path))


def _value(v) -> str:
    if isinstance(v, (tuple, list)):
        return "[" + ", ".join(_value(x) for x in v) + "]"
    if isinstance(v, float) and math.isinf(v):
        return "inf" if v > 0 else "-inf"
    if isinstance(v, (ReferenceForm, ReferenceStart, Tracks)):
        return f'"{v.value}"'
    return repr(float(v))


def save_settings(settings, path, reference: ReferenceSettings | None = None) -> Path:
    """Write a law's settings (and a reference model) as a gains file, atomically.

    Parameters
    ----------
    settings : MsacGains, NonadaptiveGains or SliGains
        The law's settings.
    path : str or pathlib.Path
        The TOML file to write.
    reference : ReferenceSettings, optional
        The reference model to write beside them.

    Returns
    -------
    pathlib.Path
        ``load_settings`` reads it back equal.
    """
    law = getattr(settings, "law", None)
    if law is None or law.settings_type is None or not isinstance(settings, law.settings_type):
        raise ValueError(f"settings must be a law's settings (MsacGains, NonadaptiveGains, "
                         f"...); got {type(settings).__name__}")
    out = [f'law = "{law.name}"', f'tracks = "{settings.tracks.value}"', "", "[gains]"]
    declared = {d.name: d for d in law.declared}

    def note(name: str) -> str:              # the declaration's symbol and unit
        d = declared.get(name)
        return "" if d is None else f"  # {d.symbol}" + (f" [{d.unit}]" if d.unit else "")
    out += [f"{name} = {_value(getattr(settings, name))}{note(name)}" for name in
            _gain_fields(law.settings_type) if getattr(settings, name) is not None]
    if reference is not None:
        out += ["", "[reference]"] + [f"{name} = {_value(getattr(reference, name))}"
                                      for name in ("form", "wn", "xi", "initial")]
    return write_text(Path(path), "\n".join(out) + "\n")
