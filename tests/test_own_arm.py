"""Your own arm: parameter files, n-link laws, rest states, inverse kinematics, initial
states, smooth and sampled trajectories, stop metrics, gains files."""

from pathlib import Path

import numpy as np
import pytest

import fjmodel as fj
from fjmodel.control.composite import controller_symbols, null_space_term
from fjmodel.control.law import Controller
from fjmodel.core.kinematics import Elbow, Kinematics, inverse_kinematics
from fjmodel.core.param_files import load_parameters, parameters_to_toml, save_parameters
from fjmodel.sim.metrics import settling_times, stop_overshoots
from fjmodel.sim.moves import point_to_point, read_path_csv, read_trajectory, sampled_path
from fjmodel.testing import random_parameters

#: the C builds, the wheel, the FMUs and the long runs: make test, not make test-fast
pytestmark = pytest.mark.slow

ROOT = Path(__file__).resolve().parents[1]
ARMS = ROOT / "examples" / "arms"
VERTICAL = ARMS / "vertical_3link.toml"


@pytest.fixture(scope="module")
def vertical():
    return load_parameters(VERTICAL)


# --- parameter files -------------------------------------------------------------------

def test_the_paper_file_is_the_paper_preset():
    assert load_parameters(ARMS / "paper_2link.toml") == fj.paper_parameters()


def test_save_and_load_round_trip(tmp_path, rng):
    for n in (1, 2, 3, 5):
        p = random_parameters(rng, n)
        f = save_parameters(p, tmp_path / f"arm{n}.toml", name=f"random {n}")
        assert load_parameters(f) == p           # floats written exactly (repr)


def test_the_vertical_arm(vertical):
    assert vertical.n_links == 3 and vertical.gravity == 9.81
    assert [lk.length for lk in vertical.links] == [0.6, 0.45, 0.3]
    assert vertical.links[0].com == 0.3 and vertical.links[0].inertia == pytest.approx(0.09)
    assert vertical.rotors[2].gear_ratio == 80.0 and vertical.rotors[0].torque_limit == 120.0
    m = fj.build_model("nonlinear", vertical)
    assert m.rotor_coupling is fj.RotorCoupling.ENERGY           # physical by default
    assert set(m.symbolic.features.names()) == {"gravity", "gears", "joint_damping",
                                                "motor_friction", "torque_limits"}


_GOOD = """gravity = 9.81
[[links]]
length = 0.5
mass = 1.0
[[joints]]
stiffness = 100.0
rotor_inertia = 0.001
"""


@pytest.mark.parametrize("change, message", [
    (lambda t: t.replace("mass = 1.0", "mass = 1.0\ncolour = 3"),
     "links[0]: unknown key 'colour'; allowed keys: com, inertia, length, mass"),
    (lambda t: t.replace("mass = 1.0\n", ""), "links[0]: missing key 'mass' (allowed range (0, 1e+06] kg)"),
    (lambda t: t.replace("mass = 1.0", 'mass = "heavy"'), "mass = 'heavy' is a str, not a number"),
    (lambda t: t.replace("mass = 1.0", "mass = -1.0"), "mass = -1.0 is out of range; allowed range (0, 1e+06] kg"),
    (lambda t: t.replace("mass = 1.0", "mass = true"), "mass = True is a bool, not a number"),
    (lambda t: t.replace("stiffness = 100.0", "stiffness = 0.0"), "joints[0]: stiffness = 0.0 is out of range"),
    (lambda t: t.replace("gravity = 9.81", "gravity = 1e9"), "gravity = 1000000000.0 is out of range; allowed range [0, 100] m/s²"),
    (lambda t: t + "[[joints]]\nstiffness = 1.0\nrotor_inertia = 1.0\n", "1 [[links]] but 2 [[joints]]"),
    (lambda t: t.replace("mass = 1.0", "mass = 1.0\ncom = 0.7"), "links[0]: Link.com = 0.7 is out of range; allowed: <= Link.length"),
    (lambda t: t + "[joints.friction]\ngamma9 = 1.0\n", "joints[0].friction: unknown key 'gamma9'"),
    (lambda t: t.replace("gravity", "gravit"), "unknown key 'gravit'"),
    (lambda t: t.replace("[[links]]", "[links]"), "links: expected an array of tables [[links]]"),
    (lambda t: "schema = 2\n" + t, "schema = 2; this version of fjmodel reads schema 1"),
    (lambda t: t.replace("= 0.5", "= "), "not valid TOML"),
])
def test_a_bad_file_is_one_line_naming_file_and_key(tmp_path, change, message):
    f = tmp_path / "arm.toml"
    f.write_text(change(_GOOD))
    with pytest.raises(ValueError) as err:
        load_parameters(f)
    text = str(err.value)
    assert text.startswith(str(f)) and message in text and "\n" not in text


