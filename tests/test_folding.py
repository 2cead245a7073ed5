"""Folding powers of two out of the derived graphs changes no bit and removes operations."""

import casadi as ca
import numpy as np
import pytest

from fjmodel.testing import random_parameters, random_state
from fjmodel.core.folding import fold_powers_of_two
from fjmodel.core.models import ModelKind, symbolic_model


def test_small_expression():
    x, y, m = ca.SX.sym("x"), ca.SX.sym("y"), ca.SX.sym("m")
    e = (0.5 * m) * (2 * x) + (0.5 * m) * (2 * y)
    f = ca.Function("f", [x, y, m], [e])
    g = ca.Function("g", [x, y, m], [fold_powers_of_two(e)])
    assert g.n_instructions() < f.n_instructions()
    assert float(g(3.0, 4.0, 5.0)) == float(f(3.0, 4.0, 5.0)) == 35.0
    assert "0.5" not in str(fold_powers_of_two(e))


def test_other_constants_stay():
    x = ca.SX.sym("x")
    e = 0.3 * (2 * x)
    assert float(ca.Function("g", [x], [fold_powers_of_two(e)])(1.0)) == 0.3 * 2.0


@pytest.mark.parametrize("kind", list(ModelKind))
def test_bit_identical_forward_dynamics(kind, rng):
    """The models' Functions are folded; the raw Euler-Lagrange graph gives the same bits."""
    m = symbolic_model(kind, 2, kind.default_coupling)
    raw_xdot = ca.vertcat(m.eom.dz[:2], m.eom.ddz[:2], m.eom.dz[2:], m.eom.ddz[2:]) \
        if kind.flexible else ca.vertcat(m.eom.dz, m.eom.ddz)
    raw = ca.Function("raw", [m.x, m.tau, m.p], [raw_xdot], {"cse": True})
    folded = m.functions["forward_dynamics"]
    assert folded.n_instructions() < raw.n_instructions()
    for _ in range(300):
        params = random_parameters(rng)
        x, tau = random_state(rng, 2, kind.flexible), rng.uniform(-50, 50, 2)
        np.testing.assert_array_equal(np.asarray(folded(x, tau, params.pack())),
                                      np.asarray(raw(x, tau, params.pack())))


def test_christoffel_is_the_operators_graph():
    """christoffel_coriolis builds its n³ terms with SX.binary (for speed): the graph is
    node for node the one CasADi's operators make of the textbook sum, structural zeros
    of M included."""
    from fjmodel.core.lagrange import christoffel_coriolis
    n = 3
    q, dq, p = ca.SX.sym("q", n), ca.SX.sym("dq", n), ca.SX.sym("p", n)
    M = ca.SX(n, n)
    for i in range(n):
        M[i, i] = p[i] + ca.sin(q[i])
    M[0, 1] = M[1, 0] = p[0] * ca.cos(q[1])                # M[0, 2], M[1, 2]: structural 0
    dM = [ca.reshape(ca.jacobian(ca.vec(M), q[i]), n, n) for i in range(n)]
    expected = ca.SX.zeros(n, n)
    for k in range(n):
        for j in range(n):
            expected[k, j] = sum(0.5 * (dM[i][k, j] + dM[j][k, i] - dM[k][i, j]) * dq[i]
                                 for i in range(n))
    got = christoffel_coriolis(M, q, dq)
    assert got.sparsity() == expected.sparsity()
    assert ca.Function("f", [q, dq, p], [got]).serialize() == \
        ca.Function("f", [q, dq, p], [expected]).serialize()


def test_a_deep_graph_folds_without_recursion():
    """The graph is read as a Function's algorithm, not walked recursively: a chain far
    deeper than Python's recursion limit folds, to the same value."""
    x = ca.SX.sym("x")
    e = x
    for _ in range(2000):            # ~6000 nested calls for a recursive walk
        e = 0.5 * ca.sin(2 * e)
    f, g = (ca.Function("f", [x], [v]) for v in (e, fold_powers_of_two(e)))
    assert float(g(0.3)) == float(f(0.3))
