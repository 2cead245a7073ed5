"""Build the C (``codegen/Makefile``) from Python, and run the harness."""

from __future__ import annotations

import shutil
import subprocess
from dataclasses import dataclass
from pathlib import Path

import numpy as np

__all__ = ["CBuild", "build", "ROOT", "run_harness"]

ROOT = Path(__file__).resolve().parent.parent


@dataclass(frozen=True)
class CBuild:
    directory: Path

    @property
    def shared(self) -> Path:
        return self.directory / "libfjmodel.so"

    @property
    def static(self) -> Path:
        return self.directory / "libfjmodel.a"

    @property
    def sim(self) -> Path:
        return self.directory / "fj_sim"

    @property
    def bench(self) -> Path:
        return self.directory / "fj_bench"

    def objects(self) -> list[Path]:
        """The objects archived in the static library (kernels and the embedded API)."""
        names = subprocess.run(["ar", "t", str(self.static)], capture_output=True, text=True,
                               check=True).stdout.split()
        found = {p.name: p for p in self.directory.glob("*/*.o")}
        return [found[n] for n in names]


def build(name: str = "c", cc: str = "gcc", **make_vars: str) -> CBuild:
    """``make -C codegen CC=cc BUILD=build/<name> VAR=value...``; raises on failure."""
    if shutil.which(cc) is None:
        raise FileNotFoundError(f"C compiler {cc!r} not found")
    directory = ROOT / "build" / name
    args = ["make", "-s", "-C", str(ROOT / "codegen"), f"CC={cc}", f"BUILD={directory}"]
    args += [f"{k}={v}" for k, v in make_vars.items()]
    r = subprocess.run(args, capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError(f"C build failed ({' '.join(args)}):\n{r.stdout}\n{r.stderr}")
    return CBuild(directory)


def run_harness(sim: Path, model: str, law: str, *, mode: str = "continuous",
                dt: float = 1e-3, stiffness: float | None = None, laps: int = 1,
                wrapper: list[str] | None = None, out: Path | None = None) -> dict:
    """Run ``fj_sim`` and load its CSV as {column: array}."""
    out = out or sim.parent / f"run_{model}_{law}_{mode}.csv"
    args = [str(sim), "--model", model, "--law", law, "--mode", mode, "--dt", repr(dt),
            "--laps", str(laps), "--out", str(out)]
    args += ["--stiffness", repr(stiffness)] if stiffness is not None else []
    r = subprocess.run((wrapper or []) + args, capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError(f"fj_sim failed ({' '.join(args)}): {r.stderr}")
    data = np.genfromtxt(out, delimiter=",", names=True)
    cols = {name: np.asarray(data[name]) for name in data.dtype.names}
    cols["stderr"] = r.stderr
    return cols
