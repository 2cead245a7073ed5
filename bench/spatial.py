"""Spatial robots in `make bench`: derivation time, forward-dynamics instruction counts
beside ADAM's CasADi ABA (when ADAM is importable), the generated C per call, and the
Python per-call paths beside Pinocchio's `aba`; writes BENCHMARKS-spatial.md.

    python -m bench.spatial
"""

from __future__ import annotations

import platform
import tempfile
import time
from pathlib import Path

import numpy as np

import fjmodel as fj
from fjmodel.codegen.spatial import footprint_spatial, generate_spatial
from fjmodel.core.spatial import _derive, build_spatial_model
from fjmodel.core.urdf import example_urdf
from fjmodel.sim.native_functions import native

ROOT = Path(__file__).resolve().parents[1]
FINGERS = ("panda_finger_joint1", "panda_finger_joint2")
ROBOTS = {"ur5": (), "panda": FINGERS}


def _per_call(fn, reps: int = 5, inner: int = 2000) -> float:
    best = np.inf
    for _ in range(reps):
        t = time.perf_counter()
        for _ in range(inner):
            fn()
        best = min(best, (time.perf_counter() - t) / inner)
    return best * 1e6


def _adam_instructions(name: str, robot) -> int | None:
    try:
        from adam.casadi import KinDynComputations
    except ImportError:
        return None
    kd = KinDynComputations(str(example_urdf(name)), list(robot.joint_names))
    return kd.aba_fun().n_instructions()


def main() -> int:
    rows, calls = [], []
    drives = ROOT / "examples" / "robots" / "panda_drives.toml"
    for name, locked in ROBOTS.items():
        robot = fj.load_robot(example_urdf(name), locked=locked)
        if name == "panda":
            robot = fj.load_robot(example_urdf(name), drives=drives, locked=locked)
        for kind in ("rigid", "linear") if robot.drives else ("rigid",):
            _derive.cache_clear()
            t = time.perf_counter()
            m = build_spatial_model(kind, robot)
            derive = time.perf_counter() - t
            gen = Path(tempfile.mkdtemp()) / "gen"
            generate_spatial(gen, m)
            fd = next(r for r in footprint_spatial(gen, m)
                      if r.name.endswith("_forward_dynamics"))
            adam = _adam_instructions(name, robot) if kind == "rigid" else None
            rows.append((f"{name} {kind}", derive, fd.instructions, adam, fd.ns_per_call))
            f = m.functions["forward_dynamics"]
            x = m.rest_state(np.zeros(robot.n_joints))
            tau = np.zeros(robot.n_joints)
            nat = native(m)
            X = np.tile(x, (10000, 1))
            T = np.zeros((10000, robot.n_joints))
            t = time.perf_counter()
            nat.many(X, T)
            many = (time.perf_counter() - t) / 10000 * 1e6
            pin_us = None
            if kind == "rigid":
                try:
                    import pinocchio as pin
                    full = pin.buildModelFromUrdf(str(example_urdf(name)))
                    ids = [full.getJointId(j) for j in locked]
                    pm = pin.buildReducedModel(full, ids, pin.neutral(full)) if ids else full
                    d = pm.createData()
                    q0 = pin.neutral(pm)
                    v0 = np.zeros(pm.nv)
                    pin_us = _per_call(lambda: pin.aba(pm, d, q0, v0, v0))
                except ImportError:
                    pass
            calls.append((f"{name} {kind}", _per_call(lambda: f(x, tau, m.p), inner=500),
                          _per_call(lambda: nat(x, tau)), many, pin_us))
    L = ["# Benchmarks: spatial robots", "",
         f"Measured by `python -m bench.spatial` (part of `make bench`) on {platform.machine()}"
         f" {platform.processor() or ''}, Python {platform.python_version()}; one run, a "
         "shared machine (ratios from the same run).", "",
         "## Derivation and forward dynamics", "",
         "| model | derived in [s] | instructions | ADAM CasADi ABA (floating base) | "
         "C ns per call |", "|---|---|---|---|---|"]
    for label, derive, ins, adam, ns in rows:
        peer = adam if adam else ("not installed" if label.endswith("rigid") else
                                  "- (rigid only)")
        L.append(f"| {label} | {derive:.2f} | {ins} | {peer} | {ns:.0f} |")
    L += ["", "## Forward dynamics from Python, per call [µs]", "",
          "| model | CasADi Function | compiled, one row | compiled, per row of 10,000 | "
          "Pinocchio `aba` |", "|---|---|---|---|---|"]
    for label, cas, one, many, pin_us in calls:
        L.append(f"| {label} | {cas:.1f} | {one:.1f} | {many:.2f} | "
                 f"{'-' if pin_us is None else f'{pin_us:.1f}'} |")
    (ROOT / "BENCHMARKS-spatial.md").write_text("\n".join(L) + "\n")
    print("\n".join(L))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
