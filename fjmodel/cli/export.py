"""``fjm codegen``, ``fjm check-c``, ``fjm c-report``: the C export (``fjmodel.codegen``)
of the paper's set-up (``ExportConfig.paper()``), or of your arm with ``--params FILE``
(and ``--settings FILE`` per law: ``ExportConfig.for_arm``), sized for its links and effects;
``--precision single`` for an MCU's single-precision FPU, ``fjm c-report --target
cortex-m4f`` for what it costs there."""

from __future__ import annotations

import argparse
from pathlib import Path

from .common import (add_joint_law_arguments, add_settings_file_argument, add_space_arguments,
                     joint_start,
                     positive_int, robot_gains)


def _add_config(p: argparse.ArgumentParser) -> None:
    p.add_argument("--params", metavar="FILE.toml", default=None,
                   help="your arm (default: the paper's set-up)")
    add_settings_file_argument(p, "a law's settings and reference model (once per law; the "
                                  "others keep their defaults)", append=True)
    p.add_argument("--precision", choices=["double", "single"], default="double",
                   help="the real type of the C (single: float throughout, for an MCU)")



def _add_robot(p: argparse.ArgumentParser) -> None:
    from .common import add_robot_arguments
    add_robot_arguments(p)
    p.add_argument("--model", choices=["rigid", "linear", "nonlinear"], default=None,
                   help="with --urdf: the model whose kernels to export (default linear with "
                        "--drives, rigid without)")


def export_config(args: argparse.Namespace):
    """The ``ExportConfig`` the options name."""
    import dataclasses

    from ..codegen.registry import ExportConfig
    from ..control.settings_files import load_settings
    from .common import arm_parameters

    precision = getattr(args, "precision", "double")
    params = arm_parameters(args) if args.params else None
    base = ExportConfig(precision=precision) if params is None else \
        ExportConfig.for_arm(params, precision=precision)
    if not args.settings:
        return base
    n_links = base.n_links
    by_law = {s.law.name: s for s in base.settings}
    references = set()
    for file in args.settings:
        settings, reference = load_settings(file)
        if not settings.law.supports(n_links):
            raise ValueError(f"{file}: the {settings.law.name} law is built for "
                             f"{', '.join(map(str, settings.law.link_counts))} links; the "
                             f"arm has {n_links}")
        if settings.law.double_only and precision == "single":
            raise ValueError(f"{file}: the {settings.law.name} law is exported in double "
                             f"precision only: {settings.law.double_only}")
        if settings.law.name not in by_law:
            raise ValueError(f"{file}: the export carries the laws {', '.join(by_law)}; "
                             f"not {settings.law.name}")
        by_law[settings.law.name] = settings
        if reference is not None:
            references.add(reference)
    if len(references) > 1:
        raise ValueError("--settings: the files give different reference models; the export "
                         "runs one beside every law")
    reference = references.pop() if references else None
    return dataclasses.replace(base, settings=tuple(by_law.values()),
                               reference=reference or base.reference)


def add_arguments(p: argparse.ArgumentParser, name: str) -> None:
    if name == "codegen":
        p.add_argument("--out", default=None,
                       help="an empty or new folder (default: the checkout's generated_c/; "
                            "required with --params or --settings)")
        _add_config(p)
        _add_robot(p)
        p.add_argument("--fold-parameters", action="store_true",
                       help="with --urdf: the robot's numbers folded into the kernels (no p "
                            "input): fewer operations, a new export for new numbers")
        add_joint_law_arguments(p, "whose embedded controller to write instead of the "
                                   "kernels")
        add_space_arguments(p, "exported")
    elif name == "check-c":
        p.add_argument("--samples", type=positive_int, default=1000)
        p.add_argument("--generated", default=None,
                       help="check the C of this folder (from fjm codegen --out DIR)")
        _add_config(p)
        _add_robot(p)
    else:
        p.add_argument("--json", action="store_true")
        p.add_argument("--generated", default=None)
        p.add_argument("--min-ms", type=float, default=20.0,
                       help="time each kernel for at least this long per repetition")
        p.add_argument("--target", choices=["host", "cortex-m4f"], default="host",
                       help="cortex-m4f: the single-precision controller cross-compiled "
                            "(arm-none-eabi-gcc): code, stack, state, double helpers")
        _add_config(p)
        _add_robot(p)
        add_joint_law_arguments(p, "whose single-precision controller --target reports")
        add_space_arguments(p, "reported")


