"""The Panda's 1 kHz loop in plain C
=================================

The Panda's 1 kHz control loop in plain C, checked against Python: its embedded MSAC
controller and its generated plant model compiled under the strict flags with
``panda_c_loop.c``, run for a minimum-jerk move from "ready" to a pick pose and a hold,
and compared sample for sample with the same sampled loop evaluated by CasADi in Python,
and with the continuous closed loop of ``simulate_robot``.

    python examples/robots/panda_c_loop.py [OUT_DIR]

1. ``generate_controller``: the joint-space MSAC controller (gains by the rule at the
   start), ``generate_spatial(..., folded=True)``: the plant's RK4 step, the Panda's
   numbers folded in.
2. ``robot_plant_step``: how many RK4 steps of the plant a 1-ms period needs (the
   fastest mode at rest), passed to the C as PLANT_SUBSTEPS.
3. The C loop's angles against Python's sampled loop (the same kernels through CasADi:
   the difference is floating-point order, ~1e-12 rad) and against the continuous loop
   (the zero-order hold of a 1 kHz controller).
"""

import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

import fjmodel as fj
from fjmodel.codegen.spatial import generate_spatial, spatial_functions
from fjmodel.codegen.spatial_controller import controller_kernel, generate_controller
from fjmodel.codegen.toolchain import GENERATED, STRICT_C, compile_c
from fjmodel.control.joint_space import law_initial_state
from fjmodel.core.urdf import example_urdf
from fjmodel.sim.robot_run import joint_gains, simulate_robot
from fjmodel.sim.step_rule import robot_plant_step

#: the example's folder (sphinx-gallery runs an example there, without __file__)
HERE = Path(globals().get("__file__", "./_")).resolve().parent
READY = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]
PICK = [0.6, 0.15, 0.0, -2.0, 0.0, 2.15, 1.4]
DT, MOVE, RUN, PRINT_EVERY = 1e-3, 1.5, 2.5, 10


def _build(out: Path, substeps: int) -> Path:
    """The C loop: the kernels (CasADi's files with their one relaxation) and the API and
    main under the strict flags, -O2."""
    objects = []
    # what the loop calls: the controller (its API and kernel) and the plant's RK4 step
    for src in (out / "controller" / "fj_panda_linear_msac.c",
                out / "controller" / "fj_panda_linear_msac_kernel.c",
                out / "plant" / "fj_panda_linear_rk4_step.c"):
        extra = () if src.name == "fj_panda_linear_msac.c" else GENERATED
        objects.append(compile_c("gcc", [*STRICT_C, *extra, "-O2", "-c", f"-I{src.parent}"],
                                 [src], out / f"{src.stem}.o", libs=()))
    objects.append(compile_c("gcc", [*STRICT_C, "-O2", "-c", f"-I{out / 'controller'}",
                                     f"-I{out / 'plant'}", f"-DPLANT_SUBSTEPS={substeps}",
                                     f"-DPRINT_EVERY={PRINT_EVERY}"],
                             [HERE / "panda_c_loop.c"], out / "panda_c_loop.o", libs=()))
    return compile_c("gcc", [], objects, out / "panda_c_loop")


def _python_loop(model, gains, x0, substeps):
    """The same sampled loop through CasADi: (t, q) every PRINT_EVERY periods."""
    ctrl = controller_kernel(model, gains)
    # the plant's RK4 step, ``substeps`` times in one call (the torque and h held)
    plant = spatial_functions(model, folded=True)[-1].expand().mapaccum("plant_period",
                                                                      substeps)
    qa, qb = np.array(READY), np.array(PICK)
    x, xr, z = np.array(x0), np.r_[qa, np.zeros(7)], law_initial_state(model, gains)
    ts, qs = [], []
    for k in range(int(round(RUN / DT)) + 1):
        t = k * DT
        s = min(t / MOVE, 1.0)
        h = s ** 3 * (10 - 15 * s + 6 * s * s)
        dh = 0.0 if t >= MOVE else 30 * s * s * (1 - s) ** 2 / MOVE
        ddh = 0.0 if t >= MOVE else 60 * s * (1 - s) * (1 - 2 * s) / MOVE ** 2
        tau, xr, z = (np.asarray(v).ravel() for v in ctrl(
            x, qa + (qb - qa) * h, (qb - qa) * dh, (qb - qa) * ddh, xr, z, DT))
        if k % PRINT_EVERY == 0:
            ts.append(t)
            qs.append(x[:7].copy())
        xs = plant(x, np.tile(tau[:, None], (1, substeps)), np.full((1, substeps),
                                                                    DT / substeps))
        x = np.asarray(xs)[:, -1]
    return np.array(ts), np.array(qs)


def main(out: Path) -> None:
    robot = fj.load_robot(example_urdf("panda"), drives=HERE / "panda_drives.toml",
                          locked=("panda_finger_joint1", "panda_finger_joint2"))
    model = fj.build_model("linear", robot)
    gains = joint_gains(model, "msac", READY)
    out.mkdir(parents=True, exist_ok=True)
    generate_controller(out / "controller", model, gains)
    generate_spatial(out / "plant", model, folded=True)
    rule = robot_plant_step(model, [READY, PICK])
    substeps = rule.steps_for(DT, DT / 10)
    print(f"plant: {rule.describe()}; {substeps} RK4 steps per 1-ms period")
    exe = _build(out, substeps)
    x0 = model.rest_state(READY)
    setup = " ".join(repr(float(v)) for v in [RUN, MOVE, *x0, *PICK])
    r = subprocess.run([str(exe)], input=setup, capture_output=True, text=True, check=True)
    table = np.array([[float(v) for v in line.split(",")] for line in r.stdout.split()])
    t_c, q_c, tau_c = table[:, 0], table[:, 1:8], table[:, 8:15]
    t_py, q_py = _python_loop(model, gains, x0, substeps)
    print(f"C loop: {len(t_c)} samples over {RUN:g} s, peak torque "
          f"{np.abs(tau_c).max():.1f} N·m")
    print(f"C against Python's sampled loop: {np.abs(q_c - q_py).max():.1e} rad at most")
    moves = fj.JointTrajectory((READY, PICK), (MOVE,), (0.0, RUN - MOVE))
    run = simulate_robot(model, moves, gains, dt_out=PRINT_EVERY * DT)
    n = min(len(run.t), len(t_c))
    assert np.allclose(run.t[:n], t_c[:n])
    print(f"C against the continuous loop (simulate_robot): "
          f"{np.abs(q_c[:n] - run.x[:n, :7]).max():.1e} rad at most (the 1-kHz hold)")
    print(f"final error {np.abs(q_c[-1] - PICK).max():.1e} rad")


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else Path(tempfile.mkdtemp()))
