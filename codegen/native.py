"""The compiled square runner (``fj_square_run``) called from Python through ctypes: the
fastest way the toolkit offers to run many closed loops (e.g. Monte-Carlo sweeps)."""

from __future__ import annotations

import ctypes
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from .build import build

__all__ = ["NativeRun", "run_square"]

_COLUMNS = 9


@dataclass(frozen=True)
class NativeRun:
    t: np.ndarray
    end_effector: np.ndarray     #: (n, 2) [m]
    desired: np.ndarray          #: (n, 2) [m]
    tau: np.ndarray              #: (n, 2) [N·m]
    reference: np.ndarray        #: (n, 2) [m]
    diverged: bool


@lru_cache(maxsize=None)
def _library() -> ctypes.CDLL:
    lib = ctypes.CDLL(str(build("c").shared))
    f = lib.fj_square_run
    f.restype = ctypes.c_int
    f.argtypes = [ctypes.c_int, ctypes.c_int, ctypes.POINTER(ctypes.c_double), ctypes.c_double,
                  ctypes.c_int, ctypes.c_double, ctypes.POINTER(ctypes.c_double), ctypes.c_int,
                  ctypes.POINTER(ctypes.c_int)]
    return lib


def run_square(model: str, law: str, p: np.ndarray, *, dt: float = 1e-3, laps: int = 1,
               out_period: float = 0.01) -> NativeRun:
    """One run of the square in C: model 'linear'/'nonlinear', law 'adaptive'/'nonadaptive',
    packed arm parameters ``p`` (``ArmParameters.pack()``), RK4 step ``dt``."""
    if model not in ("linear", "nonlinear") or law not in ("adaptive", "nonadaptive"):
        raise ValueError(f"model {model!r} / law {law!r}: allowed linear|nonlinear, "
                         "adaptive|nonadaptive")
    p = np.ascontiguousarray(p, dtype=float)
    capacity = int(laps * 4 * (np.ceil(15.0 / out_period) + 1) + 1)
    buf = np.empty((capacity, _COLUMNS))
    n = ctypes.c_int(0)
    ptr = ctypes.POINTER(ctypes.c_double)
    rc = _library().fj_square_run(int(model == "nonlinear"), int(law == "adaptive"),
                                  p.ctypes.data_as(ptr), dt, laps, out_period,
                                  buf.ctypes.data_as(ptr), capacity, ctypes.byref(n))
    if rc == 2:
        raise ValueError("fj_square_run rejected its arguments")
    rows = buf[:n.value]
    return NativeRun(rows[:, 0], rows[:, 1:3], rows[:, 3:5], rows[:, 5:7], rows[:, 7:9],
                     diverged=rc == 1)
