"""Spatial robots in `make bench`: derivation time, forward-dynamics instruction counts
and C per call beside Pinocchio's symbolic ABA (``bench.peers``: casadi_kin_dyn, in an
environment of its own) and ADAM's CasADi ABA (when ADAM is importable) for the UR5, the
Panda and planar chains of n = 2 … 12 with the growth exponents, and the Python per-call
paths beside Pinocchio's `aba`, and the step time of the Panda's embedded controllers;
writes BENCHMARKS-spatial.md.

    python -m bench.spatial
"""

from __future__ import annotations

import platform
import tempfile
import time
from pathlib import Path

import casadi as ca
import numpy as np

import fjmodel as fj
from fjmodel.codegen.spatial import footprint_spatial, generate_spatial
from fjmodel.core.spatial import _derive_now, build_spatial_model
from fjmodel.core.urdf import example_urdf
from fjmodel.sim.native_functions import native

from .peers import pinocchio_aba, time_c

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


def _planar_urdf(n: int) -> str:
    """A planar chain of n equal links (0.5 m, 2 kg, a rod about z) as URDF, for both
    sides of the comparison."""
    links, joints = ['<link name="base"/>'], []
    for i in range(n):
        links.append(f'<link name="link{i + 1}"><inertial><origin xyz="0.25 0 0"/>'
                     '<mass value="2.0"/><inertia ixx="1e-4" ixy="0" ixz="0" iyy="0.0417" '
                     'iyz="0" izz="0.0417"/></inertial></link>')
        parent = "base" if i == 0 else f"link{i}"
        joints.append(f'<joint name="j{i + 1}" type="revolute"><parent link="{parent}"/>'
                      f'<child link="link{i + 1}"/><origin xyz="{0.5 if i else 0} 0 0"/>'
                      '<axis xyz="0 0 1"/><limit effort="100" lower="-3" upper="3" '
                      'velocity="3"/></joint>')
    return f'<robot name="planar{n}">{"".join(links + joints)}</robot>'


def _panda_fingers_fixed() -> Path:
    """The Panda's URDF with its fingers fixed (what fjmodel's --lock does), for Pinocchio."""
    text = example_urdf("panda").read_text()
    for j in FINGERS:
        text = text.replace(f'<joint name="{j}" type="prismatic">',
                            f'<joint name="{j}" type="fixed">')
    text = text.replace('<mimic joint="panda_finger_joint1"/>', "")
    out = Path(tempfile.mkdtemp()) / "panda_fingers_fixed.urdf"
    out.write_text(text)
    return out


def _numeric(m) -> ca.Function:
    """The rigid forward dynamics with the robot's numbers folded in (as Pinocchio's is)."""
    f = m.functions["forward_dynamics"]
    x, tau = ca.SX.sym("x", f.numel_in(0)), ca.SX.sym("tau", f.numel_in(1))
    return ca.Function(f"fj_{m.robot.name}_numeric_fd", [x, tau], [f(x, tau, ca.DM(m.p))],
                       {"cse": True})


def _exponent(ns, counts) -> float:
    return float(np.polyfit(np.log(ns), np.log(counts), 1)[0])


