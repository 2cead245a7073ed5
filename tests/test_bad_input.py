"""Bad input is never silent: each case below is one clear error naming what is wrong and
what is allowed (Python API: a ValueError; the CLI: one line, its own exit code, no
traceback; files: whole or nothing). The embedded C API's cases are fj_api_test's
(test_codegen.py::test_embedded_api_contract) and the fuzz targets'.

Counts by area are in ``CASES`` (test_the_suite_is_large_enough)."""

import math
import subprocess
import sys

import numpy as np
import pytest
from conftest import check_cli_error

from fjmodel import MsacSettings, NonadaptiveSettings, ReferenceSettings, build_model, square
from fjmodel.control.analysis import FrozenGains, kd_limit, linearize, stability_map
from fjmodel.control.law import Law, law_named
from fjmodel.control.limits import OperatingLimits
from fjmodel.core.kinematics import inverse_kinematics
from fjmodel.core.params import Friction, Joint, Link, ParameterLayout, Rotor, paper_parameters
from fjmodel.sim.simulate import DivergenceBounds, simulate
from fjmodel.sim.trajectory import circle, line, path_configurations

LIN = build_model("linear")
Q = path_configurations(square(), (4.5, 4.5), "up", 4)


def _sim(**kw):
    return simulate(LIN, square(), NonadaptiveSettings(), **kw)


