"""The ``fjm`` command: one module per subcommand, each with ``add_arguments`` and ``run``.

    fjm equations   the derived equations of motion, as text or LaTeX
    fjm compare     energy-derived models against the paper's printed equations
    fjm figures     Figs. 4 and 5
    fjm simulate    one closed-loop run of the square, with its metrics
    fjm stability   the constant-gain stability map of a plant
    fjm rest        the arm at rest in a configuration, held against gravity
    fjm calibrate   the search behind the paper's defaults
    fjm reproduce   every scenario of Section VI, the long runs, report and figures
    fjm codegen     the C kernels (generated_c/, or --out DIR)
    fjm check-c     the generated C against the Python model
    fjm c-report    object size, stack, instructions, ns per call
    fjm fmu         FMI 2.0 FMUs of the plant, the controller and the closed loop
    fjm sweep       a Monte-Carlo sweep of the closed loop on Dask, to Parquet
    fjm laws        the control laws and their settings (symbol, unit, range, default)

Every failure is one line on stderr; exit codes: 0 success, 1 a check that did not pass,
2 bad usage or a bad value, 3 a run that diverged, 4 a file that could not be read or
written.
"""

from __future__ import annotations

import argparse
import gc
import importlib
import sys
import warnings
from contextlib import contextmanager

from .. import __version__

__all__ = ["main", "parser", "EXIT_USAGE", "EXIT_DIVERGED", "EXIT_IO"]

EXIT_USAGE, EXIT_DIVERGED, EXIT_IO = 2, 3, 4

#: subcommand -> (module, help)
COMMANDS = {
    "equations": ("equations", "print M, C, S, joint torque, friction and the EOM"),
    "compare": ("compare", "energy-derived models vs the printed equations"),
    "figures": ("figures", "draw the paper's figures 4 and 5 as PNG"),
    "simulate": ("simulate", "one closed-loop run of the square, with metrics"),
    "stability": ("stability", "constant-gain stability map and K_d limit"),
    "rest": ("rest", "the arm at rest: motor angles, torsions, holding torque"),
    "calibrate": ("calibrate", "search the readings that reproduce the paper"),
    "reproduce": ("reproduce", "every scenario of Section VI: report and figures"),
    "codegen": ("export", "generate the C kernels (generated_c/ or --out DIR)"),
    "check-c": ("export", "the generated C against the Python model"),
    "c-report": ("export", "footprint of the generated C"),
    "fmu": ("fmu", "FMI 2.0 FMUs (ME + CS) of the plant, controller, closed loop"),
    "sweep": ("sweep", "Monte-Carlo sweep on Dask, results to Parquet"),
    "laws": ("laws", "the control laws and their settings"),
}


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors: the problem and the allowed values, no usage block
    (``fjm CMD --help`` shows it)."""

    def error(self, message: str):
        self.exit(EXIT_USAGE, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def parser(argv: list[str] | None = None) -> argparse.ArgumentParser:
    """The ``fjm`` parser. With ``argv`` naming a command, only that command's parser is
    built and its module imported (and what that needs: ``fjm simulate`` never loads
    scipy.optimize or sympy; the other thirteen parsers cost ~10 ms of every start);
    without, or with a name that is no command (argparse lists them all), every
    command's."""
    ap = _Parser(prog="fjm", description="Flexible-joint manipulator toolkit "
                 "(models from energies, MSAC control, C export).")
    ap.add_argument("--version", action="version", version=f"fjm (fjmodel) {__version__}")
    sub = ap.add_subparsers(dest="command", required=True, parser_class=_Parser)
    chosen = None if argv is None else next((a for a in argv if not a.startswith("-")), "")
    ap.commands = {}
    for name, (module, help_) in COMMANDS.items():
        if chosen in COMMANDS and name != chosen:
            continue
        p = sub.add_parser(name, help=help_)
        ap.commands[name] = p
        if chosen is None or chosen == name:
            with _imports_uncollected():
                mod = importlib.import_module(f"{__name__}.{module}")
            mod.add_arguments(p, name)
            p.set_defaults(run=mod.run)
    return ap


@contextmanager
def _imports_uncollected():
    """The cyclic garbage collector off while a command's modules load, and what they
    loaded frozen after (``gc.freeze``: left out of later collections). The imports
    (numpy, CasADi, fjmodel's classes) make ~10⁵ objects and no garbage; the collector
    walked them ~70 times, 25-45 ms of ``fjm simulate``'s ~0.35-s start."""
    was_enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        gc.freeze()
        if was_enabled:
            gc.enable()


def _unknown_options(ap: argparse.ArgumentParser, argv: list[str]) -> None:
    """An option the command does not have is named first (argparse would name a missing
    required option instead)."""
    name = next((a for a in argv if not a.startswith("-")), None)
    if name not in getattr(ap, "commands", {}):
        return
    known = ap.commands[name]._option_string_actions
    rest = argv[argv.index(name) + 1:]
    for a in rest:
        if a == "--":
            return
        opt = a.split("=", 1)[0]
        if a.startswith("--") and not any(k.startswith(opt) for k in known):  # abbreviations
            ap.commands[name].error(f"unrecognized argument {opt}")


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    with warnings.catch_warnings():
        warnings.showwarning = _one_line
        ap = parser(argv)
        _unknown_options(ap, argv)
        args = ap.parse_args(argv)
        return _run(args)


def _one_line(message, category, filename, lineno, file=None, line=None) -> None:
    """A warning (a former name's notice, ``deprecation.former_key``) as one line."""
    print(f"fjm: warning: {message}", file=sys.stderr)


def _run(args: argparse.Namespace) -> int:
    from ..sim.diverged import SimulationDiverged

    try:
        return args.run(args)
    except ValueError as err:
        print(f"fjm {args.command}: error: {err}", file=sys.stderr)
        return EXIT_USAGE
    except SimulationDiverged as err:
        print(f"fjm {args.command}: {err}", file=sys.stderr)
        return EXIT_DIVERGED
    except OSError as err:
        print(f"fjm {args.command}: error: {err}", file=sys.stderr)
        return EXIT_IO
    except (RecursionError, MemoryError) as err:
        print(f"fjm {args.command}: error: the problem is too large for this machine "
              f"({type(err).__name__}); reduce it", file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        print(f"fjm {args.command}: interrupted (outputs are written whole or not at all)",
              file=sys.stderr)
        return 130
