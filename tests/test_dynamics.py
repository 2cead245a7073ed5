"""Physics invariants of the energy-derived models."""

import casadi as ca
import numpy as np
import pytest

from conftest import integrate
from fjmodel import Friction, build_model, paper_parameters
from fjmodel.testing import random_parameters, random_state
from fjmodel.core.models import Model, ModelKind, RotorCoupling, symbolic_model

CASES = [(ModelKind.RIGID, RotorCoupling.NONE, 2), (ModelKind.LINEAR, RotorCoupling.NONE, 2),
         (ModelKind.NONLINEAR, RotorCoupling.AS_PRINTED, 2),
         (ModelKind.NONLINEAR, RotorCoupling.ENERGY, 2),
         (ModelKind.LINEAR, RotorCoupling.NONE, 3), (ModelKind.NONLINEAR, RotorCoupling.ENERGY, 3),
         (ModelKind.LINEAR, RotorCoupling.NONE, 1)]
IDS = [f"{k.value}-{c.value}-n{n}" for k, c, n in CASES]


DEFINITE = [c for c in CASES if c[1] is not RotorCoupling.AS_PRINTED]


@pytest.mark.parametrize("kind, coupling, n", DEFINITE,
                         ids=[i for c, i in zip(CASES, IDS) if c in DEFINITE])
def test_mass_matrix_symmetric_positive_definite(kind, coupling, n, rng):
    m = symbolic_model(kind, n, coupling)
    full = m.functions.get("full_mass_matrix", m.functions["mass_matrix"])
    for _ in range(300):
        p = random_parameters(rng, n).pack()
        M = np.asarray(full(rng.uniform(-np.pi, np.pi, n), p))
        np.testing.assert_allclose(M, M.T, rtol=0, atol=1e-13 * np.abs(M).max())
        assert np.linalg.eigvalsh(M).min() > 0


def test_as_printed_coupling_definite_for_the_paper_parameters():
    m = build_model("nonlinear")
    for q2 in np.linspace(-np.pi, np.pi, 73):
        M = m.full_mass_matrix([0.3, q2])
        np.testing.assert_allclose(M, M.T, rtol=0, atol=1e-14 * np.abs(M).max())
        assert np.linalg.eigvalsh(M).min() > 0.5


def test_as_printed_coupling_is_indefinite_for_a_heavy_outer_rotor():
    """Eq. (16)'s S without the J_m2 in M_11 gives an indefinite kinetic energy once
    J_m2 exceeds what the links can carry: M(q) − J_m2 e1e1ᵀ must stay positive."""
    base = paper_parameters()
    m = build_model("nonlinear", base, rotor_coupling="as_printed")
    assert np.linalg.eigvalsh(m.full_mass_matrix([0.0, np.pi])).min() > 0
    heavy = base.__class__(base.links, (base.rotors[0], base.rotors[0].__class__(50.0)),
                           base.joints, base.friction)
    full = symbolic_model(ModelKind.NONLINEAR, 2, RotorCoupling.AS_PRINTED).functions[
        "full_mass_matrix"]
    assert np.linalg.eigvalsh(np.asarray(full([0.0, np.pi], heavy.pack()))).min() < 0
    with pytest.raises(ValueError, match="kinetic energy is indefinite.*Jm_2 = 50"):
        build_model("nonlinear", heavy, rotor_coupling="as_printed")   # refused, not built
    energy = build_model("nonlinear", heavy)                # the default: energy, definite
    assert energy.rotor_coupling is RotorCoupling.ENERGY
    assert np.linalg.eigvalsh(energy.full_mass_matrix([0.0, np.pi])).min() > 0


def test_a_light_geared_arm_with_the_printed_coupling_is_refused():
    """The issue's example: a 0.3 m, 0.2 kg link with a rotor of 0.05 kg·m²."""
    from fjmodel import Link, Rotor
    light = paper_parameters().__class__(
        (Link.uniform_rod(0.3, 0.2),) * 2, (Rotor(0.05),) * 2,
        paper_parameters().joints, paper_parameters().friction)
    with pytest.raises(ValueError, match=r"eigenvalue -\d") as err:
        build_model("nonlinear", light, rotor_coupling="as_printed")
    assert "m_2 = 0.2 kg" in str(err.value) and "'energy'" in str(err.value)
    assert np.linalg.eigvalsh(build_model("nonlinear", light).full_mass_matrix([0, np.pi])).min() > 0


