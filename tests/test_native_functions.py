"""A model's Function compiled and called from Python (``sim.native_functions``): the same
numbers as CasADi's, one row or N rows a call, bad input refused."""

import shutil
from pathlib import Path

import numpy as np
import pytest

import fjmodel as fj
from fjmodel.sim.native_functions import native

pytestmark = pytest.mark.skipif(shutil.which("gcc") is None, reason="gcc not installed")


def _models():
    out = [fj.build_model("nonlinear", rotor_coupling="as_printed")]
    try:
        from fjmodel.core.urdf import example_urdf
        out.append(fj.build_model("linear", fj.load_robot(
            example_urdf("panda"), drives=Path(__file__).resolve().parents[1]
            / "examples" / "robots" / "panda_drives.toml",
            locked=("panda_finger_joint1", "panda_finger_joint2"))))
    except ImportError:
        pass
    return out


@pytest.mark.parametrize("index", [0, 1])
@pytest.mark.slow
def test_compiled_forward_dynamics_is_casadis(index):
    models = _models()
    if index >= len(models):
        pytest.skip("yourdfpy or example-robot-data not installed")
    m = models[index]
    fd = native(m, "forward_dynamics")
    rng = np.random.default_rng(1)
    n, nx = m.n_links, m.state.size
    X = rng.uniform(-0.5, 0.5, (50, nx))
    T = rng.uniform(-5, 5, (50, n))
    rows = fd.many(X, T)
    for k in range(50):
        ref = np.asarray(m.functions["forward_dynamics"](X[k], T[k], m.p)).ravel()
        assert np.array_equal(fd(X[k], T[k]), ref)
        assert np.array_equal(rows[k], ref)
    shared = fd.many(X, T[0])                      # one torque for every row
    assert np.array_equal(shared[3], np.asarray(m.functions["forward_dynamics"](
        X[3], T[0], m.p)).ravel())


def test_bad_input_to_a_compiled_function():
    m = fj.build_model("linear")
    fd = native(m)
    with pytest.raises(ValueError, match="x needs 8 finite numbers per row"):
        fd(np.zeros(7), np.zeros(2))
    with pytest.raises(ValueError, match="expected 2 inputs"):
        fd(np.zeros(8))
    with pytest.raises(ValueError, match="x needs 8 finite numbers"):
        fd(np.full(8, np.nan), np.zeros(2))
    with pytest.raises(ValueError, match="every row input needs 3 rows"):
        fd.many(np.zeros((3, 8)), np.zeros((2, 2)))
    with pytest.raises(ValueError, match="'nope'"):
        native(m, "nope")
