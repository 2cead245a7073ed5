"""Argument types and the arm options shared by the ``fjm`` subcommands.

Every command that builds a model takes ``--params FILE.toml`` (your arm,
``fjmodel.load_parameters``); without it the model is the paper's arm, the paper preset:
its parameters and Spong's k from ``--stiffness``. The rotor coupling of the nonlinear
model follows the one rule ``build_model`` does (``ModelKind.default_coupling_for``): the
paper's printed one on the paper's arm, the energy-consistent one on a file's arm, unless
``--rotor-coupling`` says otherwise.
"""

from __future__ import annotations

import argparse

from ..core.energies import RotorCoupling

__all__ = ["add_settings_file_argument", "positive_int", "paper_model", "add_arm_arguments",
           "arm_model", "arm_parameters",
           "number_list", "add_robot_arguments", "robot_from_args"]


def positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be an integer >= 1, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be an integer >= 1, got {text}")
    return value


def number_list(text: str) -> list[float]:
    """'0.1,0.2,-0.3' → [0.1, 0.2, -0.3]."""
    try:
        values = [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected comma-separated numbers, got {text!r}") \
            from None
    if not values:
        raise argparse.ArgumentTypeError(f"expected comma-separated numbers, got {text!r}")
    return values


class _Former(argparse.Action):
    """An option under its name before 0.3: stored as the new one (``dest``), with the
    one-line notice (``deprecation.former_key``)."""

    def __init__(self, *args, new: str, append: bool, **kwargs):
        self.new, self.append = new, append
        super().__init__(*args, **kwargs)

    def __call__(self, parser, namespace, values, option_string=None):
        from ..deprecation import former_key
        former_key(parser.prog, option_string, self.new)
        if self.append:
            values = [*(getattr(namespace, self.dest) or []), values]
        setattr(namespace, self.dest, values)


def add_settings_file_argument(p: argparse.ArgumentParser, help_: str,
                               append: bool = False) -> None:
    """``--settings FILE.toml`` (a law's settings file, ``control.settings_files``; once per
    law with ``append``) and its name before 0.3, ``--gains``, read with a notice."""
    p.add_argument("--settings", metavar="FILE.toml", help=help_,
                   **({"action": "append", "default": []} if append else {"default": None}))
    p.add_argument("--gains", dest="settings", metavar="FILE.toml", action=_Former,
                   new="--settings", append=append, help=argparse.SUPPRESS)


def setting_assignment(text: str) -> tuple[str, float]:
    """``NAME=VALUE`` of ``--set``: a declared setting's name and a number."""
    name, sep, value = text.partition("=")
    try:
        if not sep or not name.strip():
            raise ValueError
        return name.strip(), float(value)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r}: expected NAME=VALUE with a number "
                                         "(fjm laws lists each law's settings)") from None


def add_set_argument(p: argparse.ArgumentParser) -> None:
    p.add_argument("--set", type=setting_assignment, action="append", default=[],
                   metavar="NAME=VALUE", help="one of the law's settings (repeatable; fjm "
                   "laws lists them with their symbols, units, ranges and defaults)")


def declared_changes(law, assignments) -> dict[str, float]:
    """``--set`` assignments checked against the law's declared settings: {name: value}
    (each value checked by the settings type when it is built)."""
    names = [d.name for d in law.declared]
    out = {}
    for name, value in assignments:
        if name not in names:
            raise ValueError(f"--set {name}: the {law.name} law has no setting {name!r}; "
                             f"allowed: {', '.join(names)}")
        out[name] = value
    return out


def add_arm_arguments(p: argparse.ArgumentParser, stiffness: bool = True,
                      coupling: bool = True) -> None:
    p.add_argument("--params", metavar="FILE.toml", default=None,
                   help="your arm's parameters (schema: fjmodel.core.param_files); "
                        "default: the paper's arm")
    if stiffness:
        p.add_argument("--stiffness", type=float, default=None,
                       help="the paper's arm: Spong's joint k [N·m/rad] of the linear model "
                            "(default 500); the nonlinear joint is set by a1, a2, k_sw, a_sw")
    if coupling:
        p.add_argument("--rotor-coupling", default=None, choices=RotorCoupling.values(),
                       help="nonlinear model: default as_printed for the paper's arm, energy "
                            "for a --params arm")


def add_robot_arguments(p: argparse.ArgumentParser) -> None:
    """--urdf FILE [--drives FILE] [--lock J1,J2]: a spatial robot instead of --params."""
    p.add_argument("--urdf", metavar="ROBOT.urdf", default=None,
                   help="a spatial robot from its URDF (fjmodel.load_robot; revolute and "
                        "continuous joints move)")
    p.add_argument("--drives", metavar="DRIVES.toml", default=None,
                   help="with --urdf: one [drives.JOINT] per movable joint (the elastic "
                        "models need them)")
    p.add_argument("--lock", default="", metavar="J1,J2",
                   help="with --urdf: joints held at zero and merged (a gripper's fingers)")


