"""``fjm simulate``: one closed-loop run, metrics printed (or as JSON), samples saved.

Without files it is the paper's set-up: its arm, the law's paper gains and reading, the
12.6 m square. Each part can be yours: ``--params`` (the arm, TOML), ``--settings`` (the law,
its settings and reference model, TOML; ``fjmodel.control.settings_files``), ``--trajectory``
(a CSV of samples or a TOML of waypoints; ``fjmodel.sim.moves``), ``--initial`` (link
angles or the whole state).
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import sys

import numpy as np

from ..control.law import law_named, registered_laws
from ..control.presets import PAPER_ELBOW
from ..control.settings import ReferenceForm, ReferenceSettings, ReferenceStart, Tracks
from ..core.kinematics import Elbow
from ..files import check_output, write_text
from ..sim.metrics import evaluate
from ..sim.output import SAMPLE_SUFFIXES, write_samples
from ..sim.simulate import Integrator, SimulationDiverged, simulate
from ..sim.trajectory import default_square
from .common import (add_arm_arguments, add_robot_arguments, add_set_argument,
                     add_settings_file_argument,
                     add_space_arguments, arm_model, declared_changes, number_list,
                     positive_int, robot_from_args, robot_gains)

__all__ = ["add_arguments", "run"]


def add_arguments(p: argparse.ArgumentParser, name: str) -> None:
    p.add_argument("--model", required=True, choices=["linear", "nonlinear"])
    p.add_argument("--controller", default=None, choices=[law.name for law in registered_laws()],
                   help="the law (required unless --settings names it)")
    add_arm_arguments(p)
    add_robot_arguments(p)
    add_space_arguments(p, "runs")
    add_settings_file_argument(p, "the law, its settings and reference model (fjmodel."
                               "control.settings_files); default: the paper's for --controller")
    p.add_argument("--trajectory", metavar="FILE", default=None,
                   help="a .csv of samples t,x,y[,vx,vy] or a .toml of waypoints "
                        "(fjmodel.sim.moves); default: the square")
    p.add_argument("--initial", type=number_list, default=None, metavar="Q1,Q2,...",
                   help="start at rest with these link angles [rad], or give all 4n state "
                        "entries q,dq,qm,dqm (default: at rest on the path's start, by "
                        "inverse kinematics; write --initial=-0.2,... when the first is "
                        "negative)")
    p.add_argument("--t-end", type=float, default=None, help="default: the path's duration")
    p.add_argument("--dt-out", type=float, default=0.01,
                   help="output period of the samples [s] (default 0.01)")
    p.add_argument("--repetitions", type=positive_int, default=None,
                   help="laps of the square (default 1)")
    p.add_argument("--side", type=float, default=None,
                   help="square side [m] (default: the paper's 12.6 m, or the square fitted to "
                        "a --params arm; the time per side keeps the arm's speed)")
    p.add_argument("--tracks", choices=Tracks.values(), default=None,
                   help="default: the paper's choice for this law (fjmodel.control.presets)")
    add_set_argument(p)
    p.add_argument("--kp-integral-max", type=float, default=None,
                   help="msac: bound on K_Ie11, K_Ie22 (the bounded adaptation; default none)")
    p.add_argument("--kd-integral-max", type=float, default=None,
                   help="msac: bound on K_Ie13, K_Ie24 (default none)")
    p.add_argument("--form", choices=ReferenceForm.values(), default=None)
    p.add_argument("--wn", type=float, default=None, help="reference ω_n [rad/s]")
    p.add_argument("--xi", type=float, default=None, help="reference ξ")
    p.add_argument("--reference-start", choices=ReferenceStart.values(), default=None)
    p.add_argument("--elbow", choices=Elbow.values(), default=None)
    p.add_argument("--integrator", choices=Integrator.values(), default="auto",
                   help="auto (the default): the closed loop compiled to C where a compiler "
                        "is found, else cvodes")
    p.add_argument("--out", default=None, help="samples as .csv or .npz")
    p.add_argument("--plot", default=None, help="figure as .png")
    p.add_argument("--json", action="store_true", help="print the metrics as JSON")


def _settings(args: argparse.Namespace):
    """(law settings, reference from the settings file or None)."""
    if args.settings:
        from ..control.settings_files import load_settings
        gains, reference = load_settings(args.settings)
        if args.controller and args.controller != gains.law.name:
            raise ValueError(f"--controller {args.controller} but --settings {args.settings} is for "
                             f"the {gains.law.name} law")
    elif args.controller:
        gains, reference = law_named(args.controller).settings_type(), None
    else:
        raise ValueError("give --controller (the paper's settings) or --settings FILE")
    changes = {k: v for k, v in (("kp_integral_max", args.kp_integral_max),
                                 ("kd_integral_max", args.kd_integral_max)) if v is not None}
    fields = {f.name for f in dataclasses.fields(gains)}
    if not set(changes) <= fields:
        raise ValueError("--kp-integral-max / --kd-integral-max bound the MSAC integral "
                         f"gains; the {gains.law.name} law has none")
    changes.update(declared_changes(gains.law, args.set))
    return gains, reference, changes


def _settings_record(gains) -> dict:
    """The law's numeric settings, JSON-ready (an infinite bound, i.e. none, is null)."""
    out = {}
    for f in dataclasses.fields(gains):
        v = getattr(gains, f.name)
        if isinstance(v, float):
            out[f.name] = v if math.isfinite(v) else None
    return out


