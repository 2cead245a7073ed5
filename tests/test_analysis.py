"""Linearization, stability maps, the long-run divergence and the bounded adaptation."""

import math

import numpy as np
import pytest

from fjmodel import build_model, paper_parameters
from fjmodel.control.analysis import (STABILITY_TOLERANCE, FrozenGains, _worst_abscissa,
                                      kd_limit, linearize, msac_integral_bound, rest_states,
                                      spectral_abscissa_along, stability_map)
from fjmodel import MsacSettings
from fjmodel.sim.simulate import SimulationDiverged, simulate
from fjmodel.core.kinematics import Elbow
from fjmodel.sim.trajectory import path_configurations, square


@pytest.fixture(scope="module")
def linear():
    return build_model("linear")


@pytest.fixture(scope="module")
def soft():
    return build_model("linear", paper_parameters().with_joints(stiffness=200.0))


def _fd_jacobian(f, x, h=1e-6):
    cols = []
    for i in range(len(x)):
        e = np.zeros(len(x))
        e[i] = h
        cols.append((f(x + e) - f(x - e)) / (2 * h))
    return np.column_stack(cols)


def test_linearization_matches_finite_differences(linear, rng):
    from fjmodel import NONADAPTIVE
    from fjmodel.core.kinematics import Kinematics
    kin = Kinematics(linear.params)
    for _ in range(5):
        q = rng.uniform(-1, 1, 2)
        x = np.concatenate([q, rng.uniform(-0.3, 0.3, 2), q + rng.uniform(-0.01, 0.01, 2),
                            rng.uniform(-0.3, 0.3, 2)])
        target = rng.uniform(-3, 3, 4)
        kp, kd, kv = 7.0, 10.0, 35.0
        lin = linearize(linear, x, target, [kp, kp, kd, kd], kv)

        def xdot(x_, t_=target):
            tau = np.asarray(NONADAPTIVE.functions(2).torque(x_, t_, [kp, kd, kv, 10.0, 1.0],
                                                             linear.p)[0]).ravel()
            return linear.forward_dynamics(x_, tau)
        A = _fd_jacobian(xdot, x)
        B = _fd_jacobian(lambda t_: xdot(x, t_), target)
        C = _fd_jacobian(lambda x_: kin.task_output(x_[:2], x_[2:4]), x)
        np.testing.assert_allclose(lin.A, A, rtol=1e-5, atol=1e-5 * np.abs(A).max())
        np.testing.assert_allclose(lin.B, B, rtol=1e-5, atol=1e-6 * np.abs(B).max())
        np.testing.assert_allclose(lin.C, C, rtol=1e-6, atol=1e-7)
        assert np.all(lin.D == 0) and lin.states[0] == "q1" and lin.outputs[0] == "x_p"


def test_free_joint_mode_in_closed_form():
    """One link, no gains: a rigid double zero and the joint's free vibration at
    ω² = k (1/H + 1/J_m), H = m l_c² + I about the joint."""
    model = build_model("linear", n_links=1)
    link, jm, k = model.params.links[0], model.params.rotors[0].inertia, 500.0
    H = link.mass * link.com**2 + link.inertia
    x, _ = rest_states(model, np.array([[0.3]]))
    lin = linearize(model, x[:, 0], [0, 0, 0, 0], [0, 0, 0, 0], kv=0.0)
    w = math.sqrt(k * (1 / H + 1 / jm))
    eig = np.sort_complex(lin.eigenvalues)
    np.testing.assert_allclose(np.sort(np.abs(eig.imag))[-2:], [w, w], rtol=1e-12)
    np.testing.assert_allclose(eig.real, 0.0, atol=1e-9)
    assert np.sum(np.abs(eig) < 1e-6) == 2


def test_damped_joint_mode_matches_a_hand_written_model():
    """One link under the fast term only, τ = K_v(q̇ − q̇_m): A typed by hand from
    H q̈ = k(q_m − q), J_m q̈_m + k(q_m − q) = K_v(q̇ − q̇_m)."""
    model = build_model("linear", n_links=1)
    link, jm, k, kv = model.params.links[0], model.params.rotors[0].inertia, 500.0, 35.0
    H = link.mass * link.com**2 + link.inertia
    x, _ = rest_states(model, np.array([[-0.4]]))
    lin = linearize(model, x[:, 0], [0, 0, 0, 0], [0, 0, 0, 0], kv=kv)
    A = np.array([[0, 1, 0, 0], [-k / H, 0, k / H, 0], [0, 0, 0, 1],
                  [k / jm, kv / jm, -k / jm, -kv / jm]])   # x = [q, q̇, q_m, q̇_m]
    perm = [0, 1, 2, 3]                                  # the model's order is the same
    np.testing.assert_allclose(lin.A[np.ix_(perm, perm)], A, rtol=1e-12, atol=1e-12)