def add_joint_law_arguments(p: argparse.ArgumentParser, what: str) -> None:
    """--controller LAW --q Q1,...: a --urdf robot's joint-space law and the configuration
    its gains are derived at (``control.joint_space.joint_gains``); ``what`` says what the
    command does with them."""
    from ..control.joint_space import JOINT_LAWS
    p.add_argument("--controller", choices=JOINT_LAWS, default=None,
                   help=f"with --urdf: the joint-space law {what} (its gains by the stated "
                        "rule at --q)")
    p.add_argument("--q", type=number_list, default=None, metavar="Q1,Q2,...",
                   help="with --urdf and --controller: the configuration the gains are derived "
                        "at [rad] (default all zeros; write --q=-0.1,... when negative)")


def joint_start(args: argparse.Namespace, n: int) -> list[float]:
    """The configuration of --q, or all zeros."""
    return list(args.q) if args.q is not None else [0.0] * n


def add_space_arguments(p: argparse.ArgumentParser, what: str) -> None:
    """--space joint|task [--frame F]: a --urdf robot's law in joint or task space."""
    p.add_argument("--space", choices=["joint", "task"], default=None,
                   help=f"with --urdf: the law {what} in joint space (the default) or in "
                        "task space (the --frame's position, the transpose-Jacobian law)")
    p.add_argument("--frame", default=None,
                   help="with --urdf --space task: the frame steered (default the robot's "
                        "task frame)")


def robot_gains(args: argparse.Namespace, model, q0):
    """The gains by the rule of --controller in --space (joint_gains or task_gains) at q0;
    a law the space does not have, or --frame without --space task, is one line."""
    from ..control.joint_space import JOINT_LAWS, joint_gains
    from ..control.task_space import TASK_LAWS, task_gains
    space = getattr(args, "space", None) or "joint"
    laws = TASK_LAWS if space == "task" else JOINT_LAWS
    if args.controller not in laws:
        raise ValueError(f"--urdf: give --controller {', '.join(laws)} (the {space}-space "
                         "laws)")
    if getattr(args, "frame", None) and space != "task":
        raise ValueError("--frame goes with --space task (the frame a task-space law steers)")
    if space == "task":
        return task_gains(model, args.controller, q0, args.frame)
    return joint_gains(model, args.controller, q0)


def robot_from_args(args: argparse.Namespace):
    """The ``Robot`` of --urdf (with --drives, --lock), or None."""
    if getattr(args, "urdf", None) is None:
        for opt in ("drives", "lock"):
            if getattr(args, opt, None):
                raise ValueError(f"--{opt} goes with --urdf ROBOT.urdf")
        return None
    if getattr(args, "params", None):
        raise ValueError("--params (a planar arm) and --urdf (a spatial robot): give one")
    from ..core.urdf import load_robot
    locked = tuple(s.strip() for s in args.lock.split(",") if s.strip())
    return load_robot(args.urdf, drives=args.drives, locked=locked)


def arm_parameters(args: argparse.Namespace):
    """The ``ArmParameters`` of ``--params``, or None (the paper's arm)."""
    if getattr(args, "params", None) is None:
        return None
    from ..core.param_files import load_parameters
    return load_parameters(args.params)


def arm_model(kind: str, args: argparse.Namespace):
    """The model ``kind`` of the arm the options name (``--params`` or the paper's)."""
    from ..core.models import build_model

    coupling = getattr(args, "rotor_coupling", None)   # None: ModelKind.default_coupling_for
    params = arm_parameters(args)
    if params is None:
        return paper_model(kind, getattr(args, "stiffness", None), coupling)
    if getattr(args, "stiffness", None) is not None:
        raise ValueError("--stiffness sets the paper's arm; a --params arm has its joint "
                         "stiffness in its file")
    return build_model(kind, params, rotor_coupling=coupling)


def paper_model(kind: str, stiffness: float | None = None, rotor_coupling=None):
    """The paper's arm as ``kind``, with Spong's k set by ``--stiffness`` (linear only: the
    nonlinear joint is set by a1, a2, k_sw, a_sw, and a stiffness it would not use is
    refused rather than reported)."""
    from ..core.models import build_model
    from ..core.params import paper_parameters

    params = paper_parameters()
    if stiffness is not None:
        if kind != "linear":
            raise ValueError(f"--stiffness sets Spong's k of the linear model; the {kind} "
                             "joint's stiffness is a1, a2, k_sw, a_sw (fjmodel.Joint)")
        params = params.with_joints(stiffness=stiffness)
    return build_model(kind, params, rotor_coupling=rotor_coupling)
