"""``fjm equations``: the derived equations of motion, as text or LaTeX."""

from __future__ import annotations

import argparse
import sys

from ..core.energies import RotorCoupling
from ..core.equations import equations_text
from ..core.models import ModelKind, build_model
from .common import positive_int


def add_arguments(p: argparse.ArgumentParser, name: str) -> None:
    p.add_argument("--model", required=True, choices=ModelKind.values())
    p.add_argument("--n-links", type=positive_int, default=2)
    p.add_argument("--format", choices=["text", "latex"], default="text")
    p.add_argument("--rotor-coupling", choices=RotorCoupling.values(), default=None,
                   help="default: as_printed for nonlinear, none otherwise")


def run(args: argparse.Namespace) -> int:
    model = build_model(args.model, n_links=args.n_links, rotor_coupling=args.rotor_coupling)
    sys.stdout.write(equations_text(model.symbolic, args.format))
    return 0
