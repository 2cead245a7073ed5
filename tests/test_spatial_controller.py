"""The embedded controller of a spatial robot (codegen.spatial_controller): generated
under the strict flags, stepped in C bit for bit as the CasADi kernel in Python, every
refusal its status, and its step time."""

import re
import shutil
import subprocess

import numpy as np
import pytest

import fjmodel as fj
from fjmodel.codegen.controller_api import STATUSES
from fjmodel.codegen.spatial_controller import (controller_kernel, controller_stem,
                                                generate_controller)
from fjmodel.codegen.toolchain import GENERATED, SINGLE, STRICT_C
from fjmodel.core.urdf import example_urdf
from fjmodel.sim.joint_moves import read_joint_trajectory
from fjmodel.sim.robot_run import simulate_robot

pytestmark = pytest.mark.slow
ROOT = __import__("pathlib").Path(__file__).resolve().parents[1]
READY = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]
STATUS = {s.c: s.code for s in STATUSES}

DRIVER = r"""
#define _POSIX_C_SOURCE 199309L
#include <stdio.h>
#include <math.h>
#include <string.h>
#include <time.h>
#include "STEM.h"
#define N UP_N_JOINTS
#define NX UP_N_X
typedef casadi_real real;   /* double, or float for a single-precision export */
static int get(FILE *in, real *v) {
  double d;
  if (fscanf(in, "%lf", &d) != 1) return 0;
  *v = (real)d;
  return 1;
}
int main(int argc, char **argv) {
  static STEM_t c, zero;
  real q0[N], x[NX], qd[N], dqd[N], ddqd[N], tau[N], dt, bad[NX];
  int i, k, steps;
  FILE *in = fopen(argv[1], "r");
  (void)argc;
  for (i = 0; i < N; ++i) if (!get(in, &q0[i])) return 90;
  if (!get(in, &dt) || fscanf(in, "%d", &steps) != 1) return 91;
  printf("init %d\n", STEM_init(&c, q0));
  for (k = 0; k < steps; ++k) {
    for (i = 0; i < NX; ++i) if (!get(in, &x[i])) return 92;
    for (i = 0; i < N; ++i) if (!get(in, &qd[i]) || !get(in, &dqd[i]) || !get(in, &ddqd[i])) return 93;
    printf("step %d", STEM_step(&c, dt, x, qd, dqd, ddqd, tau));
    for (i = 0; i < N; ++i) printf(" %.17g", (double)tau[i]);
    printf("\n");
  }
  /* refusals */
  printf("null %d\n", STEM_step(&c, dt, NULL, qd, dqd, ddqd, tau));
  printf("uninit %d\n", STEM_step(&zero, dt, x, qd, dqd, ddqd, tau));
  printf("dt0 %d\n", STEM_step(&c, 0.0, x, qd, dqd, ddqd, tau));
  printf("dtbig %d\n", STEM_step(&c, 2 * UP_MAX_DT, x, qd, dqd, ddqd, tau));
  memcpy(bad, x, sizeof bad); bad[0] = NAN;
  printf("nan %d\n", STEM_step(&c, dt, bad, qd, dqd, ddqd, tau));
  memcpy(bad, x, sizeof bad); bad[N] = 1e3;
  printf("rate %d\n", STEM_step(&c, dt, bad, qd, dqd, ddqd, tau));
  memcpy(bad, x, sizeof bad); bad[2 * N] += 2.0;
  printf("torsion %d\n", STEM_step(&c, dt, bad, qd, dqd, ddqd, tau));
  {
    real bqd[N], bdqd[N];
    memcpy(bqd, qd, sizeof bqd); memcpy(bdqd, dqd, sizeof bdqd);
    bqd[0] += 1.0; bdqd[0] += 10.0;     /* an error far beyond the torque's limit */
    printf("torque %d\n", STEM_step(&c, dt, x, bqd, bdqd, ddqd, tau));
  }
  {
    struct timespec a, b;
    long r;
    clock_gettime(CLOCK_MONOTONIC, &a);
    for (r = 0; r < 20000; ++r) { x[0] += (real)1e-12; STEM_step(&c, dt, x, qd, dqd, ddqd, tau); }
    clock_gettime(CLOCK_MONOTONIC, &b);
    printf("ns %.1f\n", ((b.tv_sec - a.tv_sec) * 1e9 + (b.tv_nsec - a.tv_nsec)) / 20000.0);
  }
  return 0;
}
"""


