"""The closed-loop FMU of a URDF robot (codegen.robot_fmu, fjm fmu --urdf): valid FMI 2.0,
simulated in FMPy in Co-Simulation and Model Exchange along the Panda's pick-and-place
equal to simulate_robot, a drive's stiffness changed in the tool the robot with that
stiffness, and the CLI's one-line refusals."""

from pathlib import Path

import numpy as np
import pytest

fmpy = pytest.importorskip("fmpy")
from fmpy import simulate_fmu  # noqa: E402
from fmpy.validation import validate_fmu  # noqa: E402

import fjmodel as fj  # noqa: E402
from conftest import check_cli_error  # noqa: E402
from fjmodel.cli import main  # noqa: E402
from fjmodel.core.spatial import parameter_names  # noqa: E402
from fjmodel.core.urdf import example_urdf  # noqa: E402
from fjmodel.sim.joint_moves import read_joint_trajectory  # noqa: E402
from fjmodel.sim.robot_run import simulate_robot  # noqa: E402

pytestmark = pytest.mark.slow
ROOT = Path(__file__).resolve().parents[1]
DRIVES = ROOT / "examples" / "robots" / "panda_drives.toml"
MOVES = ROOT / "examples" / "robots" / "panda_pick_place.toml"
FINGERS = ["panda_finger_joint1", "panda_finger_joint2"]
ROBOT = ["--urdf", str(example_urdf("panda")), "--drives", str(DRIVES), "--lock",
         ",".join(FINGERS)]
TIP = ["tip_x", "tip_y", "tip_z"]


@pytest.fixture(scope="module")
def panda_fmu(tmp_path_factory):
    out = tmp_path_factory.mktemp("fmu")
    assert main(["fmu", *ROBOT, "--model", "linear", "--controller", "msac", "--trajectory",
                 str(MOVES), "--out", str(out)]) == 0
    robot = fj.load_robot(example_urdf("panda"), drives=DRIVES, locked=tuple(FINGERS))
    model = fj.build_model("linear", robot)
    moves = read_joint_trajectory(MOVES, 7)
    return out / "fjm_panda_linear_joint_msac.fmu", model, moves


def _tip(model, run):
    f = model.frame_functions(model.robot.task_frame)["position"].map(len(run.t))
    return np.asarray(f(run.x[:, :7].T, np.tile(model.p[:, None], (1, len(run.t))))).T


def test_the_robot_fmu_is_valid(panda_fmu):
    path, _, _ = panda_fmu
    assert validate_fmu(str(path)) == []


@pytest.mark.parametrize("fmi_type, tol", [("CoSimulation", 1e-7), ("ModelExchange", 1e-6)])
def test_the_fmu_in_fmpy_is_simulate_robot(panda_fmu, fmi_type, tol):
    """The hand along the 10-s pick-and-place: the FMU (RK4 at 1 ms in CS; FMPy's CVode
    at rtol 1e-8 in ME) within ``tol`` m of fjm's compiled run at every 10-ms sample."""
    path, model, moves = panda_fmu
    run = simulate_robot(model, moves, fj.joint_gains(model, "msac", moves.start))
    extra = {"solver": "CVode", "relative_tolerance": 1e-8} if fmi_type == "ModelExchange" \
        else {}
    r = simulate_fmu(str(path), fmi_type=fmi_type, stop_time=moves.duration,
                     output_interval=0.01, output=TIP + ["tau[1]"], **extra)
    got = np.column_stack([np.interp(run.t, r["time"], r[k]) for k in TIP])
    worst = np.abs(got - _tip(model, run)).max()
    print(f"{fmi_type}: the FMU's tip within {worst:.1e} m of simulate_robot")
    assert worst < tol
    assert np.abs(np.interp(run.t, r["time"], r["tau[1]"]) - run.tau[:, 1]).max() < 1e-2


def test_a_stiffness_changed_in_the_tool_is_the_robot_with_it(panda_fmu):
    path, model, moves = panda_fmu
    names = parameter_names(model.robot)
    P = np.array(model.p)
    P[names.index("k_2")] = 4000.0
    g = fj.joint_gains(model, "msac", moves.start)
    run = simulate_robot(model, moves, g, plant=P, t_end=3.0)
    r = simulate_fmu(str(path), stop_time=3.0, output_interval=0.01, output=TIP,
                     start_values={"k_2": 4000.0})
    got = np.column_stack([np.interp(run.t, r["time"], r[k]) for k in TIP])
    assert np.abs(got - _tip(model, run)).max() < 1e-7
    nominal = simulate_robot(model, moves, g, t_end=3.0)
    assert np.abs(_tip(model, nominal) - _tip(model, run)).max() > 1e-6   # it mattered


def test_fjm_fmu_urdf_refuses_in_one_line(capsys, tmp_path):
    check_cli_error(["fmu", *ROBOT, "--model", "linear", "--out", str(tmp_path)],
                    "--urdf: give --trajectory MOVES.toml", 2, capsys)
    check_cli_error(["fmu", *ROBOT, "--model", "linear", "--kind", "plant", "--trajectory",
                     str(MOVES), "--out", str(tmp_path)],
                    "--kind: a --urdf robot's FMU is its closed loop", 2, capsys)
    check_cli_error(["fmu", "--trajectory", str(MOVES), "--out", str(tmp_path)],
                    "--trajectory goes with --urdf", 2, capsys)
    check_cli_error(["fmu", "--controller", "sli", "--out", str(tmp_path)],
                    "Slotine-Li's FMU is a --urdf robot's", 2, capsys)


def test_write_robot_fmu_refuses_in_one_line(panda_fmu, tmp_path):
    from fjmodel.codegen.robot_fmu import write_robot_fmu
    _, model, moves = panda_fmu
    g = fj.joint_gains(model, "msac", moves.start)
    for make, says in [
            (lambda: write_robot_fmu(tmp_path / "x.zip", model, g, moves), "ends in .fmu"),
            (lambda: write_robot_fmu(tmp_path / "x.fmu", fj.build_model("rigid", model.robot),
                                     g, moves), "its flexible-joint model")]:
        with pytest.raises(ValueError) as err:
            make()
        assert says in str(err.value) and "\n" not in str(err.value)