@pytest.mark.parametrize("kind, coupling, n", CASES, ids=IDS)
def test_mdot_minus_2c_is_skew(kind, coupling, n, rng):
    m = symbolic_model(kind, n, coupling)
    eom = m.eom
    Mdot = ca.jtimes(ca.vec(eom.M), eom.z, eom.dz)          # chain rule: Σ ∂M/∂z_i ż_i
    N = ca.Function("N", [eom.z, eom.dz, m.p],
                    [ca.reshape(Mdot, eom.M.shape) - 2 * eom.C, eom.M, eom.C])
    Mf = ca.Function("M", [eom.z, m.p], [eom.M])
    nz = eom.z.shape[0]
    h = 1e-6
    for _ in range(100):
        p = random_parameters(rng, n).pack()
        z, dz = rng.uniform(-np.pi, np.pi, nz), rng.uniform(-2, 2, nz)
        Nz, M, C = (np.asarray(a) for a in N(z, dz, p))
        scale = np.abs(M).max() * (1 + np.abs(dz).max())
        np.testing.assert_allclose(Nz, -Nz.T, atol=1e-12 * scale)
        Mdot_fd = (np.asarray(Mf(z + h * dz, p)) - np.asarray(Mf(z - h * dz, p))) / (2 * h)
        N_fd = Mdot_fd - 2 * C
        np.testing.assert_allclose(N_fd, -N_fd.T, atol=1e-6 * scale)
        np.testing.assert_allclose(Mdot_fd, Nz + 2 * C, atol=1e-6 * scale)


@pytest.mark.parametrize("kind, coupling, n", CASES, ids=IDS)
def test_coriolis_vector_equals_christoffel_matrix_times_rate(kind, coupling, n, rng):
    for _ in range(200):
        params = random_parameters(rng, n)
        model = Model(symbolic_model(kind, n, coupling), params, check_definite=False)
        q, dq = rng.uniform(-np.pi, np.pi, n), rng.uniform(-3, 3, n)
        c = model.coriolis_vector(q, dq)
        np.testing.assert_allclose(c, model.coriolis(q, dq) @ dq, rtol=1e-12,
                                   atol=1e-12 * (1 + np.abs(c).max()))


def _conservative(params):
    return params.with_friction(Friction.off())


@pytest.mark.parametrize("kind, coupling, n", [
    ("linear", "none", 2), ("nonlinear", "as_printed", 2), ("nonlinear", "energy", 2),
    ("linear", "none", 3), ("nonlinear", "energy", 3)])
def test_energy_conserved_without_friction_and_torque(kind, coupling, n, rng):
    params = _conservative(paper_parameters(n))
    model = build_model(kind, params, rotor_coupling=coupling)
    x0 = random_state(rng, n, True) * np.r_[np.ones(n), 0.3 * np.ones(n), np.ones(2 * n)]
    x0[2 * n:3 * n] = x0[:n] + rng.uniform(-0.05, 0.05, n)
    _, xs = integrate(model, x0, np.zeros(n), 10.0, n_out=101)
    E = np.array([model.energy(x) for x in xs])
    assert np.all(np.isfinite(E))
    assert np.abs(E - E[0]).max() / abs(E[0]) < 1e-8
    assert np.abs(xs[-1] - xs[0]).max() > 1e-2          # it did move


def test_energy_never_rises_with_friction(rng):
    model = build_model("nonlinear")
    x0 = np.array([0.3, -0.4, 0.5, -0.3, 0.32, -0.41, 0.0, 0.2])
    _, xs = integrate(model, x0, np.zeros(2), 10.0, n_out=1001)
    E = np.array([model.energy(x) for x in xs])
    assert np.all(np.diff(E) <= 1e-9 * abs(E[0]))
    assert E[-1] < E[0] * 0.999                         # and friction did dissipate


def test_nonlinear_collapses_exactly_to_spong(rng):
    for _ in range(300):
        base = random_parameters(rng)
        params = base.with_friction(Friction.off())
        params = params.__class__(params.links, params.rotors,
                                  tuple(j.__class__(j.stiffness, 0.0, j.stiffness, 0.0, j.a_sw)
                                        for j in params.joints), params.friction)
        spong = build_model("linear", params)
        collapsed = build_model("nonlinear", params, rotor_coupling="none")
        x, tau = random_state(rng, 2, True), rng.uniform(-50, 50, 2)
        np.testing.assert_array_equal(collapsed.forward_dynamics(x, tau),
                                      spong.forward_dynamics(x, tau))
        assert collapsed.energy(x) == pytest.approx(spong.energy(x), rel=1e-14)


