"""``mapped(f, n)``: a CasADi Function's ``map`` over n columns, built once per (f, n).

Building a map costs milliseconds (the stability maps of ``fjm reproduce`` built hundreds
of them before this cache); calling one costs microseconds, so every repeated map of the
toolkit goes through it.

Examples
--------
>>> import casadi as ca
>>> x = ca.SX.sym("x")
>>> f = ca.Function("sq", [x], [x * x])
>>> mapped(f, 3) is mapped(f, 3), float(mapped(f, 3)([1.0, 2.0, 3.0])[2])
(True, 9.0)
"""

from __future__ import annotations

from functools import lru_cache

import casadi as ca

__all__ = ["mapped"]


@lru_cache(maxsize=256)
def mapped(f: ca.Function, n: int) -> ca.Function:
    """``f.map(n)``, cached.

    Parameters
    ----------
    f : casadi.Function
        The Function.
    n : int
        The number of columns it is evaluated on at once.
    """
    return f.map(int(n))
