"""What single precision costs: the float kernels against CasADi, and the float embedded
controller in closed loop with the double plant (``fjm check-c --precision single``).

* ``float_kernel_differences``: every kernel of a single-precision export, called through
  ctypes with float32 inputs, against its CasADi Function (double) at the same inputs:
  the largest relative difference ‖c − py‖∞ / max(‖py‖∞, 1) (a few float epsilons,
  amplified by the kernel's conditioning).
* ``sampled_run``: a controller library's embedded API (``fj_msac_step`` /
  ``fj_nonadaptive_step``) at 1 kHz, zero-order hold, driving the double plant (its RK4
  step from the registry, CasADi) around the square; the same code serves the double and
  the single library, so ``precision_effect`` compares the two on equal terms.
"""

from __future__ import annotations

import ctypes
from dataclasses import dataclass
from pathlib import Path

import casadi as ca
import numpy as np

from fjmodel.core.models import Model, ModelKind
from fjmodel.sim.metrics import corner_overshoots
from fjmodel.sim.simulate import initial_state

from .registry import ExportConfig, registry

__all__ = ["float_kernel_differences", "sampled_run", "SampledRun", "precision_effect",
           "PrecisionEffect", "SINGLE_KERNEL_TOLERANCE", "OVERSHOOT_TOLERANCE_M",
           "PEAK_TORQUE_TOLERANCE"]

#: a float kernel's largest relative difference from the double CasADi Function
SINGLE_KERNEL_TOLERANCE = 1e-3
#: what single precision may move the paper's overshoots [m] and torque peaks (relative)
OVERSHOOT_TOLERANCE_M, PEAK_TORQUE_TOLERANCE = 1e-3, 5e-3


def _float_call(lib: ctypes.CDLL, name: str, f: ca.Function, args: list[np.ndarray]):
    """Evaluate the float kernel ``name`` column by column; outputs as float64 arrays."""
    fn = getattr(lib, name)
    fp = ctypes.POINTER(ctypes.c_float)
    n = args[0].shape[1] if args else 1
    outs = [np.zeros((f.numel_out(i), n)) for i in range(f.n_out())]
    arg_t, res_t = fp * max(f.n_in(), 1), fp * max(f.n_out(), 1)
    iw = (ctypes.c_int * 8)()
    w = (ctypes.c_float * 64)()
    for k in range(n):
        ins = [np.ascontiguousarray(a[:, k], dtype=np.float32) for a in args]
        res = [np.zeros(f.numel_out(i), dtype=np.float32) for i in range(f.n_out())]
        arg = arg_t(*[a.ctypes.data_as(fp) for a in ins])
        out = res_t(*[r.ctypes.data_as(fp) for r in res])
        if fn(arg, out, iw, w, 0) != 0:
            raise RuntimeError(f"{name} returned an error")
        for i, r in enumerate(res):
            outs[i][:, k] = r
    return outs


def float_kernel_differences(shared: Path, config: ExportConfig, n: int = 200,
                             seed: int = 0) -> dict[str, float]:
    """{kernel: largest relative difference} of a single-precision build's shared library
    (``libfjmodel.so`` of ``make -C codegen single``)."""
    from .check import _random_inputs, kernel_rng
    lib = ctypes.CDLL(str(shared))
    out = {}
    for e in registry(config):
        f = e.function
        rng = kernel_rng(seed, e.name)
        args = [a.astype(np.float32).astype(float)
                for a in _random_inputs(f, rng, n, config.n_links, seed)]
        ref = f.map(n)(*args)
        ref = [np.asarray(r) for r in (ref if isinstance(ref, (list, tuple)) else [ref])]
        # a mapped matrix output is (rows, cols * n): sample k's block, column-major
        ref = [r.reshape(r.shape[0], n, -1).transpose(2, 0, 1).reshape(-1, n) if r.size
               else np.zeros((0, n)) for r in ref]
        got = _float_call(lib, e.name, f, args)
        worst = 0.0
        for a, b in zip(ref, got):
            if a.size:
                scale = np.maximum(np.abs(a).max(axis=0), 1.0)
                worst = max(worst, float((np.abs(a - b).max(axis=0) / scale).max()))
        out[e.name] = worst
    return out


@dataclass(frozen=True)
class SampledRun:
    t: np.ndarray
    end_effector: np.ndarray
    tau: np.ndarray
    overshoot_m: list[float]

    @property
    def peak_torque(self) -> np.ndarray:
        return np.abs(self.tau).max(axis=0)


class _DoubleKernel:
    """A double kernel of a library, its argument arrays bound once (ctypes, ~1 µs)."""

    def __init__(self, lib: ctypes.CDLL, name: str, inputs: list[np.ndarray],
                 outputs: list[np.ndarray]) -> None:
        dp = ctypes.POINTER(ctypes.c_double)
        self.fn = getattr(lib, name)
        self.arg = (dp * len(inputs))(*[a.ctypes.data_as(dp) for a in inputs])
        self.res = (dp * len(outputs))(*[r.ctypes.data_as(dp) for r in outputs])
        self.iw, self.w = (ctypes.c_longlong * 8)(), (ctypes.c_double * 64)()
        self.keep = inputs + outputs

    def __call__(self) -> None:
        if self.fn(self.arg, self.res, self.iw, self.w, 0) != 0:
            raise RuntimeError("kernel error")


