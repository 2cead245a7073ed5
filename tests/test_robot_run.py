"""A spatial robot under the joint-space laws (control.joint_space, sim.robot_run): the
elastic Panda along joint waypoints under both laws with gains from the stated rule,
holding at rest exactly, a run that does not reach its target saying so, divergence named,
and fjm simulate --urdf with its one-line refusals."""

import re
from pathlib import Path

import numpy as np
import pytest

import fjmodel as fj
from conftest import check_cli_error
from fjmodel.control.joint_space import (BANDWIDTH_FRACTION, JointNonadaptiveSettings,
                                         joint_gains)
from fjmodel.core.urdf import example_urdf
from fjmodel.sim.diverged import SimulationDiverged
from fjmodel.sim.joint_moves import JointTrajectory, hold, read_joint_trajectory
from fjmodel.sim.robot_run import simulate_robot

ROOT = Path(__file__).resolve().parents[1]
DRIVES = ROOT / "examples" / "robots" / "panda_drives.toml"
MOVES = ROOT / "examples" / "robots" / "panda_moves.toml"
FINGERS = "panda_finger_joint1,panda_finger_joint2"
READY = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]


@pytest.fixture(scope="module")
def panda():
    robot = fj.load_robot(example_urdf("panda"), drives=DRIVES,
                          locked=tuple(FINGERS.split(",")))
    return fj.build_model("linear", robot)


@pytest.mark.parametrize("law", ["nonadaptive", "msac"])
def test_the_panda_follows_its_moves(panda, law):
    moves = read_joint_trajectory(MOVES, 7)
    run = simulate_robot(panda, moves, joint_gains(panda, law, moves.waypoints[0]))
    m = run.metrics()
    assert m["reached"] and m["final_error_rad"] < 1e-3
    assert m["max_error_rad"] < 0.05                       # along 2-s moves of ~0.5 rad
    limits = np.array([d.torque_limit for d in panda.robot.drives])
    assert np.all(np.array(m["peak_torque_Nm"]) < limits)
    assert run.t[-1] == pytest.approx(moves.duration) and np.isfinite(run.x).all()
    if law == "msac":
        assert np.all(run.law_state >= -1e-12) and len(m["final_law_state"]) == 14


@pytest.mark.slow
@pytest.mark.parametrize("prior, worst", [(1.0, 1e-3), (0.7, 0.03)])
def test_slotine_li_on_the_spatial_regressor(panda, prior, worst):
    """With θ̂(0) the robot's base parameters the rigid part is fed forward exactly (errors
    of the torsion only); from 70 % of them θ̂ adapts and the run still reaches."""
    import dataclasses
    moves = read_joint_trajectory(MOVES, 7)
    g = dataclasses.replace(joint_gains(panda, "sli", moves.waypoints[0]), prior=prior)
    run = simulate_robot(panda, moves, g)
    m = run.metrics()
    assert m["reached"] and m["max_error_rad"] < worst
    assert len(m["final_law_state"]) == 48                 # the Panda's base parameters
    if prior == 1.0:
        nonadaptive = simulate_robot(panda, moves, joint_gains(panda, "nonadaptive",
                                                               moves.waypoints[0]))
        assert m["max_error_rad"] < 0.1 * nonadaptive.metrics()["max_error_rad"]


@pytest.mark.parametrize("law", ["nonadaptive", "msac"])
def test_at_rest_it_stays_at_rest(panda, law):
    """The rest state holds gravity through the springs and the law compensates G(q)
    exactly: nothing moves."""
    run = simulate_robot(panda, hold(READY, 0.5), joint_gains(panda, law, READY))
    assert run.metrics()["max_error_rad"] < 1e-9
    assert np.abs(run.x[:, 7:14]).max() < 1e-8


def test_the_gain_rule_is_the_stated_one(panda):
    g = joint_gains(panda, "nonadaptive", READY)
    M = np.diag(panda.mass_matrix(READY)) + [d.gear_ratio ** 2 * d.rotor_inertia
                                             for d in panda.robot.drives]
    wc = g.kd[0] / (2 * M[0])
    np.testing.assert_allclose(g.kp, M * wc ** 2, rtol=1e-12)
    np.testing.assert_allclose(g.kd, 2 * M * wc, rtol=1e-12)
    # the lowest elastic mode of the plant linearized at rest, from its eigenvalues
    from fjmodel.control.joint_space import _lowest_resonance
    assert wc == pytest.approx(BANDWIDTH_FRACTION * _lowest_resonance(panda, READY))
    assert "lowest joint resonance" in g.rule


