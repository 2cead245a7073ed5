"""A pick-and-place of the vertical 3-link arm
===========================================

Your own trajectory: a pick-and-place cycle of the vertical 3-link arm, simulated
under both laws, its stops judged and the path plotted.

    python examples/pick_and_place.py [OUT_DIR]

The same as ``fjm simulate --model nonlinear --params examples/arms/vertical_3link.toml
--settings examples/settings/vertical_3link_msac.toml --trajectory
examples/trajectories/pick_and_place.toml --out run.csv --plot run.png``.
"""

import sys
import tempfile
from pathlib import Path

import fjmodel as fj
from fjmodel.sim.plots import path_figure

#: the example's folder (sphinx-gallery runs an example there, without __file__)
HERE = Path(globals().get("__file__", "./_")).resolve().parent


def main(out: Path) -> None:
    params = fj.load_parameters(HERE / "arms" / "vertical_3link.toml")
    model = fj.build_model("nonlinear", params)
    path = fj.read_trajectory(HERE / "trajectories" / "pick_and_place.toml")
    for law in ("nonadaptive", "msac"):
        gains, reference = fj.load_settings(HERE / "settings" / f"vertical_3link_{law}.toml")
        run = fj.simulate(model, path, gains, reference)
        m = fj.evaluate(run)
        print(f"{law:>12}: max error {1000 * m.max_error_desired_m:.2f} mm, RMS "
              f"{1000 * m.rms_error_desired_m:.2f} mm; at the {len(m.stop_overshoot_m)} stops "
              f"overshoot {[round(1000 * v, 2) for v in m.stop_overshoot_m]} mm, settled "
              f"after {[None if v is None else round(v, 2) for v in m.settling_time_s]} s; "
              f"peak torques "
              f"{[round(v, 1) for v in m.peak_torque_Nm]} N·m")
        fj.write_samples(run, out / f"pick_and_place_{law}.csv")
        path_figure(run, f"pick and place, {law}", out / f"pick_and_place_{law}.png")
    print(f"samples and figures in {out}")


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else Path(tempfile.mkdtemp()))
