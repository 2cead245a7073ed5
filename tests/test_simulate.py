"""Closed-loop simulation: tracking, adaptation, integrators, divergence."""

import numpy as np
import pytest

from fjmodel import build_model, paper_parameters
from fjmodel import MsacSettings, NonadaptiveSettings
from fjmodel.control.settings import ReferenceSettings, ReferenceStart
from fjmodel.sim.metrics import evaluate
from fjmodel.sim.simulate import SimulationDiverged, simulate
from fjmodel.sim.trajectory import circle, square

REF = ReferenceSettings(wn=1.0, xi=0.8, initial=ReferenceStart.ON_COMMAND)
ADAPTIVE = MsacSettings(tracks="reference")


@pytest.fixture(scope="module")
def linear():
    return build_model("linear")


def test_nonadaptive_reproduces_the_paper(linear):
    """Tracking the command from the elbow-up start: the paper's 0.553 m overshoots and its
    initial torque peaks, 52.9 and 30.24 N·m (Section VI)."""
    r = simulate(linear, square(), NonadaptiveSettings(), elbow="up")
    m = evaluate(r)
    np.testing.assert_allclose(m.overshoot_m, [0.553] * 3, rtol=5e-3)
    np.testing.assert_allclose(m.peak_torque_Nm, [52.9, 30.24], rtol=2e-3)
    assert m.peak_torque_time_s == [0.0, 0.0]
    assert np.isfinite(r.tau).all() and r.t[-1] == 60.0


def test_tracking_error_bounded_and_gains_bounded_over_five_laps(linear):
    r = simulate(linear, square(repetitions=5), ADAPTIVE, REF, elbow="up")
    err = np.hypot(*(r.end_effector[:, :2] - r.reference[:, :2]).T)
    assert err.max() < 0.5
    lag = np.hypot(*(r.reference[:, :2] - r.desired[:, :2]).T)
    assert lag.max() < 2 * REF.xi / REF.wn * 0.84 * 1.2     # a 2nd-order filter lags a ramp
    lap_peaks = [r.monitor[(r.t >= 60 * k) & (r.t < 60 * (k + 1))].max() for k in range(5)]
    assert max(lap_peaks) < 100
    assert lap_peaks[4] < 1.5 * lap_peaks[1]          # bounded, not growing lap after lap
    assert (r.law_state >= -1e-9).all()


def test_without_sigma_the_integral_gains_never_decrease(linear):
    g = MsacSettings(sigma_p=0.0, sigma_d=0.0, tracks="reference")
    r = simulate(linear, square(), g, REF, elbow="up", t_end=20.0)
    assert (np.diff(r.law_state, axis=0) >= -1e-9).all()
    with_sigma = simulate(linear, square(), ADAPTIVE, REF, elbow="up", t_end=20.0)
    assert (np.diff(with_sigma.law_state, axis=0) < -1e-6).any()


def test_rk4_matches_cvodes(linear):
    a = simulate(linear, square(), ADAPTIVE, REF, elbow="up", rtol=1e-10, atol=1e-12)
    b = simulate(linear, square(), ADAPTIVE, REF, elbow="up", integrator="rk4", rk4_step=1e-3)
    assert np.abs(a.end_effector[:, :2] - b.end_effector[:, :2]).max() < 1e-6
    np.testing.assert_allclose(evaluate(a).overshoot_m, evaluate(b).overshoot_m, atol=1e-6)


@pytest.mark.parametrize("kind, settings", [("linear", NonadaptiveSettings()),
                                             ("nonlinear", ADAPTIVE)])
def test_compiled_rk4_is_casadis_bit_for_bit(kind, settings, monkeypatch):
    """integrator "rk4" steps in the compiled closed loop where a compiler is found, with
    core.rk4's arithmetic in its order: every state and output equals CasADi's evaluation
    of the closed loop's rk4_step (the path without a compiler) to the last bit."""
    import fjmodel.sim.simulate as sim
    m = build_model(kind)
    run = dict(elbow="up", integrator="rk4", rk4_step=2e-3, t_end=31.0)  # two corners
    compiled = simulate(m, square(), settings, REF, **run)
    monkeypatch.setattr(sim, "compiler", lambda: None)
    casadi = simulate(m, square(), settings, REF, **run)
    assert compiled.x.shape == casadi.x.shape == (3101, casadi.x.shape[1])
    for field in ("t", "x", "tau", "monitor", "law_state", "end_effector"):
        assert np.array_equal(getattr(compiled, field), getattr(casadi, field)), field


