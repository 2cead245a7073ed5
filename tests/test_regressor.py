"""The regressor of the rigid (slow) dynamics, derived from the energies
(``fjmodel.core.regressor``): Y(q, q̇, q̇, q̈) θ = H q̈ + C q̇ (+ g) against the rigid model
with locked rotors (eq. 37), for n = 2, 3, 4, with and without gravity and gears; the
base-parameter counts of the textbooks."""

import dataclasses

import casadi as ca
import numpy as np
import pytest

from fjmodel import build_model, paper_parameters
from fjmodel.core.params import ParameterLayout
from fjmodel.core.regressor import (base_parameters, base_structure, regressor_function,
                                    rigid_torque_function, standard_parameters)
from fjmodel.testing import random_parameters


def _arm(rng, n, gravity, gears):
    params = random_parameters(rng, n)
    if gears:
        params = dataclasses.replace(params, rotors=tuple(
            dataclasses.replace(r, gear_ratio=rng.uniform(2.0, 50.0)) for r in params.rotors))
    return dataclasses.replace(params, gravity=9.81 if gravity else 0.0)


@pytest.mark.parametrize("n", [2, 3, 4])
@pytest.mark.parametrize("gravity,gears", [(False, False), (True, True)])
def test_base_regressor_reproduces_the_rigid_model(n, gravity, gears):
    """τ = H q̈ + C q̇ + g of the rigid model (its own derivation and solve) equals
    Y_b(q, q̇, q̇, q̈) θ to 1e-12 (relative), at random states, for random arms."""
    rng = np.random.default_rng(10 * n + gravity)
    for _ in range(3):
        params = _arm(rng, n, gravity, gears)
        model = build_model("rigid", params, rotor_inertia=True)
        base = base_structure(n, gravity)
        theta, _ = base_parameters(params, base)
        for _ in range(5):
            q, dq, tau = rng.uniform(-np.pi, np.pi, n), rng.uniform(-2, 2, n), \
                rng.uniform(-50, 50, n)
            ddq = model.forward_dynamics(np.r_[q, dq], tau)[n:]
            Yb = np.asarray(base.regressor(q, dq, dq, ddq, params.pack()))
            assert Yb.shape == (n, base.n_base)
            np.testing.assert_allclose(Yb @ theta, tau, rtol=1e-12, atol=1e-12 * 50)


@pytest.mark.parametrize("n", [2, 3, 4])
def test_regressor_is_the_slotine_li_form_with_distinct_v_and_a(n):
    """Y(q, q̇, v, a) π = H(q) a + C(q, q̇) v with the model's H and Christoffel C, for
    v ≠ q̇ (the form Slotine–Li needs, not only the dynamics), and it is linear in π:
    the torque written in π has a zero second derivative in π."""
    rng = np.random.default_rng(n)
    params = _arm(rng, n, False, False)
    model = build_model("rigid", params, rotor_inertia=True)
    pi = standard_parameters(params)
    Y = regressor_function(n)
    for _ in range(5):
        q, dq, v, a = rng.uniform(-2, 2, (4, n))
        want = model.mass_matrix(q) @ a + model.coriolis(q, dq) @ v
        np.testing.assert_allclose(np.asarray(Y(q, dq, v, a, params.pack())) @ pi, want,
                                   rtol=1e-12, atol=1e-11)
    f = rigid_torque_function(n)
    s = ca.SX.sym("pi", pi.size)
    args = [ca.DM(rng.uniform(-2, 2, n)) for _ in range(4)]
    hess = ca.Function("h", [s], [ca.jacobian(ca.jacobian(f(*args, s, params.pack()), s)
                                              .reshape((-1, 1)), s)])
    assert np.abs(np.asarray(hess(pi))).max() < 1e-9


def test_base_parameter_counts_are_the_textbooks():
    """Planar two links, horizontal, no rotors: 3 (Spong, Hutchinson & Vidyasagar 2006);
    under gravity 4 (their 5 has m2 l1 lc2 = l1 · m2 lc2); planar n links horizontal:
    2n − 1 (Izz_i of every link, h_i from the second on); each rotor after the first adds
    its own Jr_i."""
    assert base_structure(2, False, False).n_base == 3
    assert base_structure(2, True, False).n_base == 4
    for n in (2, 3, 4):
        assert base_structure(n, False, False).n_base == 2 * n - 1
        assert base_structure(n, True, False).n_base == 2 * n
        assert base_structure(n, False, True).n_base == 3 * n - 2
    assert base_structure(2, False).names == ("Izz_1", "h_2", "Izz_2", "Jr_2")


def test_the_paper_arm_regroups_as_the_textbook_says():
    """θ_Izz1 = Izz_1 + Jr_1 + l_1² m_2: the dropped columns are exact multiples of the kept
    ones (the combination K has the arm's l_1² = 20.25 and ones, nothing else)."""
    params = paper_parameters()
    theta, K = base_parameters(params)
    link1, link2 = params.links
    izz1 = link1.inertia + link1.mass * link1.com ** 2
    np.testing.assert_allclose(theta[0], izz1 + 1.0 + link1.length ** 2 * link2.mass,
                               rtol=1e-12)
    np.testing.assert_allclose(theta[1:], [link2.mass * link2.com,
                                           link2.inertia + link2.mass * link2.com ** 2, 1.0],
                               rtol=1e-12)
    assert set(np.round(K[K != 0], 9)) == {1.0, 20.25}


def test_regressor_depends_only_on_the_kinematic_parameters():
    """Y takes p for the lengths and g alone: changing masses, inertias or stiffness in p
    leaves it unchanged."""
    n = 2
    params = paper_parameters()
    other = dataclasses.replace(params, links=tuple(
        dataclasses.replace(link, mass=3.0, inertia=9.0) for link in params.links))
    args = [np.array([0.3, -0.7]), np.array([0.2, 0.1]), np.array([1.0, -1.0]),
            np.array([0.5, 0.4])]
    Y = regressor_function(n, True)
    assert np.array_equal(np.asarray(Y(*args, params.pack())), np.asarray(Y(*args,
                                                                            other.pack())))
    assert ParameterLayout(n).size == params.pack().size