PYTHON = {
    "parameters": [
        ("link length 1e150", lambda: Link.uniform_rod(1e150, 1.0), "Link.length"),
        ("link mass inf", lambda: Link(1.0, math.inf, 0.5, 0.1), "Link.mass"),
        ("link com string", lambda: Link(1.0, 1.0, "mid", 0.1), "Link.com"),
        ("link inertia None", lambda: Link(1.0, 1.0, 0.5, None), "Link.inertia"),
        ("rotor inertia -1", lambda: Rotor(-1.0), "Rotor.inertia"),
        ("rotor inertia True", lambda: Rotor(True), "Rotor.inertia"),
        ("joint stiffness nan", lambda: Joint(math.nan, 1, 1, 0, 1), "Joint.stiffness"),
        ("joint a_sw 1e20", lambda: Joint(1, 1, 1, 0, 1e20), "Joint.a_sw"),
        ("friction gamma5 -1", lambda: Friction(0, 1, 1, 0, -1, 0), "Friction.gamma5"),
        ("n_links 0", lambda: paper_parameters(0), "n_links"),
        ("n_links 2.5", lambda: paper_parameters(2.5), "n_links"),
        ("n_links True", lambda: ParameterLayout(True), "n_links"),
        ("unpack NaN", lambda: ParameterLayout(2).unpack(np.full(51, np.nan)), "not finite"),
        ("with_joints negative", lambda: paper_parameters().with_joints(stiffness=-1),
         "Joint.stiffness"),
        ("limits negative", lambda: OperatingLimits(max_dt=-1), "OperatingLimits.max_dt"),
        ("limits nan", lambda: OperatingLimits(max_torque=math.nan), "max_torque"),
        ("divergence bound 0", lambda: DivergenceBounds(max_rate=0), "DivergenceBounds"),
    ],
    "models": [
        ("unknown kind", lambda: build_model("elastic"), "allowed: rigid, linear"),
        ("13 links", lambda: build_model("linear", n_links=13), "allowed range [1, 12]"),
        ("links mismatch", lambda: build_model("linear", paper_parameters(3), n_links=2),
         "n_links = 2"),
        ("coupling on rigid", lambda: build_model("rigid", rotor_coupling="energy"), "rigid"),
        ("x scalar", lambda: LIN.forward_dynamics(0.1, [1, 2]), "got a scalar"),
        ("x None", lambda: LIN.forward_dynamics(None, [1, 2]), "got None"),
        ("x short", lambda: LIN.forward_dynamics(np.zeros(7), [1, 2]), "expected 8"),
        ("x NaN", lambda: LIN.forward_dynamics([np.nan] * 8, [1, 2]), "finite"),
        ("x matrix", lambda: LIN.forward_dynamics(np.zeros((2, 4)), [1, 2]), "shape (2, 4)"),
        ("tau short", lambda: LIN.forward_dynamics(np.zeros(8), [1.0]), "tau: expected 2"),
        ("tau string", lambda: LIN.forward_dynamics(np.zeros(8), "12"), "tau"),
        ("q of 3", lambda: LIN.mass_matrix([0, 0, 0]), "q: expected 2"),
        ("energy x inf", lambda: LIN.energy([np.inf] * 8), "finite"),
        ("rigid has no S", lambda: build_model("rigid").coupling_matrix([0, 0]), "no coupling"),
        ("IK out of reach", lambda: inverse_kinematics((10.0, 0.0), (4.5, 4.5), "up"),
         "out of reach"),
        ("IK NaN point", lambda: inverse_kinematics((math.nan, 0.0), (4.5, 4.5), "up"),
         "out of reach"),
        ("IK 3 links beyond reach", lambda: inverse_kinematics((3.5, 0.0), (1, 1, 1), "up"),
         "out of reach"),
        ("IK bad elbow", lambda: inverse_kinematics((5.0, 0.0), (4.5, 4.5), "left"),
         "allowed: up, down"),
    ],
    "paths": [
        ("side nan", lambda: square(side=math.nan), "square.side"),
        ("side 0", lambda: square(side=0), "square.side"),
        ("side -3", lambda: square(side=-3), "square.side"),
        ("side string", lambda: square(side="big"), "square.side"),
        ("time nan", lambda: square(time_per_side=math.nan), "square.time_per_side"),
        ("time 0", lambda: square(time_per_side=0), "square.time_per_side"),
        ("repetitions 0", lambda: square(repetitions=0), "repetitions"),
        ("repetitions 1.5", lambda: square(repetitions=1.5), "repetitions"),
        ("repetitions True", lambda: square(repetitions=True), "repetitions"),
        ("repetitions 1e6", lambda: square(repetitions=10**6), "[1, 10000]"),
        ("center NaN", lambda: square(center=(math.nan, 0)), "center"),
        ("center 3-d", lambda: square(center=(0, 0, 0)), "center"),
        ("circle radius 0", lambda: circle(0.0, 10.0), "circle.radius"),
        ("circle period nan", lambda: circle(1.0, math.nan), "circle.period"),
        ("circle 2 pieces", lambda: circle(1.0, 10.0, pieces_per_turn=2), "pieces_per_turn"),
        ("line duration 0", lambda: line((0, 5), (1, 5), 0.0), "line.duration"),
        ("line start inf", lambda: line((math.inf, 5), (1, 5), 1.0), "start"),
        ("configurations 0", lambda: path_configurations(square(), (4.5, 4.5), "up", 0),
         "n_points"),
    ],
    "simulate": [
        ("t_end -5", lambda: _sim(t_end=-5), "simulate.t_end"),
        ("t_end 0", lambda: _sim(t_end=0), "simulate.t_end"),
        ("t_end nan", lambda: _sim(t_end=math.nan), "simulate.t_end"),
        ("t_end 1e7", lambda: _sim(t_end=1e7), "simulate.t_end"),
        ("dt_out nan", lambda: _sim(dt_out=math.nan), "simulate.dt_out"),
        ("dt_out 0", lambda: _sim(dt_out=0), "simulate.dt_out"),
        ("dt_out 1e-6", lambda: _sim(dt_out=1e-6), "samples"),
        ("rk4_step 1e-7", lambda: _sim(integrator="rk4", rk4_step=1e-7), "RK4 steps"),
        ("rk4_step -1", lambda: _sim(integrator="rk4", rk4_step=-1), "simulate.rk4_step"),
        ("rtol -1", lambda: _sim(rtol=-1), "simulate.rtol"),
        ("rtol 1", lambda: _sim(rtol=1.0), "simulate.rtol"),
        ("atol nan", lambda: _sim(atol=math.nan), "simulate.atol"),
        ("integrator euler", lambda: _sim(integrator="euler"), "allowed: auto, compiled, cvodes, rk4"),
        ("elbow sideways", lambda: _sim(elbow="sideways"), "allowed: up, down"),
        ("gains a string", lambda: simulate(LIN, square(), "pid"), "settings of a control law"),
        ("model a string", lambda: simulate("linear", square(), NonadaptiveSettings()),
         "must be a Model"),
        ("path a list", lambda: simulate(LIN, [(0, 0)], NonadaptiveSettings()), "must be a Trajectory"),
        ("reference a dict", lambda: simulate(LIN, square(), MsacSettings(), {"wn": 1}),
         "ReferenceSettings"),
        ("bounds a dict", lambda: _sim(bounds={"max_rate": 1}), "DivergenceBounds"),
        ("rigid model", lambda: simulate(build_model("rigid"), square(), NonadaptiveSettings()),
         "flexible-joint model"),
        ("square off the workspace", lambda: simulate(LIN, square(side=13), MsacSettings()),
         "leaves the workspace"),
        ("square in the base", lambda: simulate(LIN, square(side=0.05), MsacSettings()),
         "inner singular region"),
    ],
    "settings": [
        ("msac gamma nan", lambda: MsacSettings(gamma_pp=math.nan), "MsacSettings.gamma_pp"),
        ("msac sigma 1", lambda: MsacSettings(sigma_d=1.0), "MsacSettings.sigma_d"),
        ("msac kv -1", lambda: MsacSettings(kv=-1), "MsacSettings.kv"),
        ("msac bound 0", lambda: MsacSettings(kp_integral_max=0), "MsacSettings.kp_integral_max"),
        ("msac bound -inf", lambda: MsacSettings(kd_integral_max=-math.inf), "kd_integral_max"),
        ("msac tracks", lambda: MsacSettings(tracks="mouse"), "unknown tracked signal"),
        ("nonadaptive kp inf", lambda: NonadaptiveSettings(kp=math.inf), "NonadaptiveSettings.kp"),
        ("nonadaptive kd 1e9", lambda: NonadaptiveSettings(kd=1e9), "NonadaptiveSettings.kd"),
        ("reference wn 1e5", lambda: ReferenceSettings(wn=1e5), "ReferenceSettings.wn"),
        ("reference xi nan", lambda: ReferenceSettings(xi=math.nan), "ReferenceSettings.xi"),
        ("reference form", lambda: ReferenceSettings(form="cubic"), "unknown reference form"),
        ("reference start", lambda: ReferenceSettings(initial="late"), "reference initial"),
        ("unknown law", lambda: law_named("pid"), "allowed: "),
        ("law name", lambda: Law(name="Bad Name", title="", state=(), monitor=(),
                                 expressions=None), "lower-case identifier"),
        ("law ranges", lambda: Law(name="x", title="", settings=("a",), state=(), monitor=(),
                                   expressions=None, settings_ranges=(1, 2)),
         "settings ranges"),
        ("law settings twice", lambda: Law(name="x", title="", settings=("kv",), state=(),
                                           monitor=(), expressions=None,
                                           settings_type=MsacSettings), "declared by MsacSettings"),
        ("law ceilings", lambda: Law(name="x", title="", settings=("a",), state=("z",),
                                     monitor=(), expressions=None, state_ceilings=("b",)),
         "state_ceilings"),
    ],
    "analysis": [
        ("kd negative", lambda: stability_map(LIN, [7.0], [-1.0, 5.0], Q), "kd = "),
        ("kp empty", lambda: stability_map(LIN, [], [5.0], Q), "kp is empty"),
        ("kv nan", lambda: stability_map(LIN, [7.0], [5.0], Q, kv=math.nan), "kv = "),
        ("configurations 3-wide", lambda: stability_map(LIN, [1.0], [1.0], np.zeros((2, 3))),
         "configurations"),
        ("configurations empty", lambda: stability_map(LIN, [1.0], [1.0], np.zeros((0, 2))),
         "configurations"),
        ("kd_limit kp -1", lambda: kd_limit(LIN, -1.0, Q), "kp = -1"),
        ("linearize x short", lambda: linearize(LIN, np.zeros(7), np.zeros(4), np.zeros(4)),
         "expected (8,)"),
        ("linearize ke inf", lambda: linearize(LIN, np.zeros(8), np.zeros(4), [1, 1, 1, np.inf]),
         "4 finite gains"),
        ("linearize target nan", lambda: linearize(LIN, np.zeros(8), [np.nan] * 4, [1] * 4),
         "target"),
        ("frozen gains", lambda: FrozenGains.parse("all"), "allowed: integral, total"),
    ],
    "export": [
        ("duplicate laws", lambda: _export(settings=(MsacSettings(), MsacSettings())),
         "one settings object per law"),
        ("no laws", lambda: _export(settings=()), "at least one law"),
        ("generate over a folder", lambda: _generate_into_foreign(), "not a folder of generated"),
        ("native laps 0", lambda: _native(laps=0), "laps"),
        ("native dt 1", lambda: _native(dt=1.0), "dt = 1"),
        ("native rigid", lambda: _native(model="rigid"), "closed loops"),
        ("native tracks", lambda: _native(settings=MsacSettings(tracks="command")), "tracks"),
    ],
}


