"""The Slotine–Li law (``control.sli``) and the paper's comparison with it (``study.sli``)."""

import numpy as np
import pytest

import fjmodel as fj
from fjmodel.control.law import Controller, law_named, registered_laws
from fjmodel.control.settings_files import load_settings, save_settings
from fjmodel.control.sli import SLI_BASE, SLI_STATE, desired_joints, singularity_margin
from fjmodel.core.kinematics import inverse_kinematics
from fjmodel.core.regressor import base_parameters, base_structure
from fjmodel.sim.metrics import side_oscillations
from fjmodel.study.scenarios import paper_interpretation
from fjmodel.sim.metrics import lateral_error
from fjmodel.study.sli import COMPARISON_PLANTS, GAIN_GRID, compare_laws, gain_rule, sli_settings


def test_the_state_is_the_derived_base_parameters():
    assert SLI_BASE == base_structure(2, gravity=True).names
    assert law_named("sli").state == SLI_STATE and "sli" in [
        law.name for law in registered_laws()]


def test_desired_joints_invert_the_kinematics():
    """FK(q_d) = the target, J(q_d) q̇_d = its velocity, and q̈_d is the second derivative of
    q_d along a constant-velocity line (central differences)."""
    lengths = (4.5, 4.5)
    arm = fj.Kinematics(fj.paper_parameters())
    p0, v = np.array([6.3, -6.3]), np.array([-0.3, 0.84])

    def at(t):
        return desired_joints(np.r_[p0 + v * t, v], lengths, 1.0)

    qd, dqd, ddqd = at(0.0)
    np.testing.assert_allclose(qd, inverse_kinematics(p0, lengths, "up"), atol=1e-14)
    np.testing.assert_allclose(arm.position(qd), p0, atol=1e-12)
    np.testing.assert_allclose(arm.jacobian(qd) @ dqd, v, atol=1e-12)
    h = 1e-4
    fd = (at(h)[0] - 2 * qd + at(-h)[0]) / h ** 2
    np.testing.assert_allclose(ddqd, fd, atol=1e-5)
    np.testing.assert_allclose(dqd, (at(h)[0] - at(-h)[0]) / (2 * h), atol=1e-8)


