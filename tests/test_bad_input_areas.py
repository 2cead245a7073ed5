"""Bad input in the areas beyond the first probe (issue "Right for your arm, everywhere"):
FMU lifecycle and steps, sweep files and resumption, compare candidates, stability grids,
trajectory files, the open loop and the step rule, parameter files, the new CLI options.
Each case is one clear error naming what is wrong and what is allowed: a ValueError (or
an fmi2Error with its logged message), one line, never silent, never a traceback.

The counts by area are in ``CASES`` (test_the_new_areas_hold_enough_cases)."""

import math
import shutil
from pathlib import Path

import numpy as np
import pytest
from conftest import check_cli_error

import fjmodel as fj
import fjmodel.sim.stability_check  # noqa: F401  (fj.sim.stability_check below)
import fjmodel.sim.step_rule  # noqa: F401
import fjmodel.sim.trajectory  # noqa: F401
import fjmodel.control.analysis  # noqa: F401
import fjmodel.core.linearization  # noqa: F401
import fjmodel.study.candidate  # noqa: F401

ROOT = Path(__file__).resolve().parents[1]
ARMS = ROOT / "examples" / "arms"
LIN = fj.build_model("linear")
Q = fj.sim.trajectory.path_configurations(fj.square(), (4.5, 4.5), "up", 3)


# -- the open loop, the step rule, models -------------------------------------------------

def _plant(x0=None, t=None, tau=None, **kw):
    from fjmodel.sim.open_loop import simulate_plant
    t = np.linspace(0, 1, 5) if t is None else t
    return simulate_plant(LIN, LIN.rest_state([0.1, 0.2]) if x0 is None else x0, t,
                          np.zeros((5, 2)) if tau is None else tau, **kw)


def _lin(**kw):
    from fjmodel.core.linearization import linearize_plant
    return linearize_plant(LIN, **kw)


OPEN_LOOP = [
    ("plant x0 short", lambda: _plant(x0=[0.0] * 7), "x0"),
    ("plant x0 nan", lambda: _plant(x0=[np.nan] * 8), "x0"),
    ("plant t one sample", lambda: _plant(t=[0.0], tau=np.zeros((1, 2))), "2 to 1,000,000"),
    ("plant t decreasing", lambda: _plant(t=np.linspace(1, 0, 5)), "strictly increasing"),
    ("plant t repeated", lambda: _plant(t=[0, 1, 1, 2, 3]), "strictly increasing"),
    ("plant t inf", lambda: _plant(t=[0, 1, 2, 3, np.inf]), "finite"),
    ("plant tau shape", lambda: _plant(tau=np.zeros((5, 3))), "5 x 2 finite torques"),
    ("plant tau nan", lambda: _plant(tau=np.full((5, 2), np.nan)), "finite torques"),
    ("plant hold unknown", lambda: _plant(hold="cubic"), "allowed: zero_order, linear"),
    ("plant rtol 0", lambda: _plant(rtol=0.0), "simulate_plant.rtol"),
    ("plant atol 1", lambda: _plant(atol=1.0), "simulate_plant.atol"),
    ("linearize x and q", lambda: _lin(x=np.zeros(8), q=[0, 0]), "not both"),
    ("linearize x short", lambda: _lin(x=np.zeros(3)), "linearize_plant: x"),
    ("linearize q scalar", lambda: _lin(q=0.5), "linearize_plant: q"),
    ("linearize tau nan", lambda: _lin(tau=[np.nan, 0]), "linearize_plant: tau"),
    ("holding torque x", lambda: fj.core.linearization.holding_torque(LIN, [1, 2]),
     "holding_torque: x"),
    ("gravity q short", lambda: LIN.gravity([0.1]), "gravity: q"),
    ("rk4 through the rule", lambda: fj.sim.step_rule.StepRule(1e-4, -1e4, (0, 0)).check(
        1e-3, "rk4_step"), "allowed up to 0.0001 s"),
    ("rk4_step 0", lambda: fj.simulate(LIN, fj.square(), fj.NonadaptiveSettings(),
                                       integrator="rk4", rk4_step=0.0), "simulate.rk4_step"),
    ("dt_out negative", lambda: fj.simulate(LIN, fj.square(), fj.NonadaptiveSettings(),
                                            dt_out=-0.01), "simulate.dt_out"),
]