def test_to_control_statespace(linear):
    control = pytest.importorskip("control", reason="python-control (extra 'control') "
                                  "not installed")
    x, t = rest_states(linear, np.array([[-0.9, 0.3]]))
    sys_ = linearize(linear, x[:, 0], t[:, 0], [7, 7, 10, 10]).to_control()
    assert isinstance(sys_, control.StateSpace) and sys_.nstates == 8
    assert np.all(np.real(sys_.poles()) < 0)


SQUARE_Q = path_configurations(square(), (4.5, 4.5), Elbow.UP, 24)


def test_kd_limit_is_where_the_abscissa_changes_sign(linear):
    lim = kd_limit(linear, 7.0, SQUARE_Q)
    q = SQUARE_Q
    below = _worst_abscissa(linear, q, np.array([[7, 7, lim - 0.01, lim - 0.01]]).T, np.array([35.0, 10.0, 1.0]))
    above = _worst_abscissa(linear, q, np.array([[7, 7, lim + 0.01, lim + 0.01]]).T, np.array([35.0, 10.0, 1.0]))
    assert below[0] < STABILITY_TOLERANCE < above[0]
    # the paper's nonadaptive gains lie inside the band
    assert 10.0 < lim


def test_stability_map_agrees_with_kd_limit(linear):
    m = stability_map(linear, [7.0], np.linspace(0, 40, 81), SQUARE_Q)
    edge = m.kd_limit(7.0)
    assert abs(edge - kd_limit(linear, 7.0, SQUARE_Q)) <= 0.5 + 1e-9      # the grid step
    assert m.stable[0, np.searchsorted(m.kd, 10.0)]             # K_d = 10, the paper's


@pytest.mark.parametrize("kp, kd, message", [
    ([7.0], [-1.0, 5.0], "kd = .*allowed range"),
    ([], [5.0], "kp is empty"),
    ([7.0], [np.nan], r"kd = \[nan\]: allowed range \[0, 1e\+06\]"),
])
def test_stability_map_bad_grids(linear, kp, kd, message):
    with pytest.raises(ValueError, match=message):
        stability_map(linear, kp, kd, SQUARE_Q)


def test_linearize_bad_inputs(linear):
    with pytest.raises(ValueError, match="expected \\(8,\\)"):
        linearize(linear, np.zeros(7), np.zeros(4), np.zeros(4))
    with pytest.raises(ValueError, match="4 finite gains"):
        linearize(linear, np.zeros(8), np.zeros(4), [1, 2, np.inf, 3])
    with pytest.raises(ValueError, match="allowed: integral, total"):
        FrozenGains.parse("some")
    with pytest.raises(ValueError, match="configurations: expected"):
        stability_map(linear, [1.0], [1.0], np.zeros((3, 3)))


def test_abscissa_turns_positive_where_the_long_run_diverges(soft):
    """k = 200: the paper's law diverges in its second lap; the integral gains frozen at
    rest stop stabilizing the arm just before."""
    with pytest.raises(SimulationDiverged) as err:
        simulate(soft, square(repetitions=2), MsacSettings())
    e = err.value
    assert 60 < e.t < 120 and e.partial is not None and e.partial.t[-1] < e.t
    t, a = spectral_abscissa_along(soft, e.partial, every=0.5)
    late = (a > STABILITY_TOLERANCE) & (t > 0)
    assert late.any() and e.t - 5.0 < t[np.argmax(late)] <= e.t
    assert np.all(a[(t > 1) & (t < 60)] < STABILITY_TOLERANCE)   # the first lap is stable


@pytest.mark.slow
def test_bounded_adaptation_keeps_the_soft_arm_bounded(linear, soft):
    kp_max, kd_max = msac_integral_bound([linear, soft], SQUARE_Q)
    assert kp_max == 10.0
    assert kd_max == pytest.approx(0.8 * min(kd_limit(m, kp, SQUARE_Q) for m in (linear, soft)
                                             for kp in (2.5, 5.0, 7.5, 10.0)))
    q = SQUARE_Q
    for m in (linear, soft):      # the box's top is inside both plants' stable regions
        corner = _worst_abscissa(m, q, np.array([[kp_max, kp_max, kd_max, kd_max]]).T, np.array([35.0, 10.0, 1.0]))
        assert corner[0] < 0
    r = simulate(soft, square(repetitions=3), MsacSettings(kp_integral_max=kp_max,
                                                        kd_integral_max=kd_max))
    # the projection is a switch in the ODE: cvodes steps across it within its tolerance
    assert r.law_state[:, :2].max() <= kp_max * (1 + 1e-5)
    assert r.law_state[:, 2:].max() <= kd_max * (1 + 1e-5)
    assert r.law_state[:, 2:].max() > kd_max - 1e-3           # the bound is reached


@pytest.mark.parametrize("args, message", [
    (([], "q"), "needs at least one"),
    (("models", "q", -1.0), "kp_bound"),
    (("models", "q", 10.0, 1.5), "margin"),
])
def test_bound_bad_inputs(linear, args, message):
    args = tuple([linear] if a == "models" else SQUARE_Q if a == "q" else a for a in args)
    with pytest.raises(ValueError, match=message):
        msac_integral_bound(*args)