def _joint_record(model) -> list[dict]:
    """The joint parameters that the model actually uses, per joint."""
    if model.kind.value == "linear":
        return [{"stiffness": j.stiffness} for j in model.params.joints]
    return [{"a1": j.a1, "a2": j.a2, "k_sw": j.k_sw, "a_sw": j.a_sw}
            for j in model.params.joints]


def _json_value(v):
    if isinstance(v, list):
        return [_json_value(x) for x in v]
    if isinstance(v, float) and not math.isfinite(v):
        return None
    return v


def run(args: argparse.Namespace) -> int:
    robot = robot_from_args(args)
    if robot is not None:
        return _robot(args, robot)
    if args.space or args.frame:
        raise ValueError(f"--{'space' if args.space else 'frame'} goes with --urdf (a planar "
                         "arm's laws are in task space, on its tip)")
    out = check_output(args.out, SAMPLE_SUFFIXES, "--out") if args.out else None
    plot = check_output(args.plot, (".png",), "--plot") if args.plot else None
    gains, file_reference, changes = _settings(args)
    # the defaults are the law's and the reference model's own (the paper's, presets)
    ref = file_reference or ReferenceSettings()
    reference = ReferenceSettings(args.form or ref.form, args.wn if args.wn is not None else
                                  ref.wn, args.xi if args.xi is not None else ref.xi,
                                  args.reference_start or ref.initial)
    if args.tracks:
        changes["tracks"] = Tracks(args.tracks)
    gains = dataclasses.replace(gains, **changes)
    model = arm_model(args.model, args)
    if args.trajectory:
        given = [o for o, v in (("--side", args.side), ("--repetitions", args.repetitions))
                 if v is not None]
        if given:
            raise ValueError(f"{' and '.join(given)} shape the default square; --trajectory "
                             f"{args.trajectory} is the path itself (repeat or scale it in "
                             "its file)")
        from ..sim.moves import read_trajectory
        path = read_trajectory(args.trajectory)
    else:
        path = default_square(model.params if args.params else None, args.side,
                              args.repetitions or 1)
    try:
        result = simulate(model, path, gains, reference, elbow=args.elbow or PAPER_ELBOW,
                          integrator=args.integrator, t_end=args.t_end, initial=args.initial,
                          dt_out=args.dt_out)
    except SimulationDiverged as err:       # the samples up to the divergence, kept
        if err.partial is not None:
            if out:
                write_samples(err.partial, out)
            if plot:
                from ..sim.plots import path_figure
                path_figure(err.partial, f"{err.partial.law.name}, {args.model}, {path.name}"
                            f" (diverged at {err.t:.3g} s)", plot)
            written = [str(p) for p in (out, plot) if p]
            if written:
                print(f"note: the samples before the divergence written to "
                      f"{', '.join(written)}", file=sys.stderr)
        raise
    for note in result.notes:
        print(f"note: {note}", file=sys.stderr)
    metrics = {k: _json_value(v) for k, v in evaluate(result).as_dict().items()}
    settings = {"model": args.model, "controller": result.law.name,
                "params": args.params or "paper", "n_links": model.n_links,
                "joints": _joint_record(model), "rotor_coupling": model.rotor_coupling.value,
                "tracks": gains.tracks.value, "law_settings": _settings_record(gains),
                "reference": reference.as_dict(),
                "path": path.name, "elbow": result.elbow.value,
                "integrator": result.integrator.value}
    if out:
        write_samples(result, out)
    if plot:
        from ..sim.plots import path_figure
        path_figure(result, f"{result.law.name}, {args.model}, {path.name}", plot)
    if args.json:
        import json                 # (here: a run without --json does not load it)
        print(json.dumps({"settings": settings, "metrics": metrics}, indent=1))
    else:
        print(" ".join(f"{k}={v}" for k, v in settings.items()
                       if k not in ("reference", "law_settings", "joints")),
              f"reference={settings['reference']}")
        for k, v in metrics.items():
            shown = [x if x is None else round(x, 4) for x in v] if isinstance(v, list) else \
                (v if v is None else round(v, 4))
            print(f"  {k:<36} {shown}")
    return 0