def test_the_gain_rule_reads_its_constants_from_the_defaults_table(panda):
    """GainRule's keys (gain_rule.*) change the rule when it runs; out of range, one line."""
    base = joint_gains(panda, "msac", READY)
    try:
        fj.set_defaults({"gain_rule.bandwidth_fraction": 0.1, "gain_rule.error_scale_rad": 0.01})
        half = joint_gains(panda, "msac", READY)
    finally:
        fj.reset_defaults()
    assert half.wn == pytest.approx(base.wn / 2, rel=1e-12)
    # Γ_pp = K_p / e0²: K_p falls 4x with ω_c², e0² rises 4x
    np.testing.assert_allclose(half.gamma_pp, np.array(base.gamma_pp) / 16, rtol=1e-12)
    assert "0.1 x the lowest joint resonance" in half.rule and "(0.01 rad)^2" in half.rule
    assert joint_gains(panda, "msac", READY) == base                    # reset
    for bad, message in (({"gain_rule.bandwidth_fraction": 1.5},
                          "defaults.gain_rule.bandwidth_fraction = 1.5 is out of range; "
                          "allowed range (0, 1]"),
                         ({"gain_rule.ceiling_bandwidth": 0.5}, "ceiling_bandwidth = 0.5"),
                         ({"joint_msac.sigma_p": 1.0}, "joint_msac.sigma_p = 1 is out of "
                          "range; allowed range [0, 1)")):
        with pytest.raises(ValueError, match=re.escape(message)):
            fj.set_defaults(bad)


def test_a_run_that_does_not_reach_its_target_says_so(panda):
    far = [0.8, -0.1, 0.5, -1.5, 0.4, 2.2, 0.2]
    soft = JointNonadaptiveSettings((1.0,) * 7, (1.0,) * 7, (1.0,) * 7)
    run = simulate_robot(panda, JointTrajectory((READY, far), (0.5,)), soft)
    m = run.metrics()
    assert not m["reached"] and m["final_error_rad"] > 0.01


@pytest.mark.slow
@pytest.mark.parametrize("integrator", ["compiled", "cvodes"])
def test_divergence_names_the_time_and_the_state(integrator):
    """A link-side stiffness far beyond the springs' (non-collocated, no torque limit)
    drives the torsion up: stopped, the time and the state named (the compiled
    integrator at the first accepted step beyond the rate bound)."""
    from fjmodel.core.chain import Drive
    robot = fj.load_robot(example_urdf("ur5")).with_drives((Drive(100.0, 1e-4, 100.0),) * 6)
    model = fj.build_model("linear", robot)
    q0 = [0.0, -1.0, 1.0, 0.0, 0.5, 0.0]
    wild = JointNonadaptiveSettings((1e5,) * 6, (0.0,) * 6, (0.0,) * 6)
    with pytest.raises(SimulationDiverged) as err:
        simulate_robot(model, JointTrajectory((q0, [0.3] * 6), (1.0,)), wild,
                       integrator=integrator)
    assert "diverged at t =" in str(err.value) and err.value.state.shape == (24,)
    assert 0 < err.value.t < 1.0


PICK_PLACE = ROOT / "examples" / "robots" / "panda_pick_place.toml"


@pytest.mark.slow
def test_the_compiled_run_is_cvodes_run(panda):
    """The compiled closed loop (Dormand–Prince in C) and cvodes on the same 10-s
    pick-and-place under MSAC: the joints within 1e-7 rad, the tip within 1e-7 m of
    each other at their default tolerances."""
    moves = read_joint_trajectory(PICK_PLACE, 7)
    g = joint_gains(panda, "msac", moves.start)
    a = simulate_robot(panda, moves, g)
    b = simulate_robot(panda, moves, g, integrator="cvodes")
    assert np.array_equal(a.t, b.t)
    assert np.abs(a.x[:, :7] - b.x[:, :7]).max() < 1e-7
    assert np.abs(a.tip_error_m() - b.tip_error_m()).max() < 1e-7
    assert np.abs(a.tau - b.tau).max() < 1e-3