def run(args: argparse.Namespace) -> int:
    from .common import robot_from_args
    robot = robot_from_args(args)
    if robot is not None:
        return _spatial(args, robot)
    if args.model is not None:
        raise ValueError("--model goes with --urdf (the planar export carries every model)")
    if getattr(args, "space", None) or getattr(args, "frame", None):
        raise ValueError("--space and --frame go with --urdf and --controller (a robot's "
                         "embedded controller)")
    if getattr(args, "controller", None) or getattr(args, "q", None) is not None:
        raise ValueError("--controller and --q go with --urdf (the planar export carries "
                         "its laws' embedded API)")
    if getattr(args, "fold_parameters", False):
        raise ValueError("--fold-parameters goes with --urdf (the planar export keeps its "
                         "parameters an input of every kernel)")
    return {"codegen": _codegen, "check-c": _check_c, "c-report": _c_report}[args.command](args)


def _spatial(args: argparse.Namespace, robot) -> int:
    """The C of a spatial robot (``codegen.spatial``): its kernels, checked and measured."""
    from ..codegen import spatial as sc
    from ..core.spatial import build_spatial_model
    if args.settings:
        raise ValueError("--settings: a --urdf robot's controller takes its gains by the rule "
                         "(--controller LAW --q ...)")
    controller = getattr(args, "controller", None)
    if args.precision != "double" and not (args.command == "codegen" and controller):
        raise ValueError("--precision single: with --urdf, for the embedded controller "
                         "(fjm codegen --controller LAW); its kernels are double")
    if (getattr(args, "space", None) or getattr(args, "frame", None)) and not controller:
        raise ValueError("--space and --frame go with --controller (the law of the robot's "
                         "embedded controller)")
    model = build_spatial_model(args.model or ("linear" if robot.drives else "rigid"), robot)
    if args.command == "c-report" and args.target != "host":
        return _robot_mcu_report(args, model)
    if args.command == "c-report" and (controller or args.q is not None):
        raise ValueError("--controller and --q: with --target (the controller on an MCU); "
                         "the host report is of the kernels of --generated")
    if args.command == "codegen":
        if not args.out:
            raise ValueError("--urdf: give --out DIR (generated_c/ holds the paper's)")
        if args.controller:
            return _robot_controller(args, model)
        if args.q is not None:
            raise ValueError("--q goes with --controller (the configuration of its gains)")
        files = sc.generate_spatial(Path(args.out), model, folded=args.fold_parameters)
        print(f"wrote {len(files)} files into {args.out} ({robot.name}, {model.n_links} "
              f"joints, the {model.kind_name} model"
              f"{', its numbers folded in' if args.fold_parameters else ''}: "
              f"{', '.join(f.name() for f in sc.spatial_functions(model))})")
        return 0
    if not args.generated:
        raise ValueError("--urdf: give --generated DIR (from fjm codegen --urdf ... --out DIR)")
    gen = Path(args.generated)
    if args.command == "check-c":
        diffs = sc.check_spatial(gen, model, n=min(args.samples, 1000))
        print(f"{'kernel':<44} max rel. difference C vs CasADi ({min(args.samples, 1000)} "
              "random inputs)")
        for name, d in diffs.items():
            print(f"{name:<44} {d:.1e}")
        ok = all(d <= 1e-13 for d in diffs.values())
        print(f"\ncompiled with {' '.join(sc.STRICT_FLAGS)}; tolerance 1e-13 relative: "
              f"{'all met' if ok else 'NOT MET'}")
        return 0 if ok else 1
    rows = sc.footprint_spatial(gen, model)
    if args.json:
        import dataclasses
        import json
        print(json.dumps([dataclasses.asdict(r) for r in rows], indent=1))
    else:
        print(f"| {'kernel':<42} | instructions | .text bytes | ns per call |")
        print(f"|{'-' * 44}|{'-' * 14}|{'-' * 13}|{'-' * 13}|")
        for r in rows:
            print(f"| {r.name:<42} | {r.instructions:>12} | {r.object_bytes:>11} | "
                  f"{r.ns_per_call:>11.1f} |")
    return 0


def _codegen(args: argparse.Namespace) -> int:
    from ..codegen.generate import generate

    if (args.params or args.settings or args.precision != "double") and not args.out:
        raise ValueError("--params / --settings / --precision export your set-up: give --out DIR "
                         "(the checkout's generated_c/ holds the paper's, in double)")
    config = export_config(args)
    files = generate(Path(args.out) if args.out else None, config)
    print(f"wrote {len(files)} files into {files[0].parent} ({config.n_links} links, "
          f"{config.precision.value} precision, laws "
          f"{', '.join(law.name for law in config.laws)}; effects: "
          f"{', '.join(config.features.names()) or 'none beyond the paper'})")
    return 0