@pytest.fixture(scope="module")
def panda():
    robot = fj.load_robot(example_urdf("panda"),
                          drives=ROOT / "examples" / "robots" / "panda_drives.toml",
                          locked=("panda_finger_joint1", "panda_finger_joint2"))
    return fj.build_model("linear", robot)


@pytest.fixture(scope="module")
def panda_runs(panda):
    """A second of the Panda's moves under MSAC and the nonadaptive law (the states the C
    is fed; Slotine–Li's are the nonadaptive run's, its own Python run is the slow one)."""
    moves = read_joint_trajectory(ROOT / "examples" / "robots" / "panda_moves.toml", 7)
    return {law: (moves, simulate_robot(panda, moves, fj.joint_gains(panda, law, READY),
                                        t_end=1.0)) for law in ("msac", "nonadaptive")}


def _drive(panda, panda_runs, law, tmp_path, precision="double"):
    """The generated controller of ``law`` compiled under the strict flags (and the
    single-precision ones for a float export) with the driver above, fed the samples of
    a Python run along the Panda's moves: (its output lines, the samples (x, command),
    dt, the Python kernel's torques at those samples with the state carried the same
    way, the stem)."""
    if shutil.which("gcc") is None:
        pytest.skip("gcc not installed")
    gains = fj.joint_gains(panda, law, READY)
    gen = tmp_path / "gen"
    generate_controller(gen, panda, gains, precision=precision)
    stem = controller_stem(panda, gains)
    (tmp_path / "driver.c").write_text(DRIVER.replace("STEM", stem).replace("UP", stem.upper()))
    exe = tmp_path / "driver"
    objs = []
    for src in [gen / f"{stem}_kernel.c", gen / f"{stem}.c", tmp_path / "driver.c"]:
        extra = GENERATED if src.name.endswith("_kernel.c") else ()
        if precision == "single" and src.parent == gen:
            extra = (*extra, *SINGLE)
        obj = tmp_path / f"{src.stem}.o"
        # the equality is the point here: Slotine-Li's 0.5-MB kernel at -O0 (8 s at -O2;
        # the README's step times are -O2's)
        opt = "-O0" if law == "sli" and src.name.endswith("_kernel.c") else "-O1"
        r = subprocess.run(["gcc", *STRICT_C, *extra, opt, f"-I{gen}", "-c", str(src), "-o",
                            str(obj)], capture_output=True, text=True)
        assert r.returncode == 0, r.stderr
        objs.append(str(obj))
    subprocess.run(["gcc", *objs, "-lm", "-o", str(exe)], check=True)
    moves, run = panda_runs["msac" if law == "msac" else "nonadaptive"]
    dt, steps = float(run.t[1] - run.t[0]), len(run.t)     # the samples are dt apart
    rows = []
    for k in range(steps):            # the run's state and command at each of its samples
        qd, dqd = moves.command(run.t[k])
        rows.append((np.asarray(run.x[k]), np.column_stack([qd, dqd, np.zeros(7)])))

    def text(values):
        return " ".join(repr(float(v)) for v in values)
    lines = [text(READY), f"{dt!r} {steps}"] + [text(x) + " " + text(cmd.ravel())
                                                for x, cmd in rows]
    (tmp_path / "in.txt").write_text("\n".join(lines) + "\n")
    out = subprocess.run([str(exe), str(tmp_path / "in.txt")], capture_output=True,
                         text=True, check=True).stdout.splitlines()
    f = controller_kernel(panda, gains)
    from fjmodel.control.joint_space import law_initial_state
    xr, z = np.r_[READY, np.zeros(7)], law_initial_state(panda, gains)
    python = []
    for x, cmd in rows:
        tau, xr, z = (np.asarray(v).ravel() for v in f(x, cmd[:, 0], cmd[:, 1], cmd[:, 2],
                                                       xr, z, dt))
        python.append(tau)
    return out, steps, np.array(python), stem


