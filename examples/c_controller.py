"""Your arm's C controller in a C main loop
========================================

Your arm -> generated C controller -> a small C main loop with a plant, run for a few
seconds, and checked against Python.

    python examples/c_controller.py [OUT_DIR]

1. ``fjm codegen --params examples/arms/vertical_3link.toml --settings ... --out OUT/gen``:
   the kernels and the embedded API's tables for this arm (3 links, gravity, gears, ...);
2. ``make -C codegen library``: libfjmodel.a (no heap, -std=c99 -Wall -Wextra -Werror
   -pedantic);
3. examples/c_loop/main.c, compiled with the same flags against it: the MSAC controller at
   1 kHz driving the generated plant through a minimum-jerk move;
4. the same move in Python (``fjmodel.simulate``, the law in continuous time): the C
   loop's end effector must stay within 2 mm of it (the difference is the 1 kHz sampling:
   ~0.8 mm, as a 10 kHz build of the same loop shows).
"""

import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

import fjmodel as fj
from fjmodel.codegen.build import build
from fjmodel.codegen.generate import generate
from fjmodel.codegen.registry import ExportConfig

#: the example's folder (sphinx-gallery runs an example there, without __file__)
HERE = Path(globals().get("__file__", "./_")).resolve().parent
STRICT = ["-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic", "-O2"]
TARGET, MOVE, RUN = (0.6, 0.5), 1.5, 3.0
TOLERANCE_M = 2e-3       # the 1 kHz zero-order hold alone accounts for ~0.8 mm


def main(out: Path) -> int:
    params = fj.load_parameters(HERE / "arms" / "vertical_3link.toml")
    settings = [fj.load_settings(HERE / "settings" / f"vertical_3link_{law}.toml")
                for law in ("nonadaptive", "msac")]
    config = ExportConfig.for_arm(params, tuple(s for s, _ in settings), settings[1][1])
    gen = out / "gen"
    generate(gen, config)
    # into the content-keyed build folder (build.build_root()): a second run, or fjm
    # check-c of the same export, compiles nothing again
    lib = build("c", generated=gen, target="library")
    cc = shutil.which("gcc") or shutil.which("cc")
    exe = out / "c_loop"
    subprocess.run([cc, *STRICT, f"-I{gen}",
                    str(HERE / "c_loop" / "main.c"), str(lib.static), "-lm", "-o", str(exe)],
                   check=True)
    run = subprocess.run([str(exe), *map(str, TARGET), str(MOVE), str(RUN)],
                         capture_output=True, text=True, check=True)
    c = np.genfromtxt(run.stdout.splitlines(), delimiter=",", names=True)
    model = fj.build_model("nonlinear", params)
    start = (config.square.command(0.0)[0], config.square.command(0.0)[1])
    path = fj.point_to_point([start, TARGET], MOVE, RUN - MOVE)
    x0 = model.rest_state(fj.inverse_kinematics(start, [lk.length for lk in params.links],
                                                config.elbow))
    py = fj.simulate(model, path, config.settings[1], config.reference, initial=x0)
    xy = np.column_stack([np.interp(c["t"], py.t, py.end_effector[:, k]) for k in (0, 1)])
    gap = float(np.hypot(c["x"] - xy[:, 0], c["y"] - xy[:, 1]).max())
    final = float(np.hypot(c["x"][-1] - TARGET[0], c["y"][-1] - TARGET[1]))
    print(f"C loop ({exe.name}, {lib.static.stat().st_size // 1024} KiB library): "
          f"{len(c)} samples over {RUN:g} s; end effector {1000 * final:.2f} mm from the "
          f"target at the end; largest gap to Python's continuous-time run "
          f"{1000 * gap:.3f} mm (allowed {1000 * TOLERANCE_M:g} mm)")
    return 0 if gap <= TOLERANCE_M else 1


if __name__ == "__main__":
    status = main(Path(sys.argv[1]) if len(sys.argv) > 1 else Path(tempfile.mkdtemp()))
    if status:                    # exit only on a failure (the docs' gallery runs it too)
        sys.exit(status)
