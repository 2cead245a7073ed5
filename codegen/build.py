"""Build the C (``codegen/Makefile``) from Python, and run the harness.

Works the same from a source checkout and from an installed wheel (``resources``): the
Makefile builds the C this package carries, or the C of another folder (``generated``,
e.g. from ``fjm codegen --out DIR``), into a build folder of its own.
"""

from __future__ import annotations

import hashlib
import os
import shutil
import subprocess
import tempfile
from dataclasses import dataclass
from pathlib import Path

try:
    import fcntl
except ImportError:          # not POSIX: builds in one folder are not serialised
    fcntl = None

import numpy as np

from .resources import build_root, codegen_dir, generated_dir

__all__ = ["CBuild", "build", "run_harness", "fresh_build_dir"]


@dataclass(frozen=True)
class CBuild:
    directory: Path

    @property
    def shared(self) -> Path:
        return self.directory / "libfjmodel.so"

    @property
    def kernels(self) -> Path:
        return self.directory / "libfjkernels.so"

    @property
    def harness_library(self) -> Path:
        return self.directory / "libfjharness.so"

    @property
    def static(self) -> Path:
        return self.directory / "libfjmodel.a"

    @property
    def sim(self) -> Path:
        return self.directory / "fj_sim"

    @property
    def bench(self) -> Path:
        return self.directory / "fj_bench"

    @property
    def api_test(self) -> Path:
        return self.directory / "fj_api_test"

    def objects(self) -> list[Path]:
        """The objects archived in the static library (kernels and the embedded API)."""
        names = subprocess.run(["ar", "t", str(self.static)], capture_output=True, text=True,
                               check=True).stdout.split()
        found = {p.name: p for p in self.directory.glob("*/*.o")}
        return [found[n] for n in names]


#: the make targets that change the flags of the objects they share with the others
#: (``single`` adds -Wdouble-promotion -Wfloat-conversion to the kernels and the API): part
#: of the content key. Every other target builds a subset of the same objects with the
#: same flags, so builds of one export (``all``, ``library``, ``shared``, ``kernels``,
#: ``fuzz``, whose objects have a folder of their own) share one folder and compile each
#: object once.
FLAG_TARGETS = ("single",)


def content_key(gen: Path, cc: str, target: str, make_vars: dict) -> str:
    """A digest of everything a build's objects read: the generated folder, the C this
    package carries (harness, FMU wrapper, Makefile), the compiler (its version), the
    make variables and a target that changes the flags (``FLAG_TARGETS``). Builds of
    different inputs never share a folder, so no object of another export or flag set is
    ever linked."""
    h = hashlib.sha256()
    roots = [Path(gen), codegen_dir()]
    for root in roots:
        for f in sorted(p for p in root.rglob("*") if p.is_file() and p.suffix in
                        (".c", ".h", ".json", "") and "__pycache__" not in p.parts):
            h.update(str(f.relative_to(root)).encode())
            h.update(f.read_bytes())
    version = subprocess.run([cc, "--version"], capture_output=True, text=True).stdout
    flags = target if target in FLAG_TARGETS else ""
    h.update(f"{cc}\n{version}\n{flags}\n{sorted(make_vars.items())}".encode())
    return h.hexdigest()[:16]


def fresh_build_dir(prefix: str = "fjmodel-c-") -> Path:
    """A new, empty folder to build into (nothing cached from an earlier build)."""
    return Path(tempfile.mkdtemp(prefix=prefix))


