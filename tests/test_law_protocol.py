"""A law is one object: a joint-space PID defined here, in the test file alone, simulates,
exports its C and compiles it, touching no other module of the toolkit."""

import ctypes
import shutil
from dataclasses import dataclass

import casadi as ca
import numpy as np
import pytest

from fjmodel import build_model, paper_parameters, simulate, square
from fjmodel.codegen.build import build, fresh_build_dir
from fjmodel.codegen.generate import generate
from fjmodel.codegen.registry import ExportConfig, registry
from fjmodel.control.composite import tracking_error
from fjmodel.control.law import Controller, Law, LawExpressions
from fjmodel.control.settings import Tracks
from fjmodel.core.params import ParameterLayout


def _joint_target(s):
    """q_d: the elbow-up inverse kinematics of the tracked position (closed form in SX)."""
    lay = ParameterLayout(s.n_links)
    l1, l2 = (lay.split(s.p)["l"][i] for i in range(2))
    x, y = s.target[0], s.target[1]
    c2 = (x * x + y * y - l1 * l1 - l2 * l2) / (2 * l1 * l2)
    q2 = ca.acos(ca.fmin(ca.fmax(c2, -1), 1))
    return ca.vertcat(ca.atan2(y, x) - ca.atan2(l2 * ca.sin(q2), l1 + l2 * ca.cos(q2)), q2)


def _expressions(s, z, g) -> LawExpressions:
    """τ = K_p (q_d − q_m) + K_i z − K_d q̇_m, ż = q_d − q: a motor-side PID in joint space."""
    kp, ki, kd = g[0], g[1], g[2]
    qd = _joint_target(s)
    e, _ = tracking_error(s)                       # reported: the task-space position error
    tau = kp * (qd - s.qm) + ki * z - kd * s.dqm
    return LawExpressions(tau, ca.vertcat(e[0], e[1]), qd - s.q)


@dataclass(frozen=True)
class JointPidSettings:
    kp: float = 400.0
    ki: float = 20.0
    kd: float = 150.0
    tracks: Tracks = Tracks.COMMAND

    @property
    def law(self) -> Law:
        return JOINT_PID

    def pack(self) -> np.ndarray:
        return np.array([self.kp, self.ki, self.kd])


JOINT_PID = Law(name="joint_pid", title="joint-space PID (a toy law)",
                settings=("kp", "ki", "kd"), state=("z1", "z2"), monitor=("x_e", "y_e"),
                expressions=_expressions, settings_type=JointPidSettings)


def test_the_toy_law_simulates():
    # half the square: on the left side atan2 would wrap q_d by 2π (a toy law's limit)
    r = simulate(build_model("linear"), square(), JointPidSettings(), t_end=30.0)
    assert r.law is JOINT_PID and r.law_state.shape == (len(r.t), 2)
    assert r.monitor.shape == (len(r.t), 2)                    # its monitor: x_e, y_e
    err = np.hypot(*(r.end_effector[:, :2] - r.desired[:, :2]).T)
    assert err[len(r.t) // 2:].max() < 1.0 and np.isfinite(r.tau).all()


def test_a_law_written_in_a_notebook_cell_simulates(tmp_path):
    """A cell's code has a file name only in linecache (IPython's /tmp/ipykernel_*/*.py):
    its closed loop is derived, not keyed by a file that is not there (FileNotFoundError)."""
    import linecache
    cell = str(tmp_path / "ipykernel_0" / "cell.py")              # never written
    src = "def cell_expressions(s, z, g):\n    return _expressions(s, z, g)\n"
    linecache.cache[cell] = (len(src), None, src.splitlines(True), cell)
    ns = {"_expressions": _expressions}
    exec(compile(src, cell, "exec"), ns)
    law = Law(name="joint_pid_cell", title="a law from a cell", settings=("kp", "ki", "kd"),
              state=("z1", "z2"), monitor=("x_e", "y_e"),
              expressions=ns["cell_expressions"], settings_type=JointPidSettings)

    @dataclass(frozen=True)
    class CellSettings(JointPidSettings):
        @property
        def law(self) -> Law:
            return law

    try:
        r = simulate(build_model("linear"), square(), CellSettings(), t_end=2.0)
    finally:
        del linecache.cache[cell]
    assert r.law is law and np.isfinite(r.tau).all()


@pytest.mark.slow
def test_the_toy_law_exports_compiles_and_equals_python(tmp_path):
    """Its kernels, closed loops and embedded API (fj_joint_pid_init/_step, generated from
    the law object: no C written for it) compile, and equal Python."""
    if shutil.which("gcc") is None:
        pytest.skip("gcc not installed")
    config = ExportConfig(settings=(JointPidSettings(),))
    names = {e.name for e in registry(config)}
    assert {"fj_joint_pid_law", "fj_linear_joint_pid_rk4_step",
            "fj_nonlinear_joint_pid_outputs"} <= names
    assert not any("msac" in n or "nonadaptive" in n for n in names)
    out = tmp_path / "generated"
    generate(out, config)
    api = (out / "fj_controller.c").read_text()
    assert "fj_status_t fj_joint_pid_step(" in (out / "fj_controller.h").read_text()
    # z' = q_d - q depends on q itself: the API must not wrap the link angles for it
    assert "memcpy(x, m->x, sizeof x);" in api and "law_state(" not in api
    c = build("toy", directory=fresh_build_dir(), generated=out, target="shared")
    step = next(e.function for e in registry(config) if e.name == "fj_linear_joint_pid_rk4_step")
    ext = ca.external(step.name(), str(c.shared))
    rng = np.random.default_rng(1)
    X = rng.uniform(-0.5, 0.5, step.numel_in(0))
    P = np.concatenate([paper_parameters().pack(), JointPidSettings().pack(), [9.4, 0.85]])
    args = (X, 0.3, [6.3, -6.3, 0.0, 0.84], P, 1e-3)
    np.testing.assert_array_equal(np.asarray(ext(*args)[0]), np.asarray(step(*args)[0]))

    # the embedded step: 50 samples of 1 ms at a fixed measurement against Python's law and
    # explicit Euler of its state
    lib = ctypes.CDLL(str(c.shared))
    par, ctrl = ctypes.create_string_buffer(4096), ctypes.create_string_buffer(4096)
    lib.fj_joint_pid_default_params(par)
    assert lib.fj_joint_pid_init(ctrl, par) == 0
    lib.fj_joint_pid_step.argtypes = [ctypes.c_void_p, ctypes.c_double, ctypes.c_void_p,
                                      ctypes.c_void_p]
    model = build_model("linear")
    um = config.square.command(0.0)
    x = model.rest_state(np.array([-0.6, 1.3]))
    meas = np.ascontiguousarray(np.concatenate([x, um]))
    tau = np.zeros(2)
    law = Controller(JointPidSettings(), paper_parameters())
    z = np.zeros(2)
    for _ in range(50):
        assert lib.fj_joint_pid_step(ctrl, 1e-3, meas.ctypes.data, tau.ctypes.data) == 0
        want, _ = law.torque(x, um, z)
        np.testing.assert_allclose(tau, want, rtol=1e-12, atol=1e-12)
        z = z + 1e-3 * law.state_rate(x, um, z)


def test_a_law_name_must_be_a_c_identifier():
    with pytest.raises(ValueError, match="lower-case identifier"):
        Law(name="Joint PID", title="", settings=(), state=(), monitor=(),
            expressions=_expressions)
