"""The Panda's closed-loop FMU in FMPy
===================================

The elastic Panda's closed loop as an FMU, simulated in FMPy against ``fjm simulate``:
what a Simulink, OpenModelica or Dymola user imports.

    python examples/robots/panda_fmu.py [OUT_DIR]

1. ``write_robot_fmu`` (``fjm fmu --urdf ... --controller msac --trajectory
   panda_pick_place.toml --out DIR``): FMI 2.0 Model Exchange + Co-Simulation, the law
   (gains by the rule) and the 10-s pick-and-place built in, the plant's parameters the
   FMU's own.
2. FMPy runs it both ways; each is compared with ``simulate_robot`` (the compiled closed
   loop) on the hand's position every 10 ms.
3. A stiffness changed in the tool (``start_values={"k_2": 4000}``): the FMU starts at
   rest for it and equals ``simulate_robot(..., plant=P)`` with that stiffness.
"""

import sys
import tempfile
from pathlib import Path

import numpy as np
from fmpy import simulate_fmu

import fjmodel as fj
from fjmodel.codegen.robot_fmu import write_robot_fmu
from fjmodel.core.spatial import parameter_names
from fjmodel.core.urdf import example_urdf
from fjmodel.sim.joint_moves import read_joint_trajectory
from fjmodel.sim.robot_run import simulate_robot

#: the example's folder (sphinx-gallery runs an example there, without __file__)
HERE = Path(globals().get("__file__", "./_")).resolve().parent
TIP = ["tip_x", "tip_y", "tip_z"]


def _tip(model, run):
    f = model.frame_functions(model.robot.task_frame)["position"].map(len(run.t))
    return np.asarray(f(run.x[:, :7].T, np.tile(model.p[:, None], (1, len(run.t))))).T


def _fmu_tip(result, t):
    return np.column_stack([np.interp(t, result["time"], result[k]) for k in TIP])


def main(out: Path) -> None:
    robot = fj.load_robot(example_urdf("panda"), drives=HERE / "panda_drives.toml",
                          locked=("panda_finger_joint1", "panda_finger_joint2"))
    model = fj.build_model("linear", robot)
    moves = read_joint_trajectory(HERE / "panda_pick_place.toml", robot.n_joints)
    gains = fj.joint_gains(model, "msac", moves.start)
    out.mkdir(parents=True, exist_ok=True)
    path = write_robot_fmu(out / "panda_msac.fmu", model, gains, moves)
    print(f"wrote {path} ({path.stat().st_size // 1024} KiB)")
    run = simulate_robot(model, moves, gains)
    for fmi_type, extra in (("CoSimulation", {}),
                            ("ModelExchange", {"solver": "CVode", "relative_tolerance": 1e-8})):
        r = simulate_fmu(str(path), fmi_type=fmi_type, stop_time=moves.duration,
                         output_interval=0.01, output=TIP, **extra)
        worst = np.abs(_fmu_tip(r, run.t) - _tip(model, run)).max()
        print(f"{fmi_type} in FMPy: the hand within {worst:.1e} m of fjm's simulate_robot")
    P = np.array(model.p)
    P[parameter_names(robot).index("k_2")] = 4000.0
    soft = simulate_robot(model, moves, gains, plant=P)
    r = simulate_fmu(str(path), stop_time=moves.duration, output_interval=0.01, output=TIP,
                     start_values={"k_2": 4000.0})
    print(f"k_2 = 4000 N·m/rad set in the tool: within "
          f"{np.abs(_fmu_tip(r, soft.t) - _tip(model, soft)).max():.1e} m of "
          f"simulate_robot(plant=...) (it moved the hand by up to "
          f"{np.abs(_tip(model, soft) - _tip(model, run)).max() * 1e3:.2f} mm)")


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else Path(tempfile.mkdtemp()))