def test_on_the_desired_motion_the_law_is_the_computed_torque():
    """e = ė = 0 and θ̂ = θ: the slow torque is Y(q_d, q̇_d, q̇_d, q̈_d) θ = H q̈_d + C q̇_d of
    the rigid arm with locked rotors (eq. 37), the fast term zero with q̇_m = q̇."""
    params = fj.paper_parameters()
    rigid = fj.build_model("rigid", params, rotor_inertia=True)
    theta, _ = base_parameters(params, base_structure(2, True))
    c = Controller(fj.SliSettings(), params)
    target = np.array([6.3, -6.3, -0.3, 0.84])
    qd, dqd, ddqd = desired_joints(target, (4.5, 4.5), 1.0)
    x = np.r_[qd, dqd, qd, dqd]
    tau, s = c.torque(x, target, theta)
    np.testing.assert_allclose(s, 0.0, atol=1e-13)
    want = rigid.mass_matrix(qd) @ ddqd + rigid.coriolis(qd, dqd) @ dqd
    np.testing.assert_allclose(tau, want, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(c.state_rate(x, target, theta), 0.0, atol=1e-13)


def test_adaptation_is_the_gradient_of_the_sliding_error():
    """θ̂̇ = −Γ Y_bᵀ s: its change of the slow torque opposes s (d/dθ̂ of sᵀτ_s is Yᵀs)."""
    params = fj.paper_parameters()
    g = fj.SliSettings(gamma=2.0)
    c = Controller(g, params)
    rng = np.random.default_rng(1)
    target = np.array([6.3, -6.3, -0.3, 0.84])
    qd = inverse_kinematics(target[:2], (4.5, 4.5), "up")
    x = np.r_[qd + rng.uniform(-0.1, 0.1, 2), rng.uniform(-0.2, 0.2, 2), qd, 0.0, 0.0]
    theta = np.array([5.0, 20.0, 1.7, 5.0, 0.5])
    tau, s = c.torque(x, target, theta)
    rate = c.state_rate(x, target, theta)
    # the torque is affine in θ̂: recover Y_b column by column
    Yb = np.column_stack([c.torque(x, target, theta + e)[0] - tau for e in np.eye(5)])
    np.testing.assert_allclose(rate, -g.gamma * Yb.T @ s, rtol=1e-9, atol=1e-12)


def test_sli_tracks_a_stiff_arm_with_the_true_parameters():
    """Nearly rigid joints, θ̂(0) = θ, the command tracked: the end effector settles onto
    each side (under 2 mm from the side over the second half of every side)."""
    stiff = fj.build_model("linear", fj.paper_parameters().with_joints(stiffness=1e5))
    run = fj.simulate(stiff, fj.square(), fj.SliSettings(prior_fraction=1.0, tracks="command",
                                                      lam=5.0, kd=100.0, gamma=1e-6),
                      integrator="cvodes")
    assert max(side_oscillations(run.t, run.end_effector[:, :2], run.path)) < 2e-3
    np.testing.assert_allclose(run.law_state[-1], run.law_state[0], rtol=1e-4)


def test_compiled_and_cvodes_agree_for_sli():
    """The compiled DOPRI5 rejects a trial step that leaves the law's domain (NaN) like any
    other (it once declared it a divergence at t = 0.01 s)."""
    m = fj.build_model("linear")
    g = fj.SliSettings(tracks="reference")
    a = fj.simulate(m, fj.square(), g, t_end=10.0, integrator="compiled")
    b = fj.simulate(m, fj.square(), g, t_end=10.0, integrator="cvodes", rtol=1e-10,
                    atol=1e-12)
    assert np.abs(a.end_effector - b.end_effector).max() < 1e-5


@pytest.mark.slow
def test_the_gain_rule_gives_the_defaults():
    """``gain_rule`` over ``GAIN_GRID`` picks the ``SliSettings`` defaults, and the faster
    adaptations of the grid do not complete the lap on every plant."""
    interp = paper_interpretation()
    best, table = gain_rule(interp)
    d = fj.SliSettings()
    assert best == {"lam": d.lam, "kd": d.kd, "gamma": d.gamma}
    assert len(table) == np.prod([len(v) for v in GAIN_GRID.values()])
    assert all(r["worst_overshoot_m"] == np.inf for r in table if r["gamma"] == 10.0)


def test_the_comparison_shows_the_sustained_oscillation():
    """Section VI: SLI "exhibits sustained oscillations that fail to properly converge ...
    along each side". On every plant SLI's oscillation along the sides grows from the
    first side to the last, while MSAC's does not grow by as much."""
    interp = paper_interpretation()
    rows = compare_laws(interp)
    assert [(r["plant"], r["law"]) for r in rows] == [
        (p, law) for p, _ in COMPARISON_PLANTS for law in ("nonadaptive", "msac", "sli")]
    by = {(r["plant"], r["law"]): r for r in rows}
    for plant, _ in COMPARISON_PLANTS:
        sli, msac = by[plant, "sli"]["side_oscillation_m"], by[plant, "msac"][
            "side_oscillation_m"]
        assert np.all(np.diff(sli) > 0) and sli[-1] > 1.1 * sli[0], (plant, sli)
        assert sli[-1] / sli[0] > msac[-1] / msac[0], (plant, sli, msac)
        assert by[plant, "sli"]["theta_change"] > 0.1       # it does adapt


def test_lateral_error_is_zero_on_the_path():
    run = fj.simulate(fj.build_model("linear"), fj.square(), fj.NonadaptiveSettings(),
                      t_end=5.0)
    assert np.abs(lateral_error(run.t, run.desired[:, :2], run.path)).max() < 1e-12


@pytest.mark.parametrize("kwargs,message", [
    ({"lam": 0.0}, "SliSettings.lam = 0 is out of range; allowed range (0, 10000] 1/s"),
    ({"kd": -1.0}, "SliSettings.kd = -1 is out of range; allowed range (0, 1e+06] N·m·s/rad"),
    ({"gamma": 0.0}, "SliSettings.gamma = 0 is out of range; allowed range (0, 1e+06]"),
    ({"elbow": 0.5}, "SliSettings.elbow = 0.5 is out of range; allowed: 1 (up, q2 > 0) or -1"),
    ({"prior": [1.0, 2.0]}, "SliSettings.prior has 2 entries; expected 5 (theta_h_1, "),
    ({"prior": [1.0, 2.0, 3.0, float("nan"), 1.0]}, "SliSettings.prior[3] = nan is not finite"),
    ({"prior_fraction": 0.0}, "SliSettings.prior_fraction = 0 is out of range"),
])
def test_bad_settings_are_one_line(kwargs, message):
    with pytest.raises(ValueError) as err:
        fj.SliSettings(**kwargs)
    assert str(err.value).startswith(message) and "\n" not in str(err.value)


def test_a_path_the_law_cannot_follow_is_refused():
    """A circle about the base (the elbow nearly folded) and a start on the other elbow are
    one line each, before anything is compiled."""
    m = fj.build_model("linear")
    near = fj.circle(radius=0.2, period=30.0)
    margin, _ = singularity_margin(near, (4.5, 4.5))
    assert margin < 0.05
    with pytest.raises(ValueError, match=r"the sli law cannot follow this path: at t = "
                                         r".* \|sin q2\| = 0\.\d+ < 0\.05"):
        fj.simulate(m, near, fj.SliSettings())
    with pytest.raises(ValueError, match=r"SliSettings.elbow = 1 \(up\) but the arm starts on "
                                         r"the other branch"):
        fj.simulate(m, fj.square(), fj.SliSettings(), elbow="down")


def test_more_links_are_refused_in_one_line():
    arm = fj.load_parameters("examples/arms/vertical_3link.toml")
    with pytest.raises(ValueError, match=r"^the sli law is built for two links .*; the arm "
                                         r"has 3$"):
        fj.simulate(fj.build_model("linear", arm), fj.fitted_square(arm), fj.SliSettings())


def test_gains_file_round_trip(tmp_path):
    g = fj.SliSettings(lam=7.0, prior=(1.0, 2.0, 3.0, 4.0, 5.0))
    f = save_settings(g, tmp_path / "sli.toml")
    assert "prior = [1.0, 2.0, 3.0, 4.0, 5.0]" in f.read_text()
    assert load_settings(f)[0] == g
    assert load_settings(save_settings(fj.SliSettings(), tmp_path / "d.toml"))[0] == fj.SliSettings()


def test_sli_settings_follow_the_interpretation():
    interp = paper_interpretation()
    s = sli_settings(interp)
    assert s.tracks == interp.for_law("msac").tracks and s.elbow == 1.0


def test_the_export_refuses_sli_where_it_is_not_built(tmp_path, capsys):
    """`--settings sli.toml` for a three-link arm, or with --precision single: one line each,
    exit 2; without --settings such exports simply leave the law out."""
    from fjmodel.cli import main
    gains = save_settings(fj.SliSettings(), tmp_path / "sli.toml")
    arm = "examples/arms/vertical_3link.toml"
    assert main(["codegen", "--params", arm, "--settings", str(gains), "--out",
                 str(tmp_path / "a")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "the sli law is built for 2 links; the arm has 3" in err
    assert main(["codegen", "--precision", "single", "--settings", str(gains), "--out",
                 str(tmp_path / "b")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "exported in double precision only" in err
    from fjmodel.codegen.registry import ExportConfig
    assert "sli" not in [law.name for law in ExportConfig(precision="single").laws]
    assert "sli" not in [law.name for law in ExportConfig.for_arm(
        fj.load_parameters(arm)).laws]
