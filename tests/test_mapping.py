"""A Function mapped over columns (``core.mapping``): ``evaluate_columns`` gives the map's
own numbers, sparse outputs filled in, a broadcast column, bad shapes refused."""

import casadi as ca
import numpy as np
import pytest

import fjmodel as fj
from fjmodel.core.mapping import evaluate_columns, mapped


def _f():
    x, y, p = ca.SX.sym("x", 2), ca.SX.sym("y", 2), ca.SX.sym("p", 3)
    return ca.Function("f", [x, y, p], [ca.jacobian(x * y[0] * p[1], x),     # diagonal
                                         ca.vertcat(x + 1, ca.sin(p)), ca.SX(2, 2)])


def test_the_maps_numbers_with_sparse_outputs_and_a_broadcast_column():
    rng = np.random.default_rng(0)
    X, Y, P = rng.normal(size=(2, 7)), rng.normal(size=(2, 7)), rng.normal(size=3)
    ref = [np.asarray(o) for o in mapped(_f(), 7)(X, Y, P)]
    got = evaluate_columns(_f(), 7, X, Y, P)
    assert [g.shape for g in got] == [(2, 14), (5, 7), (2, 14)]
    for r, g in zip(ref, got):
        np.testing.assert_array_equal(g, r)


def test_a_closed_loops_outputs_bit_for_bit():
    """The paper's MSAC loop's outputs (what ``simulate`` evaluates on its samples) at
    random columns, through the buffer and through the map."""
    from fjmodel.control.closed_loop import closed_loop
    from fjmodel.control.settings import ReferenceSettings
    s = fj.MsacSettings()
    out = closed_loop(fj.build_model("linear").symbolic, s.law, s.tracks,
                      ReferenceSettings().form).outputs
    rng = np.random.default_rng(1)
    args = [rng.normal(size=(out.size1_in(i), 50 * out.size2_in(i)))
            for i in range(out.n_in())]
    for a, b in zip(evaluate_columns(out, 50, *args), mapped(out, 50)(*args)):
        np.testing.assert_array_equal(a, np.asarray(b))


@pytest.mark.parametrize("inputs, message", [
    ((np.zeros((2, 3)), np.zeros((2, 3))), "2 inputs given, it takes 3"),
    ((np.zeros((2, 4)), np.zeros((2, 3)), np.zeros(3)), r"input i0 has shape \(2, 4\)"),
])
def test_bad_shapes_are_refused(inputs, message):
    with pytest.raises(ValueError, match=message):
        evaluate_columns(_f(), 3, *inputs)
