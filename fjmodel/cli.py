"""The ``fjm`` command.

    fjm equations --model {rigid,linear,nonlinear} [--n-links N] [--format text|latex]
                  [--rotor-coupling C]
    fjm compare [--samples N] [--seed S]
    fjm figures [--only stiffness,friction] [--out DIR]
    fjm simulate --model M --controller {adaptive,nonadaptive} [--stiffness K]
                 [--repetitions N] [--wn W --xi X] [--tracks command|reference]
                 [--out FILE.csv|.npz] [--plot FILE.png] [--json]
    fjm calibrate [--write] [--out FILE] [--quick]
    fjm reproduce --out DIR [--only NAME,...] [--no-figures] [--no-long] [--laps N]
    fjm stability --model M [--stiffness K] [--kp A:B:N] [--kd A:B:N] [--kv KV] [--plot F]
    fjm codegen [--out DIR]         the C kernels into generated_c/
    fjm check-c                     the C against the Python model
    fjm c-report [--json]           object size, stack, instructions, ns per call
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from .energies import RotorCoupling
from .models import ModelKind

__all__ = ["main", "parser"]


def _equations(args: argparse.Namespace) -> int:
    from .equations import equations_text
    from .models import build_model

    model = build_model(args.model, n_links=args.n_links, rotor_coupling=args.rotor_coupling)
    sys.stdout.write(equations_text(model.symbolic, args.format))
    return 0


def _compare(args: argparse.Namespace) -> int:
    from .compare import as_printed_indefinite_fraction, compare_models, format_table

    rows = compare_models(n_samples=args.samples, seed=args.seed)
    print(format_table(rows))
    share = as_printed_indefinite_fraction(args.samples, args.seed)
    print(f"\nnonlinear/as_printed: the printed S without Jm2 in M11 leaves the kinetic energy "
          f"indefinite at {100 * share:.1f}% of the random (parameters, q) samples (heavy outer "
          "rotor, light links); it is positive definite for the paper's parameters, and the "
          "'energy' coupling is positive definite always.")
    return 0 if all(r.ok for r in rows) else 1


def _figures(args: argparse.Namespace) -> int:
    from .figures import ModelFigure, draw_model_figures

    which = ModelFigure.parse_list(args.only) if args.only else None
    for path in draw_model_figures(Path(args.out), which):
        print(f"wrote {path}")
    return 0


def _simulate(args: argparse.Namespace) -> int:
    from .cli_simulate import run_simulate
    return run_simulate(args)


def _calibrate(args: argparse.Namespace) -> int:
    from .calibrate import SearchGrid, calibrate, to_json
    from .scenarios import CALIBRATION_FILE

    grid = SearchGrid(wn=(0.5, 1.0, 2.0), xi=(0.8, 1.0), refine=False) if args.quick \
        else SearchGrid()
    t0 = time.perf_counter()
    record = calibrate(grid, workers=args.workers)
    record["search"]["seconds"] = round(time.perf_counter() - t0, 1)
    text = to_json(record)
    target = CALIBRATION_FILE if args.write else (Path(args.out) if args.out else None)
    if target:
        target.write_text(text)
        print(f"wrote {target}")
    best, fit = record["best"], record["fit"]
    print(f"elbow: {best['elbow']}")
    for law in ("nonadaptive", "adaptive"):
        print(f"{law}: {best[law]}  score {fit[law]['score']:.4f}")
        for name, rel in (fit[law]["residuals"] or {}).items():
            print(f"    {name:<28} {rel:+.2%}")
    return 0


def _reproduce(args: argparse.Namespace) -> int:
    from .report import reproduce

    only = [s.strip() for s in args.only.split(",") if s.strip()] if args.only else None
    results = reproduce(Path(args.out), only=only, figures=not args.no_figures,
                        long=not args.no_long, laps=args.laps)
    for s in results["scenarios"]:
        pairs = ", ".join(f"{o:.3f}/{p:.3f}" for o, p in zip(s["overshoot_m"],
                                                            s["paper"]["overshoot_m"]))
        print(f"{s['name']:<32} overshoot ours/paper [m]: {pairs}")
    print(f"report: {Path(args.out) / 'report.md'}")
    return 0


def _codegen(args: argparse.Namespace) -> int:
    from codegen.generate import GENERATED_DIR, generate

    files = generate(Path(args.out) if args.out else GENERATED_DIR)
    print(f"wrote {len(files)} files into {files[0].parent}")
    return 0


def _check_c(args: argparse.Namespace) -> int:
    from codegen.build import build
    from codegen.check import (CVODES_TOLERANCE, KERNEL_TOLERANCE, RK4_TOLERANCE,
                               closed_loop_differences, kernel_differences)

    c = build()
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
    from codegen.footprint import as_json, footprint, format_footprint

    rows = footprint()
    print(as_json(rows) if args.json else format_footprint(rows))
    return 0


def _positive_int(text: str) -> int:
    value = int(text)
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be an integer >= 1, got {text}")
    return value


def parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="fjm", description="Flexible-joint manipulator toolkit "
                                 "(models from energies, comparison with the paper).")
    sub = ap.add_subparsers(dest="command", required=True)

    p = sub.add_parser("equations", help="print M, C, S, joint torque, friction and the EOM")
    p.add_argument("--model", required=True, choices=[k.value for k in ModelKind])
    p.add_argument("--n-links", type=_positive_int, default=2)
    p.add_argument("--format", choices=["text", "latex"], default="text")
    p.add_argument("--rotor-coupling", choices=[c.value for c in RotorCoupling], default=None,
                   help="default: as_printed for nonlinear, none otherwise")
    p.set_defaults(run=_equations)

    p = sub.add_parser("compare", help="energy-derived models vs the printed equations")
    p.add_argument("--samples", type=_positive_int, default=1000)
    p.add_argument("--seed", type=int, default=0)
    p.set_defaults(run=_compare)

    p = sub.add_parser("figures", help="draw the paper's figures as PNG")
    p.add_argument("--only", default="", help="comma-separated: stiffness,friction")
    p.add_argument("--out", default="figures")
    p.set_defaults(run=_figures)

    from .cli_simulate import add_simulate_arguments
    p = sub.add_parser("simulate", help="one closed-loop run of the square, with metrics")
    add_simulate_arguments(p)
    p.set_defaults(run=_simulate)

    p = sub.add_parser("calibrate", help="search the readings that reproduce the paper")
    p.add_argument("--write", action="store_true",
                   help="store the result as the defaults of fjm reproduce")
    p.add_argument("--out", default=None, help="write the full record to this JSON file")
    p.add_argument("--quick", action="store_true", help="a small grid (a smoke test)")
    p.add_argument("--workers", type=_positive_int, default=2)
    p.set_defaults(run=_calibrate)

    p = sub.add_parser("reproduce", help="every scenario of Section VI: report and figures")
    p.add_argument("--out", required=True)
    p.add_argument("--only", default="", help="comma-separated scenario names")
    p.add_argument("--no-figures", action="store_true")
    p.add_argument("--no-long", action="store_true",
                   help="skip the long runs, the stability maps and the bounded adaptation")
    p.add_argument("--laps", type=_positive_int, default=20, help="laps of the long runs")
    p.set_defaults(run=_reproduce)

    from .cli_stability import add_stability_arguments, run_stability
    p = sub.add_parser("stability", help="constant-gain stability map and K_d limit")
    add_stability_arguments(p)
    p.set_defaults(run=run_stability)

    p = sub.add_parser("codegen", help="generate the C kernels (generated_c/)")
    p.add_argument("--out", default=None)
    p.set_defaults(run=_codegen)
    p = sub.add_parser("check-c", help="the generated C against the Python model")
    p.add_argument("--samples", type=_positive_int, default=1000)
    p.set_defaults(run=_check_c)
    p = sub.add_parser("c-report", help="footprint of the generated C")
    p.add_argument("--json", action="store_true")
    p.set_defaults(run=_c_report)
    return ap


#: exit codes: bad usage or value, a run that diverged, a file that could not be written
EXIT_USAGE, EXIT_DIVERGED, EXIT_IO = 2, 3, 4


def main(argv: list[str] | None = None) -> int:
    from .simulate import SimulationDiverged

    args = parser().parse_args(argv)
    try:
        return args.run(args)
    except ValueError as err:
        print(f"fjm {args.command}: error: {err}", file=sys.stderr)
        return EXIT_USAGE
    except SimulationDiverged as err:
        print(f"fjm {args.command}: {err}", file=sys.stderr)
        return EXIT_DIVERGED


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
