"""The task-space laws of a spatial robot (control.task_space): the Panda's hand along a
straight line and through the pick-and-place under the transpose-Jacobian nonadaptive
law and MSAC, at rest exactly, the gains by the stated rule, the null-space term only
dissipating, and the one-line refusals."""

from pathlib import Path

import casadi as ca
import numpy as np
import pytest

import fjmodel as fj
from conftest import check_cli_error
from fjmodel.control.joint_space import BANDWIDTH_FRACTION, _lowest_resonance
from fjmodel.control.task_space import task_gains, task_law
from fjmodel.core.urdf import example_urdf
from fjmodel.sim.joint_moves import hold, read_joint_trajectory
from fjmodel.sim.robot_run import simulate_robot

ROOT = Path(__file__).resolve().parents[1]
DRIVES = ROOT / "examples" / "robots" / "panda_drives.toml"
PICK_PLACE = ROOT / "examples" / "robots" / "panda_pick_place.toml"
FINGERS = ("panda_finger_joint1", "panda_finger_joint2")
READY = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])


@pytest.fixture(scope="module")
def panda():
    robot = fj.load_robot(example_urdf("panda"), drives=DRIVES, locked=FINGERS)
    return fj.build_model("linear", robot)


@pytest.mark.parametrize("law, worst_mm", [("nonadaptive", 2.0), ("msac", 6.0)])
def test_the_hand_follows_a_line_in_task_space(panda, law, worst_mm):
    """22 cm in 2 s: the hand TCP within a few mm of the line, on its end at the end,
    the torques within the drives' limits."""
    p0 = panda.frame_position(READY, "panda_hand_tcp")
    line = fj.task_line(panda, READY, p0 + [0.0, 0.2, -0.1], 2.0)
    g = task_gains(panda, law, READY)
    run = simulate_robot(panda, line, g)
    m = run.metrics()
    assert m["max_tip_error_m"] < worst_mm * 1e-3
    assert m["final_tip_error_m"] < 2e-3
    limits = np.array([d.torque_limit for d in panda.robot.drives])
    assert np.all(np.array(m["peak_torque_Nm"]) < limits)


@pytest.mark.slow
@pytest.mark.parametrize("law", ["nonadaptive", "msac"])
def test_the_pick_and_place_in_task_space(panda, law):
    """The hand reaches the last waypoint's position (the task law leaves the four
    redundant directions free: the joints may settle elsewhere, the metric says which)."""
    moves = read_joint_trajectory(PICK_PLACE, 7)
    m = simulate_robot(panda, moves, task_gains(panda, law, moves.start)).metrics()
    assert m["reached"] and m["final_tip_error_m"] < 1e-3
    assert m["max_tip_error_m"] < 0.01


@pytest.mark.parametrize("law", ["nonadaptive", "msac"])
def test_at_rest_it_stays_at_rest(panda, law):
    run = simulate_robot(panda, hold(READY, 0.5), task_gains(panda, law, READY))
    assert np.abs(run.x[:, :7] - READY).max() < 1e-9
    assert run.metrics()["max_tip_error_m"] < 1e-9


def test_the_gain_rule_is_the_stated_one(panda):
    g = task_gains(panda, "nonadaptive", READY)
    Jm = np.asarray(panda.mass_matrix(READY)) + np.diag(
        [d.gear_ratio ** 2 * d.rotor_inertia for d in panda.robot.drives])
    J = np.asarray(panda.frame_jacobian(READY, "panda_hand_tcp"))
    lam = np.diag(np.linalg.inv(J @ np.linalg.solve(Jm, J.T)))
    wc = BANDWIDTH_FRACTION * _lowest_resonance(panda, READY)
    np.testing.assert_allclose(g.kp, lam * wc ** 2, rtol=1e-12)
    np.testing.assert_allclose(g.kd, 2 * lam * wc, rtol=1e-12)
    assert g.kn == pytest.approx(2 * wc * np.diag(Jm).min())
    msac = task_gains(panda, "msac", READY)
    np.testing.assert_allclose(msac.kp_max, 2.25 * np.array(g.kp), rtol=1e-12)
    assert "Lambda_ii" in g.rule and msac.form.value == "feedforward"


def test_the_null_space_term_only_dissipates(panda):
    """With zero task error and no gravity term, the law's power on the motors is
    −K_n q̇_mᵀ (I − J⁺J) q̇_m ≤ 0 and it exerts no force on the frame (J J⁺ = I)."""
    import dataclasses
    g = dataclasses.replace(task_gains(panda, "nonadaptive", READY), gc=0.0,
                            kv=(0.0,) * 7)
    n = 7
    x, qd, dqd, ddqd = (ca.SX.sym(s, k) for s, k in (("x", 28), ("qd", 7), ("dqd", 7),
                                                      ("ddqd", 7)))
    law = task_law(panda, g, x, qd, dqd, ddqd, ca.SX.zeros(6), ca.SX.zeros(0))
    f = ca.Function("tau", [x, qd, dqd, ddqd], [law.tau])
    rng = np.random.default_rng(2)
    J = ca.Function("J", [x], [panda.frame_functions("panda_hand_tcp")["jacobian"](
        x[:n], panda.p)])
    for _ in range(20):
        q = READY + rng.uniform(-0.3, 0.3, 7)
        vm = rng.uniform(-1, 1, 7)
        X = np.r_[q, np.zeros(7), q, vm]
        tau = np.asarray(f(X, q, np.zeros(7), np.zeros(7))).ravel()   # no task error
        assert tau @ vm <= 1e-12
        Jq = np.asarray(J(X))
        assert np.abs(np.linalg.pinv(Jq.T) @ tau).max() < 1e-9      # no force on the frame