def peer_section() -> list[str]:
    """The comparison with Pinocchio's symbolic ABA (module docstring)."""
    from fjmodel.core.models import ModelKind, RotorCoupling, symbolic_model
    work = Path(tempfile.mkdtemp(prefix="fjmodel-bench-peers-"))
    urdfs = {"ur5": example_urdf("ur5"), "panda": _panda_fingers_fixed()}
    planar = list(range(2, 13))
    for n in planar:
        urdfs[f"planar{n}"] = work / f"planar{n}.urdf"
        urdfs[f"planar{n}"].write_text(_planar_urdf(n))
    peers, peer_dir, why = pinocchio_aba(urdfs)
    L = ["", "## Beside Pinocchio's symbolic ABA", ""]
    if not peers:
        return L + [f"Pinocchio's symbolic ABA not measured: {why}."]
    L += ["Rigid forward dynamics q̈ = FD(q, q̇, τ), the same model on both sides (checked: "
          "the accelerations at one state agree to the last column). fjmodel's as exported "
          "(parameters p an input), and with the robot's numbers folded in as Pinocchio's "
          "are (casadi_kin_dyn traces Pinocchio's ABA with the URDF's inertias as "
          f"numbers; CasADi {peers['ur5']['casadi']} there). C: gcc -O2, best of 5 × 20,000 "
          "calls.", "",
          "| robot | n | fjmodel, p input | fjmodel, numbers folded | Pinocchio ABA | ratio "
          "(folded / Pinocchio) | planar pipeline | C ns: fjmodel p input | C ns: folded | "
          "C ns: Pinocchio | max abs(Δq̈) |", "|---|---|---|---|---|---|---|---|---|---|---|"]
    counts = {"p": [], "folded": [], "pin": [], "planar": []}
    for label, urdf in urdfs.items():
        robot = fj.load_robot(urdf)
        m = build_spatial_model("rigid", robot)
        n = robot.n_joints
        f, g = m.functions["forward_dynamics"], _numeric(m)
        gen = work / f"gen_{label}"
        generate_spatial(gen, m)
        cg = ca.CodeGenerator(f"{g.name()}.c", {"with_header": True})
        cg.add(g)
        cg.generate(str(gen) + "/")
        sz = lambda h: [h.sz_arg(), h.sz_res(), h.sz_iw(), h.sz_w()]   # noqa: E731
        ns_p = time_c(gen, f.name(), [2 * n, n, m.p.size], sz(f), fill={2: list(m.p)})
        ns_g = time_c(gen, g.name(), [2 * n, n], sz(g))
        pr = peers[label]
        ns_pin = time_c(peer_dir, pr["function"], pr["inputs"], pr["sz"])
        k = np.arange(1, n + 1)
        ours = m.forward_dynamics(np.r_[0.1 * k, -0.05 * k], 0.2 * k)[n:]
        diff = float(np.abs(ours - np.array(pr["ddq_check"])).max())
        plan = "-"
        if label.startswith("planar"):
            plan = symbolic_model(ModelKind.RIGID, n, RotorCoupling.NONE).functions[
                "forward_dynamics"].n_instructions()
            counts["p"].append(f.n_instructions())
            counts["folded"].append(g.n_instructions())
            counts["pin"].append(pr["instructions"])
            counts["planar"].append(plan)
        L.append(f"| {label} | {n} | {f.n_instructions()} | {g.n_instructions()} | "
                 f"{pr['instructions']} | {g.n_instructions() / pr['instructions']:.2f} | "
                 f"{plan} | {ns_p:.0f} | {ns_g:.0f} | {ns_pin:.0f} | {diff:.1e} |")
    L += ["", "Growth of the instruction count with n (planar chains, n = 2 … 12, slope of "
          "log count on log n): " + ", ".join(
              f"{name} n^{_exponent(planar, counts[key]):.2f}"
              for key, name in (("p", "fjmodel (p input)"), ("folded", "fjmodel (folded)"),
                                ("planar", "fjmodel's planar pipeline"),
                                ("pin", "Pinocchio ABA"))) + "."]
    return L