@pytest.mark.parametrize("law", ["msac", "nonadaptive", "sli"])
def test_the_c_controller_is_the_kernel_step_for_step(panda, panda_runs, law, tmp_path):
    out, steps, python, stem = _drive(panda, panda_runs, law, tmp_path)
    assert out[0] == "init 0"
    for k in range(steps):
        code, *c_tau = out[1 + k].split()[1:]
        assert code == "0" and np.array_equal(np.array(c_tau, dtype=float), python[k]), k
    codes = dict(line.split() for line in out[1 + steps:] if not line.startswith("ns"))
    assert int(codes["null"]) == STATUS["FJ_ERR_NULL"]
    assert int(codes["uninit"]) == STATUS["FJ_ERR_NOT_INITIALIZED"]
    assert int(codes["dt0"]) == int(codes["dtbig"]) == STATUS["FJ_ERR_BAD_DT"]
    assert int(codes["nan"]) == STATUS["FJ_ERR_NONFINITE_INPUT"]
    assert int(codes["rate"]) == int(codes["torsion"]) == STATUS["FJ_ERR_IMPLAUSIBLE_STATE"]
    assert int(codes["torque"]) == STATUS["FJ_ERR_TORQUE_BOUND"]
    ns = float(re.search(r"^ns ([\d.]+)", "\n".join(out), re.M).group(1))
    print(f"{stem}: {ns:.0f} ns per step")
    assert ns > 0


#: the float controller's torques from the double kernel's along the same second of
#: samples, relative to the largest torque of the run
SINGLE_TORQUE_TOLERANCE = 1e-3


@pytest.mark.parametrize("law", ["msac", "nonadaptive"])
def test_the_single_precision_controller_tracks_the_double_one(panda, panda_runs, law,
                                                                tmp_path):
    """The float export compiles under -Wdouble-promotion -Wfloat-conversion -Werror, keeps
    every status, and its torques along the samples stay within SINGLE_TORQUE_TOLERANCE
    of the double kernel's (its law state integrated in float the whole second)."""
    out, steps, python, stem = _drive(panda, panda_runs, law, tmp_path, "single")
    assert out[0] == "init 0"
    c = np.array([[float(v) for v in line.split()[2:]] for line in out[1:1 + steps]])
    assert all(line.split()[1] == "0" for line in out[1:1 + steps])
    scale = np.abs(python).max()
    worst = np.abs(c - python).max() / scale
    print(f"{stem} in float: torques within {worst:.1e} of the double kernel's "
          f"(peak {scale:.1f} N m)")
    assert worst <= SINGLE_TORQUE_TOLERANCE
    assert 0 < worst                      # float, not double: the test can tell
    codes = dict(line.split() for line in out[1 + steps:] if not line.startswith("ns"))
    assert int(codes["nan"]) == STATUS["FJ_ERR_NONFINITE_INPUT"]
    assert int(codes["torque"]) == STATUS["FJ_ERR_TORQUE_BOUND"]