def test_the_compiled_rk4_refuses_bad_sizes(linear):
    """The compiled loop's RK4 checks what it hands to C: the state's size and the sorted
    step indices inside the run, one line each."""
    import shutil
    if shutil.which("gcc") is None and shutil.which("cc") is None:
        pytest.skip("no C compiler")
    from fjmodel.control.closed_loop import closed_loop
    from fjmodel.sim.compiled import compiled_loop
    path, g, ref = square(), ADAPTIVE, REF
    loop = compiled_loop(closed_loop(linear.symbolic, g.law, g.tracks, ref.form, path.degree))
    c = path.segment_at(0.0).padded(path.degree)
    P = np.concatenate([linear.p, g.pack(), ref.pack()])
    X0 = np.zeros(loop.nx)
    assert loop.rk4(X0, c, P, 10, 1e-3, [0, 4, 9]).shape == (3, loop.nx)
    for x0, at in ((np.zeros(loop.nx + 1), [0]), (X0, [4, 2]), (X0, [10]), (X0, [-1])):
        with pytest.raises(ValueError, match=r"^rk4: x0 must have \d+ entries") as err:
            loop.rk4(x0, c, P, 10, 1e-3, at)
        assert "\n" not in str(err.value)


def test_corners_are_not_smeared():
    """The command's velocity jumps at the corners; the step there is an output sample,
    so the torque at t = 15 s shows the step response, and nothing before 15 s does."""
    r = simulate(build_model("linear"), square(), NonadaptiveSettings(), elbow="up")
    i = np.searchsorted(r.t, 15.0)
    assert r.t[i] == pytest.approx(15.0)
    jump = np.abs(r.tau[i] - r.tau[i - 1]).max()
    assert jump > 2.0 and jump > 20 * np.abs(r.tau[i - 1] - r.tau[i - 2]).max()


def test_nonlinear_and_other_paths_run():
    m = build_model("nonlinear")
    r = simulate(m, circle(6.0, 60.0), NonadaptiveSettings(), elbow="up", t_end=20.0)
    assert np.isfinite(r.x).all() and r.t[-1] == pytest.approx(20.0)
    assert np.hypot(*(r.end_effector[-1, :2] - r.desired[-1, :2])) < 0.3


@pytest.mark.parametrize("gains, cause", [
    (NonadaptiveSettings(kv=0.0), "K_v = 0"),
    (NonadaptiveSettings(kd=5e4), "joint vibration"),
])
def test_divergence_is_detected(linear, gains, cause):
    with pytest.raises(SimulationDiverged) as err:
        simulate(linear, square(), gains, elbow="up")
    e = err.value
    assert 0 <= e.t < 60 and e.state.shape == (12,)
    assert cause in str(e) and "diverged at t =" in str(e)


@pytest.mark.parametrize("make, message", [
    (lambda m: simulate(m, square(side=13.0), NonadaptiveSettings()), "leaves the workspace"),
    (lambda m: simulate(m, square(), "pid"), "must be the settings of a control law"),
    (lambda m: simulate(m, square(), NonadaptiveSettings(), integrator="euler"),
     "allowed: auto, compiled, cvodes, rk4"),
    (lambda m: simulate(build_model("rigid"), square(), NonadaptiveSettings()),
     "flexible-joint model"),
    (lambda m: simulate(m, square(), NonadaptiveSettings(), elbow="sideways"), "allowed: up, down"),
    (lambda m: build_model("linear", paper_parameters().with_joints(stiffness=0)),
     "Joint.stiffness"),
])
def test_bad_inputs(linear, make, message):
    with pytest.raises(ValueError, match=message):
        make(linear)


def test_library_defaults_are_the_paper(linear):
    """simulate(build_model("linear"), square(), MsacSettings()) is Fig. 7 and
    NonadaptiveSettings() Fig. 6, with no other argument (fjmodel.control.presets)."""
    m = evaluate(simulate(linear, square(), MsacSettings()))
    np.testing.assert_allclose(m.overshoot_m, [0.107, 0.104, 0.082], atol=3e-3)
    np.testing.assert_allclose(m.peak_torque_Nm, [93.4, 53.3], rtol=1e-2)
    np.testing.assert_allclose(m.peak_torque_after_transient_Nm, [43.6, 31.8], rtol=5e-2)
    assert 44 < m.peak_torque_after_transient_time_s[0] < 46      # the third corner
    n = evaluate(simulate(linear, square(), NonadaptiveSettings()))
    np.testing.assert_allclose(n.overshoot_m, [0.553] * 3, rtol=5e-3)
    np.testing.assert_allclose(n.peak_torque_Nm, [52.9, 30.24], rtol=2e-3)