_STEP_TIMER = r"""
#define _POSIX_C_SOURCE 199309L
#include <stdio.h>
#include <time.h>
#include "STEM.h"
static const double Q0[] = {Q0S};
static const double X0[] = {X0S};
int main(void) {
  static STEM_t c;
  double x[UP_N_X], qd[UP_N_JOINTS], z[UP_N_JOINTS] = {0}, tau[UP_N_JOINTS], best = 1e300;
  long k;
  int i, r, rc = 0;
  for (i = 0; i < UP_N_X; ++i) x[i] = X0[i];
  for (i = 0; i < UP_N_JOINTS; ++i) qd[i] = Q0[i];
  if (STEM_init(&c, Q0) != 0) return 90;
  for (r = 0; r < 5; ++r) {
    struct timespec a, b;
    double ns;
    clock_gettime(CLOCK_MONOTONIC, &a);
    for (k = 0; k < 20000; ++k) { x[0] += 1e-12; rc |= STEM_step(&c, 1e-3, x, qd, z, z, tau); }
    clock_gettime(CLOCK_MONOTONIC, &b);
    ns = ((b.tv_sec - a.tv_sec) * 1e9 + (b.tv_nsec - a.tv_nsec)) / 20000.0;
    if (ns < best) best = ns;
  }
  printf("%.1f %d\n", best, rc);
  return 0;
}
"""


def controller_section() -> list[str]:
    """ns per step of the Panda's embedded joint-space controllers (``fjm codegen --urdf
    --controller``), the API with its checks, gcc -O2, best of 5 × 20,000 steps at rest."""
    import subprocess

    from fjmodel.codegen.spatial_controller import controller_stem, generate_controller
    from fjmodel.codegen.toolchain import GENERATED, STRICT_C
    robot = fj.load_robot(example_urdf("panda"), locked=FINGERS,
                          drives=ROOT / "examples" / "robots" / "panda_drives.toml")
    m = fj.build_model("linear", robot)
    q0 = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]
    L = ["", "## The embedded controller of the Panda (joint space), per step", "",
         "`fjm codegen --urdf ... --controller LAW --q=READY`: the API (every check) and its "
         "kernel, gcc -O2, best of 5 × 20,000 steps at rest in the ready pose.", "",
         "| law | ns per step | kernel C [kB] |", "|---|---|---|"]
    for law in ("nonadaptive", "msac", "sli"):
        gen = Path(tempfile.mkdtemp()) / "gen"
        generate_controller(gen, m, fj.joint_gains(m, law, q0))
        stem = controller_stem(m, fj.joint_gains(m, law, q0))
        main_c = gen.parent / "timer.c"
        main_c.write_text(_STEP_TIMER.replace("STEM", stem).replace("UP", stem.upper())
                          .replace("Q0S", ", ".join(map(repr, q0)))
                          .replace("X0S", ", ".join(repr(float(v))
                                                    for v in m.rest_state(q0))))
        exe = gen.parent / "timer"
        subprocess.run(["gcc", *STRICT_C, *GENERATED, "-O2", f"-I{gen}", str(main_c),
                        str(gen / f"{stem}.c"), str(gen / f"{stem}_kernel.c"), "-lm", "-o",
                        str(exe)], check=True, capture_output=True)
        ns, rc = subprocess.run([str(exe)], capture_output=True, text=True,
                                check=True).stdout.split()
        if rc != "0":
            raise RuntimeError(f"the {law} controller refused a step at rest ({rc})")
        size = (gen / f"{stem}_kernel.c").stat().st_size / 1e3
        L.append(f"| {law} | {float(ns):.0f} | {size:.0f} |")
    return L


def main() -> int:
    rows, calls = [], []
    drives = ROOT / "examples" / "robots" / "panda_drives.toml"
    for name, locked in ROBOTS.items():
        robot = fj.load_robot(example_urdf(name), locked=locked)
        if name == "panda":
            robot = fj.load_robot(example_urdf(name), drives=drives, locked=locked)
        for kind in ("rigid", "linear") if robot.drives else ("rigid",):
            t = time.perf_counter()
            _derive_now(kind, robot, "none")     # the derivation itself, not its disk cache
            derive = time.perf_counter() - t
            m = build_spatial_model(kind, robot)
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
    L += controller_section()
    L += peer_section()
    (ROOT / "BENCHMARKS-spatial.md").write_text("\n".join(L) + "\n")
    print("\n".join(L))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
