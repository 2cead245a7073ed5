"""``fjm compare``: the energy-derived models against the paper's printed equations, or
against your own hand-coded model (``--against FILE.py:FUNCTION``, ``study.candidate``)."""

from __future__ import annotations

import argparse

from ..core.energies import RotorCoupling
from ..core.models import ModelKind
from ..study.candidate import CANDIDATE_TOLERANCE, compare, format_departures, load_callable
from ..study.compare import as_printed_indefinite_fraction, compare_models, format_table
from .common import arm_parameters, positive_int


def _seed(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a whole number >= 0, got {text!r}") \
            from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be a whole number >= 0, got {value}")
    return value


def add_arguments(p: argparse.ArgumentParser, name: str) -> None:
    p.add_argument("--samples", type=positive_int, default=None,
                   help="random samples (default 1000; 200 with --against)")
    p.add_argument("--seed", type=_seed, default=0, help="a whole number >= 0 (default 0)")
    p.add_argument("--against", metavar="FILE.py:FUNCTION", default=None,
                   help="your model: a function (x, tau, params) -> xdot")
    p.add_argument("--mass-matrix", metavar="FILE.py:FUNCTION", default=None,
                   help="with --against: your M(q, params) as well")
    p.add_argument("--model", choices=ModelKind.values(), default="nonlinear",
                   help="with --against: the derived model to compare with")
    p.add_argument("--params", metavar="FILE.toml", default=None,
                   help="with --against: your arm (default: random arms)")
    p.add_argument("--n-links", type=positive_int, default=None,
                   help="with --against and no --params: links of the random arms (default 2)")
    p.add_argument("--rotor-coupling", choices=RotorCoupling.values(), default=None,
                   help="with --against: of the nonlinear model (default energy)")
    p.add_argument("--tolerance", type=float, default=CANDIDATE_TOLERANCE,
                   help="with --against: relative agreement demanded")


def _rows(args: argparse.Namespace) -> list:
    candidate = load_callable(args.against)
    mass = load_callable(args.mass_matrix) if args.mass_matrix else None
    return compare(candidate, arm_parameters(args), kind=args.model, n_links=args.n_links,
                   rotor_coupling=args.rotor_coupling, mass_matrix=mass,
                   n_samples=args.samples or 200, seed=args.seed, tolerance=args.tolerance)


def _child(args: argparse.Namespace, pipe) -> None:
    """In a child process: the comparison's rows, or the one-line error, through ``pipe``."""
    try:
        pipe.send(("rows", _rows(args)))
    except OSError as err:
        pipe.send(("oserror", str(err)))
    except (ValueError, ImportError) as err:
        pipe.send(("error", str(err)))
    except BaseException as err:                       # noqa: BLE001 - reported, one line
        pipe.send(("error", f"the candidate's module raised {type(err).__name__}: {err}"))
    pipe.close()


def _isolated(args: argparse.Namespace) -> list:
    """The comparison run in a child process, so that a candidate that ends its process
    (``os._exit``, a crash in an extension) can neither pass the gate nor leave it silent."""
    import multiprocessing as mp
    ctx = mp.get_context("spawn")
    here, there = ctx.Pipe(duplex=False)
    child = ctx.Process(target=_child, args=(args, there), daemon=True)
    child.start()
    there.close()
    try:
        kind, value = here.recv()
    except EOFError:
        child.join()
        raise ValueError(f"the candidate {args.against} ended the comparison's process (exit "
                         f"code {child.exitcode}) before it finished: it must return xdot, "
                         "never exit") from None
    child.join()
    if kind == "error":
        raise ValueError(value)
    if kind == "oserror":
        raise OSError(value)
    return value


def _against(args: argparse.Namespace) -> int:
    rows = _isolated(args)
    print(format_table(rows))
    where = format_departures(rows)
    if where:
        print("\n" + where)
    return 0 if all(r.verdict == "agree" for r in rows) else 1


def run(args: argparse.Namespace) -> int:
    if args.against:
        return _against(args)
    extra = [f"--{k.replace('_', '-')}" for k in ("mass_matrix", "params", "n_links",
                                                  "rotor_coupling")
             if getattr(args, k) is not None]
    if extra:
        raise ValueError(f"{extra[0]} needs --against FILE.py:FUNCTION (the printed equations "
                         "are the paper's two-link arm's)")
    samples = args.samples or 1000
    rows = compare_models(n_samples=samples, seed=args.seed)
    print(format_table(rows))
    share = as_printed_indefinite_fraction(samples, args.seed)
    print(f"\nnonlinear/as_printed: the printed S without Jm2 in M11 leaves the kinetic energy "
          f"indefinite at {100 * share:.1f}% of the random (parameters, q) samples (heavy outer "
          "rotor, light links); it is positive definite for the paper's parameters, and the "
          "'energy' coupling is positive definite always.")
    return 0 if all(r.ok for r in rows) else 1
