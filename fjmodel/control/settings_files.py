"""A law's settings (and the reference model beside it) in a TOML file: a settings file.

    law = "msac"                      # a registered law: msac, nonadaptive, ...
    tracks = "reference_position"     # optional: command, reference, reference_position

    [settings]                        # the fields of the law's settings dataclass
    gamma_pp = 150.0                  # (MsacSettings, NonadaptiveSettings, ...): any left out
    kv = 35.0                         # keep their defaults; inf is "no bound"
    kp_integral_max = inf

    [reference]                       # optional: eq. (49), ReferenceSettings
    form = "second_order"             # second_order, feedforward, printed
    wn = 9.3991                       # rad/s
    xi = 0.8494
    initial = "at_rest"               # at_rest, on_command

``load_settings(path)`` returns ``(settings, reference)`` (reference None when the file has
no ``[reference]``); ``save_settings`` writes one back. A bad file is one line naming the
file, the key and what is allowed. The table's name before 0.3, ``[gains]``, is read with
a notice.

Examples
--------
>>> import tempfile, pathlib
>>> from fjmodel import MsacSettings
>>> f = pathlib.Path(tempfile.mkdtemp()) / "msac.toml"
>>> _ = save_settings(MsacSettings(kv=20.0), f)
>>> load_settings(f)[0] == MsacSettings(kv=20.0)
True
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

from ..deprecation import former_key
from ..files import input_path, read_toml, write_text
from ..schema import Reader, toml_line
from .law import law_named, registered_laws
from .settings import ReferenceSettings, declared_settings

__all__ = ["load_settings", "save_settings", "settings_from_dict"]

_TOP = {"law", "tracks", "settings", "gains", "reference"}
#: the [reference] keys: ReferenceSettings' fields, in their order
_REFERENCE_ORDER = tuple(f.name for f in dataclasses.fields(ReferenceSettings))
_REFERENCE = set(_REFERENCE_ORDER)


def _note(declared, name: str) -> str:
    """A declared setting's symbol and unit, the comment beside it in the file."""
    d = next((d for d in declared if d.name == name), None)
    return "" if d is None else d.symbol + (f" [{d.unit}]" if d.unit else "")


def _setting_fields(settings_type) -> list[str]:
    return [f.name for f in dataclasses.fields(settings_type) if f.name != "tracks"
            and not f.name.startswith("_")]


def settings_from_dict(data: dict, source: str = "settings"):
    """(law settings, ReferenceSettings or None) from a parsed mapping."""
    r = Reader(source)
    r.table("", data)
    r.keys("", data, _TOP)
    if "gains" in data:
        if "settings" in data:
            raise r.fail("", "give [settings] once ([gains] is its name before 0.3)")
        former_key(source, "[gains]", "[settings]")
        data = {**data, "settings": data["gains"]}
    if "law" not in data:
        raise r.fail("", f"missing key 'law'; allowed: "
                     f"{', '.join(law.name for law in registered_laws())}")
    try:
        law = law_named(data["law"])
    except ValueError as err:
        raise r.fail("law", str(err)) from None
    if law.settings_type is None:
        raise r.fail("", f"law {law.name!r} has no settings dataclass to read")
    table = r.table("settings", data.get("settings", {}))
    r.keys(f"settings (the {law.name} law)", table, _setting_fields(law.settings_type))
    kwargs = {key: r.numeric("settings", key, value) for key, value in table.items()}
    if "tracks" in data:
        kwargs["tracks"] = data["tracks"]
    try:
        settings = law.settings_type(**kwargs)
    except ValueError as err:
        raise r.fail("", str(err)) from None
    reference = None
    if "reference" in data:
        ref = r.table("reference", data["reference"])
        r.keys("reference", ref, _REFERENCE)
        reference = r.build("reference", ReferenceSettings, **ref)
    return settings, reference


def load_settings(path):
    """(settings, reference or None) of a settings file (schema above).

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


def save_settings(settings, path, reference: ReferenceSettings | None = None) -> Path:
    """Write a law's settings (and a reference model) as a settings file, atomically.

    Parameters
    ----------
    settings : MsacSettings, NonadaptiveSettings or SliSettings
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
        raise ValueError(f"settings must be a law's settings (MsacSettings, NonadaptiveSettings, "
                         f"...); got {type(settings).__name__}")
    out = [toml_line("law", law.name), toml_line("tracks", settings.tracks), "", "[settings]"]
    out += [toml_line(name, getattr(settings, name), _note(law.declared, name)) for name in
            _setting_fields(law.settings_type) if getattr(settings, name) is not None]
    if reference is not None:
        out += ["", "[reference]"] + [
            toml_line(name, getattr(reference, name), _note(declared_settings(reference), name))
            for name in _REFERENCE_ORDER]
    return write_text(Path(path), "\n".join(out) + "\n")
