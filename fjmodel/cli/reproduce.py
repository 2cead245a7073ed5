"""``fjm reproduce``: every scenario of Section VI, the long runs, the stability analysis
and the comparison with Slotine-Li, written as report.md, results.json and the figures
(``study.report``)."""

from __future__ import annotations

import argparse
from pathlib import Path

from ..study.longrun import LONG_RUN_LAPS
from ..study.report import reproduce
from .common import positive_int


def add_arguments(p: argparse.ArgumentParser, name: str) -> None:
    p.add_argument("--out", required=True)
    p.add_argument("--only", default="", help="comma-separated scenario names")
    p.add_argument("--no-figures", action="store_true")
    p.add_argument("--no-long", action="store_true",
                   help="skip the long runs, the stability maps, the bounded adaptation "
                        "and the comparison with Slotine-Li")
    p.add_argument("--laps", type=positive_int, default=LONG_RUN_LAPS,
                   help="laps of the long runs")


def run(args: argparse.Namespace) -> int:
    only = [s.strip() for s in args.only.split(",") if s.strip()] if args.only else None
    results = reproduce(Path(args.out), only=only, figures=not args.no_figures,
                        long=not args.no_long, laps=args.laps)
    for s in results["scenarios"]:
        pairs = ", ".join(f"{o:.3f}/{p:.3f}" for o, p in zip(s["overshoot_m"],
                                                            s["paper"]["overshoot_m"]))
        print(f"{s['name']:<32} overshoot ours/paper [m]: {pairs}")
    print(f"report: {Path(args.out) / 'report.md'}")
    return 0
