"""C-loop timings of the exported kernels beside the hand-written-equations kernels.

Builds ``build/bench/fj_bench``: the same ``codegen/harness/fj_bench.c`` loop, linked
with a registry that lists the energy-derived forward dynamics and their hand-written
counterparts (``handwritten.py``) side by side, plus the embedded controller steps."""

from __future__ import annotations

import subprocess
from pathlib import Path

import casadi as ca

from bench.handwritten import handwritten_forward_dynamics
from fjmodel.codegen.build import build
from fjmodel.codegen.footprint import bench
from fjmodel.codegen.generate import CODEGEN_OPTIONS, _registry_files
from fjmodel.codegen.precision import Precision
from fjmodel.codegen.registry import Export, Port, registry
from fjmodel.codegen.resources import build_root, codegen_dir, generated_dir
from fjmodel.codegen.toolchain import GENERATED, STRICT_C
from fjmodel.core.params import ParameterLayout

__all__ = ["build_bench", "run_bench", "kernels"]

OUT = build_root() / "bench"
STRICT = [*STRICT_C, "-O2", *GENERATED]


def kernels() -> list[Export]:
    """The registry's kernels and the hand-written forward dynamics."""
    hw = [Export(handwritten_forward_dynamics(k), (Port("x", ("",) * 8, ""),
                                                   Port("tau", ("",) * 2, ""),
                                                   Port("p", ("",) * ParameterLayout(2).size,
                                                        "")),
                 (Port("xdot", ("",) * 8, ""),), f"hand-written {k}") for k in
          ("linear", "nonlinear")]
    return list(registry()) + hw


def build_bench(cc: str = "gcc") -> Path:
    lib = build("c", cc=cc)
    gen = OUT / "gen"
    gen.mkdir(parents=True, exist_ok=True)
    exports = kernels()
    for e in exports[-2:]:
        cg = ca.CodeGenerator(f"{e.name}.c", CODEGEN_OPTIONS)
        cg.add(e.function)
        cg.generate(str(gen) + "/")
    h, c = _registry_files(exports, Precision.DOUBLE)
    (gen / "fj_registry.h").write_text(h)
    (gen / "fj_registry.c").write_text(c)
    exe = OUT / "fj_bench"
    sources = [codegen_dir() / "harness" / "fj_bench.c", gen / "fj_registry.c",
               generated_dir() / "fj_controllers.c"] + \
        [gen / f"{e.name}.c" for e in exports[-2:]]
    cmd = [cc, *STRICT, f"-I{gen}", f"-I{generated_dir()}",
           f"-I{codegen_dir() / 'harness'}", *map(str, sources), str(lib.static), "-lm",
           "-o", str(exe)]
    subprocess.run(cmd, check=True, capture_output=True, text=True)
    return exe


def run_bench(exe: Path, min_ms: float = 50.0, reps: int = 9) -> dict[str, tuple]:
    class _C:  # the interface codegen.footprint.bench expects
        bench = exe
    return bench(_C, min_ms, reps)
