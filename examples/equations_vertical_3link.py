"""The equations of motion of your arm
===================================

The equations of motion of your arm, from its TOML file: text on screen, LaTeX to a file.

    python examples/equations_vertical_3link.py [OUT_DIR]

Builds the nonlinear model of examples/arms/vertical_3link.toml (gravity, 100:1 gears,
joint damping, motor friction, torque limits: every effect its file uses enters the
energies) and writes M(q), the coupling, the joint torques, the friction and the
Euler–Lagrange equations. The same as ``fjm equations --model nonlinear --params FILE``.
"""

import sys
import tempfile
from pathlib import Path

import fjmodel as fj
from fjmodel.core.equations import equations_text

#: beside the example (sphinx-gallery runs an example in its folder, without __file__)
ARM = Path(globals().get("__file__", "./_")).resolve().parent / "arms" / "vertical_3link.toml"


def main(out: Path) -> None:
    params = fj.load_parameters(ARM)
    model = fj.build_model("nonlinear", params)
    text = equations_text(model.symbolic, "text")
    print(text[:2600] + ("\n[...]" if len(text) > 2600 else ""))
    latex = out / "vertical_3link_equations.tex"
    latex.write_text(equations_text(model.symbolic, "latex"))
    print(f"\n{model}: {len(text.splitlines())} lines of equations; LaTeX in {latex}")


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else Path(tempfile.mkdtemp()))