@pytest.mark.slow
def test_msac_ceilings_keep_the_pick_and_place_bounded(panda):
    """Behind the paper's second-order reference model (0.07 rad of lag on the
    pick-and-place) MSAC's gains Γ e² grow past the joints' resonance without the
    ceilings (the paper's law) and the torques leave the drives' limits by orders of
    magnitude; with the rule's ceilings (2.25 K_p, 1.5 K_d) the run stays within them and
    reaches its target; the rule's feedforward reference keeps the errors (and the
    gains) small in the first place."""
    import dataclasses
    moves = read_joint_trajectory(PICK_PLACE, 7)
    rule = joint_gains(panda, "msac", moves.start)
    limits = np.array([d.torque_limit for d in panda.robot.drives])
    lagging = dataclasses.replace(rule, form="second_order")
    for g, worst in ((rule, 0.01), (lagging, 0.1)):
        m = simulate_robot(panda, moves, g).metrics()
        assert m["reached"] and np.all(np.array(m["peak_torque_Nm"]) < limits)
        assert m["max_error_rad"] < worst
    paper = dataclasses.replace(lagging, kp_max=(), kd_max=())
    wild = simulate_robot(panda, moves, paper, t_end=1.5).metrics()
    assert np.max(np.array(wild["peak_torque_Nm"]) / limits) > 100


def test_bad_input_is_one_line(panda, tmp_path):
    with pytest.raises(ValueError, match="has 6 joint angles per waypoint; panda has 7"):
        simulate_robot(panda, hold([0.0] * 6, 1.0), joint_gains(panda, "msac", READY))
    with pytest.raises(ValueError, match="unknown joint-space law 'pid'"):
        joint_gains(panda, "pid", READY)
    f = tmp_path / "moves.toml"
    f.write_text("[[waypoints]]\nq = [0.0, 0.0]\ndwell = 1.0\n")
    with pytest.raises(ValueError, match=r"waypoints\[0\].q: expected 7 finite numbers"):
        read_joint_trajectory(f, 7)
    f.write_text("[[waypoints]]\nq = [0.0]\n[[waypoints]]\nq = [1.0]\n")
    with pytest.raises(ValueError, match=r"waypoints\[1\]: missing key 'duration'"):
        read_joint_trajectory(f)
    with pytest.raises(ValueError, match=r"durations\[0\] = -1 is out of range"):
        JointTrajectory(((0.0,), (1.0,)), (-1.0,))


@pytest.mark.slow
def test_fjm_simulate_urdf(capsys, tmp_path):
    import json

    from fjmodel.cli import main
    robot = ["--urdf", str(example_urdf("panda")), "--drives", str(DRIVES), "--lock", FINGERS]
    out = tmp_path / "run.csv"
    assert main(["simulate", "--model", "linear", "--controller", "nonadaptive", *robot,
                 "--trajectory", str(MOVES), "--out", str(out), "--json"]) == 0
    r = json.loads(capsys.readouterr().out)
    assert r["metrics"]["reached"] and "lowest joint resonance" in r["settings"]["rule"]
    header = out.read_text().splitlines()[0].split(",")
    assert header[:2] == ["t", "q1"] and "tau7" in header and "qd7" in header
    assert main(["simulate", "--model", "linear", "--controller", "msac", *robot,
                 "--trajectory", str(MOVES), "--t-end", "1.0"]) == 0
    text = capsys.readouterr().out
    assert "gains by the rule" in text and "did not reach it" in text
    check_cli_error(["simulate", "--model", "linear", "--controller", "msac", *robot,
                     "--trajectory", str(MOVES), "--elbow", "up"],
                    "--elbow is the planar closed loop's", 2, capsys)
    check_cli_error(["simulate", "--model", "linear", "--controller", "msac", *robot],
                    "give --trajectory MOVES.toml", 2, capsys)
    check_cli_error(["simulate", "--model", "linear", "--controller", "toy", *robot,
                     "--trajectory", str(MOVES)], "invalid choice: 'toy'", 2, capsys)


def test_task_space_paths_lie_on_their_lines_and_circles(panda):
    from fjmodel.sim.task_paths import task_circle, task_line
    frame = panda.robot.task_frame
    p0 = panda.frame_position(READY, frame)
    d = np.array([0.0, 0.2, -0.1])
    line = task_line(panda, READY, p0 + d, 2.0)
    P = np.array([panda.frame_position(q, frame) for q in line.q]) - p0
    u = d / np.linalg.norm(d)
    assert np.abs(P - np.outer(P @ u, u)).max() < 1e-9             # on the line
    assert np.abs(P[-1] - d).max() < 1e-9 and np.abs(line.dq[-1]).max() < 1e-9
    # the rates are the Jacobian's: J q̇ = ṗ at every sample
    for q, dq, t in list(zip(line.q, line.dq, line.t))[::10]:
        tau = t / 2.0
        ds = 30 * tau ** 2 * (1 - tau) ** 2 / 2.0
        np.testing.assert_allclose(panda.frame_jacobian(q, frame) @ dq, d * ds, atol=1e-6)
    circle = task_circle(panda, READY, p0 + [0.0, 0.1, 0.0], [1.0, 0.0, 0.0], 3.0)
    C = np.array([panda.frame_position(q, frame) for q in circle.q])
    r = np.linalg.norm((C - p0 - [0.0, 0.1, 0.0])[:, 1:], axis=1)
    assert np.abs(r - 0.1).max() < 1e-9 and np.abs(C[:, 0] - p0[0]).max() < 1e-9


