"""``fjm fmu``: FMI 2.0 FMUs (Model Exchange and Co-Simulation) of the plant, the
controller and the closed loop, for the paper's set-up or your arm (``--params``)."""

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
    p.add_argument("--controller", choices=["msac", "nonadaptive"], default="msac")
    p.add_argument("--sample-period", type=float, default=1e-3,
                   help="the controller FMU's period [s] (a parameter in the FMU too)")
    _add_config(p)
    from .common import add_robot_arguments
    add_robot_arguments(p)


def run(args: argparse.Namespace) -> int:
    from .common import refuse_robot
    refuse_robot(args, "fmu")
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
