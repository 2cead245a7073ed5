"""Your hand-coded model against the energy-derived one
====================================================

Your hand-coded model against the energy-derived one.

    python examples/check_my_model.py

examples/handcoded_arm.py is a numpy model of a planar flexible-joint arm written from
the centre-of-mass Jacobians (gravity, gears, joint damping, motor friction, torque
limits), the way one writes it by hand. ``fjmodel.compare`` evaluates it beside the
model fjmodel derives from the energies of examples/arms/vertical_3link.toml, at random
states and torques, and says where they depart. Then a typo is planted (g = 9.80) to show
what a mismatch looks like. Exit status 1 if the hand-coded model does not agree.
"""

import dataclasses
import importlib.util
import sys
from pathlib import Path

import fjmodel as fj
from fjmodel.study.candidate import format_departures
from fjmodel.study.compare import format_table

#: the example's folder (sphinx-gallery runs an example there, without __file__)
HERE = Path(globals().get("__file__", "./_")).resolve().parent


def _handcoded():
    spec = importlib.util.spec_from_file_location("handcoded_arm", HERE / "handcoded_arm.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def main() -> int:
    hc = _handcoded()
    params = fj.load_parameters(HERE / "arms" / "vertical_3link.toml")
    rows = fj.compare(hc.xdot, params, kind="linear", mass_matrix=hc.mass_matrix,
                      n_samples=300)
    print(format_table(rows))

    def typo(x, tau, p):
        return hc.xdot(x, tau, dataclasses.replace(p, gravity=9.80))
    planted = fj.compare(typo, params, kind="linear", n_samples=50)
    print("\nwith g = 9.80 planted in the hand-coded model:\n" + format_departures(planted))
    return 0 if all(r.verdict == "agree" for r in rows) else 1


if __name__ == "__main__":
    status = main()
    if status:                    # exit only on a failure (the docs' gallery runs it too)
        sys.exit(status)