def test_a_missing_file_is_an_os_error(tmp_path):
    with pytest.raises(OSError):
        load_parameters(tmp_path / "nope.toml")


def test_the_toml_writer_keeps_inf_and_neutral_tables():
    text = parameters_to_toml(fj.paper_parameters())
    assert "torque_limit = inf" in text and "[joints.motor_friction]" not in text


# --- the laws on a redundant arm, gravity, saturation --------------------------------

def test_null_space_damping_is_passive_and_leaves_the_task(rng, vertical):
    import casadi as ca
    s = controller_symbols(3)
    kin = fj.Kinematics(vertical)
    tn = ca.Function("tn", [s.x, s.p], [null_space_term(s, ca.jacobian(
        kin.functions["fj_forward_kinematics"](s.q, s.p), s.q), 2.0)])
    p = vertical.pack()
    for _ in range(20):
        x = rng.uniform(-1, 1, 12)
        tau = np.asarray(tn(x, p)).ravel()
        J = kin.jacobian(x[:3])
        np.testing.assert_allclose(J @ tau, 0, atol=1e-12)        # no task-space force
        assert x[9:] @ tau <= 1e-14                               # power −K_n |P q̇_m|² ≤ 0
        x[9:] = J.T @ rng.uniform(-1, 1, 2)                       # motion of the task only
        np.testing.assert_allclose(np.asarray(tn(x, p)).ravel(), 0, atol=1e-12)


def test_at_rest_the_laws_hold_the_arm_against_gravity(vertical):
    """At rest on the path's start with q_m holding the links (``rest_state``), both laws
    with full gravity compensation command exactly the holding torque: no transient."""
    m = fj.build_model("nonlinear", vertical)
    x = m.rest_state([-0.4, 0.9, 0.7])
    hold = m.stiffness_torque(x[:3], x[6:9])
    np.testing.assert_allclose(m.forward_dynamics(x, hold), 0, atol=1e-9)
    y = Kinematics(vertical).task_output(x[:3], x[3:6])
    for gains in (fj.NonadaptiveSettings(kp=2000, kd=50, kv=5), fj.MsacSettings(kv=5)):
        tau, _ = Controller(gains, vertical).torque(x, y)
        np.testing.assert_allclose(tau, hold, rtol=1e-12, atol=1e-12)
    tau0, _ = Controller(fj.NonadaptiveSettings(gravity_compensation=0.0), vertical).torque(x, y)
    np.testing.assert_allclose(tau0, 0, atol=1e-12)              # the paper's law: none


def test_the_laws_saturate_at_the_torque_limits(vertical):
    c = Controller(fj.NonadaptiveSettings(kp=1e5, kd=0, kv=0), vertical)
    x = fj.build_model("linear", vertical).rest_state([-0.4, 0.9, 0.7])
    far = Kinematics(vertical).task_output(x[:3], x[3:6]) + [0.3, -0.3, 0, 0]
    tau, _ = c.torque(x, far)
    limits = [r.torque_limit for r in vertical.rotors]
    assert np.all(np.abs(tau) <= limits) and np.any(np.isclose(np.abs(tau), limits))


