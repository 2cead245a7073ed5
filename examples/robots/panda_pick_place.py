"""The Panda's pick-and-place and a task-space line
================================================

The elastic Panda's 10-s pick-and-place in joint space, and its hand along a straight
line in task space, under the joint-space laws: the nonadaptive composite law and MSAC,
their gains from the stated rule (a fifth of the lowest joint resonance), the tip error,
torsions and torques.

    python examples/robots/panda_pick_place.py [OUT_DIR]

1. ``fj.load_robot`` with ``panda_drives.toml``, fingers locked; ``fj.build_model("linear",
   robot)``: Spong's model of the 7-joint chain.
2. ``read_joint_trajectory("panda_pick_place.toml")``: ready pose, over the pick, down,
   up, across to the place, down, up, home (minimum-jerk, with dwells; 10 s).
3. ``joint_gains(model, law, q0)``: the rule, printed; ``simulate_robot``: the run (the
   closed loop compiled to C once, then integrated there).
4. A figure (``panda_pick_place.png``): the hand's distance from where the command puts
   it, the torsions q_m − q and the motor torques under both laws.
5. Slotine–Li from the robot's base parameters on the same moves, and the hand's TCP along
   a 22-cm straight line in 2 s (``fj.task_line``: the line solved by inverse kinematics)
   under both laws in joint space (on the line's joint path) and in task space
   (``fj.task_gains``: the transpose-Jacobian law on the hand's position): how far it
   strays from the line (``panda_task_line.png``).
"""

import sys
import tempfile
import time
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

#: the example's folder (sphinx-gallery runs an example there, without __file__)
HERE = Path(globals().get("__file__", "./_")).resolve().parent


def _report(law, model, moves, gains):
    t = time.perf_counter()
    run = simulate_robot(model, moves, gains)
    m = run.metrics()
    print(f"{law}: tip off the command at most {run.tip_error_m().max() * 1e3:.1f} mm, joints "
          f"{m['max_error_rad']:.3g} rad, final {m['final_error_rad']:.2e} rad "
          f"({'reached' if m['reached'] else 'NOT reached'}), peak torque "
          f"{max(m['peak_torque_Nm']):.1f} N·m; {time.perf_counter() - t:.2f} s for "
          f"{moves.duration:g} s")
    return run


def _plot(axes, run, n):
    axes[0].plot(run.t, run.tip_error_m() * 1e3)
    axes[1].plot(run.t, run.x[:, 2 * n:3 * n] - run.x[:, :n])
    axes[2].plot(run.t, run.tau)


def main(out: Path) -> None:
    robot = fj.load_robot(example_urdf("panda"), drives=HERE / "panda_drives.toml",
                          locked=("panda_finger_joint1", "panda_finger_joint2"))
    model = fj.build_model("linear", robot)
    n = model.n_links
    moves = read_joint_trajectory(HERE / "panda_pick_place.toml", n)
    fig, axes = plt.subplots(3, 2, figsize=(11, 8), sharex=True)
    for col, law in enumerate(("nonadaptive", "msac")):
        gains = joint_gains(model, law, moves.start)
        if col == 0:
            print(f"gains rule: {gains.rule}")
        _plot(axes[:, col], _report(law, model, moves, gains), n)
        axes[0, col].set_title(f"pick-and-place, joint-space {law}")
    labels = (f"{robot.task_frame} off the command [mm]", "torsion q_m - q [rad]", "tau [N·m]")
    for row, label in enumerate(labels):
        axes[row, 0].set_ylabel(label)
    for ax in axes[2]:
        ax.set_xlabel("t [s]")
    fig.tight_layout()
    out.mkdir(parents=True, exist_ok=True)
    save_figure(fig, out / "panda_pick_place.png", dpi=90)
    print(f"wrote {out / 'panda_pick_place.png'}")

    _report("sli", model, moves, joint_gains(model, "sli", moves.start))

    q0 = moves.start
    p0 = model.frame_position(q0, robot.task_frame)
    line = fj.task_line(model, q0, p0 + [0.0, 0.2, -0.1], 2.0)
    fig, axes = plt.subplots(3, 2, figsize=(11, 8), sharex=True)
    for col, space in enumerate(("joint", "task")):
        for law in ("nonadaptive", "msac"):
            gains = joint_gains(model, law, q0) if space == "joint" else \
                fj.task_gains(model, law, q0)
            run = simulate_robot(model, line, gains)
            print(f"{robot.task_frame} along a {np.linalg.norm([0.2, 0.1]) * 100:.0f}-cm line "
                  f"in 2 s ({space}-space {law}): at most {run.tip_error_m().max() * 1e3:.2f} "
                  f"mm off it, {run.metrics()['final_tip_error_m'] * 1e3:.2f} mm at the end")
            if law == "nonadaptive":
                _plot(axes[:, col], run, n)
                axes[0, col].set_title(f"along a straight line, {space}-space nonadaptive")
    for ax, label in zip(axes[:, 0], labels):
        ax.set_ylabel(label.replace("the command", "the line"))
    for ax in axes[2]:
        ax.set_xlabel("t [s]")
    fig.tight_layout()
    save_figure(fig, out / "panda_task_line.png", dpi=90)
    print(f"wrote {out / 'panda_task_line.png'}")


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else Path(tempfile.mkdtemp()))
