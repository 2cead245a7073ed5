"""``fjm stability``: the constant-gain stability map of one plant and its K_d limits."""

from __future__ import annotations

import argparse
import json

import numpy as np

from ..control.analysis import kd_limit, stability_map
from ..control import presets
from ..control.presets import GRAVITY_COMPENSATION, NULL_SPACE_DAMPING, PAPER_KP, PAPER_KV
from ..core.kinematics import Elbow
from ..files import check_output
from ..sim.trajectory import default_square, path_configurations
from .common import (add_arm_arguments, add_joint_law_arguments, add_robot_arguments,
                     add_space_arguments, robot_gains,
                     arm_model, joint_start, positive_int, robot_from_args)

__all__ = ["add_arguments", "run", "parse_range"]


def parse_range(text: str, name: str) -> np.ndarray:
    """'A:B:N' → N values from A to B (N ≥ 1, A ≤ B, both ≥ 0), or a comma list."""
    try:
        if ":" in text:
            a, b, n = text.split(":")
            lo, hi, count = float(a), float(b), int(n)
            if count < 1 or hi < lo:
                raise ValueError
            return np.linspace(lo, hi, count)
        return np.array([float(v) for v in text.split(",") if v.strip()])
    except ValueError:
        raise ValueError(f"--{name} {text!r}: expected START:STOP:COUNT with STOP >= START "
                         "and COUNT >= 1, or a comma-separated list of gains") from None


def add_arguments(p: argparse.ArgumentParser, name: str) -> None:
    p.add_argument("--model", required=True, choices=["linear", "nonlinear"])
    add_arm_arguments(p)
    add_robot_arguments(p)
    p.add_argument("--kp", default="0:40:41", help="K_p grid [N/m], START:STOP:COUNT or list")
    p.add_argument("--kd", default="0:40:81", help="K_d grid [N·s/m]")
    p.add_argument("--kv", type=float, default=PAPER_KV, help="fast-term gain [N·m·s/rad]")
    p.add_argument("--kn", type=float, default=NULL_SPACE_DAMPING,
                   help="null-space damping [N·m·s/rad] (n > 2 links)")
    p.add_argument("--gc", type=float, default=GRAVITY_COMPENSATION,
                   help="compensated fraction of gravity (an arm under gravity)")
    p.add_argument("--side", type=float, default=None,
                   help="square side [m] the configurations are sampled on (default: the "
                        "paper's, or one fitted to a --params arm)")
    p.add_argument("--points", type=positive_int, default=24,
                   help="configurations sampled along the square")
    p.add_argument("--check", type=int, default=4, metavar="N",
                   help="check the map's verdict by simulation at N grid points (both sides "
                        "of its edge, then its corners; 0: none; default 4)")
    p.add_argument("--plot", default=None, help="the map as .png")
    p.add_argument("--json", action="store_true")
    add_joint_law_arguments(p, "whose closed loop is linearized at rest in --q")
    add_space_arguments(p, "linearized")


def run(args: argparse.Namespace) -> int:
    robot = robot_from_args(args)
    if robot is not None:
        return _robot(args, robot)
    if args.controller or args.q is not None or args.space or args.frame:
        raise ValueError("--controller, --q, --space and --frame go with --urdf (a planar "
                         "arm's map is over the constant gains --kp, --kd)")
    plot = check_output(args.plot, (".png",), "--plot") if args.plot else None
    kp, kd = parse_range(args.kp, "kp"), parse_range(args.kd, "kd")
    model = arm_model(args.model, args)
    label = args.model if args.stiffness is None else f"{args.model} k={args.stiffness:g}"
    if args.params:
        label += f" ({args.params})"
    path = default_square(model.params if args.params else None, args.side)
    q = path_configurations(path, tuple(lk.length for lk in model.params.links),
                            Elbow(presets.PAPER_ELBOW), args.points)
    extra = {"kn": args.kn, "gc": args.gc}
    if not 0 <= args.check <= 50:
        raise ValueError(f"--check {args.check}: allowed range [0, 50] grid points")
    m = stability_map(model, kp, kd, q, args.kv, label=label, **extra)
    limit = kd_limit(model, PAPER_KP, q, args.kv, **extra)
    edges = {float(k): m.kd_limit(k) for k in kp}
    checks, t_check = [], min(path.duration, 10.0)
    if args.check:
        from ..sim.stability_check import check_map
        checks = check_map(model, m, path, args.check, t_check, Elbow(presets.PAPER_ELBOW),
                           **extra)
    if plot:
        from ..sim.plots import stability_maps_figure
        stability_maps_figure([m], {}, None, plot)
    if args.json:
        print(json.dumps(_finite({
            "model": label, "kv": args.kv, "kd_limit_at_paper_kp": limit,
            "stable_fraction": float(m.stable.mean()), "friction": m.friction,
            "kd_upper_edge_by_kp": edges,
            "checked_by_simulation": [{"kp": c.kp, "kd": c.kd, "abscissa": c.abscissa,
                                       "linearized_stable": c.linearized_stable,
                                       "simulated_stable": c.simulated_stable,
                                       "diverged_at_s": c.diverged_at, "agrees": c.agrees}
                                      for c in checks]}), indent=1, allow_nan=False))
    else:
        print(f"{label}, K_v = {args.kv:g}: stable at {m.stable.mean():.0%} of the grid "
              "(linearized at rest along the square)")
        if m.friction:
            print(f"  {m.friction}")
        print(f"upper edge of the stable K_d band at K_p = {PAPER_KP:g}: {limit:.3f} N·s/m")
        for k, v in edges.items():
            print(f"  K_p {k:8.3f}  K_d upper edge (grid) {v:8.3f}")
        if checks:
            bad = sum(not c.agrees for c in checks)
            print(f"checked by simulation (the nonadaptive law with these constant gains, "
                  f"{t_check:g} s of {path.name}): {len(checks) - bad} of {len(checks)} agree")
            for c in checks:
                print(f"  {c.describe(t_check)}")
    return 0