#: the options of the planar closed loop that a --urdf robot's joint-space run has not
_PLANAR_ONLY = ("settings", "repetitions", "side", "tracks", "kp_integral_max",
                "kd_integral_max", "form", "reference_start", "elbow", "initial", "plot")


def _robot(args: argparse.Namespace, robot) -> int:
    """fjm simulate --urdf: the joint-space law on the robot along joint waypoints, its
    gains by the stated rule (``control.joint_space.joint_gains``), printed with the run."""
    from ..core.spatial import build_spatial_model
    from ..sim.joint_moves import read_joint_trajectory
    from ..sim.robot_run import simulate_robot
    from ..sim.robot_run import INTEGRATORS
    given = [o for o in _PLANAR_ONLY if getattr(args, o) not in (None, False)]
    if given:
        raise ValueError(f"--{given[0].replace('_', '-')} is the planar closed loop's; a "
                         "--urdf robot runs the joint-space law (--controller, --trajectory, "
                         "--wn, --xi, --t-end, --dt-out, --integrator, --out, --json)")
    integrator = "compiled" if args.integrator == "auto" else args.integrator
    if integrator not in INTEGRATORS:
        raise ValueError(f"--integrator {integrator}: a --urdf robot's run takes "
                         f"{', '.join(INTEGRATORS)} (auto: compiled)")
    space = args.space or "joint"
    if not args.trajectory:
        raise ValueError("--urdf: give --trajectory MOVES.toml (joint waypoints: "
                         "[[waypoints]] q = [...] [rad], duration, dwell)")
    model = build_spatial_model(args.model, robot)
    moves = read_joint_trajectory(args.trajectory, robot.n_joints)
    gains = robot_gains(args, model, moves.start)
    if args.controller == "msac" and (args.wn is not None or args.xi is not None):
        gains = dataclasses.replace(gains, wn=args.wn if args.wn is not None else gains.wn,
                                    xi=args.xi if args.xi is not None else gains.xi)
    elif args.wn is not None or args.xi is not None:
        raise ValueError("--wn and --xi set MSAC's reference model (the nonadaptive law "
                         "tracks the command)")
    run = simulate_robot(model, moves, gains, dt_out=args.dt_out, t_end=args.t_end,
                         integrator=integrator)
    metrics = run.metrics()
    if args.out:
        out = check_output(args.out, (".csv",), "--out")
        n = model.n_links
        names = [*model.state.names, *(f"tau{i + 1}" for i in range(n)),
                 *(f"qd{i + 1}" for i in range(n))]
        table = np.column_stack([run.t, run.x, run.tau, run.qd])
        import io
        buf = io.StringIO()
        np.savetxt(buf, table, delimiter=",", header=",".join(["t", *names]), comments="")
        write_text(out, buf.getvalue())
    settings = {"robot": robot.name, "joints": list(robot.joint_names), "model": args.model,
                "controller": args.controller, "space": space, "rule": gains.rule,
                "law_settings": {k: getattr(v, "value", v) for k, v in
                                 dataclasses.asdict(gains).items()
                                 if k != "rule"},
                "trajectory": str(args.trajectory), "t_end": float(run.t[-1])}
    if args.json:
        import json
        print(json.dumps({"settings": settings, "metrics": metrics}, indent=1))
        return 0
    print(f"{robot.name}: {args.model} model, {space}-space {args.controller}, "
          f"{run.t[-1]:g} s along {args.trajectory}")
    print(f"gains by the rule: {gains.rule}")
    for key, value in metrics.items():
        if key == "final_law_state" and (not value or len(value) > 14):
            continue
        shown = [round(v, 4) for v in value] if isinstance(value, list) else \
            (f"{value:.4g}" if isinstance(value, float) else value)
        print(f"  {key:<24} {shown}")
    if not metrics["reached"]:
        off = (f"{metrics['final_tip_error_m'] * 1e3:.3g} mm" if space == "task" else
               f"{metrics['final_error_rad']:.3g} rad")
        print(f"  (the run ends {off} from the last waypoint: it did not reach it; a longer "
              "dwell or higher gains)")
    return 0
