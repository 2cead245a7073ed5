"""FMI 2.0 FMUs: checked by two real clients (FMPy, fmu-manipulation-toolbox), simulated
by FMPy against Python, co-simulated, rebuilt from their sources, and refusing bad input."""

import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

fmpy = pytest.importorskip("fmpy")
from fmpy import extract, read_model_description, simulate_fmu  # noqa: E402
from fmpy.fmi2 import (FMU2Slave, fmi2CallbackAllocateMemoryTYPE,  # noqa: E402
                       fmi2CallbackFreeMemoryTYPE, fmi2CallbackFunctions,
                       fmi2CallbackLoggerTYPE)
from fmpy.validation import validate_fmu  # noqa: E402

import fjmodel as fj  # noqa: E402
import fjmodel.sim.simulate  # noqa: E402,F401  (fj.sim.simulate below)
from fjmodel.cli import main  # noqa: E402
from fjmodel.codegen.fmu import write_fmu  # noqa: E402
from fjmodel.codegen.registry import ExportConfig, registry  # noqa: E402
from fjmodel.sim.metrics import corner_overshoots  # noqa: E402

#: the C builds, the wheel, the FMUs and the long runs: make test, not make test-fast
pytestmark = pytest.mark.slow

if shutil.which("gcc") is None:
    pytest.skip("gcc not installed", allow_module_level=True)

PAPER = ExportConfig.paper()


@pytest.fixture(scope="module")
def fmus(tmp_path_factory):
    out = tmp_path_factory.mktemp("fmus")
    assert main(["fmu", "--out", str(out)]) == 0
    paths = {p.stem: p for p in out.glob("*.fmu")}
    paths["linear_loop"] = write_fmu(out / "loop_linear.fmu", "closed_loop", PAPER, "linear")
    return paths


def _slave(path, messages=None):
    md = read_model_description(path)
    s = FMU2Slave(guid=md.guid, unzipDirectory=extract(path),
                  modelIdentifier=md.coSimulation.modelIdentifier, instanceName="t")
    if messages is None:
        s.instantiate()
    else:
        cb = fmi2CallbackFunctions()
        cb.logger = fmi2CallbackLoggerTYPE(
            lambda c, name, status, cat, msg: messages.append(msg.decode()))
        cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(fmpy.calloc)
        cb.freeMemory = fmi2CallbackFreeMemoryTYPE(fmpy.free)
        s.instantiate(callbacks=cb)
        s._callbacks = cb                          # keep the callbacks alive
    return s, {v.name: v.valueReference for v in md.modelVariables}


def test_three_fmus_written_and_valid(fmus):
    assert {"fjm_plant_nonlinear", "fjm_controller_msac",
            "fjm_closed_loop_nonlinear_msac"} <= set(fmus)
    for path in fmus.values():
        assert validate_fmu(str(path)) == []
        md = read_model_description(path)
        assert md.modelExchange and md.coSimulation
        names = {v.name for v in md.modelVariables}
        assert {"k_1", "a2_2", "l_1"} <= names                  # the parameter layout


def test_a_second_checker_agrees(fmus):
    import sys
    tool = shutil.which("fmutool") or str(Path(sys.executable).parent / "fmutool")
    if not Path(tool).exists():
        pytest.skip("fmutool (fmu-manipulation-toolbox) not installed")
    for path in fmus.values():
        r = subprocess.run([tool, "-input", str(path), "-check"], capture_output=True,
                           text=True)
        text = r.stdout + r.stderr
        assert r.returncode == 0 and "compliant with FMI-2.0" in text, text
        assert "No semantic error" in text


def test_parameters_carry_units_ranges_and_the_arms_values(fmus):
    md = read_model_description(fmus["fjm_plant_nonlinear"])
    k = next(v for v in md.modelVariables if v.name == "a1_1")
    assert k.causality == "parameter" and float(k.start) == 500.0 and k.unit == "N*m/rad^3"
    assert float(k.min) == 0.0 and float(k.max) == 1e9


@pytest.mark.parametrize("fmi_type", ["CoSimulation", "ModelExchange"])
def test_the_closed_loop_fmu_reproduces_the_paper(fmus, fmi_type):
    r = simulate_fmu(str(fmus["fjm_closed_loop_nonlinear_msac"]), fmi_type=fmi_type,
                     stop_time=60.0, output_interval=0.01, output=["x_p", "y_p"],
                     relative_tolerance=1e-8 if fmi_type == "ModelExchange" else None)
    os_fmu = corner_overshoots(r["time"], np.column_stack([r["x_p"], r["y_p"]]), fj.square())
    py = fj.simulate(fj.build_model("nonlinear", rotor_coupling="as_printed"), fj.square(),
                     fj.MsacSettings())
    np.testing.assert_allclose(os_fmu, fj.evaluate(py).overshoot_m, atol=1e-3)
    np.testing.assert_allclose(os_fmu, [0.111, 0.092, 0.081], atol=2e-3)   # the paper's


