"""The peers of ``bench.spatial``: Pinocchio's symbolic ABA (``cmeel-casadi-kin-dyn``) in an
environment of its own, and the timing of any generated C kernel.

``cmeel-casadi-kin-dyn`` pins Pinocchio 2.6 and its own CasADi (3.6), which cannot share a
venv with fjmodel's (Pinocchio 3, CasADi 3.8): it is installed once into
``build/peer-venv`` (or the Python named by ``$FJMODEL_PEER_PYTHON``), and
``peer_aba.py`` runs there, writing counts and C that this side compiles and times.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import venv
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PEER_VENV = ROOT / "build" / "peer-venv"


def peer_python() -> tuple[Path | None, str]:
    """(the peers' Python, "") or (None, why not)."""
    env = os.environ.get("FJMODEL_PEER_PYTHON")
    candidates = [Path(env)] if env else []
    candidates.append(PEER_VENV / "bin" / "python")
    probe = "from casadi_kin_dyn import casadi_kin_dyn"
    for py in candidates:
        if py.is_file() and subprocess.run([str(py), "-c", probe],
                                           capture_output=True).returncode == 0:
            return py, ""
    if env:
        return None, f"$FJMODEL_PEER_PYTHON={env} cannot import casadi_kin_dyn"
    print(f"bench: installing cmeel-casadi-kin-dyn into {PEER_VENV} (once) ...",
          file=sys.stderr)
    venv.create(PEER_VENV, with_pip=True, clear=True)
    py = PEER_VENV / "bin" / "python"
    r = subprocess.run([str(py), "-m", "pip", "install", "-q", "cmeel-casadi-kin-dyn"],
                       capture_output=True, text=True, timeout=1800)
    if r.returncode != 0:
        return None, ("cmeel-casadi-kin-dyn could not be installed: " +
                      (r.stderr.strip().splitlines() or ["no output"])[-1])
    return py, ""


def pinocchio_aba(urdfs: dict[str, Path]) -> tuple[dict, Path | None, str]:
    """{label: counts and C sizes} of Pinocchio's symbolic ABA for each URDF, the folder of
    its C, and why not (when the peers' environment is unavailable)."""
    py, why = peer_python()
    if py is None:
        return {}, None, why
    out = Path(tempfile.mkdtemp(prefix="fjmodel-peers-"))
    r = subprocess.run([str(py), str(Path(__file__).with_name("peer_aba.py")), str(out),
                        *[f"{k}={v}" for k, v in urdfs.items()]], capture_output=True,
                       text=True)
    if r.returncode != 0:
        return {}, None, "peer_aba.py failed: " + r.stderr.strip()[-300:]
    return json.loads((out / "peers.json").read_text()), out, ""


def time_c(gen: Path, name: str, inputs: list[int], sz: list[int], fill: dict | None = None,
           calls: int = 20000) -> float:
    """ns per call of the generated kernel ``name`` (in ``gen``), best of 5 repetitions of
    ``calls`` calls; inputs 0.1 (i + 1), and input k set from ``fill[k]`` (a list)."""
    fill = fill or {}
    with tempfile.TemporaryDirectory(prefix="fjmodel-time-") as tmp:
        return _time_c_in(Path(tmp), gen, name, inputs, sz, fill, calls)


def _time_c_in(work: Path, gen: Path, name: str, inputs: list[int], sz: list[int],
               fill: dict, calls: int) -> float:
    """``time_c``'s timing loop built and run in ``work``."""
    decls = "".join(f"static double in{i}[{max(k, 1)}];\n" for i, k in enumerate(inputs))
    inits = "".join(f"  for (i = 0; i < {k}; ++i) in{j}[i] = 0.1 * (i + 1);\n"
                    for j, k in enumerate(inputs) if j not in fill)
    for k, values in fill.items():
        text = ", ".join(repr(float(v)) if abs(v) < float("inf") else "1e300" for v in values)
        decls += f"static const double F{k}[] = {{{text}}};\n"
        inits += f"  for (i = 0; i < {len(values)}; ++i) in{k}[i] = F{k}[i];\n"
    src = work / "time.c"
    src.write_text(f"""#define _POSIX_C_SOURCE 199309L
#include <stdio.h>
#include <time.h>
#include "{name}.h"
{decls}static double out0[4096];
static casadi_int iw[{max(sz[2], 1)}];
static casadi_real w[{max(sz[3], 1)}];
int main(void) {{
  const casadi_real *arg[{max(sz[0], len(inputs))}]; casadi_real *res[{max(sz[1], 1)}];
  long k; int i, r; double best = 1e300;
{inits}  {"".join(f"arg[{i}] = in{i}; " for i in range(len(inputs)))}res[0] = out0;
  for (r = 0; r < 5; ++r) {{
    struct timespec a, b; double ns;
    clock_gettime(CLOCK_MONOTONIC, &a);
    for (k = 0; k < {calls}; ++k) {{ in0[0] += 1e-12; {name}(arg, res, iw, w, 0); }}
    clock_gettime(CLOCK_MONOTONIC, &b);
    ns = ((b.tv_sec - a.tv_sec) * 1e9 + (b.tv_nsec - a.tv_nsec)) / {calls};
    if (ns < best) best = ns;
  }}
  printf("%.1f %g\\n", best, out0[0]);
  return 0;
}}
""")
    exe = work / "time"
    subprocess.run(["gcc", "-O2", "-std=c99", f"-I{gen}", str(src), str(gen / f"{name}.c"),
                    "-lm", "-o", str(exe)], check=True, capture_output=True)
    return float(subprocess.run([str(exe)], capture_output=True, text=True,
                                check=True).stdout.split()[0])
