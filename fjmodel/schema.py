"""The one schema layer of fjmodel's TOML files (an arm's parameters, a law's gains, a
trajectory, a sweep, a robot's drives): reading a parsed file against its declared keys
(``Reader``: one-line errors naming the file, the table and the key, with what is allowed)
and writing one back (``toml_value``, ``toml_line``: the one formatter of a number, a
choice, a string or a list, exact and read back equal).

A file's module declares its keys (their ranges come from the dataclasses the file fills:
``core.params``' fields, a law's ``settings.setting`` declarations) and reads with
``Reader``; nothing else parses or formats a value.

Examples
--------
>>> r = Reader("msac.toml")
>>> r.keys("settings", {"kv": 1.0}, ("kv", "kp"))
>>> r.keys("settings", {"Kv": 1.0}, ("kv", "kp"))
Traceback (most recent call last):
...
ValueError: msac.toml: settings: unknown key 'Kv'; allowed keys: kp, kv
>>> toml_value(float("inf")), toml_value(0.1), toml_value([1.0, 2.5]), toml_value("up")
('inf', '0.1', '[1.0, 2.5]', '"up"')
"""

from __future__ import annotations

import math
from enum import Enum

__all__ = ["Reader", "toml_value", "toml_line"]


class Reader:
    """Checks one parsed file (``source`` names it in every error).

    Parameters
    ----------
    source : str
        The file (or what stands for it) the errors name.
    """

    def __init__(self, source: str) -> None:
        self.source = source

    def fail(self, where: str, message: str) -> ValueError:
        """The one-line error: ``source: where: message``.

        Parameters
        ----------
        where : str
            The table or key path ('' for the top level).
        message : str
            What is wrong and what is allowed.
        """
        return ValueError(f"{self.source}: {where}: {message}" if where else
                          f"{self.source}: {message}")

    def table(self, where: str, value) -> dict:
        """``value`` if it is a table, else the error.

        Parameters
        ----------
        where : str
            Its name in the file.
        value : object
            What the file holds there.
        """
        if not isinstance(value, dict):
            raise self.fail(where, f"expected a table ([{where}])" if where else
                            "expected a table at the top level")
        return value

    def keys(self, where: str, table: dict, allowed) -> None:
        """Refuse a key of ``table`` not in ``allowed`` (naming the first, sorted).

        Parameters
        ----------
        where : str
            The table's name.
        table : dict
            The table.
        allowed : iterable of str
            Its declared keys.
        """
        unknown = sorted(set(table) - set(allowed))
        if unknown:
            raise self.fail(where, f"unknown key {unknown[0]!r}; allowed keys: "
                            f"{', '.join(sorted(allowed))}")

    def number(self, where: str, key: str, value, rng) -> float:
        """``value`` as a float inside ``rng`` (``core.choices.Range``), else the error.

        Parameters
        ----------
        where : str
            The table's name.
        key : str
            The key.
        value : object
            The file's value.
        rng : Range
            The allowed range.
        """
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            allowed = "a finite number" if math.isinf(rng.low) and math.isinf(rng.high) \
                else f"allowed range {rng.describe()}"
            raise self.fail(where, f"{key} = {value!r} is a {type(value).__name__}, not a "
                            f"number; {allowed}")
        if not rng.contains(float(value)):
            raise self.fail(where, f"{key} = {value!r} is out of range; allowed range "
                            f"{rng.describe()}")
        return float(value)

    def numeric(self, where: str, key: str, value):
        """``value`` if it is a number or a non-empty list of numbers (a setting given per
        joint), else the error; the range is the dataclass's to check.

        Parameters
        ----------
        where : str
            The table's name.
        key : str
            The key.
        value : object
            The file's value.
        """
        items = value if isinstance(value, list) else [value]
        if not items or any(isinstance(v, bool) or not isinstance(v, (int, float))
                            for v in items):
            raise self.fail(where, f"{key} = {value!r} is not a number (or a list of "
                            "numbers)")
        return value

    def choice(self, where: str, key: str, value, choices):
        """The member of the ``core.choices.Choice`` ``choices`` that ``value`` names.

        Parameters
        ----------
        where : str
            The table's name.
        key : str
            The key.
        value : object
            The file's value.
        choices : type
            The Choice (an Enum of strings).
        """
        values = [m.value for m in choices]
        if value not in values:
            raise self.fail(where, f"{key} = {value!r}; allowed: "
                            f"{', '.join(repr(v) for v in values)}")
        return choices(value)

    def array(self, data: dict, name: str, what: str) -> list:
        """The array of tables ``[[name]]`` of ``data`` (non-empty), else the error.

        Parameters
        ----------
        data : dict
            The enclosing table.
        name : str
            The array's key.
        what : str
            What one table is (the error says it).
        """
        if name not in data:
            raise self.fail("", f"missing [[{name}]]: {what}")
        items = data[name]
        if not isinstance(items, list) or not items or \
                not all(isinstance(t, dict) for t in items):
            raise self.fail(name, f"expected an array of tables [[{name}]], {what}")
        return items

    def required(self, where: str, table: dict, keys, describe) -> None:
        """Refuse a table missing one of ``keys`` (``describe(key)`` says what it takes).

        Parameters
        ----------
        where : str
            The table's name.
        table : dict
            The table.
        keys : iterable of str
            Its required keys.
        describe : callable
            key -> what is allowed.
        """
        for key in keys:
            if key not in table:
                raise self.fail(where, f"missing key {key!r} ({describe(key)})")

    def build(self, where: str, cls, **kwargs):
        """``cls(**kwargs)``, a ``ValueError`` it raises (a relation between fields)
        named by the file and the table.

        Parameters
        ----------
        where : str
            The table's name.
        cls : type
            The dataclass the table fills.
        **kwargs
            Its fields.
        """
        try:
            return cls(**kwargs)
        except ValueError as err:
            raise self.fail(where, str(err)) from None


def toml_value(v) -> str:
    """The TOML text of a value, exact: a float by its shortest repr (``inf``, ``-inf``),
    an int, a bool, a string quoted, a choice by its value, a list or tuple element-wise.

    Parameters
    ----------
    v : float, int, bool, str, Enum, list or tuple
        The value.
    """
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, Enum):
        return toml_value(v.value)
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n") + '"'
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    if isinstance(v, int):
        return str(v)
    v = float(v)
    if math.isinf(v):
        return "inf" if v > 0 else "-inf"
    return repr(v)


def toml_line(key: str, value, note: str = "") -> str:
    """``key = value`` (``toml_value``), with ``  # note`` when given.

    Parameters
    ----------
    key : str
        The key.
    value : object
        Its value.
    note : str, optional
        A comment (a symbol and unit).
    """
    return f"{key} = {toml_value(value)}" + (f"  # {note}" if note else "")
