"""Footprint of the generated C (``fjm c-report``): per function the object size, the
worst-case stack (gcc ``-fstack-usage``), the CasADi instruction count and the time per
call measured in a C loop (``fj_bench``)."""

from __future__ import annotations

import json
import subprocess
from dataclasses import asdict, dataclass
from pathlib import Path

from fjmodel.control.law import law_named

from .build import CBuild, build
from .controller_api import api_kernels
from .resources import generated_dir

__all__ = ["Footprint", "footprint", "format_footprint", "bench", "as_json"]



@dataclass(frozen=True)
class Footprint:
    name: str
    object_bytes: int | None
    stack_bytes: int | None
    instructions: int | None
    ns_median: float
    ns_min: float
    ns_max: float


def _object_size(obj: Path) -> int:
    out = subprocess.run(["size", str(obj)], capture_output=True, text=True, check=True).stdout
    text, data, bss = (int(v) for v in out.splitlines()[1].split()[:3])
    return text + data + bss


def _stack_usage(su: Path) -> dict[str, int]:
    """{function: bytes} from a gcc .su file."""
    out = {}
    for line in su.read_text().splitlines():
        where, size, _kind = line.split("\t")
        out[where.rsplit(":", 1)[-1]] = int(size)
    return out


def bench(c: CBuild, min_ms: float = 20.0, reps: int = 7) -> dict[str, tuple[float, ...]]:
    """{name: (median, min, max) ns per call} from fj_bench."""
    r = subprocess.run([str(c.bench), "--min-ms", repr(min_ms), "--reps", str(reps)],
                       capture_output=True, text=True, check=True)
    return {name: (float(a), float(b), float(m)) for name, a, b, m, _ in
            (line.split() for line in r.stdout.splitlines())}


def footprint(min_ms: float = 20.0, reps: int = 7, generated: Path | None = None
              ) -> list[Footprint]:
    gen = Path(generated) if generated is not None else generated_dir()
    stack_build = build("c", generated=gen)     # its objects carry their .su files
    timed = bench(stack_build, min_ms, reps)
    whole = json.loads((gen / "MANIFEST.json").read_text())
    manifest = whole["functions"]
    laws = whole["configuration"]["controllers"]
    kernels_stack, rows = {}, []
    for name in manifest:
        obj = stack_build.directory / "gen" / f"{name}.o"
        su = _stack_usage(obj.with_suffix(".su"))
        kernels_stack[name] = sum(su.values())     # NAME -> casadi_f0 -> helpers
        rows.append(Footprint(name, _object_size(obj), kernels_stack[name],
                              manifest[name]["n_instructions"], *timed[name]))
    rt_obj = stack_build.directory / "api" / "fj_controller.o"
    su = _stack_usage(rt_obj.with_suffix(".su"))
    for law in laws:                    # each step calls its law's kernel and eq. (49)'s
        api, callees = f"fj_{law}_step", api_kernels([law_named(law)])
        own = su.get(api)
        stack = None if own is None else own + max(kernels_stack[c] for c in callees)
        rows.append(Footprint(api, _object_size(rt_obj), stack, None, *timed[api]))
    return rows


def format_footprint(rows: list[Footprint]) -> str:
    head = (f"| {'function':<34} | object [B] | stack [B] | instructions | ns/call median "
            "(min-max) |")
    lines = [head, "|" + "|".join("-" * (len(c)) for c in head.split("|")[1:-1]) + "|"]
    for r in rows:
        obj = "" if r.object_bytes is None else str(r.object_bytes)
        stack = "" if r.stack_bytes is None else str(r.stack_bytes)
        ins = "" if r.instructions is None else str(r.instructions)
        lines.append(f"| {r.name:<34} | {obj:>10} | {stack:>9} | {ins:>12} | "
                     f"{r.ns_median:8.1f} ({r.ns_min:.1f}-{r.ns_max:.1f}) |")
    lines.append("\nfj_<law>_step: object = the whole embedded API "
                 "(fj_controller.o); stack = own frame + the deepest kernel it calls.")
    return "\n".join(lines)


def as_json(rows: list[Footprint]) -> str:
    return json.dumps([asdict(r) for r in rows], indent=1)