def sampled_run(shared: Path, single: bool, config: ExportConfig, kind: ModelKind | str,
                law: str, plant_library: Path, dt: float = 1e-3) -> SampledRun:
    """The embedded API of ``shared`` (a single- or double-precision build of ``config``)
    at 1 kHz on the double plant ``kind`` (its RK4 kernel from ``plant_library``, a double
    build of the same configuration), one lap of the configuration's square."""
    kind = ModelKind.parse(kind)
    real = ctypes.c_float if single else ctypes.c_double
    dtype = np.float32 if single else np.float64
    lib = ctypes.CDLL(str(shared))
    par, ctrl = ctypes.create_string_buffer(4096), ctypes.create_string_buffer(4096)
    getattr(lib, f"fj_{law}_default_params")(par)
    status = getattr(lib, f"fj_{law}_init")(ctrl, par)
    if status != 0:
        raise RuntimeError(f"fj_{law}_init: status {status}")
    step = getattr(lib, f"fj_{law}_step")
    step.argtypes = [ctypes.c_void_p, real, ctypes.c_void_p, ctypes.c_void_p]
    model = Model(config.model(kind), config.params)
    kin = next(e.function for e in registry(config) if e.name == "fj_task_output")
    path = config.square
    nx, n = model.state.size, model.n_links
    x = np.ascontiguousarray(initial_state(model, path, config.elbow))
    x_next, tau_d, h_d = np.zeros(nx), np.zeros(n), np.array([dt])
    plant = _DoubleKernel(ctypes.CDLL(str(plant_library)), f"fj_{kind.value}_rk4_step",
                          [x, tau_d, np.ascontiguousarray(model.p), h_d], [x_next])
    n_steps = int(round(path.duration / dt))
    meas = np.zeros(nx + 4, dtype=dtype)
    tau = np.zeros(n, dtype=dtype)
    ts, xs, taus = [], [], []
    commands = path.command(dt * np.arange(n_steps + 1))
    meas_ptr, tau_ptr, h = meas.ctypes.data, tau.ctypes.data, real(dt)
    for k in range(n_steps + 1):
        t = k * dt
        meas[:nx] = x
        meas[nx:] = commands[k]
        rc = step(ctrl, h, meas_ptr, tau_ptr)
        if rc != 0:
            raise RuntimeError(f"fj_{law}_step at t = {t:.3f} s: status {rc}")
        if k % 10 == 0:
            ts.append(t)
            xs.append(x[:2 * n].copy())
            taus.append(tau.astype(float).copy())
        if k < n_steps:
            tau_d[:] = tau
            plant()
            x[:] = x_next
    t, q = np.array(ts), np.array(xs).T          # the tip at every sample, in one call
    y = np.asarray(kin.map(len(t))(q[:n], q[n:], np.tile(model.p[:, None], (1, len(t)))))
    y = y[:2].T
    return SampledRun(t, y, np.array(taus), corner_overshoots(t, y, path))


@dataclass(frozen=True)
class PrecisionEffect:
    model: str
    law: str
    overshoot_double_m: list[float]
    overshoot_single_m: list[float]
    peak_torque_double: list[float]
    peak_torque_single: list[float]

    @property
    def overshoot_shift_m(self) -> float:
        return float(np.max(np.abs(np.subtract(self.overshoot_single_m,
                                               self.overshoot_double_m))))

    @property
    def peak_torque_shift(self) -> float:
        d = np.asarray(self.peak_torque_double)
        return float(np.max(np.abs(np.asarray(self.peak_torque_single) - d) / d))

    @property
    def ok(self) -> bool:
        return self.overshoot_shift_m <= OVERSHOOT_TOLERANCE_M and \
            self.peak_torque_shift <= PEAK_TORQUE_TOLERANCE


def precision_effect(double_lib: Path, single_lib: Path, config: ExportConfig,
                     cases=(("linear", "msac"), ("nonlinear", "msac"),
                            ("linear", "nonadaptive"))) -> list[PrecisionEffect]:
    """The single-precision controller against the double one, each at 1 kHz on the
    double plant (``double_lib``'s kernels): the paper's overshoots and torque peaks."""
    out = []
    for kind, law in cases:
        d = sampled_run(double_lib, False, config, kind, law, double_lib)
        s = sampled_run(single_lib, True, config, kind, law, double_lib)
        out.append(PrecisionEffect(kind, law, d.overshoot_m, s.overshoot_m,
                                   d.peak_torque.tolist(), s.peak_torque.tolist()))
    return out
