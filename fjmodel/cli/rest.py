"""``fjm rest``: the arm at rest in a configuration, its springs holding it against
gravity: the motor angles, the torsions and the torque that holds it there."""

from __future__ import annotations

import argparse
import json

import numpy as np

from .common import add_arm_arguments, arm_model, number_list

__all__ = ["add_arguments", "run"]


def add_arguments(p: argparse.ArgumentParser, name: str) -> None:
    p.add_argument("--model", choices=["rigid", "linear", "nonlinear"], default="linear")
    add_arm_arguments(p)
    from .common import add_robot_arguments
    add_robot_arguments(p)
    p.add_argument("--q", type=number_list, default=None, metavar="Q1,Q2,...",
                   help="link angles [rad] (default: all zero; write --q=-0.2,... when the "
                        "first is negative)")
    p.add_argument("--json", action="store_true")


def run(args: argparse.Namespace) -> int:
    from ..core.linearization import holding_torque
    from .common import robot_from_args
    robot = robot_from_args(args)
    if robot is not None:
        from ..core.spatial import build_spatial_model
        model = build_spatial_model(args.model, robot)
    else:
        model = arm_model(args.model, args)
    n = model.n_links
    q = np.zeros(n) if args.q is None else np.asarray(args.q, dtype=float)
    if q.size != n:
        raise ValueError(f"--q: the arm has {n} links; got {q.size} angles")
    x = model.rest_state(q)
    hold = model.gravity(q) if not model.state.flexible else \
        (holding_torque(model, x) if robot is None else
         np.asarray(model.functions["spring_torque"](q, x[2 * n:3 * n], model.p)).ravel())
    record = {"model": args.model, "q": q.tolist(), "torque_Nm": hold.tolist()}
    if model.state.flexible:
        qm = x[2 * n:3 * n]
        record |= {"qm": qm.tolist(), "torsion": (qm - q).tolist()}
    if args.json:
        print(json.dumps(record, indent=1))
        return 0
    print(f"at rest, {args.model} model, {n} links "
          f"({args.urdf or args.params or 'the paper arm'}):")
    for k, v in record.items():
        if isinstance(v, list):
            unit = {"q": "rad", "qm": "rad", "torsion": "rad", "torque_Nm": "N·m"}[k]
            name = {"torque_Nm": "holding torque"}.get(k, k)
            print(f"  {name:<15} [{', '.join(f'{x:.6g}' for x in v)}] {unit}")
    return 0