# -- stability grids ----------------------------------------------------------------------

def _map(kp=(7.0,), kd=(10.0,), **kw):
    from fjmodel.control.analysis import stability_map
    return stability_map(LIN, kp, kd, Q, **kw)


def _limit(**kw):
    from fjmodel.control.analysis import kd_limit
    return kd_limit(LIN, 7.0, Q, **kw)


STABILITY = [
    ("kp inf", lambda: _map(kp=[math.inf]), "kp = [inf]: allowed range [0, 1e+06]"),
    ("kp nan", lambda: _map(kp=[math.nan]), "kp = [nan]"),
    ("kp negative", lambda: _map(kp=[-1.0]), "kp = [-1.0]"),
    ("kp 1e300", lambda: _map(kp=[1e300]), "allowed range [0, 1e+06]"),
    ("kp 2e6", lambda: _map(kp=[2e6]), "allowed range [0, 1e+06]"),
    ("kd inf", lambda: _map(kd=[math.inf]), "kd = [inf]"),
    ("kd 1e7", lambda: _map(kd=[1e7]), "allowed range [0, 1e+06]"),
    ("kp empty", lambda: _map(kp=[]), "kp is empty"),
    ("kd empty", lambda: _map(kd=[]), "kd is empty"),
    ("grid 600 x 600", lambda: _map(kp=np.linspace(0, 1, 600), kd=np.linspace(0, 1, 600)),
     "360,000 points; allowed up to 250,000"),
    ("grid 1e7 points", lambda: _map(kp=np.linspace(0, 1, 4000), kd=np.linspace(0, 1, 2500)),
     "allowed up to 250,000"),
    ("kv negative", lambda: _map(kv=-1.0), "kv = -1"),
    ("kv nan", lambda: _map(kv=math.nan), "analysis.kv"),
    ("kn negative", lambda: _map(kn=-1.0), "analysis.kn"),
    ("gc 2", lambda: _map(gc=2.0), "analysis.gc"),
    ("friction unknown", lambda: _map(friction="wet"), "allowed: worst, at_rest, sliding"),
    ("limit friction unknown", lambda: _limit(friction="dry"), "allowed: worst"),
    ("configurations empty", lambda: fj.control.analysis.stability_map(
        LIN, [7.0], [10.0], np.zeros((0, 2))), "configurations"),
    ("check points 0", lambda: fj.sim.stability_check.grid_samples(_map(), 0),
     "check_map.points"),
    ("check points 51", lambda: fj.sim.stability_check.grid_samples(_map(), 51),
     "check_map.points"),
]


# -- compare candidates -------------------------------------------------------------------

def _candidate(fn, **kw):
    return fj.compare(fn, fj.load_parameters(ARMS / "vertical_3link.toml"), kind="linear",
                      n_samples=kw.pop("n_samples", 3), **kw)


def _exit(*_):
    raise SystemExit(0)


def _load(tmp, text, name="xdot"):
    from fjmodel.study.candidate import load_callable
    f = Path(tmp) / "cand.py"
    f.write_text(text)
    return load_callable(f"{f}:{name}")


COMPARE = [
    ("sys.exit", lambda: _candidate(_exit), "called sys.exit(0)"),
    ("complex", lambda: _candidate(lambda x, tau, p: np.zeros(12) + 1j), "complex numbers"),
    ("complex list", lambda: _candidate(lambda x, tau, p: [0j] * 12), "complex numbers"),
    ("raises", lambda: _candidate(lambda x, tau, p: 1 / 0), "raised ZeroDivisionError"),
    ("wrong shape", lambda: _candidate(lambda x, tau, p: np.zeros(5)), "shape (5,)"),
    ("returns str", lambda: _candidate(lambda x, tau, p: "fast"), "not numbers"),
    ("returns None", lambda: _candidate(lambda x, tau, p: None), "not numbers"),
    ("not callable", lambda: fj.compare(3), "must be a callable"),
    ("mass matrix not callable", lambda: fj.compare(lambda x, t, p: x, mass_matrix=3),
     "mass_matrix must be a callable"),
    ("params not arm", lambda: fj.compare(lambda x, t, p: x, params={"links": 2}),
     "params must be ArmParameters"),
    ("n_samples float", lambda: fj.compare(lambda x, t, p: x, n_samples=2.5),
     "not a whole number"),
    ("n_samples 0", lambda: fj.compare(lambda x, t, p: x, n_samples=0), "compare.n_samples"),
    ("seed negative", lambda: fj.compare(lambda x, t, p: x, seed=-1), "compare.seed = -1"),
    ("seed float", lambda: fj.compare(lambda x, t, p: x, seed=1.5), "compare.seed = 1.5"),
    ("tolerance 0", lambda: fj.compare(lambda x, t, p: x, tolerance=0.0), "compare.tolerance"),
    ("kind unknown", lambda: fj.compare(lambda x, t, p: x, kind="soft"), "allowed: rigid"),
    ("spec no colon", lambda: fj.study.candidate.load_callable("model.py"),
     "expected FILE.py:FUNCTION"),
    ("spec not py", lambda: fj.study.candidate.load_callable("model.txt:f"), "a .py file"),
]