def test_a_stiffness_changed_in_the_tool_is_the_arm_with_that_stiffness(fmus):
    """The linear closed loop with k = 200 set as FMU parameters reproduces Python's k = 200
    run (the paper's Fig. 13)."""
    r = simulate_fmu(str(fmus["linear_loop"]), fmi_type="CoSimulation", stop_time=60.0,
                     output_interval=0.01, output=["x_p", "y_p"],
                     start_values={"k_1": 200.0, "k_2": 200.0})
    os_fmu = corner_overshoots(r["time"], np.column_stack([r["x_p"], r["y_p"]]), fj.square())
    soft = fj.build_model("linear", fj.paper_parameters().with_joints(stiffness=200.0))
    np.testing.assert_allclose(os_fmu, fj.evaluate(fj.simulate(soft, fj.square(),
                                                               fj.MsacSettings())).overshoot_m,
                               atol=1e-3)


def test_the_plant_fmu_under_pythons_torques(fmus):
    model = fj.build_model("nonlinear", rotor_coupling="as_printed")
    run = fj.simulate(model, fj.square(), fj.MsacSettings(), integrator="rk4", t_end=10.0,
                      dt_out=1e-3)
    table = np.zeros(len(run.t), dtype=[("time", float), ("tau1", float), ("tau2", float)])
    table["time"], table["tau1"], table["tau2"] = run.t, run.tau[:, 0], run.tau[:, 1]
    r = simulate_fmu(str(fmus["fjm_plant_nonlinear"]), fmi_type="CoSimulation",
                     stop_time=10.0, output_interval=1e-3, input=table,
                     output=["x_p", "y_p"])
    plant = next(e.function for e in registry(PAPER) if e.name == "fj_nonlinear_rk4_step")
    n = len(run.t)          # the exported RK4 step under the same torques, one CasADi call
    x = np.column_stack([run.x[0], np.asarray(plant.mapaccum(n - 1)(
        run.x[0], run.tau[:-1].T, model.p, 1e-3))])
    fk = fj.Kinematics(model.params).functions["fj_forward_kinematics"]
    ys = np.asarray(fk.map(n)(x[:2], np.tile(model.p[:, None], (1, n)))).T
    assert np.hypot(r["x_p"] - ys[:, 0], r["y_p"] - ys[:, 1]).max() < 1e-6   # seen: 7e-14


def test_the_plant_fmu_in_model_exchange(fmus):
    r = simulate_fmu(str(fmus["fjm_plant_nonlinear"]), fmi_type="ModelExchange",
                     stop_time=2.0, output_interval=0.01, output=["q1", "q2"],
                     relative_tolerance=1e-10)
    model = fj.build_model("nonlinear", rotor_coupling="as_printed")
    x0 = fj.sim.simulate.initial_state(model, fj.square(), "up")
    import casadi as ca
    dae = {"x": ca.SX.sym("x", 8)}
    dae["ode"] = model.functions["forward_dynamics"](dae["x"], [0, 0], model.p)
    F = ca.integrator("F", "cvodes", dae, 0.0, list(r["time"][1:]),
                      {"abstol": 1e-12, "reltol": 1e-12})
    q = np.asarray(F(x0=x0)["xf"])[:2].T
    assert np.abs(q - np.column_stack([r["q1"], r["q2"]])[1:]).max() < 1e-6


def test_the_controller_cosimulated_with_the_plant_is_the_sampled_run(fmus):
    """Two FMUs in an FMPy master loop at 1 kHz against the embedded API driving the
    plant in Python (``codegen.single.sampled_run``): the same C, the same numbers."""
    from fjmodel.codegen.build import build
    from fjmodel.codegen.single import sampled_run
    P, pv = _slave(fmus["fjm_plant_nonlinear"])
    C, cv = _slave(fmus["fjm_controller_msac"])
    for s in (P, C):
        s.setupExperiment(startTime=0.0)
        s.enterInitializationMode()
        s.exitInitializationMode()
    names = fj.StateLayout(2, True).names
    px, cx = [pv[k] for k in names], [cv[k + "_meas"] for k in names]
    cu = [cv[k] for k in ("x_d", "y_d", "xdot_d", "ydot_d")]
    dt, n = 1e-3, 20000
    cmd, out = fj.square().command(dt * np.arange(n + 1)), []
    for k in range(n + 1):
        C.setReal(cx, P.getReal(px))
        C.setReal(cu, list(cmd[k]))
        C.doStep(currentCommunicationPoint=k * dt, communicationStepSize=dt)
        tau = C.getReal([cv["tau1"], cv["tau2"]])
        if k % 10 == 0:
            out.append(P.getReal([pv["x_p"], pv["y_p"]]))
        if k < n:
            P.setReal([pv["tau1"], pv["tau2"]], tau)
            P.doStep(currentCommunicationPoint=k * dt, communicationStepSize=dt)
    lib = build("c").shared
    ref = sampled_run(lib, False, PAPER, "nonlinear", "msac", lib)
    assert np.hypot(*(np.array(out) - ref.end_effector[:len(out)]).T).max() < 1e-3  # seen: 0


