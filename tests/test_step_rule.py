"""Fixed steps never beyond RK4's stability: the step rule (``sim.step_rule``) and every
fixed-step path that uses it (simulate rk4, the C harness, the CS FMU, the square runner)."""

from pathlib import Path

import numpy as np
import pytest

import fjmodel as fj
from fjmodel.codegen.registry import ExportConfig
from fjmodel.sim.step_rule import SAFETY, plant_step, rk4_stable_step, run_step

LAB = Path(__file__).resolve().parents[1] / "examples" / "arms" / "lab_2link.toml"


@pytest.fixture(scope="module")
def lab():
    return fj.load_parameters(LAB)


def test_rk4_stability_limits():
    assert rk4_stable_step(-1.0) == pytest.approx(2.785293, abs=1e-6)
    assert rk4_stable_step(-1e4) == pytest.approx(2.785293e-4, rel=1e-6)
    assert rk4_stable_step(3j) == pytest.approx(2 * np.sqrt(2) / 3, rel=1e-12)
    assert rk4_stable_step(0.5) == np.inf                   # a growing mode: no limit
    lam = -2 + 5j
    h = rk4_stable_step(lam)
    R = [abs(1 + z + z**2 / 2 + z**3 / 6 + z**4 / 24) for z in (0.999 * h * lam,
                                                                 1.001 * h * lam)]
    assert R[0] <= 1 < R[1]


def test_the_rule_finds_the_motor_friction_mode(lab):
    """The lab arm's Coulomb motor friction, 0.05 N·m smoothed by tanh(10 N q̇_m) on a
    1.2e-5 kg·m² rotor: λ ≈ −γ4 γ5 / J_m = −41,667 1/s, which a 1 ms RK4 step cannot
    carry (|R(hλ)| ≫ 1)."""
    rule = plant_step(fj.build_model("linear", lab))
    assert rule.eigenvalue.real == pytest.approx(-0.05 * 10 / 1.2e-5, rel=0.01)
    z = 1e-3 * rule.eigenvalue                  # hλ ≈ −42: each step multiplies it by 1e5
    assert abs(1 + z + z**2 / 2 + z**3 / 6 + z**4 / 24) > 1e5
    assert rule.h_max == pytest.approx(SAFETY * rk4_stable_step(rule.eigenvalue))
    paper = plant_step(fj.build_model("linear"))
    assert paper.h_max > 1e-2                               # the paper's arm: 1 ms is fine


def test_simulate_rk4_sub_steps_a_stiff_arm(lab):
    """Before: the 1 ms RK4 run of this arm was 0.81 mm off and said nothing."""
    m = fj.build_model("linear", lab)
    path = fj.fitted_square(lab)
    run = fj.simulate(m, path, fj.NonadaptiveSettings(), integrator="rk4", t_end=0.3)
    assert run.rk4_step < 6e-5 and 1e-3 / run.rk4_step == pytest.approx(
        round(1e-3 / run.rk4_step))                         # 1 ms in equal sub-steps
    assert "sub-stepping" in run.notes[0] and "-4.2e+04" in run.notes[0].replace(
        "-4.196e+04", "-4.2e+04")
    ref = fj.simulate(m, path, fj.NonadaptiveSettings(), integrator="cvodes", t_end=0.3,
                      rtol=1e-11, atol=1e-12)
    assert np.abs(run.end_effector[:, :2] - ref.end_effector[:, :2]).max() < 1e-8
    paper = fj.simulate(fj.build_model("linear"), fj.square(), fj.NonadaptiveSettings(),
                        integrator="rk4", t_end=0.1)
    assert paper.rk4_step == 1e-3 and paper.notes == ()


def test_the_harness_step_follows_the_arm(lab):
    assert ExportConfig.paper().harness_dt == 1e-3
    dt = ExportConfig.for_arm(lab).harness_dt
    assert dt < 6e-5 and 1e-3 / dt == pytest.approx(round(1e-3 / dt))
    rule = run_step(fj.build_model("nonlinear", lab, rotor_coupling="energy"),
                    ExportConfig.for_arm(lab).square, fj.MsacSettings(), fj.ReferenceSettings())
    assert dt <= rule.h_max


def test_the_square_runner_refuses_an_unstable_step():
    from fjmodel.codegen.native import run_square
    with pytest.raises(ValueError, match=r"dt = 0.05 s is beyond RK4's stability for this "
                                         r"model \(fastest mode .*allowed up to 0.0046"):
        run_square("nonlinear", "msac", fj.paper_parameters(), dt=0.05, out_period=0.05)
