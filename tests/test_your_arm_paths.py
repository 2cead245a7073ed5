"""The paths around a user's own arm: the open loop, one default path, the stability map
checked by simulation, the compare gate, the edges of paths and files (issue "Right for
your arm, everywhere"). Each test fails on the behaviour before the fix."""

import json
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import fjmodel as fj
import fjmodel.sim.trajectory  # noqa: F401  (fj.sim.trajectory below)
from fjmodel.cli import main
from fjmodel.core.linearization import holding_torque, linearize_plant
from fjmodel.sim.metrics import corner_overshoots
from fjmodel.sim.open_loop import simulate_plant
from fjmodel.sim.trajectory import default_square

ROOT = Path(__file__).resolve().parents[1]
LAB = ROOT / "examples" / "arms" / "lab_2link.toml"


@pytest.fixture(scope="module")
def lab():
    return fj.load_parameters(LAB)


# -- the open loop ------------------------------------------------------------------------

def test_the_plant_linearized_at_rest_under_gravity(lab):
    """A, B, C, D of the plant alone: torque in, link and motor angles out; at the rest
    state the linearization's right-hand side is zero (an equilibrium), and its modes
    include the motor friction's −γ4γ5/J_m."""
    m = fj.build_model("linear", lab)
    lin = linearize_plant(m, q=[-1.2, 0.5])
    x0 = m.rest_state([-1.2, 0.5])
    np.testing.assert_allclose(m.forward_dynamics(x0, holding_torque(m, x0)), 0.0, atol=1e-9)
    assert lin.A.shape == (8, 8) and lin.B.shape == (8, 2) and lin.C.shape == (4, 8)
    assert lin.inputs == ("tau1", "tau2") and lin.outputs == ("q1", "q2", "qm1", "qm2")
    assert np.isclose(lin.eigenvalues.real.min(), -0.05 * 10 / 1.2e-5, rtol=0.02)
    h = 1e-7                                   # B is the derivative in τ, by differences
    dx = (m.forward_dynamics(x0, holding_torque(m, x0) + [h, 0]) -
          m.forward_dynamics(x0, holding_torque(m, x0) - [h, 0])) / (2 * h)
    np.testing.assert_allclose(lin.B[:, 0], dx, rtol=1e-6, atol=1e-6)
    ss = lin.to_control()
    assert ss.ninputs == 2 and ss.noutputs == 4


def test_the_plant_under_a_torque_history(lab):
    """At rest under its holding torque it stays; under zero torque it falls (its motor
    friction off: with it, the drives' 10 N·m of Coulomb friction hold the arm); the
    zero-order hold equals one constant-torque integration."""
    import dataclasses
    m = fj.build_model("linear", dataclasses.replace(
        lab, motor_friction=(fj.Friction.off(),) * 2))
    x0 = m.rest_state([-1.2, 0.5])
    t = np.linspace(0.0, 0.5, 51)
    hold = np.tile(holding_torque(m, x0), (51, 1))
    run = simulate_plant(m, x0, t, hold)
    assert np.abs(run.x - x0).max() < 1e-9
    fall = simulate_plant(m, x0, t, np.zeros((51, 2)))
    assert fall.x[-1, 0] < x0[0] - 0.1
    from conftest import integrate
    _, ref = integrate(m, x0, np.zeros(2), 0.5, n_out=51, tol=1e-11)
    assert np.abs(fall.x - ref).max() < 1e-6
    with pytest.raises(ValueError, match=r"tau must be 51 x 2 finite torques"):
        simulate_plant(m, x0, t, np.zeros((50, 2)))
    with pytest.raises(ValueError, match="strictly increasing"):
        simulate_plant(m, x0, t[::-1], hold)


def test_fjm_rest(capsys):
    assert main(["rest", "--params", str(LAB), "--q=-1.2,0.5", "--json"]) == 0
    r = json.loads(capsys.readouterr().out)
    k = np.array([3000.0, 1500.0])
    np.testing.assert_allclose(np.array(r["torsion"]) * k, r["torque_Nm"], rtol=1e-12)
    assert main(["rest", "--q", "1"]) == 2
    assert "--q: the arm has 2 links; got 1 angles" in capsys.readouterr().err


# -- one default path ---------------------------------------------------------------------

