"""The elastic Panda along joint waypoints under the joint-space laws: the nonadaptive
composite law and MSAC, their gains from the stated rule (a fifth of the lowest joint
resonance), the tracking errors, torsions and torques.

    python examples/robots/panda_moves.py [OUT_DIR]

1. ``fj.load_robot`` with ``panda_drives.toml``, fingers locked; ``fj.build_model("linear",
   robot)``: Spong's model of the 7-joint chain.
2. ``read_joint_trajectory("panda_moves.toml")``: ready pose, a reach, back (minimum-jerk,
   with dwells).
3. ``joint_gains(model, law, q0)``: the rule, printed; ``simulate_robot``: the run.
4. A figure (``panda_moves.png``): the joints' tracking error, the torsions q_m − q and the
   motor torques under both laws.
"""

import sys
import tempfile
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import fjmodel as fj  # noqa: E402
from fjmodel.core.urdf import example_urdf  # noqa: E402
from fjmodel.sim.joint_moves import read_joint_trajectory  # noqa: E402
from fjmodel.sim.plots import save_figure  # noqa: E402
from fjmodel.sim.robot_run import joint_gains, simulate_robot  # noqa: E402

HERE = Path(__file__).resolve().parent


def main(out: Path) -> None:
    robot = fj.load_robot(example_urdf("panda"), drives=HERE / "panda_drives.toml",
                          locked=("panda_finger_joint1", "panda_finger_joint2"))
    model = fj.build_model("linear", robot)
    moves = read_joint_trajectory(HERE / "panda_moves.toml", robot.n_joints)
    fig, axes = plt.subplots(3, 2, figsize=(11, 8), sharex=True)
    for col, law in enumerate(("nonadaptive", "msac")):
        gains = joint_gains(model, law, moves.waypoints[0])
        run = simulate_robot(model, moves, gains)
        m = run.metrics()
        print(f"{law}: max error {m['max_error_rad']:.4f} rad, final "
              f"{m['final_error_rad']:.2e} rad ({'reached' if m['reached'] else 'NOT reached'}"
              f"), peak torque {max(m['peak_torque_Nm']):.1f} N·m")
        if col == 0:
            print(f"gains rule: {gains.rule}")
        n = model.n_links
        axes[0, col].plot(run.t, run.qd - run.x[:, :n])
        axes[1, col].plot(run.t, run.x[:, 2 * n:3 * n] - run.x[:, :n])
        axes[2, col].plot(run.t, run.tau)
        axes[0, col].set_title(f"joint-space {law}")
    for row, label in enumerate(("q_d - q [rad]", "torsion q_m - q [rad]", "tau [N·m]")):
        axes[row, 0].set_ylabel(label)
    for ax in axes[2]:
        ax.set_xlabel("t [s]")
    fig.tight_layout()
    out.mkdir(parents=True, exist_ok=True)
    save_figure(fig, out / "panda_moves.png", dpi=90)
    print(f"wrote {out / 'panda_moves.png'}")


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else Path(tempfile.mkdtemp()))