def _check_c(args: argparse.Namespace) -> int:
    from ..codegen.build import build
    from ..codegen.registry import ExportConfig
    from ..codegen.check import (CVODES_TOLERANCE, KERNEL_TOLERANCE, RK4_TOLERANCE,
                                 api_contract, check_manifest, closed_loop_differences,
                                 kernel_differences)

    gen = Path(args.generated) if args.generated else None
    config = export_config(args)
    if (args.params or args.settings or args.precision != "double") and gen is None:
        raise ValueError("--params / --settings / --precision: give --generated DIR, the C "
                         "generated for them")
    if gen is not None:
        check_manifest(gen, config)
    if config.precision.value == "single":
        return _check_single(args, config, gen)
    c = build("c", generated=gen)      # the content key tells exports apart
    kernels = kernel_differences(c, n=args.samples, config=config)
    print(f"{'kernel':<36} max rel. difference C vs CasADi ({args.samples} random inputs)")
    for name, d in kernels.items():
        print(f"{name:<36} {d:.1e}")
    loops = closed_loop_differences(c, config=config)
    print(f"\n{'closed loop, 60 s':<26} {'C vs Python RK4':>16} {'C vs cvodes':>12} "
          f"{'1 kHz sampled':>14}  overshoot continuous -> sampled [m]")
    for r in loops:
        shifts = ", ".join(f"{a:.4f}->{b:.4f}" for a, b in
                           zip(r.overshoot_continuous_m, r.overshoot_sampled_m)) or \
            "(no embedded API for this law: its kernels and closed loops only)"
        print(f"{r.model + ' ' + r.law:<26} {r.vs_python_rk4_m:16.1e} {r.vs_cvodes_m:12.1e} "
              f"{r.sampled_vs_continuous_m:14.1e}  {shifts}")
    api_ok = True
    if config.paper_laws:
        r = api_contract(c, config)
        api_ok = r.returncode == 0
        print(f"\nembedded API contract (fj_api_test): {r.stdout.strip().splitlines()[-1]}")
    paper = config == ExportConfig.paper()
    ok = api_ok and all(d <= KERNEL_TOLERANCE for d in kernels.values()) and all(
        r.vs_python_rk4_m <= RK4_TOLERANCE and (r.vs_cvodes_m <= CVODES_TOLERANCE or not paper)
        for r in loops)
    cvodes = (f"RK4 (1 ms) vs cvodes {CVODES_TOLERANCE:g} m" if paper else
              "RK4 (1 ms) vs cvodes: the fixed step's own error on this arm, reported")
    print(f"\ntolerances: kernels {KERNEL_TOLERANCE:g} relative, C vs Python RK4 "
          f"{RK4_TOLERANCE:g} m, {cvodes}: {'all met' if ok else 'NOT MET'}")
    return 0 if ok else 1


def _check_single(args: argparse.Namespace, config, gen: Path) -> int:
    """A single-precision export: the float kernels against CasADi, its embedded API's
    contract, and the float controller against the double one on the double plant."""
    import dataclasses
    import tempfile

    from ..codegen.build import build
    from ..codegen.check import api_contract
    from ..codegen.generate import generate
    from ..codegen.single import (OVERSHOOT_TOLERANCE_M, PEAK_TORQUE_TOLERANCE,
                                  SINGLE_KERNEL_TOLERANCE, float_kernel_differences,
                                  precision_effect)

    single = build("c", generated=gen, target="single")
    kernels = float_kernel_differences(single.shared, config, n=min(args.samples, 200))
    print(f"{'kernel (float)':<36} max rel. difference from CasADi (double)")
    for name, d in kernels.items():
        print(f"{name:<36} {d:.1e}")
    api = api_contract(single, config)
    print(f"\nembedded API contract, single precision (fj_api_test): "
          f"{api.stdout.strip().splitlines()[-1]}")
    with tempfile.TemporaryDirectory(prefix="fjmodel-double-") as tmp:
        twin = Path(tmp) / "gen"           # the build keeps its own copy (content-keyed)
        generate(twin, dataclasses.replace(config, precision="double"))
        shared = build("c", generated=twin, target="shared").shared
    effects = precision_effect(shared, single.shared, config)
    print(f"\n{'1 kHz on the double plant':<26} overshoots double -> single [m]"
          f"{'':>18}peak torque shift")
    for e in effects:
        shifts = ", ".join(f"{a:.5f}->{b:.5f}" for a, b in
                           zip(e.overshoot_double_m, e.overshoot_single_m))
        print(f"{e.model + ' ' + e.law:<26} {shifts}  {100 * e.peak_torque_shift:.4f} %")
    ok = api.returncode == 0 and all(d <= SINGLE_KERNEL_TOLERANCE for d in kernels.values()) \
        and all(e.ok for e in effects)
    print(f"\ntolerances: float kernels {SINGLE_KERNEL_TOLERANCE:g} relative, overshoots "
          f"{1000 * OVERSHOOT_TOLERANCE_M:g} mm, torque peaks {100 * PEAK_TORQUE_TOLERANCE:g} %: "
          f"{'all met' if ok else 'NOT MET'}")
    return 0 if ok else 1