def _export(**kw):
    from fjmodel.codegen.registry import ExportConfig
    return ExportConfig(**kw)


def _generate_into_foreign():
    import tempfile
    from pathlib import Path

    from fjmodel.codegen.generate import generate
    d = Path(tempfile.mkdtemp())
    (d / "my_notes.txt").write_text("mine")
    try:
        return generate(d)
    finally:
        assert (d / "my_notes.txt").read_text() == "mine"      # never deleted


def _native(model="linear", **kw):
    from fjmodel.codegen.native import run_square
    return run_square(model, "msac", paper_parameters(), **kw)


_ALL = [(area, name, make, message) for area, rows in PYTHON.items()
        for name, make, message in rows]


@pytest.mark.parametrize("area, name, make, message", _ALL, ids=[f"{a}:{n}" for a, n, _, _ in _ALL])
def test_python_api(area, name, make, message):
    with pytest.raises(ValueError) as err:
        make()
    assert message in str(err.value), str(err.value)
    assert "\n" not in str(err.value)


CLI = [
    (["simulate", "--model", "x", "--controller", "msac"], "invalid choice", 2),
    (["simulate", "--model", "linear", "--controller", "pid"], "invalid choice", 2),
    (["simulate", "--model", "linear"], "give --controller", 2),
    (["simulate", "--model", "linear", "--controller", "msac", "--repetitions", "0"],
     "integer >= 1", 2),
    (["simulate", "--model", "linear", "--controller", "msac", "--repetitions", "two"],
     "integer >= 1", 2),
    (["simulate", "--model", "linear", "--controller", "msac", "--repetitions", "10000"],
     "samples", 2),
    (["simulate", "--model", "linear", "--controller", "msac", "--stiffness", "nan"],
     "Joint.stiffness", 2),
    (["simulate", "--model", "linear", "--controller", "msac", "--stiffness", "abc"],
     "invalid float", 2),
    (["simulate", "--model", "linear", "--controller", "msac", "--side", "-1"],
     "square.side", 2),
    (["simulate", "--model", "linear", "--controller", "msac", "--side", "13"],
     "leaves the workspace", 2),
    (["simulate", "--model", "linear", "--controller", "msac", "--wn", "0"],
     "ReferenceSettings.wn", 2),
    (["simulate", "--model", "linear", "--controller", "msac", "--xi", "inf"],
     "ReferenceSettings.xi", 2),
    (["simulate", "--model", "linear", "--controller", "msac", "--tracks", "x"],
     "invalid choice", 2),
    (["simulate", "--model", "linear", "--controller", "msac", "--elbow", "left"],
     "invalid choice", 2),
    (["simulate", "--model", "linear", "--controller", "msac", "--out", "run.txt"],
     "allowed suffixes .csv, .npz", 2),
    (["simulate", "--model", "linear", "--controller", "msac", "--out", "/no/such/run.csv"],
     "does not exist", 2),
    (["simulate", "--model", "linear", "--controller", "msac", "--plot", "run.pdf"],
     "allowed suffixes .png", 2),
    (["simulate", "--model", "linear", "--controller", "msac", "--out", "."],
     "allowed suffixes", 2),
    (["simulate", "--model", "nonlinear", "--controller", "msac", "--stiffness", "300"],
     "--stiffness sets", 2),
    (["simulate", "--model", "linear", "--controller", "msac", "--stiffness", "200",
      "--repetitions", "2"], "diverged at t =", 3),
    (["equations", "--model", "linear", "--n-links", "50"], "allowed range [1, 12]", 2),
    (["equations", "--model", "linear", "--n-links", "6"], "at most 4 links", 2),
    (["equations", "--model", "linear", "--n-links", "-1"], "integer >= 1", 2),
    (["equations", "--model", "linear", "--format", "pdf"], "invalid choice", 2),
    (["equations", "--model", "rigid", "--rotor-coupling", "energy"], "allows only 'none'", 2),
    (["compare", "--samples", "0"], "integer >= 1", 2),
    (["compare", "--seed", "x"], "--seed: must be a whole number >= 0, got 'x'", 2),
    (["figures", "--only", "bode"], "allowed: stiffness, friction", 2),
    (["stability", "--model", "linear", "--kd", "5:1:3"], "--kd '5:1:3'", 2),
    (["stability", "--model", "linear", "--kp", "0:1:0"], "--kp '0:1:0'", 2),
    (["stability", "--model", "linear", "--kv", "-1"], "kv = -1", 2),
    (["stability", "--model", "linear", "--points", "0"], "integer >= 1", 2),
    (["stability", "--model", "linear", "--plot", "m.svg"], "allowed suffixes .png", 2),
    (["reproduce"], "required", 2),
    (["reproduce", "--out", "o", "--only", "fig99"], "unknown scenario", 2),
    (["reproduce", "--out", "o", "--laps", "0"], "integer >= 1", 2),
    (["calibrate", "--workers", "0"], "integer >= 1", 2),
    (["c-report", "--min-ms", "-5"], "--min-ms -5", 2),
    (["check-c", "--samples", "0"], "integer >= 1", 2),
    (["nonsense"], "invalid choice", 2),
]