def test_one_default_square_for_every_command(lab, capsys):
    """Before: fjm simulate --params failed ('leaves the workspace') where fjm fmu and
    codegen fitted a square; with --side the time per side stayed 15 s."""
    fitted = default_square(lab)
    assert fitted.name == fj.fitted_square(lab).name
    from fjmodel.codegen.registry import ExportConfig
    cfg = ExportConfig.for_arm(lab)
    assert cfg.square.name == fitted.name and cfg.time_per_side == fitted.segments[0].duration
    assert default_square(side=10.18).segments[0].duration == pytest.approx(12.1)
    assert main(["simulate", "--model", "linear", "--controller", "nonadaptive", "--params",
                 str(LAB), "--t-end", "0.5", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["settings"]["path"] == fitted.name


def test_trajectory_refuses_the_squares_options(capsys):
    traj = ROOT / "examples" / "trajectories" / "pick_and_place.toml"
    for opt in (["--side", "5"], ["--repetitions", "2"]):
        assert main(["simulate", "--model", "linear", "--controller", "nonadaptive",
                     "--trajectory", str(traj), *opt]) == 2
        assert "shape the default square; --trajectory" in capsys.readouterr().err


# -- the stability map checked by simulation ---------------------------------------------

@pytest.mark.slow
def test_the_map_says_its_friction_and_is_checked_by_simulation(lab, capsys):
    """Before: the whole grid was called stable and nothing said the K_d = 200 run
    diverges; now the map keeps the worse of the two friction linearizations, says so,
    and the sampled runs that disagree with it are reported."""
    assert main(["stability", "--model", "linear", "--params", str(LAB), "--kp",
                 "0:4000:21", "--kd", "0:200:21", "--kv", "5", "--json"]) == 0
    r = json.loads(capsys.readouterr().out)
    assert r["stable_fraction"] < 0.5 and "linearized twice" in r["friction"]
    corner = next(c for c in r["checked_by_simulation"] if c["kp"] == 4000 and c["kd"] == 200)
    assert not corner["simulated_stable"] and corner["diverged_at_s"] < 5
    assert corner["agrees"]                     # the map now calls it unstable too
    assert all("agrees" in c for c in r["checked_by_simulation"])


@pytest.mark.slow
def test_the_papers_friction_linearizations():
    from fjmodel.control.analysis import kd_limit
    from fjmodel.sim.trajectory import path_configurations
    m = fj.build_model("nonlinear", rotor_coupling="as_printed")
    q = path_configurations(fj.square(), (4.5, 4.5), "up", 24)
    rest = kd_limit(m, 7.0, q, friction="at_rest")
    sliding = kd_limit(m, 7.0, q, friction="sliding")
    assert rest == pytest.approx(25.79, abs=0.01) and sliding < rest - 5
    assert kd_limit(m, 7.0, q) == pytest.approx(sliding)         # the worse, by default


@pytest.mark.parametrize("argv, says", [
    (["--kp", "1e300"], "kp = [1e+300]: allowed range [0, 1e+06]"),
    (["--kp", "0:1:3000", "--kd", "0:1:3000"], "9,000,000 points; allowed up to 250,000"),
    (["--check", "99"], "--check 99: allowed range [0, 50]")])
def test_stability_grids_are_bounded(argv, says, capsys):
    """Before: an 8-million-point grid hung, K_p 1e300 was accepted."""
    assert main(["stability", "--model", "linear", *argv]) == 2
    assert says in capsys.readouterr().err


def test_stability_json_is_valid_json(capsys):
    """Before: a K_p without a stable K_d wrote a literal NaN."""
    assert main(["stability", "--model", "linear", "--kp", "0,1", "--kd", "0", "--check", "0",
                 "--json"]) == 0
    text = capsys.readouterr().out
    assert "NaN" not in text and json.loads(text)["kd_upper_edge_by_kp"]["0.0"] is None


# -- the compare gate ---------------------------------------------------------------------

@pytest.mark.parametrize("body, says", [
    ("import sys\ndef xdot(x, tau, params):\n    sys.exit(0)\n",
     "called sys.exit(0) instead of returning"),
    ("import os\ndef xdot(x, tau, params):\n    os._exit(0)\n",
     "ended the comparison's process (exit code 0) before it finished"),
    ("import numpy as np\nimport sys\nsys.path.insert(0, {root!r})\n"
     "from handcoded_arm import xdot as _x\n"
     "def xdot(x, tau, params):\n    return _x(x, tau, params) + 0j\n",
     "returned complex numbers")])
@pytest.mark.slow
def test_a_candidate_can_neither_pass_nor_silence_the_gate(tmp_path, body, says):
    """Before: sys.exit(0) and os._exit(0) made fjm compare exit 0 with no output, and a
    complex-valued candidate 'agreed'."""
    f = tmp_path / "cand.py"
    f.write_text(body.format(root=str(ROOT / "examples")))
    r = subprocess.run([sys.executable, "-m", "fjmodel.cli", "compare", "--against",
                        f"{f}:xdot", "--model", "linear", "--params",
                        str(ROOT / "examples" / "arms" / "vertical_3link.toml"),
                        "--samples", "5"], capture_output=True, text=True, cwd=tmp_path)
    assert r.returncode == 2 and says in r.stderr, (r.returncode, r.stdout, r.stderr)


def test_compare_takes_whole_samples_and_seeds():
    with pytest.raises(ValueError, match=r"n_samples = 2.5 is not a whole number"):
        fj.compare(lambda x, tau, p: x, n_samples=2.5)
    with pytest.raises(ValueError, match=r"seed = -1"):
        fj.compare(lambda x, tau, p: x, seed=-1)


# -- paths --------------------------------------------------------------------------------

def test_a_long_dwell_no_longer_hides_a_move_through_the_base():
    """A 1000 s dwell, then a 1 s move through the base singularity: before, the 2000
    samples in time put 2 of them in the move and the crossing passed."""
    segs = (fj.sim.trajectory.Segment.linear(0.0, 1000.0, (6.0, -6.0), (0.0, 0.0)),
            fj.sim.trajectory.Segment.linear(1000.0, 1001.0, (6.0, -6.0), (-12.0, 12.0)))
    path = fj.Trajectory(segs, name="dwell then through the base")
    with pytest.raises(ValueError, match="enters the inner singular region: point "
                                         r"\(0.000, 0.000\) m"):
        fj.sim.trajectory.check_workspace(path, (4.5, 4.5))


def test_an_absurd_command_speed_is_refused():
    path = fj.line((6.0, -6.0), (6.0, 6.0), 5e-7)
    with pytest.raises(ValueError, match=r"commands 2.4e\+07 m/s; allowed up to 10 m/s"):
        fj.simulate(fj.build_model("linear"), path, fj.NonadaptiveSettings())


def test_a_divergence_names_the_start_not_the_gains():
    m = fj.build_model("linear")
    q = fj.inverse_kinematics((6.3, -6.3), (4.5, 4.5), "up")
    x0 = np.r_[q, 40.0, 40.0, q, 40.0, 40.0]
    with pytest.raises(fj.SimulationDiverged, match="likely cause: the start: its rates "
                                                    "reach 40 rad/s"):
        fj.simulate(m, fj.square(), fj.NonadaptiveSettings(), initial=x0, t_end=2.0)


def test_the_corner_window_includes_its_last_sample():
    """The overshoot window ends at t_c + T_out/2 inclusive: an excursion there counts
    (kills the mutant that drops the window's last sample)."""
    path = fj.square()
    t = np.round(np.arange(0.0, 60.0 + 1e-9, 0.01), 10)
    xy = path.command(t)[:, :2].copy()
    k = int(np.argmin(np.abs(t - (15.0 + 7.5))))         # corner 1 at 15 s, next side 15 s
    xy[k] += 0.25 * np.array([0.0, 1.0])                  # beyond it along the incoming y
    assert corner_overshoots(t, xy, path)[0] == pytest.approx(0.25, abs=1e-9)


# -- files and small edges -----------------------------------------------------------------

def test_a_loader_given_no_path_says_so():
    for load in (fj.load_parameters, fj.load_settings, fj.read_trajectory, fj.load_sweep):
        with pytest.raises(ValueError, match="expected a file path .* got NoneType"):
            load(None)


def test_an_unwritable_output_is_named_by_its_own_name(tmp_path):
    from fjmodel.files import write_text
    with pytest.raises(OSError, match=r"cannot write /proc/fjmodel-x.txt"):
        write_text(Path("/proc/fjmodel-x.txt"), "x")


def test_reproduce_refuses_an_unwritable_output_before_any_work(capsys):
    import time
    t0 = time.time()
    assert main(["reproduce", "--out", "/proc/fjmodel-x", "--no-long", "--no-figures"]) == 2
    assert time.time() - t0 < 5 and "--out /proc/fjmodel-x: its folder" in \
        capsys.readouterr().err


def test_an_unknown_option_is_named_first(capsys):
    """Before: fjm simulate --bogus named the missing --model."""
    with pytest.raises(SystemExit) as stop:
        main(["simulate", "--bogus", "1"])
    assert stop.value.code == 2
    assert "unrecognized argument --bogus" in capsys.readouterr().err


def test_forward_dynamics_beyond_double_is_an_error():
    """Before: NaN, silently."""
    with pytest.raises(ValueError, match="forward_dynamics: the result is not finite"):
        fj.build_model("linear").forward_dynamics([1e200] * 8, [0.0, 0.0])


def test_a_diverged_run_keeps_its_samples(tmp_path, capsys):
    gains = tmp_path / "g.toml"
    gains.write_text('law = "nonadaptive"\n[settings]\nkp = 40.0\nkd = 40.0\n')
    out, plot = tmp_path / "run.csv", tmp_path / "run.png"
    assert main(["simulate", "--model", "linear", "--settings", str(gains), "--out", str(out),
                 "--plot", str(plot), "--dt-out", "0.005"]) == 3
    t = np.genfromtxt(out, delimiter=",", names=True, comments="#")["t"]
    assert 0.4 < t[-1] < 0.47 and np.allclose(np.diff(t)[:5], 0.005) and plot.exists()
    assert "samples before the divergence written to" in capsys.readouterr().err


@pytest.mark.skipif(shutil.which("gcc") is None, reason="gcc not installed")
@pytest.mark.slow
def test_the_c_loop_example_compiles_against_a_single_precision_export(tmp_path):
    """Before: examples/c_loop/main.c used double for the controller's fj_real."""
    from fjmodel.codegen.build import build
    from fjmodel.codegen.generate import generate
    from fjmodel.codegen.registry import ExportConfig
    gen = tmp_path / "gen"
    generate(gen, ExportConfig(precision="single"))
    lib = build("c-loop-single", generated=gen, directory=tmp_path / "b", target="library")
    exe = tmp_path / "c_loop"
    from fjmodel.codegen.toolchain import STRICT_C
    subprocess.run(["gcc", *STRICT_C, f"-I{gen}",
                    str(ROOT / "examples" / "c_loop" / "main.c"), str(lib.static), "-lm",
                    "-o", str(exe)], check=True)
    r = subprocess.run([str(exe), "6.0", "-5.0", "2", "2.5"], capture_output=True, text=True,
                       check=True)
    last = r.stdout.strip().splitlines()[-1].split(",")
    assert np.hypot(float(last[1]) - 6.0, float(last[2]) + 5.0) < 0.2


@pytest.mark.skipif(shutil.which("gcc") is None, reason="gcc not installed")
def test_the_harness_helpers_hold_at_their_edges():
    """Before: fj_square_samples(LONG_MAX, ...) overflowed, fj_square_segment(-1) read
    before its table and a closed loop with n_state = -1 was run (UBSan/ASan)."""
    import ctypes

    from fjmodel.codegen import native
    lib = native._library()
    long_max = 2 ** 63 - 1
    assert lib.fj_square_samples(long_max, 1, 1) == 0                  # overflow: 0, refused
    assert lib.fj_square_samples(long_max, long_max, 1) == 4 + 1
    assert lib.fj_square_samples(10, 3, 2) == 4 * 2 * 4 + 1
    lib.fj_square_segment.argtypes = [ctypes.c_long, ctypes.POINTER(ctypes.c_double)]
    c_last, c_back = (ctypes.c_double * 4)(), (ctypes.c_double * 4)()
    lib.fj_square_segment(3, c_last)
    lib.fj_square_segment(-1, c_back)
    assert list(c_back) == list(c_last)                           # laps repeat backwards
    lib.fj_square_segment(-(2 ** 62), c_back)
    assert np.all(np.isfinite(list(c_back)))
    real = lib.fj_closed_loop(b"linear", b"msac").contents
    for n_state, n_params in ((-1, real.n_params), (0, real.n_params), (real.n_state, -1),
                              (10 ** 6, real.n_params), (real.n_state, 10 ** 6)):
        fake = native._Loop(real.model, real.law, real.rk4_step, real.outputs, n_state,
                            n_params, real.n_monitor, real.X0, real.P)
        buf = (ctypes.c_double * 100)()
        n = ctypes.c_size_t(0)
        dbl = ctypes.POINTER(ctypes.c_double)
        rc = lib.fj_square_run(ctypes.byref(fake), ctypes.cast(real.P, dbl),
                               ctypes.cast(real.X0, dbl), 10, 5, 1, buf, 100, ctypes.byref(n))
        assert rc == 2 and n.value == 0                           # FJ_SQUARE_BAD_ARGS