def test_spong_approaches_rigid_as_stiffness_grows():
    """k → ∞ locks each rotor to its link: the limit is H(q) q̈ + C q̇ = τ, H = M + J_m
    (the quasi-steady-state model, eq. 37)."""
    tau = np.array([3.0, -1.0])
    rigid = build_model("rigid", rotor_inertia=True)
    t, xr = integrate(rigid, np.array([0.2, 0.5, 0.0, 0.0]), tau, 2.0, n_out=21)
    errors = []
    for k in (1e3, 1e4, 1e5):
        spong = build_model("linear", paper_parameters().with_joints(stiffness=k))
        x0 = np.array([0.2, 0.5, 0.0, 0.0, 0.2, 0.5, 0.0, 0.0])
        _, xs = integrate(spong, x0, tau, 2.0, n_out=21, tol=1e-10)
        errors.append(np.abs(xs[:, :2] - xr[:, :2]).max())
    assert errors[0] > errors[1] > errors[2]
    assert errors[2] < 1e-3 * np.abs(xr[:, :2] - xr[0, :2]).max()


def test_single_link_closed_form(rng):
    for _ in range(100):
        params = random_parameters(rng, 1)
        L, R, J, F = params.links[0], params.rotors[0], params.joints[0], params.friction[0]
        x, tau = random_state(rng, 1, True), rng.uniform(-20, 20, 1)
        q, dq, qm, dqm = x
        inertia = L.mass * L.com**2 + L.inertia
        lin = build_model("linear", params).forward_dynamics(x, tau)
        d = qm - q
        np.testing.assert_allclose(lin, [dq, J.stiffness * d / inertia, dqm,
                                         (tau[0] - J.stiffness * d) / R.inertia], rtol=1e-13)
        g = F.gammas
        f = g[0] * (np.tanh(g[1] * dq) - np.tanh(g[2] * dq)) + g[3] * np.tanh(g[4] * dq) \
            + g[5] * dq
        tk = J.a1 * d**3 + J.a2 * d - J.k_sw * np.exp(-J.a_sw * d**2) * d
        for coupling in ("as_printed", "energy", "none"):
            non = build_model("nonlinear", params, rotor_coupling=coupling).forward_dynamics(x, tau)
            np.testing.assert_allclose(non, [dq, (tk - f) / inertia, dqm,
                                             (tau[0] - tk) / R.inertia], rtol=1e-12, atol=1e-12)


def test_derivation_is_compact():
    """The structure that makes the derivation and its C small (no wall clock: the
    timings are in make bench): M(q) in q2 alone, the forward dynamics without a dense
    symbolic inverse."""
    symbolic_model.cache_clear()
    for kind in ModelKind:
        m = symbolic_model(kind, 2, kind.default_coupling)
        M = m.functions["mass_matrix"]
        assert M.n_instructions() <= 40
        assert not ca.depends_on(m.eom.M[:2, :2], m.q[0])       # no q1 in M(q)
        assert m.functions["forward_dynamics"].n_instructions() <= 200


# --- beyond the paper: gravity, gears, damping, motor friction, torque limits -----------

def _vertical(n=3, **rotor):
    """A plausible geared arm in the vertical plane (gravity along -y)."""
    from fjmodel import ArmParameters, Joint, Link, Rotor
    links = tuple(Link.uniform_rod(length, mass) for length, mass in
                  ((0.6, 3.0), (0.45, 2.0), (0.3, 1.0))[:n])
    rotors = (Rotor(2e-4, **rotor),) * n
    joints = (Joint.linear(2000.0),) * n
    return ArmParameters(links, rotors, joints, (Friction.off(),) * n, gravity=9.81)


@pytest.mark.parametrize("kind, coupling", [("linear", "none"), ("nonlinear", "energy")])
def test_energy_conserved_with_gravity_and_gears(kind, coupling, rng):
    params = _vertical(gear_ratio=50.0)
    model = build_model(kind, params, rotor_coupling=coupling)
    assert model.symbolic.features.gravity and model.symbolic.features.gears
    x0 = np.r_[0.3, -0.5, 0.4, 0, 0, 0, 0.3 + 1e-3, -0.5, 0.4 - 1e-3, 0, 0, 0]
    _, xs = integrate(model, x0, np.zeros(3), 3.0, n_out=61)
    E = np.array([model.energy(x) for x in xs])
    assert np.abs(E - E[0]).max() / np.abs(E).max() < 1e-7
    T, U = model.kinetic_and_potential(xs[-1])
    assert abs(xs[-1, 0] - x0[0]) > 1e-2 and U < model.kinetic_and_potential(x0)[1]   # it fell


def test_gravity_potential_is_the_centres_of_mass_height():
    params = _vertical()
    model = build_model("linear", params)
    q = np.array([0.3, -0.5, 0.4])
    th = np.cumsum(q)
    y_joint, U = 0.0, 0.0
    for link, t in zip(params.links, th):
        U += link.mass * 9.81 * (y_joint + link.com * np.sin(t))
        y_joint += link.length * np.sin(t)
    assert model.kinetic_and_potential(np.r_[q, 0, 0, 0, q, 0, 0, 0])[1] == pytest.approx(U)