def _compare_file_cases(tmp):
    return [
        ("syntax error", lambda: _load(tmp, "def xdot(:\n"), "SyntaxError"),
        ("import raises", lambda: _load(tmp, "raise RuntimeError('no')\n"),
         "importing it raised RuntimeError: no"),
        ("no such function", lambda: _load(tmp, "def f(x, t, p):\n    return x\n", "g"),
         "has no function 'g'; it has: f"),
    ]


# -- trajectory files ---------------------------------------------------------------------

_WP = '[[waypoints]]\nx = 6.0\ny = -6.0\n'
TRAJECTORIES = [
    ("toml no waypoints", "a.toml", 'profile = "linear"\n', "waypoints"),
    ("toml one waypoint", "a.toml", _WP, "waypoints"),
    ("toml no duration", "a.toml", _WP + '[[waypoints]]\nx = 5.0\ny = -5.0\n', "duration"),
    ("toml duration 0", "a.toml", _WP + '[[waypoints]]\nx = 5.0\ny = -5.0\nduration = 0.0\n',
     "duration"),
    ("toml duration text", "a.toml",
     _WP + '[[waypoints]]\nx = 5.0\ny = -5.0\nduration = "1 s"\n', "duration"),
    ("toml dwell negative", "a.toml",
     _WP + '[[waypoints]]\nx = 5.0\ny = -5.0\nduration = 1.0\ndwell = -1.0\n', "dwell"),
    ("toml x nan", "a.toml", '[[waypoints]]\nx = nan\ny = -6.0\n' +
     '[[waypoints]]\nx = 5.0\ny = -5.0\nduration = 1.0\n', "x"),
    ("toml unknown key", "a.toml", 'speed = 3\n' + _WP, "unknown key 'speed'"),
    ("toml unknown profile", "a.toml", 'profile = "spline"\n' + _WP +
     '[[waypoints]]\nx = 5.0\ny = -5.0\nduration = 1.0\n', "profile"),
    ("toml waypoint key", "a.toml", _WP + '[[waypoints]]\nx = 5.0\ny = -5.0\nduration = 1.0\n'
     'z = 1.0\n', "unknown key 'z'"),
    ("toml not toml", "a.toml", "x = = 1\n", "not valid TOML"),
    ("suffix", "a.json", "{}", "a .csv of samples or a .toml of waypoints"),
    ("csv no header", "a.csv", "0,1,2\n1,1,2\n", "header"),
    ("csv bad header", "a.csv", "time,x,y\n0,1,2\n1,1,2\n", "header"),
    ("csv one row", "a.csv", "t,x,y\n0,6,-6\n", "samples"),
    ("csv nan", "a.csv", "t,x,y\n0,6,-6\n1,nan,-6\n2,6,-6\n", "finite"),
    ("csv text", "a.csv", "t,x,y\n0,6,-6\n1,six,-6\n2,6,-6\n", "number"),
    ("csv t decreasing", "a.csv", "t,x,y\n0,6,-6\n2,6,-5\n1,6,-4\n", "increase strictly"),
    ("csv short row", "a.csv", "t,x,y\n0,6,-6\n1,6\n2,6,-4\n", "row"),
    ("csv velocities half", "a.csv", "t,x,y,vx\n0,6,-6,0\n1,6,-5,0\n", "header"),
]


