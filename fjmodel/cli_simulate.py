"""``fjm simulate``: one closed-loop run of the square, metrics printed (or as JSON)."""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
from pathlib import Path

import numpy as np

from .gains import MsacGains, NonadaptiveGains, ReferenceForm, ReferenceSettings, \
    ReferenceStart, Tracks
from .metrics import evaluate
from .models import build_model
from .params import paper_parameters
from .scenarios import paper_interpretation
from .simulate import Integrator, SimResult, simulate
from .trajectory import Elbow, square

__all__ = ["add_simulate_arguments", "run_simulate", "write_samples"]


def add_simulate_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--model", required=True, choices=["linear", "nonlinear"])
    p.add_argument("--controller", required=True, choices=["adaptive", "nonadaptive"])
    p.add_argument("--stiffness", type=float, default=None,
                   help="Spong's joint k [N·m/rad] of the linear model (default: the paper's "
                        "500); the nonlinear joint is set by a1, a2, k_sw, a_sw instead")
    p.add_argument("--rotor-coupling", default=None,
                   choices=["none", "as_printed", "energy", "eq15_as_printed"])
    p.add_argument("--repetitions", type=int, default=1)
    p.add_argument("--side", type=float, default=12.6, help="square side [m]")
    p.add_argument("--tracks", choices=[t.value for t in Tracks], default=None,
                   help="default: the paper's choice for this law (fjmodel.presets)")
    p.add_argument("--kp-integral-max", type=float, default=None,
                   help="MSAC: bound on K_Ie11, K_Ie22 (the bounded adaptation; default none)")
    p.add_argument("--kd-integral-max", type=float, default=None,
                   help="MSAC: bound on K_Ie13, K_Ie24 (default none)")
    p.add_argument("--form", choices=[f.value for f in ReferenceForm], default=None)
    p.add_argument("--wn", type=float, default=None, help="reference ω_n [rad/s]")
    p.add_argument("--xi", type=float, default=None, help="reference ξ")
    p.add_argument("--initial", choices=[i.value for i in ReferenceStart], default=None)
    p.add_argument("--elbow", choices=[e.value for e in Elbow], default=None)
    p.add_argument("--integrator", choices=[i.value for i in Integrator], default="cvodes")
    p.add_argument("--out", default=None, help="samples as .csv or .npz")
    p.add_argument("--plot", default=None, help="figure as .png")
    p.add_argument("--json", action="store_true", help="print the metrics as JSON")


def write_samples(result: SimResult, path: Path) -> None:
    """Columns t, x, y, x_d, y_d, tau1..n, gains, plant state."""
    cols = {"t": result.t, "x": result.end_effector[:, 0], "y": result.end_effector[:, 1],
            "x_d": result.desired[:, 0], "y_d": result.desired[:, 1],
            "x_m": result.reference[:, 0], "y_m": result.reference[:, 1]}
    for j in range(result.tau.shape[1]):
        cols[f"tau{j + 1}"] = result.tau[:, j]
    for k, name in enumerate(("Kp11", "Kp22", "Kd11", "Kd22")):
        cols[name] = result.gains[:, k]
    if path.suffix == ".npz":
        np.savez(path, **cols, state=result.x)
    elif path.suffix == ".csv":
        np.savetxt(path, np.column_stack(list(cols.values())), delimiter=",",
                   header=",".join(cols), comments="", fmt="%.10g")
    else:
        raise ValueError(f"--out {path}: allowed suffixes .csv, .npz")


def _gains(args: argparse.Namespace, tracks: Tracks) -> MsacGains | NonadaptiveGains:
    bounds = {k: v for k, v in (("kp_integral_max", args.kp_integral_max),
                                ("kd_integral_max", args.kd_integral_max)) if v is not None}
    if args.controller == "adaptive":
        return MsacGains(tracks=tracks, **bounds)
    if bounds:
        raise ValueError("--kp-integral-max / --kd-integral-max bound the MSAC integral "
                         "gains; the nonadaptive law has none")
    return NonadaptiveGains(tracks=tracks)


def _model(args: argparse.Namespace):
    params = paper_parameters()
    if args.stiffness is not None:
        if args.model != "linear":
            raise ValueError(f"--stiffness sets Spong's k of the linear model; the {args.model} "
                             "joint's stiffness is a1, a2, k_sw, a_sw (fjmodel.Joint)")
        params = params.with_joints(stiffness=args.stiffness)
    return build_model(args.model, params, rotor_coupling=args.rotor_coupling)


def _gain_record(gains) -> dict:
    """The law's numeric settings, JSON-ready (an infinite bound, i.e. none, is null)."""
    out = {}
    for f in dataclasses.fields(gains):
        v = getattr(gains, f.name)
        if isinstance(v, float):
            out[f.name] = v if math.isfinite(v) else None
    return out


def _joint_record(model) -> dict:
    """The joint parameters that the model actually uses."""
    j = model.params.joints[0]
    if model.kind.value == "linear":
        return {"stiffness": j.stiffness}
    return {"a1": j.a1, "a2": j.a2, "k_sw": j.k_sw, "a_sw": j.a_sw}


def run_simulate(args: argparse.Namespace) -> int:
    interp = paper_interpretation()
    law = interp.for_law(args.controller)
    ref = law.reference
    reference = ReferenceSettings(args.form or ref.form, args.wn if args.wn is not None else
                                  ref.wn, args.xi if args.xi is not None else ref.xi,
                                  args.initial or ref.initial)
    tracks = Tracks(args.tracks) if args.tracks else law.tracks
    gains = _gains(args, tracks)
    model = _model(args)
    result = simulate(model, square(side=args.side, repetitions=args.repetitions), gains,
                      reference, elbow=args.elbow or interp.elbow, integrator=args.integrator)
    metrics = evaluate(result).as_dict()
    settings = {"model": args.model, "controller": args.controller,
                "joint": _joint_record(model), "rotor_coupling": model.rotor_coupling.value,
                "tracks": tracks.value, "gains": _gain_record(gains),
                "reference": {"form": reference.form.value, "wn": reference.wn,
                              "xi": reference.xi, "initial": reference.initial.value},
                "elbow": result.info["elbow"], "integrator": args.integrator,
                "repetitions": args.repetitions, "side": args.side}
    if args.out:
        write_samples(result, Path(args.out))
    if args.plot:
        from .plots import path_figure
        path_figure(result, f"{args.controller}, {args.model}, {settings['joint']}",
                    Path(args.plot))
    if args.json:
        print(json.dumps({"settings": settings, "metrics": metrics}, indent=1))
    else:
        print(" ".join(f"{k}={v}" for k, v in settings.items()
                       if k not in ("reference", "gains")), f"reference={settings['reference']}")
        for k, v in metrics.items():
            shown = [round(x, 4) for x in v] if isinstance(v, list) else round(v, 4)
            print(f"  {k:<36} {shown}")
    return 0