def test_gear_ratio_reflects_the_rotor_inertia():
    """At rest, a torque on the joint's drive accelerates q_m by τ / (N² J_m): the rotor's
    own inertia as the link side feels it."""
    params = _vertical(gear_ratio=50.0)
    model = build_model("linear", params)
    x = np.r_[0.0, 0.0, 0.0, 0, 0, 0, 0.0, 0.0, 0.0, 0, 0, 0]
    xdot = model.forward_dynamics(x, [2.0, 0.0, 0.0])
    assert xdot[9] == pytest.approx(2.0 / (50.0**2 * 2e-4), rel=1e-12)
    np.testing.assert_allclose(model.full_mass_matrix(x[:3])[3:, 3:], np.eye(3) * 0.5,
                               rtol=1e-14)


def test_dissipation_power_is_the_rayleigh_rate(rng):
    """Joint damping d (q̇_m − q̇): the power of its generalized forces is −2D with
    D = ½ Σ d (q̇_m − q̇)²; and the energy's rate is τ·q̇_m + that power."""
    from fjmodel import Joint
    params = _vertical()
    params = params.__class__(params.links, params.rotors,
                              (Joint.linear(2000.0, damping=3.0),) * 3, params.friction,
                              gravity=9.81)
    model = build_model("nonlinear", params)
    diss = model.functions["dissipation"]
    xs, vs = ca.SX.sym("x", 12), ca.SX.sym("v", 12)     # exact dE/dt = ∇E · ẋ
    T, U = model.functions["energy"](xs, model.p)
    energy_rate = ca.Function("dE", [xs, vs], [ca.dot(ca.gradient(T + U, xs), vs)])
    for _ in range(20):
        x = rng.uniform(-1, 1, 12)
        Q, power = (np.asarray(v).ravel() for v in diss(x, model.p))
        D = 0.5 * 3.0 * np.sum((x[9:] - x[3:6]) ** 2)
        assert power[0] == pytest.approx(-2 * D, rel=1e-12)
        tau = rng.uniform(-5, 5, 3)
        xdot = model.forward_dynamics(x, tau)
        dE = float(energy_rate(x, xdot))
        assert dE == pytest.approx(tau @ x[9:] + power[0], rel=1e-10, abs=1e-10)


def test_motor_friction_only_dissipates(rng):
    from fjmodel import ArmParameters
    base = _vertical(gear_ratio=10.0)
    params = ArmParameters(base.links, base.rotors, base.joints, base.friction,
                           (Friction(0.01, 150, 50, 0.05, 100, 1e-3),) * 3, gravity=9.81)
    model = build_model("linear", params)
    assert model.symbolic.features.motor_friction
    for _ in range(50):
        power = float(model.functions["dissipation"](rng.uniform(-2, 2, 12), model.p)[1])
        assert power <= 1e-15


def test_rigid_limit_with_gravity_and_gears():
    """k → ∞ with gravity and gears: the flexible arm approaches the rigid one with the
    reflected rotors, H = M + N² J_m (eq. 37)."""
    from fjmodel import Joint
    base = _vertical(n=2, gear_ratio=20.0)
    rigid = build_model("rigid", base, rotor_inertia=True)
    x0 = np.array([0.2, -0.4, 0.0, 0.0])
    _, xr = integrate(rigid, x0, np.zeros(2), 0.5, n_out=11)
    errors = []
    for k in (1e4, 1e5, 1e6):
        soft = base.__class__(base.links, base.rotors, (Joint.linear(k),) * 2, base.friction,
                              gravity=9.81)
        model = build_model("linear", soft)
        x = np.r_[x0[:2], 0, 0, x0[:2], 0, 0]          # at rest, springs untwisted
        _, xs = integrate(model, x, np.zeros(2), 0.5, n_out=11, tol=1e-11)
        errors.append(np.abs(xs[:, :2] - xr[:, :2]).max())
    assert errors[0] > errors[1] > errors[2] and errors[2] < 1e-3


def test_torque_limit_saturates_the_drive():
    params = _vertical(torque_limit=1.5)
    model = build_model("linear", params)
    x = np.zeros(12)
    a = model.forward_dynamics(x, [100.0, -100.0, 0.5])
    b = model.forward_dynamics(x, [1.5, -1.5, 0.5])
    np.testing.assert_array_equal(a, b)


def test_a_model_without_a_feature_refuses_parameters_that_need_it():
    with pytest.raises(ValueError, match="derived without gravity"):
        Model(symbolic_model(ModelKind.LINEAR, 3, RotorCoupling.NONE), _vertical())