# -- sweep files --------------------------------------------------------------------------

_RUN = 'runs = 4\nmodel = "linear"\ncontroller = "nonadaptive"\n'
SWEEPS = [
    ("runs 0", "runs = 0\n", "runs = 0"),
    ("runs 1e8", "runs = 100000000\n", "allowed range [1, 1e7]"),
    ("runs float", "runs = 2.5\n", "runs = 2.5"),
    ("runs text", 'runs = "many"\n', "runs = 'many'"),
    ("seed negative", "runs = 2\nseed = -1\n", "seed = -1"),
    ("model rigid", 'runs = 2\nmodel = "rigid"\n', "allowed linear, nonlinear"),
    ("controller unknown", 'runs = 2\ncontroller = "pid"\n', "pid"),
    ("laps 0", "runs = 2\nlaps = 0\n", "laps = 0"),
    ("laps 1e4", "runs = 2\nlaps = 10000\n", "laps = 10000"),
    ("t_end 0", "runs = 2\nt_end = 0.0\n", "sweep.t_end"),
    ("t_end inf", "runs = 2\nt_end = inf\n", "sweep.t_end"),
    ("unknown key", "runs = 2\nworkers = 4\n", "unknown key 'workers'"),
    ("params missing", 'runs = 2\nparams = "/no/such/arm.toml"\n', "arm.toml"),
    ("params number", "runs = 2\nparams = 3\n", "params = 3: expected a file path"),
    ("settings other law",
     _RUN + f'settings = "{ROOT}/examples/settings/vertical_3link_msac.toml"\n',
     "is for the msac law; the sweep's controller is nonadaptive"),
    ("trajectory and laps", _RUN + 'laps = 2\ntrajectory = '
     f'"{ROOT}/examples/trajectories/pick_and_place.toml"\n', "laps shape the default square"),
    ("vary not a table", _RUN + '[vary]\n"joints.stiffness" = 500.0\n', "one distribution"),
    ("vary two dists", _RUN + '[vary]\n"joints.stiffness" = {uniform = [1.0, 2.0], '
     'normal = [1.0, 0.1]}\n', "one distribution"),
    ("vary unknown dist", _RUN + '[vary]\n"joints.stiffness" = {beta = [1.0, 2.0]}\n',
     "distribution 'beta'"),
    ("vary uniform 3 numbers", _RUN + '[vary]\n"joints.stiffness" = {uniform = [1, 2, 3]}\n',
     "uniform needs 2 numbers"),
    ("vary uniform reversed", _RUN + '[vary]\n"joints.stiffness" = {uniform = [2.0, 1.0]}\n',
     "low end"),
    ("vary normal sd negative", _RUN + '[vary]\n"joints.stiffness" = {normal = [1.0, -1.0]}\n',
     "standard deviation"),
    ("vary choice empty", _RUN + '[vary]\n"joints.stiffness" = {choice = []}\n',
     "choice needs one or more"),
    ("vary nan", _RUN + '[vary]\n"joints.stiffness" = {fixed = nan}\n', "finite numbers"),
    ("vary group unknown", _RUN + '[vary]\n"motors.inertia" = {fixed = 1.0}\n',
     "allowed groups"),
    ("vary field unknown", _RUN + '[vary]\n"joints.stifness" = {fixed = 1.0}\n',
     "Joint has no field 'stifness'"),
    ("vary link field", _RUN + '[vary]\n"links.weight" = {fixed = 1.0}\n',
     "Link has no field 'weight'"),
    ("vary rotor field", _RUN + '[vary]\n"rotors.ratio" = {fixed = 1.0}\n',
     "Rotor has no field 'ratio'"),
    ("vary friction field", _RUN + '[vary]\n"friction.gamma7" = {fixed = 1.0}\n',
     "Friction has no field 'gamma7'"),
    ("vary settings field", _RUN + '[vary]\n"settings.gamma_pp" = {fixed = 1.0}\n',
     "NonadaptiveSettings has no field 'gamma_pp'"),
    ("vary reference field", _RUN + '[vary]\n"reference.zeta" = {fixed = 1.0}\n',
     "ReferenceSettings has no field 'zeta'"),
    ("vary index too large", _RUN + '[vary]\n"joints[2].a2" = {fixed = 1.0}\n',
     "the arm has 2 joints"),
    ("vary index text", _RUN + '[vary]\n"joints[one].a2" = {fixed = 1.0}\n',
     "write group[index].field"),
    ("vary gravity field", _RUN + '[vary]\n"gravity.g" = {fixed = 1.0}\n',
     "gravity alone for gravity"),
    ("vary no field", _RUN + '[vary]\n"joints" = {fixed = 1.0}\n', "write group.field"),
]


