"""``fjm codegen``, ``fjm check-c``, ``fjm c-report``: the C export of the paper's set-up
(``fjmodel.codegen``, configured with ``ExportConfig.paper()``)."""

from __future__ import annotations

import argparse
from pathlib import Path

from .common import positive_int


def add_arguments(p: argparse.ArgumentParser, name: str) -> None:
    if name == "codegen":
        p.add_argument("--out", default=None,
                       help="an empty or new folder (default: the checkout's generated_c/)")
    elif name == "check-c":
        p.add_argument("--samples", type=positive_int, default=1000)
        p.add_argument("--generated", default=None,
                       help="check the C of this folder (from fjm codegen --out DIR)")
    else:
        p.add_argument("--json", action="store_true")
        p.add_argument("--generated", default=None)
        p.add_argument("--min-ms", type=float, default=20.0,
                       help="time each kernel for at least this long per repetition")


def run(args: argparse.Namespace) -> int:
    return {"codegen": _codegen, "check-c": _check_c, "c-report": _c_report}[args.command](args)


def _codegen(args: argparse.Namespace) -> int:
    from ..codegen.generate import generate

    files = generate(Path(args.out) if args.out else None)
    print(f"wrote {len(files)} files into {files[0].parent}")
    return 0


def _check_c(args: argparse.Namespace) -> int:
    from ..codegen.build import build
    from ..codegen.check import (CVODES_TOLERANCE, KERNEL_TOLERANCE, RK4_TOLERANCE,
                                 closed_loop_differences, kernel_differences)

    gen = Path(args.generated) if args.generated else None
    c = build("check" if gen else "c", generated=gen)
    kernels = kernel_differences(c, n=args.samples)
    print(f"{'kernel':<36} max rel. difference C vs CasADi ({args.samples} random inputs)")
    for name, d in kernels.items():
        print(f"{name:<36} {d:.1e}")
    loops = closed_loop_differences(c)
    print(f"\n{'closed loop, 60 s':<26} {'C vs Python RK4':>16} {'C vs cvodes':>12} "
          f"{'1 kHz sampled':>14}  overshoot continuous -> sampled [m]")
    for r in loops:
        shifts = ", ".join(f"{a:.4f}->{b:.4f}" for a, b in
                           zip(r.overshoot_continuous_m, r.overshoot_sampled_m))
        print(f"{r.model + ' ' + r.law:<26} {r.vs_python_rk4_m:16.1e} {r.vs_cvodes_m:12.1e} "
              f"{r.sampled_vs_continuous_m:14.1e}  {shifts}")
    ok = all(d <= KERNEL_TOLERANCE for d in kernels.values()) and all(
        r.vs_python_rk4_m <= RK4_TOLERANCE and r.vs_cvodes_m <= CVODES_TOLERANCE for r in loops)
    print(f"\ntolerances: kernels {KERNEL_TOLERANCE:g} relative, C vs Python RK4 "
          f"{RK4_TOLERANCE:g} m, RK4 (1 ms) vs cvodes {CVODES_TOLERANCE:g} m: "
          f"{'all met' if ok else 'NOT MET'}")
    return 0 if ok else 1


def _c_report(args: argparse.Namespace) -> int:
    from ..codegen.footprint import as_json, footprint, format_footprint

    if not 0 < args.min_ms <= 10_000:
        raise ValueError(f"--min-ms {args.min_ms}: allowed range (0, 10000] ms")
    rows = footprint(min_ms=args.min_ms,
                     generated=Path(args.generated) if args.generated else None)
    print(as_json(rows) if args.json else format_footprint(rows))
    return 0
