"""Energy-derived models against the paper's printed equations (handcoded.py)."""

import numpy as np
import pytest

from fjmodel.study import handcoded as hc
from fjmodel.study.compare import TOLERANCE, compare_models, format_table
from fjmodel.testing import random_parameters, random_state
from fjmodel.core.models import Model, ModelKind, RotorCoupling, symbolic_model

N_SAMPLES = 1000


@pytest.fixture(scope="module")
def rows():
    return compare_models(n_samples=N_SAMPLES, seed=7)


def _row(rows, model, quantity):
    (row,) = [r for r in rows if r.model == model and r.quantity == quantity]
    return row


@pytest.mark.parametrize("model", ["rigid", "linear", "nonlinear/as_printed"])
@pytest.mark.parametrize("quantity", ["M", "C", "C dq", "c (vector form)", "xdot"])
def test_symbolic_equals_printed(rows, model, quantity):
    row = _row(rows, model, quantity)
    assert row.max_rel <= TOLERANCE, row
    assert row.verdict == "agree"


@pytest.mark.parametrize("quantity", ["S", "k(q,qm)(qm-q)", "f(dq)"])
def test_nonlinear_terms_equal_printed(rows, quantity):
    assert _row(rows, "nonlinear/as_printed", quantity).max_rel <= TOLERANCE


def test_energy_variant_differs_exactly_by_jm2_in_m11(rng):
    """½Jm2(q̇1 + q̇m2)² gives the printed S but also adds Jm2 to M11 (eq. 16 omits it)."""
    energy = symbolic_model(ModelKind.NONLINEAR, 2, RotorCoupling.ENERGY)
    for _ in range(200):
        params = random_parameters(rng)
        x = random_state(rng, 2, True)
        m = Model(energy, params)
        dM = m.mass_matrix(x[:2]) - hc.mass_matrix(x[:2], params)
        expected = np.diag([params.rotors[1].inertia, 0.0])
        np.testing.assert_allclose(dM, expected, rtol=1e-13, atol=1e-12)
        np.testing.assert_array_equal(m.coupling_matrix(x[:2]), hc.coupling_matrix(params))


def test_comparison_reports_the_explained_difference(rows):
    m = _row(rows, "nonlinear/energy", "M")
    assert m.verdict == "differ as explained" and m.max_rel > 1e-3
    assert "Jm2" in m.explanation and "M11" in m.explanation
    assert m.residual_rel <= TOLERANCE
    assert _row(rows, "nonlinear/energy", "xdot").verdict == "differ as explained"
    s15 = _row(rows, "nonlinear/eq15_as_printed", "S")
    assert s15.verdict == "differ as explained" and "S = 0" in s15.explanation
    assert all(r.ok for r in rows)
    text = format_table(rows)
    assert "differ as explained" in text and "omits" in text


def test_a_planted_fault_in_the_printed_equations_is_caught(monkeypatch):
    """The comparison is not vacuous: plant a wrong term (M12 off by 1e-9 relative, as a
    typo in a coefficient would be) into the hand-coded eq. (5), run the whole comparison,
    and the rows that depend on it say MISMATCH."""
    right = hc.mass_matrix

    def planted(q, params):
        M = right(q, params).copy()
        M[0, 1] *= 1 + 1e-9
        M[1, 0] = M[0, 1]
        return M
    monkeypatch.setattr(hc, "mass_matrix", planted)
    rows = compare_models(n_samples=30, seed=1)
    bad = {(r.model, r.quantity) for r in rows if r.verdict == "MISMATCH"}
    assert ("rigid", "M") in bad and ("linear", "M") in bad and ("rigid", "xdot") in bad
    assert ("rigid", "C") not in bad                    # the untouched terms still agree
    assert not all(r.ok for r in rows)


def test_printed_coupling_can_be_indefinite():
    from fjmodel.study.compare import as_printed_indefinite_fraction
    share = as_printed_indefinite_fraction(400, seed=3)
    assert 0 < share < 0.5
