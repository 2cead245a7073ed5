"""``fjm figures``: Figs. 4 and 5 as PNG."""

from __future__ import annotations

import argparse
from pathlib import Path

from ..study.figures import ModelFigure, draw_model_figures


def add_arguments(p: argparse.ArgumentParser, name: str) -> None:
    p.add_argument("--only", default="", help="comma-separated: stiffness,friction")
    p.add_argument("--out", default="figures")


def run(args: argparse.Namespace) -> int:
    which = ModelFigure.parse_list(args.only) if args.only else None
    for path in draw_model_figures(Path(args.out), which):
        print(f"wrote {path}")
    return 0
