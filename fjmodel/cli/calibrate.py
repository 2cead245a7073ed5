"""``fjm calibrate``: the search behind the paper's defaults (``study.calibrate``)."""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from ..study.calibrate import LAWS, SearchGrid, calibrate, to_json
from ..study.scenarios import CALIBRATION_FILE
from .common import positive_int


def add_arguments(p: argparse.ArgumentParser, name: str) -> None:
    p.add_argument("--write", action="store_true",
                   help="store the record as study/calibration.json (the evidence behind "
                        "fjmodel.control.presets)")
    p.add_argument("--out", default=None, help="write the full record to this JSON file")
    p.add_argument("--quick", action="store_true", help="a small grid (a smoke test)")
    p.add_argument("--workers", type=positive_int, default=2)


def run(args: argparse.Namespace) -> int:
    grid = SearchGrid(wn=(0.5, 1.0, 2.0), xi=(0.8, 1.0), refine=False) if args.quick \
        else SearchGrid()
    t0 = time.perf_counter()
    record = calibrate(grid, workers=args.workers)
    seconds = time.perf_counter() - t0
    text = to_json(record)
    target = CALIBRATION_FILE if args.write else (Path(args.out) if args.out else None)
    if target:
        tmp = Path(target).with_name(f".{Path(target).name}.tmp")
        tmp.write_text(text)
        tmp.replace(target)
        print(f"wrote {target}")
    best, fit = record["best"], record["fit"]
    print(f"elbow: {best['elbow']}  ({seconds:.0f} s)")
    for law in LAWS:
        print(f"{law}: {best[law]}  score {fit[law]['score']:.4f}")
        for name, rel in (fit[law]["residuals"] or {}).items():
            print(f"    {name:<28} {rel:+.2%}")
    return 0