def test_the_robot_controller_on_a_cortex_m4f(panda):
    """fjm c-report --urdf ... --controller msac --target cortex-m4f: the float controller
    cross-compiled links no double-precision helper, and its figures are what the firmware
    holds (the state is the controller's struct: reference, integral gains, work arrays)."""
    from fjmodel.codegen.mcu import TARGETS, format_mcu_report, robot_mcu_report
    if shutil.which(TARGETS["cortex-m4f"].cc) is None:
        pytest.skip("arm-none-eabi-gcc not installed (Debian's gcc-arm-none-eabi)")
    gains = fj.joint_gains(panda, "msac", READY)
    r = robot_mcu_report("cortex-m4f", panda, gains)
    text = format_mcu_report(r)
    print(text)
    assert r.double_helpers == ()
    assert r.step == "fj_panda_linear_msac_step" == r.stack_path[0]
    assert "fj_panda_linear_msac_kernel" in r.step_functions
    assert r.state_bytes >= 4 * (2 * 7 + 14)          # x_r and MSAC's K_Ip, K_Id in float
    assert r.stack_bytes == r.stack_uncut_bytes       # the robot's API wraps no angle
    assert "included above" in text and "targets" not in text.split("deepest")[1]


def test_fjm_codegen_writes_the_controller(tmp_path, capsys):
    from conftest import check_cli_error

    from fjmodel.cli import main
    robot = ["--urdf", str(example_urdf("panda")), "--drives",
             str(ROOT / "examples" / "robots" / "panda_drives.toml"), "--lock",
             "panda_finger_joint1,panda_finger_joint2"]
    q = "--q=" + ",".join(map(str, READY))
    assert main(["codegen", *robot, "--controller", "msac", q, "--out", str(tmp_path / "c")]) == 0
    assert "fj_panda_linear_msac_step" in capsys.readouterr().out
    header = (tmp_path / "c" / "fj_panda_linear_msac.h").read_text()
    assert "FJ_PANDA_LINEAR_MSAC_ERR_TORQUE_BOUND 10" in header and "lowest joint" in header
    check_cli_error(["codegen", "--controller", "msac", "--out", str(tmp_path / "d")],
                    "--controller and --q go with --urdf", 2, capsys)
    check_cli_error(["codegen", *robot, q, "--out", str(tmp_path / "e")],
                    "--q goes with --controller", 2, capsys)
    assert main(["codegen", *robot, "--controller", "nonadaptive", "--precision", "single",
                 "--out", str(tmp_path / "f")]) == 0
    assert "single precision" in capsys.readouterr().out
    header = (tmp_path / "f" / "fj_panda_linear_nonadaptive.h").read_text()
    assert "in float" in header and "const float qd[7]" in header
    check_cli_error(["codegen", *robot, "--precision", "single", "--out", str(tmp_path / "g")],
                    "--precision single: with --urdf, for the embedded controller", 2, capsys)
    check_cli_error(["c-report", *robot, "--target", "cortex-m4f"],
                    "--target cortex-m4f with --urdf: name the law, --controller LAW", 2,
                    capsys)
    check_cli_error(["c-report", *robot, "--controller", "msac"],
                    "--controller and --q: with --target", 2, capsys)
    check_cli_error(["c-report", *robot, "--settings", "g.toml", "--controller", "msac",
                     "--target", "cortex-m4f"], "--settings: a --urdf robot's controller takes "
                    "its gains by the rule", 2, capsys)


TASK_DRIVER = r"""
#include <stdio.h>
#include "STEM.h"
int main(int argc, char **argv) {
  static STEM_t c;
  double q0[UP_N_JOINTS], x[UP_N_X], pd[3], dpd[3], tau[UP_N_JOINTS], dt;
  int i, k, steps;
  FILE *in = fopen(argv[1], "r");
  (void)argc;
  for (i = 0; i < UP_N_JOINTS; ++i) if (fscanf(in, "%lf", &q0[i]) != 1) return 90;
  if (fscanf(in, "%lf %d", &dt, &steps) != 2) return 91;
  printf("init %d\n", STEM_init(&c, q0));
  for (k = 0; k < steps; ++k) {
    for (i = 0; i < UP_N_X; ++i) if (fscanf(in, "%lf", &x[i]) != 1) return 92;
    for (i = 0; i < 3; ++i) if (fscanf(in, "%lf %lf", &pd[i], &dpd[i]) != 2) return 93;
    printf("step %d", STEM_step(&c, dt, x, pd, dpd, tau));
    for (i = 0; i < UP_N_JOINTS; ++i) printf(" %.17g", tau[i]);
    printf("\n");
  }
  printf("null %d\n", STEM_step(&c, dt, x, NULL, dpd, tau));
  return 0;
}
"""