def test_the_paper_graph_has_neither_term():
    """No gravity, two links, no limits: the new terms are not in the paper's graph."""
    plain = fj.MSAC.functions(2).torque
    assert plain.n_instructions() == fj.MSAC.functions_for(fj.paper_parameters()).torque \
        .n_instructions()
    assert fj.MSAC.functions(3, gravity=True, torque_limits=True).torque.n_instructions() > \
        fj.MSAC.functions(3).torque.n_instructions() > plain.n_instructions()


# --- inverse kinematics and initial states --------------------------------------------

@pytest.mark.parametrize("n", [3, 4, 6])
@pytest.mark.parametrize("elbow", list(Elbow))
def test_equal_bend_inverse_kinematics(n, elbow, rng):
    lengths = tuple(rng.uniform(0.2, 0.8, n))
    kin = Kinematics(fj.ArmParameters(
        tuple(fj.Link.uniform_rod(l, 1.0) for l in lengths), (fj.Rotor(1e-3),) * n,
        (fj.Joint.linear(100.0),) * n, (fj.Friction.off(),) * n))
    reach = sum(lengths)
    for _ in range(10):
        r, a = rng.uniform(0.3, 0.95) * reach, rng.uniform(-np.pi, np.pi)
        q = inverse_kinematics((r * np.cos(a), r * np.sin(a)), lengths, elbow)
        np.testing.assert_allclose(kin.position(q), [r * np.cos(a), r * np.sin(a)], atol=1e-12)
        assert np.all(q[1:] == q[1]) and np.sign(q[1]) == (1 if elbow is Elbow.UP else -1)


def test_simulate_initial_state(vertical):
    m = fj.build_model("linear", vertical)
    path = point_to_point([(0.8, 0.2), (0.7, 0.4)], 1.0, 0.5)
    gains = fj.NonadaptiveSettings(kp=2000, kd=50, kv=5)
    q0 = inverse_kinematics((0.8, 0.2), (0.6, 0.45, 0.3), "down")
    run = fj.simulate(m, path, gains, initial=q0, t_end=0.2)
    np.testing.assert_allclose(run.x[0], m.rest_state(q0))
    x0 = m.rest_state(q0)
    x0[3] = 0.1
    np.testing.assert_array_equal(fj.simulate(m, path, gains, initial=x0, t_end=0.2).x[0], x0)
    for bad, msg in (([0.1, 0.2], "expected 3 link angles"), ([np.nan] * 3, "finite"),
                     ([500.0, 0, 0], "out of range"), ("up", "expected 3 link angles")):
        with pytest.raises(ValueError, match=msg):
            fj.simulate(m, path, gains, initial=bad, t_end=0.2)


def test_an_indefinite_model_is_never_simulated():
    """The issue's arm: a 0.3 m / 0.2 kg link with rotor inertia 0.05 under the printed
    coupling has a negative mass-matrix eigenvalue: refused at build, and at simulate for
    a model built unchecked (as ``compare`` builds them)."""
    from fjmodel.core.models import Model, symbolic_model
    light = fj.ArmParameters((fj.Link.uniform_rod(0.3, 0.2),) * 2, (fj.Rotor(0.05),) * 2,
                             (fj.Joint.linear(100.0),) * 2, (fj.Friction.off(),) * 2)
    with pytest.raises(ValueError, match="kinetic energy is indefinite"):
        fj.build_model("nonlinear", light, rotor_coupling="as_printed")
    unchecked = Model(symbolic_model(fj.ModelKind.NONLINEAR, 2, fj.RotorCoupling.AS_PRINTED),
                      light, check_definite=False)
    with pytest.raises(ValueError, match="kinetic energy is indefinite"):
        fj.simulate(unchecked, fj.line((0.4, 0.1), (0.3, 0.2), 1.0), fj.NonadaptiveSettings())
    fj.build_model("nonlinear", light)               # energy coupling: always definite


# --- trajectories ------------------------------------------------------------------------

