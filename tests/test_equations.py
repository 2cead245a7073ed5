"""The printed equations are the derived ones, compact, and render as LaTeX."""

import re

import pytest
import sympy as sp
from matplotlib.mathtext import MathTextParser

from fjmodel.compare import random_parameters, random_state
from fjmodel.equations import Format, equations_text, simplify_entry, to_sympy
from fjmodel.models import Model, ModelKind, RotorCoupling, symbolic_model


def _entries(text):
    """{'M11': 'expr', ...} from the text format."""
    return dict(re.findall(r"^  (\w+) = (.+)$", text, flags=re.M))


@pytest.mark.parametrize("kind", list(ModelKind))
def test_printed_entries_evaluate_to_the_model(kind, rng):
    m = symbolic_model(kind, 2, kind.default_coupling)
    entries = _entries(equations_text(m, "text"))
    assert {"M11", "M12", "M22", "C11", "C12", "C21"} <= set(entries)
    for _ in range(20):
        params = random_parameters(rng)
        x = random_state(rng, 2, kind.flexible)
        model = Model(m, params)
        values = dict(zip(m.state.names, x))
        values.update(zip(params.layout.names, params.pack()))
        M, C = model.mass_matrix(x[:2]), model.coriolis(x[:2], x[2:4])
        for name, expr in entries.items():
            if not re.fullmatch(r"[MC]\d\d", name) or expr in ("M12",):
                continue
            value = float(sp.sympify(expr, locals={k: sp.Symbol(k) for k in values})
                          .subs(values))
            i, j = int(name[1]) - 1, int(name[2]) - 1
            expected = (M if name[0] == "M" else C)[i, j]
            assert value == pytest.approx(expected, rel=1e-12, abs=1e-12)


def test_mass_matrix_prints_as_eq_5():
    text = equations_text(symbolic_model(ModelKind.RIGID, 2, RotorCoupling.NONE), "text")
    e = _entries(text)
    assert e["M11"] == "I_1 + I_2 + lc_1**2*m_1 + m_2*(l_1**2 + 2*l_1*lc_2*cos(q2) + lc_2**2)"
    assert e["M22"] == "I_2 + lc_2**2*m_2"
    assert e["C12"] == "-l_1*lc_2*m_2*(dq1 + dq2)*sin(q2)"
    assert "sin(q2)**2" not in text and "cos(q1)" not in text      # no swell, no q1


def test_no_float_noise_and_torsion_form():
    text = equations_text(symbolic_model(ModelKind.NONLINEAR, 2, RotorCoupling.AS_PRINTED),
                          "text")
    assert not re.search(r"\d\.\d+e-\d+", text)
    e = _entries(text)
    assert e["tau_k1"] == "a1_1*delta_1**3 + a2_1*delta_1 - delta_1*ksw_1*exp(-asw_1*delta_1**2)"
    assert e["S12"] == "Jm_2"
    assert "S12 ddqm2" in text and "S12 ddq1 + Jm2 ddqm2 + tau_k2 = tau2" in text


def test_energy_coupling_shows_jm2_in_m11():
    e = _entries(equations_text(symbolic_model(ModelKind.NONLINEAR, 2, RotorCoupling.ENERGY)))
    assert "Jm_2" in e["M11"] and e["S12"] == "Jm_2"


def test_simplify_cancels_pythagoras():
    q, a = sp.symbols("q a")
    assert simplify_entry(a * sp.sin(q) ** 2 + a * sp.cos(q) ** 2, []) == a


def test_to_sympy_rejects_non_scalar():
    import casadi as ca
    with pytest.raises(ValueError, match="scalar"):
        to_sympy(ca.SX.sym("x", 2))


@pytest.mark.parametrize("kind, n", [(ModelKind.NONLINEAR, 2), (ModelKind.LINEAR, 3),
                                     (ModelKind.RIGID, 1)])
def test_latex_renders_with_mathtext(kind, n):
    text = equations_text(symbolic_model(kind, n, kind.default_coupling), Format.LATEX)
    lines = [line for line in text.splitlines() if line.startswith("$")]
    assert len(lines) >= (6 if n > 1 else 2)
    parser = MathTextParser("agg")
    for line in lines:
        parser.parse(line, dpi=72)          # raises ValueError on bad TeX
    assert r"\ddot{q}_{1}" in text
    if n > 1:
        assert r"\cos{\left(q_{2} \right)}" in text
