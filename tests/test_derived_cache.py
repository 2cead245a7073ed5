"""The disk cache of derivations (``core.derived_cache``): a derivation read back keeps its
shared symbols and gives the same numbers and the same C; a value it cannot store safely
(MX, an unknown object) or a damaged file costs a derivation, never a wrong result."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from fjmodel.core import derived_cache


@pytest.fixture
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv("FJMODEL_CACHE", str(tmp_path))
    return tmp_path / "derived"


def _derivation(calls: list):
    def derive():
        calls.append(1)
        x, p = ca.SX.sym("x", 2), ca.SX.sym("p")
        e = ca.sin(x) * p
        return {"f": ca.Function("f", [x, p], [e]), "_x": x, "_p": p,
                "terms": [e, (e[0] + p,)], "n": 2, "w": np.array([1.0, 2.0])}
    return derive


def test_a_derivation_read_back_keeps_its_symbols(cache):
    calls = []
    first = derived_cache.disk_cached("t", b"key", _derivation(calls))
    again = derived_cache.disk_cached("t", b"key", _derivation(calls))
    assert calls == [1] and len(list(cache.iterdir())) == 1           # derived once
    assert again["n"] == 2 and np.array_equal(again["w"], first["w"])
    # an expression built from the stored ones: the same symbols as the stored Function's
    J = ca.Function("J", [again["_x"], again["_p"]], [ca.jacobian(again["terms"][0],
                                                                   again["_x"])])
    assert np.allclose(np.asarray(J([0.3, 0.4], 2.0)), np.diag(2.0 * np.cos([0.3, 0.4])))
    assert float(again["f"]([0.3, 0.4], 2.0)[1]) == float(first["f"]([0.3, 0.4], 2.0)[1])
    cg1, cg2 = ca.CodeGenerator("a"), ca.CodeGenerator("a")
    cg1.add(first["f"])
    cg2.add(again["f"])
    assert cg1.dump() == cg2.dump()                                   # the same C
    derived_cache.disk_cached("t", b"other key", _derivation(calls))
    assert calls == [1, 1]                                           # another key derives


def test_what_it_cannot_store_is_derived_each_time(cache):
    calls = []

    def with_mx():
        calls.append(1)
        return {"m": ca.MX.sym("m"), "obj": object()}
    for _ in range(2):
        out = derived_cache.disk_cached("t", b"mx", with_mx)
    assert calls == [1, 1] and isinstance(out["m"], ca.MX) and not cache.exists()


def test_a_damaged_file_is_derived_again(cache):
    calls = []
    derived_cache.disk_cached("t", b"key", _derivation(calls))
    (path,) = cache.iterdir()
    path.write_bytes(b"not a derivation")
    out = derived_cache.disk_cached("t", b"key", _derivation(calls))
    assert calls == [1, 1] and float(out["f"]([0.0, 1.0], 1.0)[1]) == pytest.approx(np.sin(1.0))


def test_the_models_read_back_are_the_derived_ones(cache):
    """The paper's model and a robot's, derived and read back: the same numbers, the same
    structure (M(q) free of q1: the symbols shared)."""
    from fjmodel.core import models
    from fjmodel.core.energies import RotorCoupling
    from fjmodel.core.models import Features, ModelKind
    args = (ModelKind.NONLINEAR, 2, RotorCoupling.AS_PRINTED, False,
            Features().needed_by(ModelKind.NONLINEAR))
    fresh = models._derive_now(*args)
    stored = derived_cache.disk_cached("planar", b"x", lambda: models._derive_now(*args))
    stored = derived_cache.disk_cached("planar", b"x", lambda: pytest.fail("derived again"))
    x, tau, p = np.linspace(0.1, 0.8, 8), [1.0, -2.0], models.paper_parameters().pack()
    for name in ("forward_dynamics",):
        assert np.array_equal(np.asarray(stored.functions[name](x, tau, p)),
                              np.asarray(fresh.functions[name](x, tau, p)))
    assert not ca.depends_on(stored.eom.M[:2, :2], stored.q[0])


def test_the_closed_loop_read_back_is_the_built_one(cache):
    """The paper's MSAC loop from disk: the same ODE and outputs as built now, and the
    same C (what the compiled simulate's cache is keyed by)."""
    from fjmodel.control import closed_loop as cl_module
    from fjmodel.control.msac import MSAC
    from fjmodel.control.settings import ReferenceForm, Tracks
    from fjmodel.core.models import build_model
    model = build_model("linear").symbolic
    args = (model, MSAC, Tracks.REFERENCE_POSITION, ReferenceForm.SECOND_ORDER, 1)
    cl_module.closed_loop.cache_clear()
    built = cl_module.closed_loop(*args)                 # derived, stored
    cl_module.closed_loop.cache_clear()
    read = cl_module.closed_loop(*args)                  # read back
    assert read is not built and len(list(cache.glob("closed_loop-*"))) == 1
    fresh = cl_module._functions(*args)
    rng = np.random.default_rng(0)
    X = rng.normal(size=read.layout.size)
    c, P = rng.normal(size=read.layout.n_segment), rng.normal(size=read.n_params)
    assert np.array_equal(np.asarray(read.ode(X, 0.3, c, P)), np.asarray(fresh["ode"](X, 0.3, c, P)))
    for a, b in zip(read.outputs(X, 0.3, c, P), fresh["outputs"](X, 0.3, c, P)):
        assert np.array_equal(np.asarray(a), np.asarray(b))
    cg1, cg2 = ca.CodeGenerator("a"), ca.CodeGenerator("a")
    cg1.add(read.ode)
    cg2.add(fresh["ode"])
    assert cg1.dump() == cg2.dump()
    cl_module.closed_loop.cache_clear()