def test_a_point_out_of_reach_is_one_line(panda):
    from fjmodel.sim.task_paths import inverse_kinematics, task_line
    with pytest.raises(ValueError, match=r"the point \(3, 0, 0.5\) m is out of reach of "
                       r"\w+: the closest it gets is [\d.]+ m away"):
        inverse_kinematics(panda, [3.0, 0.0, 0.5], READY)
    with pytest.raises(ValueError, match="out of reach"):
        task_line(panda, READY, [0.0, 0.0, 3.0], 1.0)


@pytest.mark.slow
def test_the_tip_follows_a_task_space_line(panda):
    from fjmodel.sim.task_paths import task_line
    p0 = panda.frame_position(READY, panda.robot.task_frame)
    line = task_line(panda, READY, p0 + [0.0, 0.2, -0.1], 2.0)
    run = simulate_robot(panda, line, joint_gains(panda, "nonadaptive", READY))
    assert run.tip_error_m().max() < 5e-3 and run.metrics()["reached"]


@pytest.mark.parametrize("law", ["nonadaptive", "msac", "sli"])
def test_the_closed_loop_linearized_at_rest(panda, law):
    """At rest in READY the closed loop is at equilibrium (residual ~0) and stable under
    each law with the rule's gains; the plant's lowest elastic mode is the rule's
    resonance (damped slightly by the joints' damping); Slotine–Li's adaptation leaves
    marginal poles."""
    from fjmodel.control.joint_space import _lowest_resonance
    from fjmodel.sim.robot_stability import linearize_robot
    g = joint_gains(panda, law, READY)
    ref = joint_gains(panda, "nonadaptive", READY)
    frozen = [*ref.kp, *ref.kd] if law == "msac" else None
    lin = linearize_robot(panda, g, READY, frozen)
    s = lin.summary()
    assert s["equilibrium_residual"] < 1e-9 and s["stable"], s
    assert s["lowest_joint_resonance_rad_s"] == _lowest_resonance(panda, READY)
    assert (s["marginal_poles"] > 0) == (law == "sli")
    if law == "msac":       # with K_I = 0 at rest MSAC has no stiffness: not stable
        assert not linearize_robot(panda, g, READY).summary()["stable"]
    ss = lin.to_control()
    assert ss.nstates == lin.A.shape[0] and ss.ninputs == 7 and ss.noutputs == 7


@pytest.mark.slow
def test_fjm_stability_urdf(capsys):
    import json

    from fjmodel.cli import main
    robot = ["--urdf", str(example_urdf("panda")), "--drives", str(DRIVES), "--lock", FINGERS]
    q = "--q=" + ",".join(map(str, READY))
    assert main(["stability", "--model", "linear", *robot, "--controller", "msac", q,
                 "--json"]) == 0
    s = json.loads(capsys.readouterr().out)
    assert s["stable"] and s["closed_loop_max_real"] < 0 and "rule" in s
    check_cli_error(["stability", "--model", "linear", *robot, "--controller", "msac",
                     "--kp", "1:2:2"], "--kp is the planar map's", 2, capsys)
    check_cli_error(["stability", "--model", "linear", *robot], "give --controller", 2,
                    capsys)
    check_cli_error(["stability", "--model", "linear", "--controller", "msac"],
                    "--controller, --q, --space and --frame go with --urdf", 2, capsys)


