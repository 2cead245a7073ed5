"""``fjm compare``: the energy-derived models against the paper's printed equations."""

from __future__ import annotations

import argparse

from ..study.compare import as_printed_indefinite_fraction, compare_models, format_table
from .common import positive_int


def add_arguments(p: argparse.ArgumentParser, name: str) -> None:
    p.add_argument("--samples", type=positive_int, default=1000)
    p.add_argument("--seed", type=int, default=0)


def run(args: argparse.Namespace) -> int:
    rows = compare_models(n_samples=args.samples, seed=args.seed)
    print(format_table(rows))
    share = as_printed_indefinite_fraction(args.samples, args.seed)
    print(f"\nnonlinear/as_printed: the printed S without Jm2 in M11 leaves the kinetic energy "
          f"indefinite at {100 * share:.1f}% of the random (parameters, q) samples (heavy outer "
          "rotor, light links); it is positive definite for the paper's parameters, and the "
          "'energy' coupling is positive definite always.")
    return 0 if all(r.ok for r in rows) else 1
