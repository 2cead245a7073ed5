"""The compiled square runner (``fj_square_run``, harness) called from Python through
ctypes: the fastest way the toolkit offers to run many closed loops (e.g. Monte-Carlo
sweeps). The step counts, the start X(0) and the parameters P come from Python (the
fixed-step rule of ``fjmodel.sim.simulate``, its initial state), not from C."""

from __future__ import annotations

import ctypes
import json
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from fjmodel.control.law import Law, law_named
from fjmodel.control.settings import ReferenceSettings
from fjmodel.core.kinematics import Elbow
from fjmodel.core.models import Model, ModelKind, build_model
from fjmodel.core.params import ArmParameters
from fjmodel.sim.simulate import closed_loop_initial_state
from fjmodel.sim.step_rule import run_step
from fjmodel.sim.trajectory import square

from .build import build
from .generate import HARNESS_OUT_PERIOD, harness_columns, harness_steps
from .resources import generated_dir

__all__ = ["NativeRun", "run_square"]

_STATUS = {0: "ok", 1: "diverged", 2: "bad arguments", 3: "kernel error"}


@dataclass(frozen=True)
class NativeRun:
    t: np.ndarray
    end_effector: np.ndarray     #: (n, 2) [m]
    desired: np.ndarray          #: (n, 2) [m]
    tau: np.ndarray              #: (n, n_links) [N·m]
    reference: np.ndarray        #: (n, 2) [m]
    diverged: bool


class _Loop(ctypes.Structure):
    _fields_ = [("model", ctypes.c_char_p), ("law", ctypes.c_char_p),
                ("rk4_step", ctypes.c_void_p), ("outputs", ctypes.c_void_p),
                ("n_state", ctypes.c_int), ("n_params", ctypes.c_int),
                ("n_monitor", ctypes.c_int), ("X0", ctypes.c_void_p), ("P", ctypes.c_void_p)]


@lru_cache(maxsize=None)
def _library() -> ctypes.CDLL:
    lib = ctypes.CDLL(str(build("c").harness_library))
    lib.fj_closed_loop.restype = ctypes.POINTER(_Loop)
    lib.fj_closed_loop.argtypes = [ctypes.c_char_p, ctypes.c_char_p]
    dbl = ctypes.POINTER(ctypes.c_double)
    lib.fj_square_run.restype = ctypes.c_int
    lib.fj_square_run.argtypes = [ctypes.POINTER(_Loop), dbl, dbl, ctypes.c_long, ctypes.c_long,
                                  ctypes.c_long, dbl, ctypes.c_size_t,
                                  ctypes.POINTER(ctypes.c_size_t)]
    lib.fj_square_samples.restype = ctypes.c_size_t
    lib.fj_square_samples.argtypes = [ctypes.c_long] * 3
    return lib


@lru_cache(maxsize=None)
def _configuration() -> dict:
    return json.loads((generated_dir() / "MANIFEST.json").read_text())["configuration"]


def run_square(model: ModelKind | str, law: Law | str, params: ArmParameters, settings=None,
               reference: ReferenceSettings | None = None, *, elbow: Elbow | str = "up",
               dt: float = 1e-3, laps: int = 1, out_period: float = HARNESS_OUT_PERIOD
               ) -> NativeRun:
    """One run of the square in C: the generated closed loop of (model, law) with the arm
    ``params`` and the law's ``settings`` (default its defaults; the tracked signal and the
    reference form are those the C was generated with), RK4 with steps of at most ``dt``."""
    kind, law = ModelKind.parse(model), law_named(law)
    cfg = _configuration()
    if law.name not in cfg["laws"] or not kind.flexible:
        raise ValueError(f"model {kind.value!r} / law {law.name!r}: the generated C has the "
                         f"closed loops linear|nonlinear x {'|'.join(cfg['laws'])}")
    settings = settings if settings is not None else law.settings_type()
    reference = reference or ReferenceSettings()
    if settings.tracks.value != cfg["tracks"][law.name] or \
            reference.form.value != cfg["reference_form"]:
        raise ValueError(f"the generated {law.name} closed loop tracks the "
                         f"{cfg['tracks'][law.name]} with a {cfg['reference_form']} reference; "
                         f"got {settings.tracks.value} / {reference.form.value} (regenerate)")
    if not (isinstance(laps, int) and 1 <= laps <= 100000):
        raise ValueError(f"laps = {laps!r}: allowed range [1, 100000] (an integer)")
    if not (np.isfinite(dt) and 1e-6 <= dt <= 0.1):
        raise ValueError(f"dt = {dt}: allowed range [1e-06, 0.1] s")
    if not (np.isfinite(out_period) and dt <= out_period <= 15.0):
        raise ValueError(f"out_period = {out_period}: allowed range [dt, 15] s")
    m: Model = build_model(kind, params, rotor_coupling=cfg["nonlinear_coupling"]
                           if kind is ModelKind.NONLINEAR else None)
    path = square()
    run_step(m, path, settings, reference, elbow).check(dt, "dt")   # refused, never unstable
    steps, every = harness_steps(path.segments[0].t1 - path.segments[0].t0, dt, out_period)
    X0 = np.ascontiguousarray(closed_loop_initial_state(m, path, settings, reference, elbow))
    P = np.ascontiguousarray(np.concatenate([m.p, settings.pack(), reference.pack()]))
    lib = _library()
    loop = lib.fj_closed_loop(kind.value.encode(), law.name.encode())
    if not loop or loop.contents.n_state != X0.size or loop.contents.n_params != P.size:
        raise ValueError(f"the generated closed loop {kind.value}/{law.name} does not match "
                         f"this arm ({X0.size} states, {P.size} parameters)")
    capacity = lib.fj_square_samples(steps, every, laps)
    cols = harness_columns(m.n_links)
    buf = np.empty((capacity, len(cols)))
    n = ctypes.c_size_t(0)
    ptr = ctypes.POINTER(ctypes.c_double)
    rc = lib.fj_square_run(loop, P.ctypes.data_as(ptr), X0.ctypes.data_as(ptr), steps, every,
                           laps, buf.ctypes.data_as(ptr), capacity, ctypes.byref(n))
    if rc not in (0, 1):
        raise ValueError(f"fj_square_run: {_STATUS.get(rc, rc)}")
    rows = buf[:n.value]
    k = 5 + m.n_links
    return NativeRun(rows[:, 0], rows[:, 1:3], rows[:, 3:5], rows[:, 5:k], rows[:, k:k + 2],
                     diverged=rc == 1)
