"""``fjm stability``: the constant-gain stability map of one plant and its K_d limits."""

from __future__ import annotations

import argparse
import json

import numpy as np

from ..control.analysis import kd_limit, stability_map
from ..control.presets import PAPER_KP, PAPER_KV
from ..files import check_output
from ..study.longrun import square_configurations
from ..study.scenarios import paper_interpretation
from .common import paper_model, positive_int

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
    p.add_argument("--stiffness", type=float, default=None,
                   help="Spong's joint k [N·m/rad] of the linear model (default 500)")
    p.add_argument("--kp", default="0:40:41", help="K_p grid [N/m], START:STOP:COUNT or list")
    p.add_argument("--kd", default="0:40:81", help="K_d grid [N·s/m]")
    p.add_argument("--kv", type=float, default=PAPER_KV, help="fast-term gain [N·m·s/rad]")
    p.add_argument("--points", type=positive_int, default=24,
                   help="configurations sampled along the square")
    p.add_argument("--plot", default=None, help="the map as .png")
    p.add_argument("--json", action="store_true")


def run(args: argparse.Namespace) -> int:
    plot = check_output(args.plot, (".png",), "--plot") if args.plot else None
    kp, kd = parse_range(args.kp, "kp"), parse_range(args.kd, "kd")
    model = paper_model(args.model, args.stiffness)
    label = args.model if args.stiffness is None else f"{args.model} k={args.stiffness:g}"
    q = square_configurations(model, paper_interpretation(), args.points)
    m = stability_map(model, kp, kd, q, args.kv, label=label)
    limit = kd_limit(model, PAPER_KP, q, args.kv)
    edges = {float(k): m.kd_limit(k) for k in kp}
    if plot:
        from ..sim.plots import stability_maps_figure
        stability_maps_figure([m], {}, None, plot)
    if args.json:
        print(json.dumps({"model": label, "kv": args.kv, "kd_limit_at_paper_kp": limit,
                          "stable_fraction": float(m.stable.mean()),
                          "kd_upper_edge_by_kp": edges}, indent=1))
    else:
        print(f"{label}, K_v = {args.kv:g}: stable at {m.stable.mean():.0%} of the grid")
        print(f"upper edge of the stable K_d band at K_p = {PAPER_KP:g}: {limit:.3f} N·s/m")
        for k, v in edges.items():
            print(f"  K_p {k:8.3f}  K_d upper edge (grid) {v:8.3f}")
    return 0