def test_bad_input_is_an_fmi2error_naming_the_variable(fmus):
    messages = []
    s, vr = _slave(fmus["fjm_plant_nonlinear"], messages)
    for name, value, says in (("a2_1", float("nan"), "a2_1 = nan is out of range"),
                              ("k_1", -5.0, "k_1 = -5 is out of range; allowed (0, 1e+09]"),
                              ("tau1", 1e6, "tau1 = 1e+06 is out of range"),
                              ("der(q1)", 1.0, "der(q1) cannot be set now")):
        with pytest.raises(Exception):
            s.setReal([vr[name]], [value])
        assert says in messages[-1]
    s.setReal([vr["lc_1"]], [5.0])                 # a relation, checked at initialization
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    with pytest.raises(Exception):
        s.exitInitializationMode()
    assert messages[-1] == "lc_1 = 5 must be <= l_1 = 4.5"


def test_the_fmu_never_returns_nan_with_ok(fmus):
    """Joints a million times stiffer (a2 = 1e9, in range) make the FMU's 1 ms RK4 blow up:
    each step either stays finite or is an fmi2Error naming the state that left the
    finite numbers, never NaN with fmi2OK."""
    messages = []
    s, vr = _slave(fmus["fjm_plant_nonlinear"], messages)
    s.setReal([vr["a2_1"], vr["a2_2"]], [1e9, 1e9])
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    s.exitInitializationMode()
    s.setReal([vr["tau1"], vr["tau2"]], [10.0, -10.0])
    names = fj.StateLayout(2, True).names
    failed = False
    for k in range(2000):
        try:
            s.doStep(currentCommunicationPoint=0.1 * k, communicationStepSize=0.1)
        except Exception:
            failed = True
            break
        assert np.all(np.isfinite(s.getReal([vr[n] for n in names])))
    assert failed and "not finite" in messages[-1]


def test_rebuilt_from_its_sources(fmus, tmp_path):
    if shutil.which("cmake") is None:
        pytest.skip("cmake not installed")
    from fmpy.build import build_platform_binary
    unzipped = Path(extract(fmus["fjm_closed_loop_nonlinear_msac"], str(tmp_path / "x")))
    shutil.rmtree(unzipped / "binaries")
    (tmp_path / "build").mkdir()
    build_platform_binary(unzipped, build_dir=tmp_path / "build")
    a = simulate_fmu(str(unzipped), fmi_type="CoSimulation", stop_time=5.0, output=["x_p"])
    b = simulate_fmu(str(fmus["fjm_closed_loop_nonlinear_msac"]), fmi_type="CoSimulation",
                     stop_time=5.0, output=["x_p"])
    np.testing.assert_allclose(a["x_p"], b["x_p"], rtol=0, atol=1e-12)


def test_your_arm_as_an_fmu(tmp_path):
    arm = Path(__file__).resolve().parents[1] / "examples" / "arms" / "vertical_3link.toml"
    assert main(["fmu", "--out", str(tmp_path), "--kind", "plant", "--params", str(arm)]) == 0
    path = tmp_path / "fjm_plant_nonlinear.fmu"
    assert validate_fmu(str(path)) == []
    md = read_model_description(path)
    assert {"q3", "gravity", "N_3", "tau3"} <= {v.name for v in md.modelVariables}
    params = fj.load_parameters(arm)
    model = fj.build_model("nonlinear", params)
    x0 = model.rest_state(fj.inverse_kinematics(fj.fitted_square(params).command(0.0)[:2],
                                                [lk.length for lk in params.links], "up"))
    hold = model.stiffness_torque(x0[:3], x0[6:9])     # what holds it against gravity
    r = simulate_fmu(str(path), fmi_type="CoSimulation", stop_time=0.5, output=["q1"],
                     start_values={f"tau{j + 1}": float(v) for j, v in enumerate(hold)})
    assert np.abs(r["q1"] - x0[0]).max() < 1e-9                  # at rest, held
    fall = simulate_fmu(str(path), fmi_type="CoSimulation", stop_time=0.5, output=["q1"])
    assert fall["q1"][-1] < x0[0] - 0.05                         # without torque it falls


def test_fmu_cli_refuses(tmp_path, capsys):
    assert main(["fmu", "--out", str(tmp_path), "--precision", "single"]) == 2
    assert "double precision" in capsys.readouterr().err