def _c_report(args: argparse.Namespace) -> int:
    import contextlib

    from ..codegen.footprint import as_json, footprint, format_footprint

    if args.target != "host":
        from ..codegen.mcu import format_mcu_report, mcu_report
        if args.generated:
            raise ValueError("--generated is the host report's; --target "
                             f"{args.target} generates the single-precision controller of "
                             "--params / --settings itself")
        report = mcu_report(args.target, export_config(args))
        if args.json:
            import dataclasses
            import json
            print(json.dumps({**dataclasses.asdict(report),
                              "step_code_bytes": report.step_code_bytes,
                              "meets_targets": report.meets_targets}, indent=1))
        else:
            print(format_mcu_report(report))
        return 0 if report.meets_targets else 1

    if not 0 < args.min_ms <= 10_000:
        raise ValueError(f"--min-ms {args.min_ms}: allowed range (0, 10000] ms")
    gen = Path(args.generated) if args.generated else None
    with contextlib.ExitStack() as stack:
        if args.params or args.settings or args.precision != "double":
            from ..codegen.check import check_manifest
            config = export_config(args)
            if gen is None:              # the arm's C, generated for the report alone
                import tempfile
                from ..codegen.generate import generate
                gen = Path(stack.enter_context(tempfile.TemporaryDirectory(
                    prefix="fjmodel-report-"))) / "gen"
                generate(gen, config)
            else:
                check_manifest(gen, config)
        rows = footprint(min_ms=args.min_ms, generated=gen)
    print(as_json(rows) if args.json else format_footprint(rows))
    return 0


def _robot_controller(args: argparse.Namespace, model) -> int:
    """fjm codegen --urdf ... --controller LAW: the robot's embedded controller."""
    from ..codegen.spatial_controller import controller_stem, generate_controller
    if args.fold_parameters:
        raise ValueError("--fold-parameters: the controller always folds the robot's numbers "
                         "and its gains in")
    q0 = joint_start(args, model.n_links)
    gains = robot_gains(args, model, q0)
    files = generate_controller(Path(args.out), model, gains, precision=args.precision)
    stem = controller_stem(model, gains)
    print(f"wrote {len(files)} files into {args.out}: {stem}_init, {stem}_step "
          f"({model.robot.name}, the {model.kind_name} model, {args.space or 'joint'}-space "
          f"{args.controller}, "
          f"{args.precision} precision; gains by the rule at q0 = {list(q0)}: {gains.rule})")
    return 0


def _robot_mcu_report(args: argparse.Namespace, model) -> int:
    """fjm c-report --urdf ... --controller LAW --target T: the robot's single-precision
    controller cross-compiled and measured (``codegen.mcu.robot_mcu_report``)."""
    from ..codegen.mcu import format_mcu_report, robot_mcu_report
    if not args.controller:
        raise ValueError(f"--target {args.target} with --urdf: name the law, --controller "
                         "LAW")
    if args.generated:
        raise ValueError(f"--generated is the host report's; --target {args.target} "
                         "generates the single-precision controller itself")
    gains = robot_gains(args, model, joint_start(args, model.n_links))
    report = robot_mcu_report(args.target, model, gains)
    if args.json:
        import dataclasses
        import json
        print(json.dumps({**dataclasses.asdict(report),
                          "step_code_bytes": report.step_code_bytes}, indent=1))
    else:
        print(f"{model.robot.name}, the {model.kind_name} model, {args.space or 'joint'}-space "
              f"{args.controller} (gains: {gains.rule})")
        print(format_mcu_report(report))
    return 0 if not report.double_helpers else 1