# -- parameter files ----------------------------------------------------------------------

_ARM = '[[links]]\nlength = 1.0\nmass = 1.0\n[[joints]]\nstiffness = 100.0\nrotor_inertia = 0.01\n'
PARAMS = [
    ("friction_scope unknown", 'friction_scope = "spong"\n' + _ARM, "friction_scope = 'spong'"),
    ("friction_scope number", "friction_scope = 1\n" + _ARM, "friction_scope = 1"),
    ("gravity negative", "gravity = -9.81\n" + _ARM, "gravity = -9.81"),
    ("gear 0", _ARM + "gear_ratio = 0.0\n", "gear_ratio = 0.0"),
    ("motor friction gamma3 > gamma2", _ARM + "[joints.motor_friction]\ngamma2 = 1.0\n"
     "gamma3 = 2.0\n", "joints[0].motor_friction: Friction.gamma3 = 2 is out of range"),
    ("friction unknown gamma", _ARM + "[joints.friction]\ngamma9 = 1.0\n",
     "unknown key 'gamma9'"),
    ("torque limit 0", _ARM + "torque_limit = 0.0\n", "torque_limit = 0.0"),
    ("damping negative", _ARM + "damping = -1.0\n", "damping = -1.0"),
    ("schema 2", "schema = 2\n" + _ARM, "reads schema 1"),
    ("links and joints differ", _ARM + '[[links]]\nlength = 1.0\nmass = 1.0\n',
     "2 [[links]] but 1 [[joints]]"),
]


# -- the CLI (one line on stderr, its exit code) ------------------------------------------

LAB = str(ARMS / "lab_2link.toml")
CLI = [
    (["rest", "--q", "1,2,3"], "the arm has 2 links; got 3 angles", 2),
    (["rest", "--q", "x"], "comma-separated numbers", 2),
    (["rest", "--model", "soft"], "invalid choice", 2),
    (["rest", "--params", "/no/such.toml"], "/no/such.toml", 4),
    (["stability", "--model", "linear", "--check", "-1"], "--check -1: allowed range", 2),
    (["stability", "--model", "linear", "--check", "51"], "--check 51", 2),
    (["stability", "--model", "linear", "--kd", "1e7"], "kd = [10000000.0]", 2),
    (["stability", "--model", "linear", "--kp", "nan"], "kp = [nan]", 2),
    (["stability", "--model", "linear", "--kp", "0:1:600", "--kd", "0:1:600"],
     "allowed up to 250,000", 2),
    (["simulate", "--model", "linear", "--controller", "nonadaptive", "--dt-out", "0"],
     "simulate.dt_out", 2),
    (["simulate", "--model", "linear", "--controller", "nonadaptive", "--dt-out", "x"],
     "invalid float", 2),
    (["simulate", "--model", "linear", "--controller", "nonadaptive", "--trajectory",
      str(ROOT / "examples" / "trajectories" / "pick_and_place.toml"), "--side", "1"],
     "shape the default square", 2),
    (["simulate", "--model", "linear", "--controller", "nonadaptive", "--params", LAB,
      "--side", "5"], "leaves the workspace", 2),
    (["simulate", "--model", "linear", "--controller", "nonadaptive", "--bogus"],
     "unrecognized argument --bogus", 2),
    (["c-report", "--target", "cortex-m4f", "--generated", "/tmp"],
     "--generated is the host report's", 2),
    (["compare", "--seed", "-3"], "must be a whole number >= 0, got -3", 2),
    (["compare", "--against", "nofile.py:f"], "nofile.py: no such file", 4),
    (["compare", "--against", "model.txt:f"], "a .py file", 2),
    (["reproduce", "--out", "/proc/fjmodel-bad", "--no-long"], "cannot take the output", 2),
    (["equations", "--model", "linear", "--params", "/no/such.toml"], "/no/such.toml", 4),
    (["equations", "--model", "rigid", "--urdf", "/no/such.urdf"], "no such URDF file", 4),
    (["equations", "--model", "linear", "--drives", "d.toml"], "--drives goes with --urdf", 2),
    (["equations", "--model", "rigid", "--urdf", "r.urdf", "--params", "a.toml"],
     "--params (a planar arm) and --urdf (a spatial robot): give one", 2),
    (["codegen", "--model", "rigid", "--out", "x"], "--model goes with --urdf", 2),
    (["equations", "--model", "rigid", "--entry", "M(1,1)"], "--entry goes with --urdf", 2),
]


