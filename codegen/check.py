"""Prove that the C does what the Python model does (``fjm check-c``).

1. Kernels: every generated function, loaded back from the shared library with
   ``casadi.external``, against its CasADi Function at random inputs (random valid arm
   parameters for ``p``, ``fjmodel.testing``): largest relative difference
   ‖c − py‖∞ / max(‖py‖∞, 1).
2. Closed loop: the harness's continuous mode against ``fjmodel.simulate`` with the
   fixed-step RK4 of the same step (the same arithmetic: ≤ 1e-9 m expected), and against
   a tight cvodes run (the RK4 discretisation error).
3. Sampling: the embedded API sampled at 1 kHz with zero-order hold against the
   continuous law: end-effector deviation and the change of the overshoots.

All under an explicit ``ExportConfig`` (the one the C was generated with).
"""

from __future__ import annotations

import json
import subprocess
import zlib
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import casadi as ca
import numpy as np

from fjmodel.control.law import Controller
from fjmodel.control.reference import reference_initial_state
from fjmodel.control.settings import Tracks
from fjmodel.core.derived_cache import disk_cached, package_sources
from fjmodel.core.models import Model, ModelKind
from fjmodel.sim.metrics import corner_overshoots
from fjmodel.sim.simulate import initial_state, simulate
from fjmodel.testing import random_parameters

from .build import CBuild, run_harness
from .generate import harness_steps

from .registry import HARNESS_DT, ExportConfig, registry

__all__ = ["kernel_differences", "closed_loop_differences", "LoopCheck", "KERNEL_TOLERANCE",
           "RK4_TOLERANCE", "CVODES_TOLERANCE", "api_expected_torques", "api_contract",
           "check_manifest"]

KERNEL_TOLERANCE = 1e-13
RK4_TOLERANCE = 1e-9
#: what the RK4 at 1 ms may differ from cvodes at rtol 1e-10 [m]
CVODES_TOLERANCE = 1e-5


@lru_cache(maxsize=8)
def _parameter_columns(seed: int, n: int, n_links: int) -> np.ndarray:
    """``n`` random valid parameter sets of ``n_links`` links, packed, one per column:
    drawn once per check (seeded by ``seed`` alone) and shared by its kernels (drawing and
    validating them per kernel took 17 of the 20 s of a check of the paper's 26 kernels)."""
    rng = np.random.default_rng([seed, n_links])
    ps = np.column_stack([random_parameters(rng, n_links).pack() for _ in range(n)])
    ps.flags.writeable = False
    return ps


def _random_inputs(f: ca.Function, rng: np.random.Generator, n: int,
                   n_links: int, seed: int = 0) -> list[np.ndarray]:
    """Random inputs of ``f`` for ``n`` evaluations: the parameter sets of
    ``_parameter_columns(seed, ...)`` in an order of this kernel's ``rng``, the rest drawn
    from ``rng``."""
    cols = []
    for i in range(f.n_in()):
        name, size = f.name_in(i), f.numel_in(i)
        if name in ("p", "P"):
            ps = _parameter_columns(seed, n, n_links)[:, rng.permutation(n)]
            if name == "P":
                extra = size - ps.shape[0]
                g = rng.uniform(0.0, 0.9, (extra, n))   # gains, sigma in [0, 1), r > 0
                ps = np.vstack([ps, g + 0.05])
            cols.append(ps)
        elif name in ("h", "on_command"):
            cols.append(rng.uniform(1e-4, HARNESS_DT, (size, n)) if name == "h"
                        else rng.integers(0, 2, (size, n)).astype(float))
        else:
            cols.append(rng.uniform(-1.0, 1.0, (size, n)))
    return cols


def kernel_rng(seed: int, name: str) -> np.random.Generator:
    """The random inputs of one kernel: seeded by ``seed`` and its name, so that they do
    not depend on which other kernels the export carries."""
    return np.random.default_rng([seed, zlib.crc32(name.encode())])


def kernel_differences(c: CBuild, n: int = 1000, seed: int = 0,
                       config: ExportConfig | None = None) -> dict[str, float]:
    """{name: largest relative difference} over ``n`` random inputs per kernel."""
    config = config or ExportConfig.paper()
    out = {}
    for e in registry(config):
        f = e.function
        rng = kernel_rng(seed, e.name)
        ext = ca.external(e.name, str(c.shared if c.shared.exists() else c.harness_library))
        args = _random_inputs(f, rng, n, config.n_links, seed)
        ref, got = f.map(n)(*args), ext.map(n)(*args)
        ref = ref if isinstance(ref, (list, tuple)) else [ref]
        got = got if isinstance(got, (list, tuple)) else [got]
        worst = 0.0
        for a, b in zip(ref, got):
            a, b = np.asarray(a), np.asarray(b)
            if a.size == 0:
                continue
            fa, fb = np.isfinite(a), np.isfinite(b)
            if not (np.array_equal(fa, fb) and np.array_equal(np.isnan(a), np.isnan(b))
                    and np.array_equal(a[np.isinf(a)], b[np.isinf(b)])):
                worst = np.inf         # non-finite in one and not the other: never equal
                continue
            a, b = np.where(fa, a, 0.0), np.where(fb, b, 0.0)
            scale = np.maximum(np.abs(a).max(axis=0), 1.0)
            worst = max(worst, float((np.abs(a - b).max(axis=0) / scale).max()))
        out[e.name] = worst
    return out