def test_bad_task_input_is_one_line(panda, capsys):
    for make, message in [
            (lambda: task_gains(panda, "sli", READY), "unknown task-space law 'sli'"),
            (lambda: task_gains(panda, "msac", READY, "nope"), "frame 'nope'"),
            (lambda: task_gains(panda, "msac", READY[:3]), "q0: expected 7"),
            (lambda: fj.TaskNonadaptiveSettings((1.0,) * 2, (1.0,) * 3, (0.0,) * 7, "x"),
             "kp: expected 3"),
            (lambda: fj.TaskMsacSettings(*((1.0,) * 3,) * 4, (0.0,) * 7, "x", wn=-1.0),
             "wn = -1 is out of range"),
            (lambda: fj.TaskMsacSettings(*((1.0,) * 3,) * 4, (0.0,) * 7, "x", wn=1.0,
                                      form="printed"), "form = 'printed'")]:
        with pytest.raises(ValueError) as err:
            make()
        assert message in str(err.value) and "\n" not in str(err.value), (message, err.value)
    robot = ["--urdf", str(example_urdf("panda")), "--drives", str(DRIVES), "--lock",
             ",".join(FINGERS)]
    check_cli_error(["simulate", "--model", "linear", *robot, "--controller", "sli",
                     "--space", "task", "--trajectory", str(PICK_PLACE)],
                    "give --controller nonadaptive, msac (the task-space laws)", 2, capsys)
    check_cli_error(["simulate", "--model", "linear", "--controller", "msac", "--space",
                     "task"], "--space goes with --urdf", 2, capsys)
    check_cli_error(["simulate", "--model", "linear", *robot, "--controller", "msac",
                     "--frame", "panda_link7", "--trajectory", str(PICK_PLACE)],
                    "--frame goes with --space task", 2, capsys)
    check_cli_error(["codegen", *robot, "--space", "task", "--out", "/nonexistent/x"],
                    "--space and --frame go with --controller", 2, capsys)
    check_cli_error(["codegen", "--space", "task", "--out", "/nonexistent/x"],
                    "--space and --frame go with --urdf and --controller", 2, capsys)
    check_cli_error(["c-report", *robot, "--controller", "sli", "--space", "task",
                     "--target", "cortex-m4f"],
                    "give --controller nonadaptive, msac (the task-space laws)", 2, capsys)


@pytest.mark.slow
def test_fjm_simulate_in_task_space(capsys):
    import json

    from fjmodel.cli import main
    robot = ["--urdf", str(example_urdf("panda")), "--drives", str(DRIVES), "--lock",
             ",".join(FINGERS)]
    assert main(["simulate", "--model", "linear", *robot, "--controller", "msac", "--space",
                 "task", "--trajectory", str(PICK_PLACE), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["settings"]["space"] == "task" and out["metrics"]["reached"]
    assert out["metrics"]["max_tip_error_m"] < 0.01


def test_a_sampled_paths_command_is_smooth_at_its_samples(panda):
    """The command at a segment's end is the path's sample, rates and accelerations
    included (the clip's derivative once gave q̇_d = 0 there: a torque spike of 13 N·m at
    every sample of the task line under the joint-space law)."""
    from fjmodel.sim.joint_moves import segment_command
    p0 = panda.frame_position(READY, "panda_hand_tcp")
    line = fj.task_line(panda, READY, p0 + [0.0, 0.2, -0.1], 2.0)
    t0, t1, c = line.segments()[40]
    t = ca.SX.sym("t")
    f = ca.Function("cmd", [t], list(segment_command(ca.DM(c), 7, t0, t1 - t0, t)))
    for when, k in ((t1, 41), (t0, 40)):
        q, dq, ddq = (np.asarray(v).ravel() for v in f(when))
        np.testing.assert_allclose(q, line.q[k], atol=1e-12)
        np.testing.assert_allclose(dq, line.dq[k], atol=1e-9)
        np.testing.assert_allclose(ddq, line.ddq[k], atol=1e-7)
    run = simulate_robot(panda, line, fj.joint_gains(panda, "nonadaptive", READY),
                         dt_out=0.005)
    jump = np.abs(np.diff(run.tau, axis=0)).max()
    assert jump < 0.5                                  # N·m between 5-ms samples


@pytest.mark.slow
def test_fjm_stability_in_task_space(capsys):
    """The closed loop under the task-space laws linearized at rest: stable, its four
    marginal poles the self-motion a position-only law leaves free (7 joints, 3 axes)."""
    import json

    from fjmodel.cli import main
    robot = ["--urdf", str(example_urdf("panda")), "--drives", str(DRIVES), "--lock",
             ",".join(FINGERS)]
    q = "--q=" + ",".join(map(str, READY))
    for law in ("nonadaptive", "msac"):
        assert main(["stability", "--model", "linear", *robot, "--controller", law,
                     "--space", "task", q, "--json"]) == 0
        s = json.loads(capsys.readouterr().out)
        assert s["stable"] and s["marginal_poles"] == 4 and s["closed_loop_max_real"] < 0
    check_cli_error(["stability", "--model", "linear", "--space", "task"],
                    "--controller, --q, --space and --frame go with --urdf", 2, capsys)