@pytest.mark.parametrize("argv, message, code", CLI, ids=[" ".join(a) for a, _, _ in CLI])
def test_cli(argv, message, code, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    check_cli_error(argv, message, code, capsys)


def test_cli_errors_carry_no_traceback_in_a_process(tmp_path):
    """The installed command, as a user runs it."""
    r = subprocess.run([sys.executable, "-m", "fjmodel.cli", "simulate", "--model", "linear",
                        "--controller", "msac", "--stiffness", "-5"], capture_output=True,
                       text=True, cwd=tmp_path)
    assert r.returncode == 2 and "Traceback" not in r.stderr
    assert r.stderr.strip().count("\n") == 0 and "Joint.stiffness" in r.stderr


def test_files_are_whole_or_absent(tmp_path, monkeypatch):
    """An interrupted reproduce leaves the previous output whole (and no temporary
    folder), and outputs never mix runs."""
    from fjmodel.study import report
    out = tmp_path / "out"
    report.reproduce(out, only=["linear_nonadaptive"], long=False, figures=False,
                     progress=lambda m: None)
    before = {p.name: p.read_bytes() for p in out.iterdir()}

    def broken(*args, **kw):
        raise KeyboardInterrupt
    monkeypatch.setattr(report, "markdown", broken)
    with pytest.raises(KeyboardInterrupt):
        report.reproduce(out, only=["linear_adaptive"], long=False, figures=False,
                         progress=lambda m: None)
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before
    assert [p.name for p in tmp_path.iterdir()] == ["out"]
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "notes.txt").write_text("keep")
    with pytest.raises(ValueError, match="not an earlier fjm reproduce output"):
        report.reproduce(mine, only=["linear_nonadaptive"], long=False, progress=lambda m: None)
    assert (mine / "notes.txt").read_text() == "keep"


def test_samples_are_written_atomically(tmp_path, monkeypatch):
    from fjmodel.sim import output
    run = simulate(LIN, square(), NonadaptiveSettings(), t_end=2.0)
    path = output.write_samples(run, tmp_path / "run.csv")
    first = path.read_bytes()
    assert first.splitlines()[1].startswith(b"# units: s,m,m")
    monkeypatch.setattr(output.np, "savetxt", lambda *a, **k: (_ for _ in ()).throw(OSError))
    with pytest.raises(OSError):
        output.write_samples(run, path)
    assert path.read_bytes() == first and len(list(tmp_path.iterdir())) == 1


CASES = {area: len(rows) for area, rows in PYTHON.items()}
CASES["cli"] = len(CLI) + 1
CASES["files"] = 3


def test_the_suite_is_large_enough():
    """With fj_api_test's 109 C checks and the fuzz targets, the suite holds well over the
    150 cases the issue asks for."""
    assert sum(CASES.values()) >= 150, CASES
