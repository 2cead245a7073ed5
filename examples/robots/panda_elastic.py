"""An elastic-joint Panda from its URDF
====================================

An elastic-joint Franka Panda from its URDF: derived from its energies, checked against
Pinocchio where it is installed, held at rest against gravity, and its free response.

    python examples/robots/panda_elastic.py [OUT_DIR]

1. ``fj.load_robot``: example-robot-data's panda.urdf, the fingers locked (merged into the
   hand), the drives of ``panda_drives.toml`` (values and their sources in the file).
2. ``fj.build_model("linear", robot)``: Spong's model of the 7-joint chain, derived.
3. Against Pinocchio (``pin``): the rigid dynamics and the Spong forward dynamics at random
   states.
4. At rest in a posture, the springs holding the arm against gravity: the torsion each
   joint carries and the torque that holds it.
5. The free response: from that rest state, the holding torque of joint 4 released by
   10 % for 0.5 s: the joints' torsions ring at their modes and decay with the damping
   (a figure, ``panda_torsions.png``).
"""

import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import fjmodel as fj
from fjmodel.core.urdf import example_urdf

#: the example's folder (sphinx-gallery runs an example there, without __file__)
HERE = Path(globals().get("__file__", "./_")).resolve().parent
FINGERS = ("panda_finger_joint1", "panda_finger_joint2")
POSTURE = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])     # Franka's "ready"


def check_against_pinocchio(model, urdf) -> float | None:
    try:
        import pinocchio as pin
    except ImportError:
        return None
    full = pin.buildModelFromUrdf(str(urdf))
    pm = pin.buildReducedModel(full, [full.getJointId(j) for j in FINGERS], pin.neutral(full))
    d = pm.createData()
    n = model.n_links
    K = np.array([dr.stiffness for dr in model.robot.drives])
    B = np.array([dr.rotor_inertia * dr.gear_ratio ** 2 for dr in model.robot.drives])
    rng = np.random.default_rng(0)
    worst = 0.0
    for _ in range(20):
        q, v, vm = rng.uniform(-1, 1, (3, n))
        qm = q + rng.uniform(-0.01, 0.01, n)
        tau = rng.uniform(-10, 10, n)
        xdot = model.forward_dynamics(np.r_[q, v, qm, vm], tau)
        damp = np.array([dr.damping for dr in model.robot.drives]) * (vm - v)
        spring = K * (qm - q) + damp
        links = pin.aba(pm, d, q, v, spring)
        rotors = (np.clip(tau, -np.array([dr.torque_limit for dr in model.robot.drives]),
                          [dr.torque_limit for dr in model.robot.drives]) - spring) / B
        worst = max(worst, np.abs(xdot[n:2 * n] - links).max() / max(1, np.abs(links).max()),
                    np.abs(xdot[3 * n:] - rotors).max() / max(1, np.abs(rotors).max()))
    return worst


def main(out: Path) -> None:
    urdf = example_urdf("panda")
    t0 = time.perf_counter()
    robot = fj.load_robot(urdf, drives=HERE / "panda_drives.toml", locked=FINGERS)
    model = fj.build_model("linear", robot)
    print(f"{robot.name}: {robot.n_joints} joints {', '.join(robot.joint_names)}; derived in "
          f"{time.perf_counter() - t0:.1f} s")
    worst = check_against_pinocchio(model, urdf)
    print("against Pinocchio (Spong forward dynamics, 20 random states): " +
          ("pin not installed" if worst is None else f"{worst:.1e} relative"))
    x0 = model.rest_state(POSTURE)
    n = robot.n_joints
    hold = np.array([d.stiffness for d in robot.drives]) * (x0[2 * n:3 * n] - POSTURE)
    print("at rest in the 'ready' posture: torsion [mrad] " +
          ", ".join(f"{1e3 * v:.3f}" for v in x0[2 * n:3 * n] - POSTURE))
    print("  holding torque [N·m] " + ", ".join(f"{v:.2f}" for v in hold))
    t = np.linspace(0.0, 0.5, 501)
    tau = np.tile(hold, (t.size, 1))
    tau[:, 3] *= 0.9                                # joint 4 released by 10 %
    from fjmodel.sim.open_loop import simulate_plant
    run = simulate_plant(model, x0, t, tau)
    torsion = run.x[:, 2 * n:3 * n] - run.x[:, :n]
    torsion = torsion - torsion[0]                  # the change from the rest state
    print(f"free response: joint 4's torsion swings {1e3 * np.ptp(torsion[:, 3]):.3f} mrad, "
          f"the tool moves {1e3 * np.linalg.norm(model.frame_position(run.x[-1, :n], 'panda_hand_tcp') - model.frame_position(POSTURE, 'panda_hand_tcp')):.1f} mm in 0.5 s")
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(7, 3.5))
    for j in range(n):
        ax.plot(t, 1e3 * torsion[:, j], lw=1, label=robot.joint_names[j])
    ax.set_xlabel("t [s]")
    ax.set_ylabel("torsion change from rest [mrad]")
    ax.set_title("Elastic Panda: joint 4's holding torque released by 10 %")
    ax.legend(fontsize=7, ncol=2)
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(out / "panda_torsions.png", dpi=110)
    print(f"wrote {out / 'panda_torsions.png'}")


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else Path(tempfile.mkdtemp()))