def build(name: str = "c", cc: str = "gcc", *, directory: Path | None = None,
          generated: Path | None = None, target: str = "all", **make_vars: str) -> CBuild:
    """``make -C codegen TARGET CC=cc BUILD=<build root>/<name>-<content key> GEN=<generated>
    VAR=...``; raises on failure. The folder is keyed by the digest of what goes in
    (``content_key``); ``directory`` overrides it; ``target="kernels"`` builds the
    generated kernels alone (any ``ExportConfig``, no embedded API)."""
    if shutil.which(cc) is None:
        raise FileNotFoundError(f"C compiler {cc!r} not found")
    if shutil.which("make") is None:
        raise FileNotFoundError("make not found: the C is built with make")
    gen = Path(generated) if generated is not None else generated_dir()
    if not (gen / "MANIFEST.json").is_file():
        raise FileNotFoundError(f"{gen} holds no generated C (no MANIFEST.json); run "
                                "fjm codegen --out DIR first")
    keyed = directory is None
    if keyed:
        directory = build_root() / f"{name}-{content_key(gen, cc, target, make_vars)}"
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    # one make per folder at a time: processes sharing a build root (pytest-xdist workers,
    # two fjm commands) wait for each other rather than link each other's half-written objects
    with open(directory / ".lock", "w") as lock:
        if fcntl is not None:
            fcntl.flock(lock, fcntl.LOCK_EX)
        source = _keyed_copy(gen, directory) if keyed else gen
        args = ["make", "-s", f"-j{os.cpu_count() or 1}", "-C", str(codegen_dir()), target,
                f"CC={cc}", f"BUILD={directory.resolve()}", f"GEN={source.resolve()}"] + \
            [f"{k}={v}" for k, v in make_vars.items()]
        r = subprocess.run(args, capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError(f"C build failed ({' '.join(args)}):\n{r.stdout}\n{r.stderr}")
    return CBuild(directory)


def _keyed_copy(gen: Path, directory: Path) -> Path:
    """The copy of ``gen`` that a content-keyed folder builds from (its ``gen-src``, made
    by the folder's first build, whole or not at all). make judges an object by the times
    of its sources: a byte-identical export generated again (a twin, a second check, an
    example) has newer files and would be compiled again from scratch, although the
    folder's key says its objects are its objects. Built from the first copy, it
    compiles nothing; the key covers the copy's contents."""
    src = directory / "gen-src"
    if not (src / "MANIFEST.json").is_file():
        tmp = directory / "gen-src.tmp"
        shutil.rmtree(tmp, ignore_errors=True)
        shutil.rmtree(src, ignore_errors=True)
        shutil.copytree(gen, tmp)
        os.replace(tmp, src)                 # under the folder's lock: nobody reads it yet
    return src


def run_harness(sim: Path, model: str, law: str, *, mode: str = "continuous",
                steps: int | None = None, every: int | None = None,
                stiffness: float | None = None, laps: int = 1,
                wrapper: list[str] | None = None, out: Path | None = None) -> dict:
    """Run ``fj_sim`` and load its CSV as {column: array} (and its stderr). The CSV goes to
    ``out``, else to a temporary file removed after reading (never into the build folder,
    which processes share)."""
    if out is None:
        with tempfile.TemporaryDirectory(prefix="fjmodel-run-") as tmp:
            return run_harness(sim, model, law, mode=mode, steps=steps, every=every,
                               stiffness=stiffness, laps=laps, wrapper=wrapper,
                               out=Path(tmp) / f"run_{model}_{law}_{mode}.csv")
    args = [str(sim), "--model", model, "--law", law, "--mode", mode, "--laps", str(laps),
            "--out", str(out)]
    args += ["--steps", str(steps)] if steps is not None else []
    args += ["--every", str(every)] if every is not None else []
    args += ["--stiffness", repr(stiffness)] if stiffness is not None else []
    r = subprocess.run((wrapper or []) + args, capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError(f"fj_sim failed ({' '.join(args)}): {r.stderr}")
    with open(out) as f:
        names = f.readline().strip().split(",")
        data = np.loadtxt(f, delimiter=",", ndmin=2)    # ~10x genfromtxt on these files
    cols = {name: data[:, i].copy() for i, name in enumerate(names)}
    cols["stderr"] = r.stderr
    return cols