# -- FMU lifecycle and steps ---------------------------------------------------------------

FMU = [
    ("step before init", "plant", "none", ("step", 0.0, 1e-3), "not initialized"),
    ("step in init mode", "plant", "init", ("step", 0.0, 1e-3), "in initialization mode"),
    ("step after terminate", "plant", "terminated", ("step", 0.0, 1e-3), "terminated"),
    ("step h 0", "plant", "run", ("step", 0.0, 0.0), "allowed h > 0"),
    ("step h negative", "plant", "run", ("step", 0.0, -1e-3), "allowed h > 0"),
    ("step h nan", "plant", "run", ("step", 0.0, math.nan), "allowed h > 0"),
    ("step h inf", "plant", "run", ("step", 0.0, math.inf), "allowed h > 0"),
    ("step h 1e9", "plant", "run", ("step", 0.0, 1e9), "allowed at most 10000000 per call"),
    ("step h 1e16", "plant", "run", ("step", 0.0, 1e16), "allowed at most 10000000"),
    ("step wrong t", "plant", "run", ("step", 5.0, 1e-3), "but the FMU is at 0"),
    ("loop h 1e9", "closed_loop", "run", ("step", 0.0, 1e9), "allowed at most 10000000"),
    ("loop h 1e300", "closed_loop", "run", ("step", 0.0, 1e300), "allowed at most"),
    ("controller h 1e9", "controller", "run", ("step", 0.0, 1e9), "controller samples"),
    ("rk4_step 0", "plant", "none", ("set", "rk4_step", 0.0), "rk4_step = 0 is out of range"),
    ("rk4_step negative", "plant", "none", ("set", "rk4_step", -1e-3), "rk4_step"),
    ("rk4_step 2 ms", "plant", "none", ("set", "rk4_step", 2e-3), "rk4_step"),
    ("rk4_step nan", "plant", "none", ("set", "rk4_step", math.nan), "rk4_step"),
    ("loop rk4_step 1 s", "closed_loop", "none", ("set", "rk4_step", 1.0), "rk4_step"),
    ("sample period 1e-300", "controller", "none", ("set", "sample_period", 1e-300),
     "sample_period"),
    ("sample period 1e-7", "controller", "none", ("set", "sample_period", 1e-7),
     "[1e-06, "),
    ("sample period 0", "controller", "none", ("set", "sample_period", 0.0), "sample_period"),
    ("sample period 1", "controller", "none", ("set", "sample_period", 1.0), "sample_period"),
]


# ------------------------------------------------------------------------------------------

_PY = [(area, name, make, message) for area, rows in (
    ("open loop", OPEN_LOOP), ("stability", STABILITY), ("compare", COMPARE))
    for name, make, message in rows]


@pytest.mark.parametrize("area, name, make, message", _PY,
                         ids=[f"{a}:{n}" for a, n, _, _ in _PY])
def test_python_api(area, name, make, message):
    with pytest.raises(ValueError) as err:
        make()
    assert message in str(err.value), str(err.value)
    assert "\n" not in str(err.value)


@pytest.mark.parametrize("index", range(3))
def test_candidate_files(index, tmp_path):
    name, make, message = _compare_file_cases(tmp_path)[index]
    with pytest.raises(ValueError, match=message):
        make()


@pytest.mark.parametrize("name, file, text, message", TRAJECTORIES,
                         ids=[n for n, *_ in TRAJECTORIES])