def _finite(value):
    """JSON-ready: NaN and inf (no limit found) become null."""
    if isinstance(value, dict):
        return {k: _finite(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_finite(v) for v in value]
    if isinstance(value, float) and not np.isfinite(value):
        return None
    return value


#: the planar map's options, which the robot's linearization does not take
_MAP_ONLY = {"kp": "0:40:41", "kd": "0:40:81", "kv": PAPER_KV, "kn": NULL_SPACE_DAMPING,
             "gc": GRAVITY_COMPENSATION, "side": None, "points": 24, "check": 4,
             "plot": None}


def _robot(args: argparse.Namespace, robot) -> int:
    """fjm stability --urdf: the plant and the closed loop under a joint- or task-space law
    linearized at rest (``sim.robot_stability``)."""
    from ..control.joint_space import joint_gains
    from ..control.task_space import task_gains
    from ..core.spatial import build_spatial_model
    from ..sim.robot_stability import linearize_robot
    given = [k for k, default in _MAP_ONLY.items() if getattr(args, k) != default]
    if given:
        raise ValueError(f"--{given[0]} is the planar map's; a --urdf robot is linearized at "
                         "rest in --q under --controller")
    if not args.controller:
        raise ValueError("--urdf: give --controller msac, nonadaptive or sli (the law of "
                         "the closed loop)")
    model = build_spatial_model(args.model, robot)
    q0 = joint_start(args, model.n_links)
    gains = robot_gains(args, model, q0)
    space = args.space or "joint"
    frozen = None
    if args.controller == "msac":     # its Γ e² vanish at rest: K_I frozen at the rule's
        ref = task_gains(model, "nonadaptive", q0, args.frame) if space == "task" else \
            joint_gains(model, "nonadaptive", q0)
        frozen = [*ref.kp, *ref.kd]
    s = linearize_robot(model, gains, q0, frozen).summary()
    s["rule"] = gains.rule
    if frozen is not None:
        s["law_state"] = "frozen at K_Ip = Kp, K_Id = Kd of the rule (MSAC's adaptive " \
                         "gains vanish at rest)"
    if args.json:
        print(json.dumps(s, indent=1))
        return 0
    print(f"{robot.name}, the {args.model} model at rest in q0 = {list(q0)}, {space}-space "
          f"{args.controller} (gains: {gains.rule})")
    print(f"  plant: lowest joint resonance {s['lowest_joint_resonance_rad_s']:.4g} rad/s; "
          f"slowest oscillation with the torque held {s['plant_slowest_oscillation_rad_s']:.4g}"
          f" rad/s (damping ratio {s['its_damping_ratio']:.3g})")
    print(f"  the law's state: {s['law_state']}")
    print(f"  closed loop: largest real part {s['closed_loop_max_real']:.4g} 1/s, "
          f"{s['marginal_poles']} marginal poles ("
          f"{'the redundant self-motion, damped, not held' if space == 'task' else 'an adaptation without leakage'}), "
          f"{'stable' if s['stable'] else 'UNSTABLE'}")
    return 0 if s["stable"] else 1