def test_do_step_only_while_stepping(fmus):
    """Before: fmi2DoStep before initialization or after fmi2Terminate returned fmi2OK."""
    messages = []
    s, vr = _slave(fmus["fjm_plant_nonlinear"], messages)
    with pytest.raises(Exception):
        s.doStep(currentCommunicationPoint=0.0, communicationStepSize=1e-3)
    assert "allowed only in Co-Simulation between fmi2ExitInitializationMode and " \
           "fmi2Terminate (the FMU is not initialized)" in messages[-1]
    s, vr = _slave(fmus["fjm_plant_nonlinear"], messages)
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    s.exitInitializationMode()
    s.doStep(currentCommunicationPoint=0.0, communicationStepSize=1e-3)
    s.terminate()
    with pytest.raises(Exception):
        s.doStep(currentCommunicationPoint=1e-3, communicationStepSize=1e-3)
    assert "(the FMU is terminated)" in messages[-1]


@pytest.mark.parametrize("kind", ["fjm_plant_nonlinear", "fjm_closed_loop_nonlinear_msac",
                                  "fjm_controller_msac"])
def test_the_work_of_one_call_is_bounded(fmus, kind):
    """Before: a 1e9 s step never returned, and beyond 9.2e15 s the step count overflowed
    `long` (fmi2OK with q1 = 1e120 rad)."""
    messages = []
    s, vr = _slave(fmus[kind], messages)
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    s.exitInitializationMode()
    for h in (1e9, 1e16, 1e300):
        s, vr = _slave(fmus[kind], messages)
        s.setupExperiment(startTime=0.0)
        s.enterInitializationMode()
        s.exitInitializationMode()
        with pytest.raises(Exception):
            s.doStep(currentCommunicationPoint=0.0, communicationStepSize=h)
        assert "allowed at most 10000000 per call" in messages[-1], messages[-1]


def test_a_sample_period_that_would_hang_is_refused(fmus):
    messages = []
    s, vr = _slave(fmus["fjm_controller_msac"], messages)
    for bad in (1e-300, 1e-7, 0.0):
        with pytest.raises(Exception):
            s.setReal([vr["sample_period"]], [bad])
        assert "sample_period" in messages[-1] and "[1e-06, " in messages[-1]


def test_cosimulation_of_a_stiff_arm_matches_model_exchange(tmp_path):
    """The lab arm's Coulomb motor friction (mode −41,700 1/s): the CS FMU's rk4_step
    defaults to the step rule's 1 ms / 19 and co-simulation agrees with model exchange;
    before, a fixed 1 ms step left it 13.7 mm off."""
    lab = fj.load_parameters(Path(__file__).resolve().parents[1] / "examples" / "arms" /
                             "lab_2link.toml")
    path = write_fmu(tmp_path / "loop.fmu", "closed_loop", ExportConfig.for_arm(lab),
                     "nonlinear", "nonadaptive")
    step = next(v for v in read_model_description(path).modelVariables
                if v.name == "rk4_step")
    assert float(step.start) == pytest.approx(1e-3 / 19) and "fastest mode" in \
        step.description
    me = simulate_fmu(str(path), fmi_type="ModelExchange", stop_time=0.5, output_interval=0.01,
                      solver="CVode", relative_tolerance=1e-10, output=["x_p", "y_p"])
    cs = simulate_fmu(str(path), fmi_type="CoSimulation", stop_time=0.5, output_interval=0.01,
                      output=["x_p", "y_p"])
    n = min(len(me), len(cs))
    assert np.hypot(me["x_p"][:n] - cs["x_p"][:n], me["y_p"][:n] - cs["y_p"][:n]).max() < 1e-8


def test_the_same_fmu_is_compiled_once(tmp_path, monkeypatch):
    """write_fmu keeps an FMU's binary by the digest of its sources, flags and compiler:
    the same FMU written again copies it (byte for byte); another arm's compiles."""
    from fjmodel.codegen import fmu
    monkeypatch.setenv("FJMODEL_CACHE", str(tmp_path / "cache"))
    compiled = []
    real = fmu._compile_fmu
    monkeypatch.setattr(fmu, "_compile_fmu", lambda *a: compiled.append(a) or real(*a))
    a, b = tmp_path / "a" / "plant.fmu", tmp_path / "b" / "plant.fmu"
    for path in (a, b):
        path.parent.mkdir()
        write_fmu(path, "plant", model="linear")
    assert len(compiled) == 1
    binary = "binaries/linux64/fjm_plant_linear.so"
    import zipfile
    with zipfile.ZipFile(a) as za, zipfile.ZipFile(b) as zb:
        assert za.read(binary) == zb.read(binary)
    other = ExportConfig.for_arm(fj.paper_parameters().with_joints(stiffness=300.0))
    write_fmu(tmp_path / "c.fmu", "plant", config=other, model="linear")
    assert len(compiled) == 2
