"""``fjm fmu``: FMI 2.0 FMUs (Model Exchange and Co-Simulation) of the plant, the
controller and the closed loop, for the paper's set-up or your arm (``--params``); of a
URDF robot's closed loop along its joint moves (``--urdf ... --controller LAW
--trajectory MOVES.toml``, ``codegen.robot_fmu``)."""

from __future__ import annotations

import argparse
from pathlib import Path

__all__ = ["add_arguments", "run"]


def add_arguments(p: argparse.ArgumentParser, name: str) -> None:
    from .export import _add_config
    p.add_argument("--out", required=True, help="a folder: one .fmu per kind is written there")
    p.add_argument("--kind", action="append", choices=["plant", "controller", "closed_loop"],
                   default=None, help="which FMUs (repeat; default all three)")
    p.add_argument("--model", choices=["linear", "nonlinear"], default="nonlinear")
    from ..control.law import registered_laws
    p.add_argument("--controller", choices=[law.name for law in registered_laws()],
                   default="msac",
                   help="the law (sli: a --urdf robot's joint-space Slotine-Li)")
    p.add_argument("--trajectory", metavar="MOVES.toml", default=None,
                   help="with --urdf: the joint moves the closed-loop FMU follows")
    p.add_argument("--sample-period", type=float, default=1e-3,
                   help="the controller FMU's period [s] (a parameter in the FMU too)")
    _add_config(p)
    from .common import add_robot_arguments, add_space_arguments
    add_robot_arguments(p)
    add_space_arguments(p, "in the closed loop")


def run(args: argparse.Namespace) -> int:
    from .common import robot_from_args
    robot = robot_from_args(args)
    if robot is not None:
        return _robot(args, robot)
    for opt in ("trajectory", "space", "frame"):
        if getattr(args, opt):
            raise ValueError(f"--{opt} goes with --urdf (a robot's closed-loop FMU)")
    if args.controller == "sli":
        raise ValueError("--controller sli: the planar FMUs carry msac and nonadaptive; "
                         "Slotine-Li's FMU is a --urdf robot's")
    from ..codegen.fmu import write_fmu
    from .export import export_config

    if args.precision != "double":
        raise ValueError("--precision: FMUs are double precision (FMI 2.0 Reals are doubles)")
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise ValueError(f"--out {out}: exists and is not a folder")
    out.mkdir(parents=True, exist_ok=True)
    config = export_config(args)
    for kind in args.kind or ["plant", "controller", "closed_loop"]:
        name = "fjm_" + kind + ("" if kind == "controller" else f"_{args.model}") + \
            ("" if kind == "plant" else f"_{args.controller}")
        path = write_fmu(out / f"{name}.fmu", kind, config, args.model, args.controller,
                         args.sample_period)
        print(f"wrote {path} ({path.stat().st_size // 1024} KiB: FMI 2.0 ME + CS, linux64 "
              "binary and C sources)")
    return 0


def _robot(args: argparse.Namespace, robot) -> int:
    """fjm fmu --urdf: the robot's closed loop along --trajectory under --controller (its
    gains by the rule at the first waypoint)."""
    from ..codegen.robot_fmu import write_robot_fmu
    from ..core.spatial import build_spatial_model
    from ..sim.joint_moves import read_joint_trajectory
    from .common import robot_gains
    if args.kind and args.kind != ["closed_loop"]:
        raise ValueError("--kind: a --urdf robot's FMU is its closed loop (closed_loop)")
    if args.params or args.settings or args.precision != "double":
        raise ValueError("--params, --settings, --precision: a --urdf robot's FMU takes its "
                         "robot from --urdf/--drives, its gains by the rule, doubles")
    if not args.trajectory:
        raise ValueError("--urdf: give --trajectory MOVES.toml (the joint moves the closed "
                         "loop follows)")
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise ValueError(f"--out {out}: exists and is not a folder")
    model = build_spatial_model(args.model, robot)
    moves = read_joint_trajectory(args.trajectory, robot.n_joints)
    gains = robot_gains(args, model, moves.start)
    out.mkdir(parents=True, exist_ok=True)
    space = args.space or "joint"
    path = write_robot_fmu(out / f"fjm_{robot.name}_{args.model}_{space}_{gains.law}.fmu"
                           .replace("-", "_"), model, gains, moves)
    print(f"wrote {path} ({path.stat().st_size // 1024} KiB: FMI 2.0 ME + CS, linux64 binary "
          f"and C sources; {robot.name}, the {args.model} model, {space}-space {gains.law}, "
          f"{moves.duration:g} s of moves; gains: {gains.rule})")
    return 0
