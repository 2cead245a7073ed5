"""``fjm simulate``: one closed-loop run of the square, metrics printed (or as JSON)."""

from __future__ import annotations

import argparse
import dataclasses
import json
import math

from ..control.law import law_named, registered_laws
from ..control.settings import ReferenceForm, ReferenceSettings, ReferenceStart, Tracks
from ..core.energies import RotorCoupling
from ..core.kinematics import Elbow
from ..files import check_output
from ..sim.metrics import evaluate
from ..sim.output import SAMPLE_SUFFIXES, write_samples
from ..sim.simulate import Integrator, simulate
from ..sim.trajectory import PAPER_SQUARE_SIDE, square
from ..study.scenarios import paper_interpretation
from .common import paper_model, positive_int

__all__ = ["add_arguments", "run"]


def add_arguments(p: argparse.ArgumentParser, name: str) -> None:
    p.add_argument("--model", required=True, choices=["linear", "nonlinear"])
    p.add_argument("--controller", required=True, choices=[law.name for law in registered_laws()])
    p.add_argument("--stiffness", type=float, default=None,
                   help="Spong's joint k [N·m/rad] of the linear model (default: the paper's "
                        "500); the nonlinear joint is set by a1, a2, k_sw, a_sw instead")
    p.add_argument("--rotor-coupling", default=None, choices=RotorCoupling.values())
    p.add_argument("--repetitions", type=positive_int, default=1)
    p.add_argument("--side", type=float, default=PAPER_SQUARE_SIDE, help="square side [m]")
    p.add_argument("--tracks", choices=Tracks.values(), default=None,
                   help="default: the paper's choice for this law (fjmodel.control.presets)")
    p.add_argument("--kp-integral-max", type=float, default=None,
                   help="msac: bound on K_Ie11, K_Ie22 (the bounded adaptation; default none)")
    p.add_argument("--kd-integral-max", type=float, default=None,
                   help="msac: bound on K_Ie13, K_Ie24 (default none)")
    p.add_argument("--form", choices=ReferenceForm.values(), default=None)
    p.add_argument("--wn", type=float, default=None, help="reference ω_n [rad/s]")
    p.add_argument("--xi", type=float, default=None, help="reference ξ")
    p.add_argument("--initial", choices=ReferenceStart.values(), default=None)
    p.add_argument("--elbow", choices=Elbow.values(), default=None)
    p.add_argument("--integrator", choices=Integrator.values(), default="cvodes")
    p.add_argument("--out", default=None, help="samples as .csv or .npz")
    p.add_argument("--plot", default=None, help="figure as .png")
    p.add_argument("--json", action="store_true", help="print the metrics as JSON")


def _settings(args: argparse.Namespace, tracks: Tracks):
    law = law_named(args.controller)
    bounds = {k: v for k, v in (("kp_integral_max", args.kp_integral_max),
                                ("kd_integral_max", args.kd_integral_max)) if v is not None}
    fields = {f.name for f in dataclasses.fields(law.settings_type)}
    if not set(bounds) <= fields:
        raise ValueError("--kp-integral-max / --kd-integral-max bound the MSAC integral "
                         f"gains; the {law.name} law has none")
    return law.settings_type(tracks=tracks, **bounds)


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


def run(args: argparse.Namespace) -> int:
    out = check_output(args.out, SAMPLE_SUFFIXES, "--out") if args.out else None
    plot = check_output(args.plot, (".png",), "--plot") if args.plot else None
    interp = paper_interpretation()
    reading = interp.for_law(args.controller)
    ref = reading.reference
    reference = ReferenceSettings(args.form or ref.form, args.wn if args.wn is not None else
                                  ref.wn, args.xi if args.xi is not None else ref.xi,
                                  args.initial or ref.initial)
    tracks = Tracks(args.tracks) if args.tracks else reading.tracks
    gains = _settings(args, tracks)
    model = paper_model(args.model, args.stiffness, args.rotor_coupling)
    result = simulate(model, square(side=args.side, repetitions=args.repetitions), gains,
                      reference, elbow=args.elbow or interp.elbow, integrator=args.integrator)
    metrics = evaluate(result).as_dict()
    settings = {"model": args.model, "controller": result.law.name,
                "joint": _joint_record(model), "rotor_coupling": model.rotor_coupling.value,
                "tracks": tracks.value, "gains": _gain_record(gains),
                "reference": {"form": reference.form.value, "wn": reference.wn,
                              "xi": reference.xi, "initial": reference.initial.value},
                "elbow": result.elbow.value, "integrator": result.integrator.value,
                "repetitions": args.repetitions, "side": args.side}
    if out:
        write_samples(result, out)
    if plot:
        from ..sim.plots import path_figure
        path_figure(result, f"{result.law.name}, {args.model}, {settings['joint']}", plot)
    if args.json:
        print(json.dumps({"settings": settings, "metrics": metrics}, indent=1))
    else:
        print(" ".join(f"{k}={v}" for k, v in settings.items()
                       if k not in ("reference", "gains")), f"reference={settings['reference']}")
        for k, v in metrics.items():
            shown = [round(x, 4) for x in v] if isinstance(v, list) else round(v, 4)
            print(f"  {k:<36} {shown}")
    return 0