def test_minimum_jerk_moves_and_dwells():
    p = point_to_point([(1.0, 0.0), (0.0, 1.0), (0.5, 0.5)], [2.0, 1.0], [0.5, 1.0])
    assert p.duration == 4.5 and p.degree == 5 and len(p.corner_times) == 0
    for t, pos in ((0.0, (1, 0)), (2.0, (0, 1)), (2.5, (0, 1)), (3.5, (0.5, 0.5))):
        np.testing.assert_allclose(p.command(t), [*pos, 0, 0], atol=1e-12)  # rest at ends
    mid = p.command(1.0)
    np.testing.assert_allclose(mid[:2], [0.5, 0.5])
    np.testing.assert_allclose(mid[2:], [-1.875 / 2, 1.875 / 2])       # 15/8 · d / T
    stops = p.stops
    assert [s.t for s in stops] == [2.0, 3.5] and [s.rest for s in stops] == [0.5, np.inf]
    np.testing.assert_allclose(stops[0].direction, [-1 / np.sqrt(2), 1 / np.sqrt(2)])
    assert stops[0].move_length == pytest.approx(np.sqrt(2), rel=1e-6)


def test_a_fine_circle_has_no_corners_and_the_square_four():
    assert len(fj.circle(5.0, 20.0).corner_times) == 0
    assert fj.square().corner_times.tolist() == [15.0, 30.0, 45.0]
    assert fj.circle(5.0, 20.0, pieces_per_turn=8).corners(20.0).size == 7   # 45° turns


def test_sampled_paths_interpolate(tmp_path):
    t = np.linspace(0, 4, 9)
    xy = np.column_stack([0.5 + 0.2 * np.cos(t), 0.3 + 0.2 * np.sin(t)])
    v = np.column_stack([-0.2 * np.sin(t), 0.2 * np.cos(t)])
    hermite = sampled_path(t, xy, v)
    np.testing.assert_allclose(hermite.command(t[3]), [*xy[3], *v[3]], atol=1e-13)
    spline = sampled_path(t, xy)
    tt = np.linspace(0, 4, 101)
    exact = np.column_stack([0.5 + 0.2 * np.cos(tt), 0.3 + 0.2 * np.sin(tt)])
    assert np.abs(spline.command(tt)[:, :2] - exact).max() < 2e-3
    f = tmp_path / "path.csv"
    f.write_text("t,x,y,vx,vy\n" + "\n".join(",".join(repr(float(v)) for v in r) for r in
                                             np.column_stack([t, xy, v])))
    np.testing.assert_allclose(read_path_csv(f).command(tt), hermite.command(tt), atol=1e-12)
    assert read_trajectory(f).degree == 3


@pytest.mark.parametrize("text, message", [
    ("t,x\n0,1\n", "header 't,x'"), ("t,x,y\n0,1,2\n", "1 samples"),
    ("t,x,y\n0,1,2\n1,1\n", "row 3 has 2 columns"), ("t,x,y\n0,1,2\n1,a,2\n", "row 3: not a number"),
    ("t,x,y\n0,1,2\n0,1,2\n", "increase strictly"), ("t,x,y\n1,1,2\n2,1,2\n", "start at 0"),
    ("t,x,y\n0,1,2\n1,nan,2\n", "not finite"), ("", "empty"),
])
def test_a_bad_csv_is_one_line(tmp_path, text, message):
    f = tmp_path / "p.csv"
    f.write_text(text)
    with pytest.raises(ValueError, match=message) as err:
        read_path_csv(f)
    assert "\n" not in str(err.value)


def test_the_pick_and_place_file():
    p = read_trajectory(ROOT / "examples" / "trajectories" / "pick_and_place.toml")
    assert p.name == "pick and place" and len(p.stops) == 5 and p.duration == 9.4


