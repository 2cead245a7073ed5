"""Options given by name, and ranges checked once at the boundary.

``Choice`` is the base of every option of the toolkit (model kind, rotor coupling, tracked
signal, integrator, ...): ``Kind.parse("name")`` accepts a member or its value and
otherwise raises a ``ValueError`` that lists the allowed values. ``Range`` is an interval
with a unit; ``Range.check`` returns the value as a float or raises a ``ValueError``
naming the field, the value and the allowed range. Parameter layouts declare their
ranges with it, so that Python validation and the generated C checks share one table.

Examples
--------
>>> Range(0, 10, low_open=True, unit="m").check("Link", "length", 4.5)
4.5
>>> Range(0, 10, low_open=True, unit="m").describe()
'(0, 10] m'
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum

import numpy as np

__all__ = ["Choice", "Range", "vector"]


class Choice(Enum):
    """An option given by name: ``Kind.parse("name")`` accepts a member or its value and
    otherwise raises a ``ValueError`` listing the allowed values."""

    @classmethod
    def label(cls) -> str:
        return cls.__name__

    @classmethod
    def parse(cls, value):
        if isinstance(value, cls):
            return value
        try:
            return cls(value)
        except ValueError:
            allowed = ", ".join(str(k.value) for k in cls)
            raise ValueError(f"unknown {cls.label()} {value!r}; allowed: {allowed}") from None

    @classmethod
    def values(cls) -> list[str]:
        return [str(k.value) for k in cls]


@dataclass(frozen=True)
class Range:
    """The interval a number must lie in, ends open or closed, with its unit."""

    low: float = -math.inf
    high: float = math.inf
    low_open: bool = False
    high_open: bool = False
    unit: str = ""
    #: +inf itself is allowed (a bound that may be "none"); only with high = inf
    inf_ok: bool = False

    def describe(self) -> str:
        lo = "(" if self.low_open or not math.isfinite(self.low) else "["
        hi = "]" if self.inf_ok or not (self.high_open or not math.isfinite(self.high)) else ")"
        text = f"{lo}{self.low:g}, {self.high:g}{hi}"
        return f"{text} {self.unit}" if self.unit else text

    def contains(self, v: float) -> bool:
        if v == math.inf and self.inf_ok and self.high == math.inf:
            return True
        return (math.isfinite(v) and (v > self.low if self.low_open else v >= self.low)
                and (v < self.high if self.high_open else v <= self.high))

    def check(self, owner: str, name: str, value) -> float:
        """``value`` as a float, or a ``ValueError`` naming field, value and range."""
        if isinstance(value, bool):
            raise ValueError(f"{owner}.{name} = {value!r} is not a number; allowed range "
                             f"{self.describe()}")
        try:
            v = float(value)
        except (TypeError, ValueError):
            raise ValueError(f"{owner}.{name} = {value!r} is not a number; allowed range "
                             f"{self.describe()}") from None
        if not self.contains(v):
            if not math.isfinite(v):
                raise ValueError(f"{owner}.{name} = {v} is not finite; allowed range "
                                 f"{self.describe()}")
            raise ValueError(f"{owner}.{name} = {v:g} is out of range; allowed range "
                             f"{self.describe()}")
        return v


def vector(value, size: int, what: str) -> np.ndarray:
    """``value`` as a 1-D float array of ``size`` finite entries, or a ``ValueError``
    naming ``what``, the shape it has and the one it needs (a scalar is never broadcast).

    >>> vector([1, 2], 2, "q").tolist()
    [1.0, 2.0]
    >>> vector(0.1, 8, "x")
    Traceback (most recent call last):
    ...
    ValueError: x: expected 8 finite numbers, got a scalar (0.1)
    """
    if value is None or isinstance(value, (str, bytes)):
        raise ValueError(f"{what}: expected {size} finite numbers, got {value!r}")
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{what}: expected {size} finite numbers, got "
                         f"{type(value).__name__}") from None
    if arr.ndim == 0:
        raise ValueError(f"{what}: expected {size} finite numbers, got a scalar ({value!r})")
    flat = arr.reshape(-1) if arr.ndim == 1 or (arr.ndim == 2 and 1 in arr.shape) else None
    if flat is None or flat.size != size:
        raise ValueError(f"{what}: expected {size} finite numbers, got shape {arr.shape}")
    if not np.all(np.isfinite(flat)):
        raise ValueError(f"{what}: expected {size} finite numbers, got {flat.tolist()}")
    return flat
