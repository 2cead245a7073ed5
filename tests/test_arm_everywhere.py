"""A user's own arm on every path: the effects of its file carried by every model and
printed in its equations (issue "Right for your arm, everywhere")."""

import re
from pathlib import Path

import numpy as np
import pytest
import sympy as sp

import fjmodel as fj
import fjmodel.testing  # noqa: F401  (fj.testing below)
from fjmodel.core.equations import equations_text
from fjmodel.core.params import FrictionScope

ARMS = Path(__file__).resolve().parents[1] / "examples" / "arms"


@pytest.fixture(scope="module")
def lab():
    return fj.load_parameters(ARMS / "lab_2link.toml")


@pytest.fixture(scope="module")
def vertical():
    return fj.load_parameters(ARMS / "vertical_3link.toml")


def _printed(text: str, name: str) -> sp.Expr:
    """The right-hand side of the printed line ``name = ...`` as a sympy expression."""
    line = next(ln for ln in text.splitlines() if ln.strip().startswith(f"{name} = "))
    return sp.sympify(line.split(" = ", 1)[1])


def _values(model) -> dict:
    return {sp.Symbol(n): v for n, v in zip(model.params.layout.names, model.p)}


def test_printed_gravity_damping_and_motor_friction_are_the_models(lab):
    """Every generalized force the lab arm's linear model has is printed, named, and the
    printed entry evaluates to the model's own number."""
    m = fj.build_model("linear", lab)
    text = equations_text(m.symbolic)
    assert "Generalized forces: gravity (G), joint damping (D), motor friction (F)" in text
    x = np.array([-1.1, 0.4, 0.3, -0.7, -1.09, 0.41, 0.2, -0.5])
    sub = _values(m) | {sp.Symbol(s): v for s, v in zip(m.state.names, x)}
    G = m.gravity(x[:2])
    assert [float(_printed(text, f"G{i}").subs(sub)) for i in (1, 2)] == pytest.approx(G, 1e-13)
    Q, _ = m.functions["dissipation"](x, m.p)
    Q = -np.asarray(Q).ravel()                      # printed on the left-hand side
    printed = [float(_printed(text, n).subs(sub)) for n in ("D1", "D2")] + \
        [float((_printed(text, f"Dm{i}") + _printed(text, f"Fm{i}")).subs(sub)) for i in (1, 2)]
    np.testing.assert_allclose(printed, Q, rtol=1e-13, atol=1e-13)
    rows = [ln for ln in text.splitlines() if ln.startswith("  ") and " = " in ln][-4:]
    assert "+ G1 + D1 - tau_k1 = 0" in rows[0] and "+ Dm2 + Fm2 = sat(tau2)" in rows[3]
    tex = equations_text(m.symbolic, "latex")
    assert "G_{1}" in tex and "F_{m2}" in tex and "\\gamma_{m4,2}" in tex


@pytest.mark.slow
def test_link_friction_printed_for_the_linear_model_of_a_file(vertical):
    text = equations_text(fj.build_model("linear", vertical).symbolic)
    assert "link friction (f)" in text and " f1 = " in text
    assert "+ f1 + D1 - tau_k1 = 0" in text


def test_the_linear_model_carries_link_friction_from_a_file(vertical):
    """q̈ with friction = q̈ without it − M⁻¹ f(q̇) exactly (before: identical)."""
    m = fj.build_model("linear", vertical)
    free = fj.build_model("linear", vertical.with_friction(fj.Friction.off()))
    rng = np.random.default_rng(3)
    for _ in range(5):
        x = fj.testing.random_state(rng, 3, True)
        tau = rng.uniform(-10, 10, 3)
        f = m.friction(x[3:6])
        assert np.abs(f).min() > 0
        shift = np.linalg.solve(m.mass_matrix(x[:3]), f)
        np.testing.assert_allclose(m.forward_dynamics(x, tau)[3:6],
                                   free.forward_dynamics(x, tau)[3:6] - shift, atol=1e-10)


def test_the_papers_friction_stays_in_its_nonlinear_model():
    p = fj.paper_parameters()
    assert p.friction_scope is FrictionScope.NONLINEAR
    assert not fj.build_model("linear", p).symbolic.features.link_friction
    assert np.all(fj.build_model("linear", p).friction([1.0, -2.0]) == 0.0)
    assert np.all(fj.build_model("nonlinear", p).friction([1.0, -2.0]) != 0.0)
    assert fj.load_parameters(ARMS / "paper_2link.toml") == p
    everywhere = fj.ArmParameters(p.links, p.rotors, p.joints, p.friction)
    assert np.all(fj.build_model("linear", everywhere).friction([1.0, -2.0]) != 0.0)