def test_a_polynomial_path_runs_and_its_stops_are_judged(vertical):
    m = fj.build_model("linear", vertical)
    path = point_to_point([(0.8, 0.2), (0.6, 0.5)], 1.0, 1.0)
    run = fj.simulate(m, path, fj.NonadaptiveSettings(kp=2000, kd=50, kv=5))
    metrics = fj.evaluate(run)
    assert metrics.overshoot_m == [] and len(metrics.stop_overshoot_m) == 1
    assert metrics.max_error_desired_m < 0.02 and metrics.settling_time_s[0] is not None
    assert 0 <= metrics.settling_time_s[0] < 1.0


def test_stop_metrics_on_a_known_excursion():
    path = point_to_point([(0.0, 0.0), (1.0, 0.0)], 1.0, 2.0)
    t = np.linspace(0, 3, 3001)
    pos = path.command(t)[:, :2].copy()
    s = np.clip(t - 1.0, 0, None)
    pos[:, 0] += 0.05 * s * np.exp(1 - s) * (t > 1)      # peaks at 0.05 m, 1 s after
    assert stop_overshoots(t, pos, path) == pytest.approx([0.05], rel=1e-6)
    # within 2 % (0.02 m) once 0.05 s e^(1−s) ≤ 0.02: s ≈ 2.9 > the 2 s rest
    assert settling_times(t, pos, path) == [None]
    pos[:, 0] = path.command(t)[:, 0] + 0.01 * (t > 1) * (t < 1.5)
    assert settling_times(t, pos, path) == [0.0]


# --- gains files ---------------------------------------------------------------------

def test_gains_files(tmp_path):
    gains, ref = fj.load_settings(ROOT / "examples" / "settings" / "vertical_3link_msac.toml")
    assert gains.law is fj.MSAC and gains.kn == 2.0 and ref.wn == 30.0 and ref.form.value == "feedforward"
    f = fj.save_settings(gains, tmp_path / "g.toml", ref)
    assert fj.load_settings(f) == (gains, ref)
    for text, msg in (('law = "pid"', "unknown controller 'pid'"),
                      ('law = "msac"\n[settings]\nkp = 1.0',
                       r"settings \(the msac law\): unknown key 'kp'; allowed keys: gamma_di"),
                      ('law = "msac"\n[settings]\nsigma_p = 2.0', "sigma_p = 2 is out of range"),
                      ('[settings]\nkp = 1.0', "missing key 'law'"),
                      ('law = "nonadaptive"\n[reference]\nwn = -1', "wn = -1 is out of range")):
        f.write_text(text)
        with pytest.raises(ValueError, match=msg):
            fj.load_settings(f)


# --- the done-when: a 3-link vertical arm from a TOML file, through the CLI only ----------

def test_the_vertical_arm_from_its_file_to_compiled_c(tmp_path, capsys):
    """Equations, a simulation (its gains and trajectory files, CSV out), the hand-coded
    comparison, the C export and its check: ``fjm`` alone, no Python internals."""
    import shutil

    from fjmodel.cli import main
    arm = str(VERTICAL)
    gains = [str(ROOT / "examples" / "settings" / f"vertical_3link_{law}.toml")
             for law in ("nonadaptive", "msac")]
    assert main(["equations", "--model", "nonlinear", "--params", arm]) == 0
    assert "gravity" in capsys.readouterr().out
    csv = tmp_path / "run.csv"
    assert main(["simulate", "--model", "nonlinear", "--params", arm, "--settings", gains[1],
                 "--trajectory", str(ROOT / "examples" / "trajectories" / "pick_and_place.toml"),
                 "--initial=1.25,-0.9,-1.0", "--t-end", "3", "--out", str(csv), "--json"]) == 0
    import json
    out = json.loads(capsys.readouterr().out)
    assert out["settings"]["n_links"] == 3 and out["settings"]["controller"] == "msac"
    assert 0.2 < out["metrics"]["max_error_desired_m"] < 0.25     # the start is 0.22 m off
    header = csv.read_text().splitlines()[0].split(",")
    assert {"q3", "dq3", "qm3", "dqm3", "tau3", "KIe24", "x_m", "x_target"} <= set(header)
    assert main(["compare", "--against", f"{ROOT / 'examples' / 'handcoded_arm.py'}:xdot",
                 "--model", "linear", "--params", arm, "--samples", "20"]) == 0
    capsys.readouterr()
    if shutil.which("gcc") is None:
        pytest.skip("no C compiler")
    gen = tmp_path / "gen"
    config = ["--params", arm, "--settings", gains[0], "--settings", gains[1]]
    assert main(["codegen", *config, "--out", str(gen)]) == 0
    assert "3 links" in capsys.readouterr().out
    header = (gen / "fj_config.h").read_text()
    assert "#define FJ_N_LINKS 3" in header and "#define FJ_N_X 12" in header
    assert main(["check-c", *config, "--generated", str(gen), "--samples", "20"]) == 0
    out = capsys.readouterr().out
    assert "all met" in out and "0 failed" in out
    assert main(["check-c", "--generated", str(gen), "--samples", "20"]) == 2   # not paper's
    assert "generated for another configuration" in capsys.readouterr().err