def test_msac_compares_reference_position_with_command_velocity(linear):
    r = simulate(linear, square(), MsacSettings(), t_end=20.0)
    np.testing.assert_array_equal(r.target[:, 2:], r.desired[:, 2:])
    np.testing.assert_array_equal(r.target[:, :2], r.reference[:, :2])
    assert np.abs(r.reference[:, 2:] - r.desired[:, 2:]).max() > 0.1   # the filter's own


def test_divergence_carries_the_samples_before_it(linear):
    with pytest.raises(SimulationDiverged) as err:
        simulate(linear, square(), NonadaptiveSettings(kd=30.0))   # beyond the stable K_d band
    p = err.value.partial
    assert p is not None and p.t[-1] < err.value.t and np.isfinite(p.x).all()
    assert p.tau.shape == (len(p.t), 2)


@pytest.fixture
def fresh_compiled(monkeypatch):
    """The compiled path as if nothing were compiled or decided in this process yet."""
    from fjmodel.sim import compiled
    compiled.compiled_loop.cache_clear()
    monkeypatch.setattr(compiled, "_UNAVAILABLE", [])
    yield compiled
    compiled.compiled_loop.cache_clear()


def _short_run(integrator):
    return simulate(build_model("linear"), square(), NonadaptiveSettings(), t_end=2.0,
                    integrator=integrator)


def test_without_a_compiler_auto_falls_back_with_one_notice(fresh_compiled, monkeypatch,
                                                            capsys):
    monkeypatch.setattr(fresh_compiled, "compiler", lambda: None)
    run = _short_run("auto")
    assert run.integrator.value == "cvodes"
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "no C compiler found" in err
    with pytest.raises(ValueError, match=r"^integrator 'compiled' is unavailable: no C "
                                         r"compiler found .*; allowed without it: auto"):
        _short_run("compiled")


def test_an_unwritable_cache_falls_back_naming_it(fresh_compiled, monkeypatch, tmp_path,
                                                  capsys):
    blocker = tmp_path / "a_file"
    blocker.write_text("")
    monkeypatch.setenv("FJMODEL_CACHE", str(blocker / "cache"))
    assert _short_run("auto").integrator.value == "cvodes"
    assert "set FJMODEL_CACHE to a writable folder" in capsys.readouterr().err
    with pytest.raises(ValueError, match="cannot write the compiled closed loop into"):
        _short_run("compiled")


def test_a_warm_process_finds_its_loop_without_generating_its_c(fresh_compiled, monkeypatch,
                                                                tmp_path):
    """An index beside a compiled loop (keyed by the Functions themselves) names its
    library, so a later process loads it without generating the C that keys the library;
    an index naming no library sends it back to the C, and the same library."""
    monkeypatch.setenv("FJMODEL_CACHE", str(tmp_path))
    first = _short_run("compiled")
    (index,) = (tmp_path / "compiled").glob("*.index")
    generate = fresh_compiled._kernel_source
    calls = []
    monkeypatch.setattr(fresh_compiled, "_kernel_source",
                        lambda *functions: calls.append(1) or generate(*functions))
    fresh_compiled.compiled_loop.cache_clear()
    np.testing.assert_array_equal(_short_run("compiled").x, first.x)
    assert calls == []                                        # found by the index
    index.write_text("gone.so")
    fresh_compiled.compiled_loop.cache_clear()
    np.testing.assert_array_equal(_short_run("compiled").x, first.x)
    assert calls == [1] and index.read_text().endswith(".so") and index.read_text() != "gone.so"
    assert len(list((tmp_path / "compiled").glob("*.so"))) == 1         # not built again


def test_the_monitor_was_called_gains():
    """SimResult.monitor (the law's reported signals); .gains still reads it, with a
    DeprecationWarning, for one release."""
    import fjmodel as fj
    r = fj.simulate(fj.build_model("linear"), fj.square(), fj.NonadaptiveSettings(), t_end=1.0)
    with pytest.warns(DeprecationWarning, match="SimResult.monitor"):
        assert r.gains is r.monitor