@pytest.mark.parametrize("law", ["msac", "nonadaptive"])
def test_the_task_space_controller_is_its_kernel_step_for_step(panda, panda_runs, law,
                                                               tmp_path):
    """fjm codegen --urdf ... --controller LAW --space task: the step takes the hand's
    (p_d, ṗ_d), starts its reference model at p(q0) (the start kernel) and equals the
    kernel in Python bit for bit along a second of the Panda's moves."""
    import casadi as ca

    from fjmodel.codegen.spatial_controller import start_kernel
    from fjmodel.control.robot_laws import law_initial_state
    gains = fj.task_gains(panda, law, READY)
    gen = tmp_path / "gen"
    generate_controller(gen, panda, gains)
    stem = controller_stem(panda, gains)
    assert stem == f"fj_panda_linear_task_{law}"
    (tmp_path / "driver.c").write_text(TASK_DRIVER.replace("STEM", stem)
                                       .replace("UP", stem.upper()))
    objs = []
    for src in [gen / f"{stem}_kernel.c", gen / f"{stem}.c", tmp_path / "driver.c"]:
        extra = GENERATED if src.name.endswith("_kernel.c") else ()
        obj = tmp_path / f"{src.stem}.o"
        r = subprocess.run(["gcc", *STRICT_C, *extra, "-O1", f"-I{gen}", "-c", str(src),
                            "-o", str(obj)], capture_output=True, text=True)
        assert r.returncode == 0, r.stderr
        objs.append(str(obj))
    subprocess.run(["gcc", *objs, "-lm", "-o", str(tmp_path / "driver")], check=True)
    moves, run = panda_runs["msac"]
    f = panda.frame_functions("panda_hand_tcp")
    rows = []
    for k in range(len(run.t)):
        qd, dqd = moves.command(run.t[k])
        pd = np.asarray(f["position"](qd, panda.p)).ravel()
        dpd = np.asarray(f["jacobian"](qd, panda.p) @ ca.DM(dqd)).ravel()
        rows.append((np.asarray(run.x[k]), pd, dpd))
    dt = float(run.t[1] - run.t[0])
    text = lambda v: " ".join(repr(float(a)) for a in v)          # noqa: E731
    lines = [text(READY), f"{dt!r} {len(rows)}"] + [
        text(x) + " " + text(np.column_stack([pd, dpd]).ravel()) for x, pd, dpd in rows]
    (tmp_path / "in.txt").write_text("\n".join(lines) + "\n")
    out = subprocess.run([str(tmp_path / "driver"), str(tmp_path / "in.txt")],
                         capture_output=True, text=True, check=True).stdout.splitlines()
    assert out[0] == "init 0"
    kernel = controller_kernel(panda, gains)
    xr = np.asarray(start_kernel(panda, gains)(READY)).ravel()
    np.testing.assert_allclose(xr[:3], f["position"](READY, panda.p).full().ravel())
    z = law_initial_state(panda, gains)
    for k, (x, pd, dpd) in enumerate(rows):
        tau, xr, z = (np.asarray(v).ravel() for v in kernel(x, pd, dpd, xr, z, dt))
        code, *c_tau = out[1 + k].split()[1:]
        assert code == "0" and np.array_equal(np.array(c_tau, dtype=float), tau), k
    assert out[-1] == f"null {STATUS['FJ_ERR_NULL']}"