@pytest.mark.parametrize("text, message", [
    ('profile = "cubic"\n[[waypoints]]\nx = 0.5\ny = 0.5\n[[waypoints]]\nx = 0.6\ny = 0.5\n'
     'duration = 1.0', "unknown profile 'cubic'"),
    ('[[waypoints]]\nx = 0.5\ny = 0.5', "at least two [[waypoints]]"),
    ('[[waypoints]]\nx = 0.5\ny = 0.5\n[[waypoints]]\nx = 0.6\ny = 0.5',
     "waypoints[1]: missing key 'duration'"),
    ('[[waypoints]]\nx = 0.5\ny = 0.5\nduration = 1.0\n[[waypoints]]\nx = 0.6\ny = 0.5\n'
     'duration = 1.0', "waypoints[0]: unknown key 'duration'"),
    ('[[waypoints]]\nx = 0.5\ny = "up"\n[[waypoints]]\nx = 0.6\ny = 0.5\nduration = 1.0',
     "waypoints[0]: y = 'up' is a str, not a number"),
    ('[[waypoints]]\nx = 0.5\ny = 0.5\n[[waypoints]]\nx = 0.6\ny = 0.5\nduration = -1.0',
     "durations[0] = -1 is out of range"),
    ('speed = 3\n[[waypoints]]\nx = 0.5\ny = 0.5', "unknown key 'speed'"),
])
def test_a_bad_waypoint_file_is_one_line(tmp_path, text, message):
    f = tmp_path / "moves.toml"
    f.write_text(text)
    with pytest.raises(ValueError) as err:
        read_trajectory(f)
    assert message in str(err.value) and str(err.value).startswith(str(f))
    assert "\n" not in str(err.value)


def test_a_trajectory_file_needs_a_known_suffix(tmp_path):
    with pytest.raises(ValueError, match="a .csv of samples or a .toml of waypoints"):
        read_trajectory(tmp_path / "path.txt")


def test_the_model_figures_of_a_three_link_arm(tmp_path):
    """Fig. 4 and 5 of your arm (``draw_model_figures(params=...)``): the curves, evaluated
    in one call over all points, equal the model's own point by point at joint 1."""
    from fjmodel.study import figures
    params = fj.load_parameters(VERTICAL)
    model = fj.build_model("nonlinear", params)
    torsions, speeds = np.linspace(-0.5, 0.5, 21), np.linspace(-0.1, 0.1, 21)
    np.testing.assert_array_equal(
        figures._first_joint_torque(model, torsions),
        [model.stiffness_torque([0, 0, 0], [d, 0, 0])[0] for d in torsions])
    np.testing.assert_array_equal(
        figures._on_columns(model, "friction", figures._first_joint(model, speeds))[0],
        [model.friction([v, 0, 0])[0] for v in speeds])
    written = figures.draw_model_figures(tmp_path, params=params)
    assert [p.name for p in written] == ["fig04_stiffness.png", "fig05_friction.png"]
    assert all(p.read_bytes()[:4] == b"\x89PNG" for p in written)
