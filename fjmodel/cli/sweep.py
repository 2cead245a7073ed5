"""``fjm sweep``: a Monte-Carlo sweep of the closed loop on Dask (``fjmodel.sim.sweep``)."""

from __future__ import annotations

import argparse
import json

from .common import positive_int

__all__ = ["add_arguments", "run"]


def add_arguments(p: argparse.ArgumentParser, name: str) -> None:
    p.add_argument("spec", metavar="SWEEP.toml", help="runs, seed, model, controller, [vary] "
                   "(schema: fjmodel.sim.sweep)")
    p.add_argument("--out", required=True, help="the results folder (Parquet parts, "
                   "summary.json, histogram.png); an interrupted sweep resumes there")
    p.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help="a Dask scheduler, e.g. tcp://10.0.0.5:8786 (default: a local "
                        "cluster of --workers processes)")
    p.add_argument("--workers", type=positive_int, default=2)
    p.add_argument("--batch-size", type=positive_int, default=None,
                   help="runs per task (default: runs / 16 within [25, 100])")
    p.add_argument("--no-progress", action="store_true")
    p.add_argument("--json", action="store_true", help="print the summary as JSON")


def run(args: argparse.Namespace) -> int:
    from ..sim.sweep import load_sweep, sweep

    spec = load_sweep(args.spec)
    result = sweep(spec, args.out, scheduler=args.scheduler, n_workers=args.workers,
                   batch_size=args.batch_size, progress=not args.no_progress)
    if args.json:
        print(json.dumps(result.as_dict(), indent=1))
    else:
        print(f"{result.written}/{result.runs} runs in {result.out} ({result.diverged} "
              f"diverged, {result.invalid} invalid draws, {result.skipped_batches} batches "
              f"already there) in {result.seconds:.1f} s; summary.json, histogram.png")
    if result.all_invalid:
        raise ValueError(f"every run of the sweep is invalid: {result.invalid_reason}")
    return 0