@dataclass(frozen=True)
class LoopCheck:
    model: str
    law: str
    vs_python_rk4_m: float
    vs_cvodes_m: float
    sampled_vs_continuous_m: float
    overshoot_continuous_m: list[float]
    overshoot_sampled_m: list[float]


def _python_run(config: ExportConfig, kind: ModelKind, settings, **options):
    m = Model(config.model(kind), config.params)
    return simulate(m, config.square, settings, config.reference, elbow=config.elbow, **options)


def _python_path(config: ExportConfig, kind: ModelKind, settings, **options
                 ) -> tuple[np.ndarray, np.ndarray]:
    """(t, end effector x, y) of Python's run of the square. The twelve runs of a check
    take seconds (tight cvodes among them), so they are kept in the derivation cache, keyed
    by the configuration, the options, every source of fjmodel and the versions of CasADi,
    NumPy and SciPy: a second check of the same export (the wheel's, a rerun) reads them."""
    import pickle

    import scipy

    def run():
        r = _python_run(config, kind, settings, **options)
        return np.asarray(r.t, dtype=float), np.asarray(r.end_effector[:, :2], dtype=float)
    key = pickle.dumps((config, kind, settings, sorted(options.items()), np.__version__,
                        scipy.__version__))
    return disk_cached("reference-run", key, run, code=package_sources())


def _deviation(c_run: dict, t: np.ndarray, xy: np.ndarray) -> float:
    if c_run["t"].shape != t.shape or np.abs(c_run["t"] - t).max() > 1e-9:
        raise ValueError("the C and Python runs are not sampled at the same times")
    return float(np.hypot(c_run["x"] - xy[:, 0], c_run["y"] - xy[:, 1]).max())


def closed_loop_differences(c: CBuild, dt: float | None = None,
                            config: ExportConfig | None = None) -> list[LoopCheck]:
    """The C closed loops against Python's RK4 at the harness's step (``dt``, default
    ``config.harness_dt``: 1 ms, sub-stepped where the arm needs it) and against cvodes."""
    config = config or ExportConfig.paper()
    dt = config.harness_dt if dt is None else dt
    path = config.square
    duration = path.segments[0].t1 - path.segments[0].t0
    steps, every = harness_steps(duration, dt, 0.01)
    sampled_steps, sampled_every = harness_steps(duration, HARNESS_DT, 0.01)  # 1 kHz
    out = []
    for kind in (ModelKind.LINEAR, ModelKind.NONLINEAR):
        for settings in config.settings:
            law = settings.law.name
            cont = run_harness(c.sim, kind.value, law, steps=steps, every=every)
            samp = run_harness(c.sim, kind.value, law, mode="sampled", steps=sampled_steps,
                               every=sampled_every)
            rk4 = _python_path(config, kind, settings, integrator="rk4", rk4_step=dt)
            tight = _python_path(config, kind, settings, rtol=1e-10, atol=1e-12)
            xy_c = np.column_stack([cont["x"], cont["y"]])
            xy_s = np.column_stack([samp["x"], samp["y"]])
            out.append(LoopCheck(
                kind.value, law,
                vs_python_rk4_m=_deviation(cont, *rk4),
                vs_cvodes_m=_deviation(cont, *tight),
                sampled_vs_continuous_m=float(np.hypot(*(xy_s - xy_c).T).max()),
                overshoot_continuous_m=corner_overshoots(cont["t"], xy_c, path),
                overshoot_sampled_m=corner_overshoots(cont["t"], xy_s, path)
                if samp is not None else []))
    return out


def api_expected_torques(config: ExportConfig) -> list[float]:
    """Python's first-step torques of the embedded API at the harness's start (each law's
    defaults of ``config``, in the order of its table ``FJ_CONTROLLERS``): what
    ``fj_api_test`` expects."""
    path = config.square
    x0 = initial_state(Model(config.model(ModelKind.LINEAR), config.params), path,
                       config.elbow)
    um0 = path.command(0.0)
    xm0 = reference_initial_state(config.reference, um0)
    out = []
    for gains in config.settings:
        target = {Tracks.COMMAND: um0, Tracks.REFERENCE: xm0,
                  Tracks.REFERENCE_POSITION: np.concatenate([xm0[:2], um0[2:]])}[gains.tracks]
        out += Controller(gains, config.params).torque(
            x0, target, gains.law.initial_state(gains, config.params))[0].tolist()
    return out


def api_contract(c: CBuild, config: ExportConfig | None = None,
                 wrapper: tuple = ()) -> subprocess.CompletedProcess:
    """Run ``fj_api_test`` of the build with the expected torques of ``config``."""
    config = config or ExportConfig.paper()
    return subprocess.run(list(wrapper) + [str(c.api_test)] +
                          [repr(v) for v in api_expected_torques(config)],
                          capture_output=True, text=True)


def check_manifest(generated, config: ExportConfig) -> None:
    """Refuse a folder of generated C made for another arm or set-up than ``config``."""
    have = json.loads((Path(generated) / "MANIFEST.json").read_text())["configuration"]
    want = {"n_links": config.n_links, "laws": [law.name for law in config.laws],
            "p": config.params.pack().tolist(),
            "nonlinear_coupling": config.nonlinear_coupling.value,
            "precision": config.precision.value}
    for key, value in want.items():
        if have.get(key) != value:
            raise ValueError(f"{generated} was generated for another configuration ({key} "
                             f"differs): pass the --params and --settings it was generated with")