def test_trajectory_files(name, file, text, message, tmp_path):
    f = tmp_path / file
    f.write_text(text)
    with pytest.raises(ValueError) as err:
        fj.read_trajectory(f)
    assert message in str(err.value) and str(f) in str(err.value), str(err.value)
    assert "\n" not in str(err.value)


@pytest.mark.parametrize("name, text, message", SWEEPS, ids=[n for n, *_ in SWEEPS])
def test_sweep_files(name, text, message, tmp_path):
    pytest.importorskip("pyarrow")
    f = tmp_path / "s.toml"
    f.write_text(text)
    with pytest.raises(ValueError) as err:
        fj.load_sweep(f)
    assert message in str(err.value) and "s.toml" in str(err.value), str(err.value)
    assert "\n" not in str(err.value)


@pytest.mark.parametrize("name, text, message", PARAMS, ids=[n for n, *_ in PARAMS])
def test_parameter_files(name, text, message, tmp_path):
    f = tmp_path / "arm.toml"
    f.write_text(text)
    with pytest.raises(ValueError) as err:
        fj.load_parameters(f)
    assert message in str(err.value) and "arm.toml" in str(err.value), str(err.value)


@pytest.mark.parametrize("argv, message, code", CLI, ids=[" ".join(a) for a, _, _ in CLI])
def test_cli(argv, message, code, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    check_cli_error(argv, message, code, capsys)


@pytest.fixture(scope="module")
def fmus(tmp_path_factory):
    pytest.importorskip("fmpy")
    if shutil.which("gcc") is None:
        pytest.skip("gcc not installed")
    from fjmodel.codegen.fmu import write_fmu
    from fjmodel.codegen.registry import ExportConfig
    out = tmp_path_factory.mktemp("bad-fmus")
    cfg = ExportConfig.paper()
    return {kind: write_fmu(out / f"{kind}.fmu", kind, cfg, "linear")
            for kind in ("plant", "controller", "closed_loop")}


def _slave(path, messages):
    import fmpy
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import (FMU2Slave, fmi2CallbackAllocateMemoryTYPE,
                           fmi2CallbackFreeMemoryTYPE, fmi2CallbackFunctions,
                           fmi2CallbackLoggerTYPE)
    md = read_model_description(path)
    s = FMU2Slave(guid=md.guid, unzipDirectory=extract(path),
                  modelIdentifier=md.coSimulation.modelIdentifier, instanceName="bad")
    cb = fmi2CallbackFunctions()
    cb.logger = fmi2CallbackLoggerTYPE(lambda c, n, st, cat, msg: messages.append(msg.decode()))
    cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(fmpy.calloc)
    cb.freeMemory = fmi2CallbackFreeMemoryTYPE(fmpy.free)
    s.instantiate(callbacks=cb)
    s._callbacks = cb
    return s, {v.name: v.valueReference for v in md.modelVariables}


@pytest.mark.parametrize("name, kind, phase, action, message", FMU, ids=[n for n, *_ in FMU])
@pytest.mark.slow
def test_fmu(fmus, name, kind, phase, action, message):
    """Every bad call is fmi2Error with a logged message, never fmi2OK nor a hang."""
    messages = []
    s, vr = _slave(fmus[kind], messages)
    if phase != "none":
        s.setupExperiment(startTime=0.0)
        s.enterInitializationMode()
    if phase in ("run", "terminated"):
        s.exitInitializationMode()
    if phase == "terminated":
        s.terminate()
    with pytest.raises(Exception):
        if action[0] == "step":
            s.doStep(currentCommunicationPoint=action[1], communicationStepSize=action[2])
        else:
            s.setReal([vr[action[1]]], [action[2]])
    assert messages and message in messages[-1], messages


CASES = {"open loop": len(OPEN_LOOP), "stability grids": len(STABILITY),
         "compare candidates": len(COMPARE) + 3, "trajectory files": len(TRAJECTORIES),
         "sweep files": len(SWEEPS), "parameter files": len(PARAMS), "cli": len(CLI),
         "fmu lifecycle and steps": len(FMU)}


def test_the_new_areas_hold_enough_cases():
    """The issue asks for at least 150 new cases in these areas."""
    assert sum(CASES.values()) >= 150, CASES
