"""The ``fjm`` command: inspect, compare and draw the models.

    fjm equations --model {rigid,linear,nonlinear} [--n-links N] [--format text|latex]
                  [--rotor-coupling C]
    fjm compare [--samples N] [--seed S]
    fjm figures [--only stiffness,friction] [--out DIR]
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from .energies import RotorCoupling
from .models import ModelKind

__all__ = ["main", "parser"]


def _equations(args: argparse.Namespace) -> int:
    from .equations import equations_text
    from .models import build_model

    model = build_model(args.model, n_links=args.n_links, rotor_coupling=args.rotor_coupling)
    sys.stdout.write(equations_text(model.symbolic, args.format))
    return 0


def _compare(args: argparse.Namespace) -> int:
    from .compare import as_printed_indefinite_fraction, compare_models, format_table

    rows = compare_models(n_samples=args.samples, seed=args.seed)
    print(format_table(rows))
    share = as_printed_indefinite_fraction(args.samples, args.seed)
    print(f"\nnonlinear/as_printed: the printed S without Jm2 in M11 leaves the kinetic energy "
          f"indefinite at {100 * share:.1f}% of the random (parameters, q) samples (heavy outer "
          "rotor, light links); it is positive definite for the paper's parameters, and the "
          "'energy' coupling is positive definite always.")
    return 0 if all(r.ok for r in rows) else 1


def _figures(args: argparse.Namespace) -> int:
    from .figures import ModelFigure, draw_model_figures

    which = ModelFigure.parse_list(args.only) if args.only else None
    for path in draw_model_figures(Path(args.out), which):
        print(f"wrote {path}")
    return 0


def _positive_int(text: str) -> int:
    value = int(text)
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be an integer >= 1, got {text}")
    return value


def parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="fjm", description="Flexible-joint manipulator toolkit "
                                 "(models from energies, comparison with the paper).")
    sub = ap.add_subparsers(dest="command", required=True)

    p = sub.add_parser("equations", help="print M, C, S, joint torque, friction and the EOM")
    p.add_argument("--model", required=True, choices=[k.value for k in ModelKind])
    p.add_argument("--n-links", type=_positive_int, default=2)
    p.add_argument("--format", choices=["text", "latex"], default="text")
    p.add_argument("--rotor-coupling", choices=[c.value for c in RotorCoupling], default=None,
                   help="default: as_printed for nonlinear, none otherwise")
    p.set_defaults(run=_equations)

    p = sub.add_parser("compare", help="energy-derived models vs the printed equations")
    p.add_argument("--samples", type=_positive_int, default=1000)
    p.add_argument("--seed", type=int, default=0)
    p.set_defaults(run=_compare)

    p = sub.add_parser("figures", help="draw the paper's figures as PNG")
    p.add_argument("--only", default="", help="comma-separated: stiffness,friction")
    p.add_argument("--out", default="figures")
    p.set_defaults(run=_figures)
    return ap


def main(argv: list[str] | None = None) -> int:
    args = parser().parse_args(argv)
    try:
        return args.run(args)
    except ValueError as err:
        print(f"fjm {args.command}: error: {err}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