def _bad_inputs(panda):
    from fjmodel.control.joint_space import JointMsacSettings, JointSliSettings
    from fjmodel.sim.robot_stability import linearize_robot
    from fjmodel.sim.task_paths import task_circle, task_line
    g = joint_gains(panda, "nonadaptive", READY)
    moves = hold(READY, 1.0)
    p0 = panda.frame_position(READY, panda.robot.task_frame)
    seven = (1.0,) * 7
    return [
        (lambda: simulate_robot(panda, moves, g, dt_out=0.0), "dt_out = 0 is out of range"),
        (lambda: simulate_robot(panda, moves, g, rtol=0.0), "rtol = 0 is out of range"),
        (lambda: simulate_robot(panda, moves, g, t_end=2.0), "t_end = 2 is out of range"),
        (lambda: simulate_robot(panda, [READY], g), "trajectory must be a JointTrajectory"),
        (lambda: JointNonadaptiveSettings((-1.0,) * 7, seven, seven), "kp[0] = -1 is out of range"),
        (lambda: JointNonadaptiveSettings(seven, seven, seven, gc=2.0), "gc = 2 is out of range"),
        (lambda: JointNonadaptiveSettings(seven, (1.0,) * 6, seven), "kd: expected 7 finite"),
        (lambda: JointMsacSettings(seven, seven, seven, seven, seven, wn=0.0), "wn = 0 is out"),
        (lambda: JointSliSettings(seven, seven, seven, prior=-1.0), "prior = -1 is out of range"),
        (lambda: JointTrajectory((READY,), ()), "one waypoint needs a dwell > 0"),
        (lambda: JointTrajectory((READY, READY), (1.0,), (0.0, -1.0)), "dwells[1] = -1"),
        (lambda: task_line(panda, READY, p0, 0.0), "duration = 0 is out of range"),
        (lambda: task_line(panda, READY, p0, 1.0, dt=0.0), "dt = 0 is out of range"),
        (lambda: task_line(panda, READY, [0.0, 0.0], 1.0), "end: expected 3 finite"),
        (lambda: task_circle(panda, READY, p0, [0.0, 0.0, 0.0], 1.0), "axis must not be zero"),
        (lambda: task_circle(panda, READY, p0, [1.0, 0.0, 0.0], 1.0), "radius 0"),
        (lambda: linearize_robot(fj.build_model("rigid", panda.robot), g, READY),
         "a flexible model of a robot"),
        (lambda: linearize_robot(panda, joint_gains(panda, "msac", READY), READY, [0.0] * 3),
         "frozen_law_state: expected 14 finite"),
        (lambda: simulate_robot(panda, moves, g, integrator="rk4"),
         "integrator 'rk4': allowed compiled, cvodes"),
        (lambda: simulate_robot(panda, moves, g, plant=[1.0, 2.0]),
         "simulate_robot: plant: expected 213 numbers"),
        (lambda: panda.rest_state(READY, [float("nan")] * 213), "rest_state: p: expected 213"),
        (lambda: JointMsacSettings(seven, seven, seven, seven, seven, wn=1.0, kp_max=(1.0,) * 6),
         "kp_max: expected 7 finite"),
        (lambda: JointMsacSettings(seven, seven, seven, seven, seven, wn=1.0, kd_max=(-1.0,) * 7),
         "kd_max[0] = -1 is out of range"),
        (lambda: JointMsacSettings(seven, seven, seven, seven, seven, wn=1.0, form="printed"),
         "JointMsacSettings.form = 'printed'"),
        (lambda: JointMsacSettings(seven, seven, seven, seven, seven, wn=1.0, form="square"),
         "unknown reference form 'square'"),
    ]


def test_each_bad_value_is_one_line(panda):
    for make, message in _bad_inputs(panda):
        with pytest.raises(ValueError) as err:
            make()
        assert message in str(err.value) and "\n" not in str(err.value), (message, err.value)


@pytest.mark.slow
def test_the_joint_law_options_refuse_bad_values(capsys, tmp_path):
    robot = ["--urdf", str(example_urdf("panda")), "--drives", str(DRIVES), "--lock", FINGERS]
    check_cli_error(["codegen", *robot, "--controller", "msac", "--q=0,0", "--out",
                     str(tmp_path / "c")], "q0: expected 7 finite numbers", 2, capsys)
    check_cli_error(["stability", "--model", "linear", *robot, "--controller", "sli",
                     "--q=0,0,0"], "q0: expected 7 finite numbers", 2, capsys)
    check_cli_error(["simulate", "--model", "linear", "--controller", "nonadaptive", *robot,
                     "--trajectory", str(MOVES), "--wn", "5"],
                    "--wn and --xi set MSAC's reference model", 2, capsys)
    check_cli_error(["simulate", "--model", "linear", "--controller", "msac", *robot,
                     "--trajectory", str(MOVES), "--dt-out", "0"], "dt_out = 0 is out of range",
                    2, capsys)
    check_cli_error(["simulate", "--model", "linear", "--controller", "msac", *robot,
                     "--trajectory", str(MOVES), "--integrator", "rk4"],
                    "--integrator rk4: a --urdf robot's run takes compiled, cvodes", 2, capsys)
