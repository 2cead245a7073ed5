"""``fjm equations``: the derived equations of motion, as text or LaTeX."""

from __future__ import annotations

import argparse
import sys

from ..core.energies import RotorCoupling
from ..core.equations import equations_text
from ..core.models import Features, ModelKind, build_model
from .common import add_robot_arguments, arm_parameters, positive_int, robot_from_args


def add_arguments(p: argparse.ArgumentParser, name: str) -> None:
    p.add_argument("--model", required=True, choices=ModelKind.values())
    p.add_argument("--n-links", type=positive_int, default=None,
                   help="default 2, or the links of --params")
    p.add_argument("--params", metavar="FILE.toml", default=None,
                   help="your arm: its number of links and the effects it has (gravity, link "
                        "friction, gears, damping, motor friction, torque limits) enter the "
                        "equations, each force named")
    p.add_argument("--format", choices=["text", "latex"], default="text")
    p.add_argument("--rotor-coupling", choices=RotorCoupling.values(), default=None,
                   help="nonlinear model: default as_printed for the paper's arm, energy for "
                        "a --params arm")
    add_robot_arguments(p)
    p.add_argument("--entry", default=None, metavar="M(2,3)",
                   help="with --urdf: one entry in full (M(i,j), c(i), G(i), tau_k(i), "
                        "f(i), D(i), F(i), Jm(i))")


def run(args: argparse.Namespace) -> int:
    robot = robot_from_args(args)
    if robot is not None:
        from ..core.spatial import build_spatial_model
        from ..core.spatial_equations import spatial_equations
        if args.n_links is not None:
            raise ValueError("--n-links is the planar arms'; a --urdf robot has its joints")
        model = build_spatial_model(args.model, robot, args.rotor_coupling or "none")
        sys.stdout.write(spatial_equations(model, args.format, args.entry))
        return 0
    if args.entry is not None:
        raise ValueError("--entry goes with --urdf (a planar arm's equations print whole)")
    params = arm_parameters(args)
    coupling = args.rotor_coupling        # None: ModelKind.default_coupling_for, one rule
    if params is None:
        model = build_model(args.model, n_links=args.n_links or 2, rotor_coupling=coupling)
    else:
        if args.n_links is not None and args.n_links != params.n_links:
            raise ValueError(f"--n-links {args.n_links} but {args.params} has "
                             f"{params.n_links} links")
        model = build_model(args.model, params, rotor_coupling=coupling,
                            features=Features.of(params))
    sys.stdout.write(equations_text(model.symbolic, args.format))
    return 0
