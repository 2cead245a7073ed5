"""The one place of the export's compiler flags and compiler calls.

The strict flags every exported C file compiles under (``STRICT_C``), the one warning
relaxed for CasADi's generated files (``GENERATED``: their kernels keep the work-array
arguments of CasADi's calling convention), the single-precision checks, and the strict C++
flags of the C++17 wrapper. ``codegen/Makefile`` is plain make (no Python) and restates
``STRICT_C`` and ``GENERATED``; a test checks the two agree. ``compile_c`` runs a compiler
and raises with its diagnostics; ``compile_object`` and ``link_shared`` are its two other
uses (one object; a shared library of objects). Every compiler call of the export goes
through them (``build.py`` runs ``codegen/Makefile``; the compiled simulate of ``fjmodel.sim``
is below the export and keeps its own).
"""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

__all__ = ["STRICT_C", "GENERATED", "SINGLE", "STRICT_CXX", "PIC", "compile_c",
           "compile_object", "link_shared", "CompileFailed"]

STRICT_C = ("-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic")
GENERATED = ("-Wno-unused-parameter",)
#: a single-precision export: no double anywhere
SINGLE = ("-Wdouble-promotion", "-Wfloat-conversion")
STRICT_CXX = ("-std=c++17", "-Wall", "-Wextra", "-Werror", "-pedantic")
#: position-independent code for a shared library or an FMU, as codegen/Makefile builds it:
#: -fno-semantic-interposition lets the compiler inline CasADi's global helpers (casadi_sq,
#: casadi_fmax), which -fPIC alone calls (the same values, bit for bit)
PIC = ("-fPIC", "-fno-semantic-interposition")


class CompileFailed(RuntimeError):
    """A compiler call that failed; the message holds its command and diagnostics."""


def compile_c(cc: str, flags, sources, out: Path, *, libs=("-lm",), cwd=None,
              what: str = "") -> Path:
    """``cc flags sources -o out libs``: ``out``, or ``CompileFailed`` with ``what`` failed,
    the command and the tail of the diagnostics (``FileNotFoundError`` without the
    compiler)."""
    if shutil.which(cc) is None:
        raise FileNotFoundError(f"compiler {cc!r} not found")
    args = [cc, *flags, *map(str, sources), "-o", str(out), *libs]
    r = subprocess.run(args, capture_output=True, text=True, cwd=cwd)
    if r.returncode != 0:
        head = f"{what} failed: " if what else ""
        raise CompileFailed(f"{head}{' '.join(args[:8])} ... failed:\n{r.stderr[-2000:]}")
    return Path(out)


def compile_object(cc: str, flags, source, out: Path, what: str = "") -> Path:
    """``cc flags -c source -o out``: one object file (``compile_c``)."""
    return compile_c(cc, [*flags, "-c"], [source], out, libs=(), what=what)


def link_shared(cc: str, objects, out: Path, what: str = "") -> Path:
    """``cc -shared objects -o out -lm``: a shared library (``compile_c``)."""
    return compile_c(cc, ["-shared"], objects, out, what=what)
