"""The same 1000-run sweep timed in two checkouts of fjmodel, alternating, in one run.

This VM's speed drifts by 2x and more between days and within an hour, so a time measured
on one day is no reference on another. What holds is a ratio of two trees measured in the
same stretch of time: each round runs one sweep process per tree, the trees' order shuffled,
and the ratio is the median over the rounds of the second tree's time over the first's.

    python -m bench.trees OLD_TREE NEW_TREE [--rounds 3] [--rtol R --atol A]

Each tree is a checkout with its own ``.venv`` (``make setup`` there) and a ``bench/run.py``
with ``_sweep_spec`` and ``_timed_sweep`` (cf556fb, the fast-loops issue's reference, 0cea720
and the current tree have them).
A process starts a LocalCluster of 2 worker processes, warms it by one 60-run sweep (derive,
compile, load: not timed) and times three 1000-run MSAC sweeps of its own bench's spec (the
linear paper arm, k ~ U(200, 800)), with ``--rtol``/``--atol`` if given (else the tree's
bench's tolerances: cf556fb's sweep default 1e-7, the current bench's 1e-6).
"""

from __future__ import annotations

import argparse
import os
import random
import statistics
import subprocess
import sys
from pathlib import Path

#: run inside a tree (cwd = the tree, its venv's Python): prints the three times
DRIVER = r"""
import dataclasses, sys
sys.path.insert(0, ".")
from bench.run import _sweep_spec, _timed_sweep
from distributed import Client, LocalCluster

tol = tuple(map(float, sys.argv[1:3])) if len(sys.argv) > 2 else None

def spec(runs, seed):
    s = _sweep_spec("msac", runs, seed)
    return dataclasses.replace(s, rtol=tol[0], atol=tol[1]) if tol else s

if __name__ == "__main__":
    cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                           dashboard_address=":0")
    client = Client(cluster)
    _timed_sweep(spec(60, 1), client)
    s = spec(1000, 2026)
    times = []
    for _ in range(3):
        seconds, table = _timed_sweep(s, client)
        assert table.num_rows == 1000
        times.append(seconds)
    print("RESULT", s.rtol, s.atol, *times)
    client.close()
    cluster.close()
"""


def checkout(arg: str) -> Path:
    """``arg`` as a tree this can time (its bench and its .venv), or exit naming what is
    missing."""
    tree = Path(arg).resolve()
    python = tree / ".venv" / "bin" / "python"
    if not (tree / "bench" / "run.py").is_file() or not python.is_file():
        raise SystemExit(f"bench.trees: {tree} needs bench/run.py and .venv (make setup there)")
    return tree


def sweep_times(tree: Path, tol: list[str], cache: Path) -> tuple[float, float, list[float]]:
    """(rtol, atol, three 1000-run sweep times [s]) of ``tree``, in a fresh process."""
    env = {**os.environ, "FJMODEL_CACHE": str(cache)}
    r = subprocess.run([str(tree / ".venv" / "bin" / "python"), "-c", DRIVER, *tol], cwd=tree,
                       env=env, capture_output=True, text=True, timeout=1800)
    line = [s for s in r.stdout.splitlines() if s.startswith("RESULT ")]
    if r.returncode != 0 or not line:
        raise SystemExit(f"bench.trees: the sweep in {tree} failed: {r.stderr.strip()[-800:]}")
    rtol, atol, *times = map(float, line[0].split()[1:])
    return rtol, atol, times


def compare(old: Path, new: Path, rounds: int = 3, tol: list[str] = ()) -> dict:
    """The 1000-run sweep in ``old`` and ``new``, ``rounds`` rounds in shuffled order: per tree
    the median of each round, the ratios new / old by round and their median."""
    import tempfile
    trees = [checkout(str(old)), checkout(str(new))]
    medians: dict[int, list[float]] = {0: [], 1: []}
    tolerances: dict[int, tuple] = {}
    with tempfile.TemporaryDirectory() as tmp:
        for k in range(rounds):
            order = [0, 1]
            random.shuffle(order)
            for i in order:
                rtol, atol, times = sweep_times(trees[i], list(tol), Path(tmp) / f"cache{i}")
                medians[i].append(statistics.median(times))
                tolerances[i] = (rtol, atol)
                print(f"bench.trees: round {k + 1}, {trees[i]}: rtol {rtol:g} atol {atol:g}, "
                      + " ".join(f"{t:.2f}" for t in times) + " s", file=sys.stderr, flush=True)
    ratios = [b / a for a, b in zip(medians[0], medians[1])]
    return {"old": medians[0], "new": medians[1], "ratios": ratios,
            "ratio": statistics.median(ratios), "old_tol": tolerances[0],
            "new_tol": tolerances[1], "old_commit": commit(trees[0])}


def commit(tree: Path) -> str:
    """The tree's short commit ('' where git cannot say)."""
    r = subprocess.run(["git", "-C", str(tree), "rev-parse", "--short", "HEAD"],
                       capture_output=True, text=True)
    return r.stdout.strip() if r.returncode == 0 else ""


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m bench.trees", description=__doc__.split("\n")[0])
    ap.add_argument("old")
    ap.add_argument("new")
    ap.add_argument("--rounds", type=int, default=3, choices=range(1, 21), metavar="1..20")
    ap.add_argument("--rtol", type=float)
    ap.add_argument("--atol", type=float)
    args = ap.parse_args(argv)
    if (args.rtol is None) != (args.atol is None):
        ap.error("--rtol and --atol go together")
    if args.rtol is not None and not (0 < args.rtol < 1 and 0 < args.atol < 1):
        ap.error(f"--rtol {args.rtol:g} --atol {args.atol:g}: allowed range (0, 1) each")
    tol = [] if args.rtol is None else [repr(args.rtol), repr(args.atol)]
    c = compare(Path(args.old), Path(args.new), args.rounds, tol)
    print(f"median of the rounds: {statistics.median(c['old']):.2f} s (old), "
          f"{statistics.median(c['new']):.2f} s (new); new / old {c['ratio']:.3f} "
          f"(rounds: {', '.join(f'{r:.3f}' for r in c['ratios'])})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