def test_friction_scope_in_a_file_is_checked(tmp_path):
    f = tmp_path / "arm.toml"
    f.write_text('friction_scope = "spong"\n[[links]]\nlength = 1.0\nmass = 1.0\n'
                 '[[joints]]\nstiffness = 100.0\nrotor_inertia = 0.01\n')
    with pytest.raises(ValueError, match=r"arm.toml: friction_scope = 'spong'; allowed: "
                                         r"'all', 'nonlinear'"):
        fj.load_parameters(f)


def test_the_rigid_model_of_a_geared_arm_carries_its_rotors(lab):
    """N² J_m as reflected inertia (Pinocchio's armature): M22 = m l²/3 + N² J_m."""
    m = fj.build_model("rigid", lab)
    assert m.symbolic.rotor_inertia
    assert m.mass_matrix([0.0, 0.7])[1, 1] == pytest.approx(0.045 + 0.12, rel=1e-14)
    bare = fj.build_model("rigid", lab, rotor_inertia=False)
    assert bare.mass_matrix([0.0, 0.7])[1, 1] == pytest.approx(0.045, rel=1e-14)
    assert not fj.build_model("rigid").symbolic.rotor_inertia       # the paper: eq. (5)
    text = equations_text(m.symbolic)
    assert "Pinocchio's armature" in text and re.search(r"M22 = .*Jm_2\*N_2\*\*2", text)


def test_the_rigid_model_carries_motor_and_link_friction(vertical):
    """Rotors locked to their links: motor friction N f_m(N q̇) and link friction f(q̇)
    act on the links."""
    m = fj.build_model("rigid", vertical)
    free = fj.build_model("rigid", fj.ArmParameters(
        vertical.links, vertical.rotors, vertical.joints, (fj.Friction.off(),) * 3,
        (fj.Friction.off(),) * 3, gravity=vertical.gravity))
    q, dq = np.array([0.2, -0.4, 0.9]), np.array([0.3, -0.2, 0.5])
    x = np.r_[q, dq]
    N = np.array([r.gear_ratio for r in vertical.rotors])
    motor = np.array([N[i] * (f.gamma6 * N[i] * dq[i]) for i, f in
                      enumerate(vertical.motor_friction)])       # viscous only in this file
    link = m.friction(dq)
    shift = np.linalg.solve(m.mass_matrix(q), motor + link)
    np.testing.assert_allclose(m.forward_dynamics(x, np.zeros(3))[3:],
                               free.forward_dynamics(x, np.zeros(3))[3:] - shift, atol=1e-10)


def test_the_planar_queries_every_model_answers(vertical):
    """inverse_dynamics inverts the rigid forward dynamics; frame_jacobian is the
    derivative of frame_position; the tip is the kinematics' end effector."""
    m = fj.build_model("rigid", fj.ArmParameters(
        vertical.links, vertical.rotors, vertical.joints, (fj.Friction.off(),) * 3,
        (fj.Friction.off(),) * 3, gravity=vertical.gravity))
    q, dq, tau = np.array([0.2, -0.5, 0.9]), np.array([0.3, 0.1, -0.4]), np.array([5.0, -2, 1])
    ddq = m.forward_dynamics(np.r_[q, dq], tau)[3:]
    np.testing.assert_allclose(m.inverse_dynamics(q, dq, ddq), tau, atol=1e-10)
    h = 1e-6
    for frame in m.frame_names:
        J = m.frame_jacobian(q, frame)
        num = np.column_stack([(m.frame_position(q + h * e, frame) -
                                m.frame_position(q - h * e, frame)) / (2 * h)
                               for e in np.eye(3)])
        np.testing.assert_allclose(J, num, atol=1e-8)
    from fjmodel.core.kinematics import Kinematics
    np.testing.assert_allclose(m.frame_position(q, "tip")[:2],
                               Kinematics(vertical).position(q), atol=1e-14)
    assert np.all(m.frame_position(q, "link1") == 0.0)
    with pytest.raises(ValueError, match=r"frame 'hand': allowed link1, link2, link3, tip"):
        m.frame_position(q, "hand")
