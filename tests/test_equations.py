"""The printed equations are the derived ones, compact, and render as LaTeX."""

import re

import pytest
import sympy as sp
from matplotlib.mathtext import MathTextParser

from fjmodel.testing import random_parameters, random_state
from fjmodel.core.equations import Format, equations_text, simplify_entry, to_sympy
from fjmodel.core.models import Model, ModelKind, RotorCoupling, symbolic_model


def _entries(text):
    """{'M11': 'expr', ...} from the text format."""
    return dict(re.findall(r"^  (\w+) = (.+)$", text, flags=re.M))


@pytest.mark.parametrize("kind", list(ModelKind))
@pytest.mark.slow
def test_printed_entries_evaluate_to_the_model(kind, rng):
    m = symbolic_model(kind, 2, kind.default_coupling)
    entries = _entries(equations_text(m, "text"))
    assert {"M11", "M12", "M22", "C11", "C12", "C21"} <= set(entries)
    printed = None
    for _ in range(20):
        params = random_parameters(rng)
        x = random_state(rng, 2, kind.flexible)
        model = Model(m, params)
        values = dict(zip(m.state.names, x))
        values.update(zip(params.layout.names, params.pack()))
        M, C = model.mass_matrix(x[:2]), model.coriolis(x[:2], x[2:4])
        if printed is None:     # each printed entry parsed once, evaluated in doubles
            symbols = {k: sp.Symbol(k) for k in values}
            printed = {name: sp.lambdify(list(symbols.values()),
                                         sp.sympify(expr, locals=symbols), "math")
                       for name, expr in entries.items()
                       if re.fullmatch(r"[MC]\d\d", name) and expr != "M12"}
        for name, entry in printed.items():
            value = float(entry(*values.values()))
            i, j = int(name[1]) - 1, int(name[2]) - 1
            expected = (M if name[0] == "M" else C)[i, j]
            assert value == pytest.approx(expected, rel=1e-12, abs=1e-12)


def test_mass_matrix_prints_as_eq_5():
    text = equations_text(symbolic_model(ModelKind.RIGID, 2, RotorCoupling.NONE), "text")
    e = _entries(text)
    # structure, not sympy's spelling (sympy is not pinned): each entry equals eq. (5)/(6)
    # and is as compact as the printed one
    I1, I2, l1, lc1, lc2, m1, m2, q2, dq1, dq2 = sp.symbols(
        "I_1 I_2 l_1 lc_1 lc_2 m_1 m_2 q2 dq1 dq2", real=True)
    printed = {"M11": I1 + I2 + m1 * lc1**2 + m2 * (l1**2 + lc2**2 + 2 * l1 * lc2 * sp.cos(q2)),
               "M22": I2 + m2 * lc2**2,
               "C12": -m2 * l1 * lc2 * sp.sin(q2) * (dq1 + dq2)}
    names = {str(v): v for v in (I1, I2, l1, lc1, lc2, m1, m2, q2, dq1, dq2)}
    for key, expected in printed.items():
        ours = sp.sympify(e[key], locals=names)
        assert sp.simplify(ours - expected) == 0, (key, e[key])
        assert sp.count_ops(ours) <= sp.count_ops(expected), (key, e[key])
    assert "sin(q2)**2" not in text and "cos(q1)" not in text      # no swell, no q1


def test_no_float_noise_and_torsion_form():
    text = equations_text(symbolic_model(ModelKind.NONLINEAR, 2, RotorCoupling.AS_PRINTED),
                          "text")
    assert not re.search(r"\d\.\d+e-\d+", text)
    e = _entries(text)
    d, a1, a2, ksw, asw = sp.symbols("delta_1 a1_1 a2_1 ksw_1 asw_1", real=True)
    tau_k = sp.sympify(e["tau_k1"], locals={str(v): v for v in (d, a1, a2, ksw, asw)})
    assert sp.simplify(tau_k - (a1 * d**3 + a2 * d - ksw * sp.exp(-asw * d**2) * d)) == 0
    assert tau_k.free_symbols == {d, a1, a2, ksw, asw}            # written in the torsion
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
@pytest.mark.slow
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
