"""A spatial robot's closed loop under a joint-space law (``control.joint_space``),
following a ``JointTrajectory``: ``simulate_robot``.

The state is [x (the plant: q, q̇, q_m, q̇_m; or q, q̇ for a rigid model), x_r (the
reference model per joint), z (MSAC's integral gains)]; each segment of the moves is one
CasADi cvodes integration (the command's coefficients as parameters), sampled every
``dt_out``. A run that leaves the bounds (non-finite, |q̇| or a torsion beyond
``MAX_RATE``, ``MAX_TORSION``) raises ``SimulationDiverged`` naming the time and the state.

Examples
--------
>>> import fjmodel as fj
>>> from fjmodel.core.urdf import example_urdf
>>> from fjmodel.sim.joint_moves import hold
>>> m = fj.build_model("rigid", fj.load_robot(example_urdf("ur5")))
>>> q0 = [0.0, -1.0, 1.0, 0.0, 0.5, 0.0]
>>> run = simulate_robot(m, hold(q0, 1.0), joint_gains(m, "nonadaptive", q0))
>>> bool(run.metrics()["max_error_rad"] < 1e-9)
True
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import casadi as ca
import numpy as np

from ..control.joint_space import joint_gains
from ..control.robot_laws import (law_initial_state, law_state_size, reference_size,
                                  reference_start, robot_law)
from ..control.settings import tolerances
from ..core.choices import Range
from ..core.mapping import evaluate_columns, mapped
from .diverged import SimulationDiverged
from .joint_moves import JointTrajectory, SampledJointTrajectory, segment_command

__all__ = ["RobotRun", "simulate_robot", "joint_gains", "MAX_RATE", "MAX_TORSION",
           "REACHED_RAD", "REACHED_M", "INTEGRATORS"]

#: divergence bounds: joint and rotor rates [rad/s], torsion q_m − q [rad]
MAX_RATE = 100.0
MAX_TORSION = 1.0
#: a run reached its target when it ends within this of the last waypoint [rad] (a
#: joint-space law), or its frame within this of where that waypoint puts it [m] (task)
REACHED_RAD = 1e-3
REACHED_M = 1e-3
#: the integrators of ``simulate_robot``
INTEGRATORS = ("compiled", "cvodes")
_STEP = Range(0, 10, low_open=True, unit="s")
_TOL = Range(0, 1e-2, low_open=True)


@dataclass
class RobotRun:
    """Samples of a run, one row per time ``t``: the plant state ``x``, the torques
    ``tau``, the command ``qd``, the reference model ``reference``, the law state
    ``law_state`` (MSAC's [K_Ip, K_Id], Slotine–Li's θ̂; empty for the nonadaptive
    law)."""

    t: np.ndarray
    x: np.ndarray
    tau: np.ndarray
    qd: np.ndarray
    reference: np.ndarray
    law_state: np.ndarray
    gains: object
    trajectory: JointTrajectory | SampledJointTrajectory
    model: object = None

    def tip_error_m(self, frame: str | None = None) -> np.ndarray:
        """At each sample, the distance [m] of ``frame`` (default the task frame) from
        where the command puts it (the task path, for ``task_line``, ``task_circle``)."""
        frame = frame or self.model.robot.task_frame
        f = mapped(self.model.frame_functions(frame)["position"], len(self.t))
        n = self.qd.shape[1]
        P = np.tile(self.model.p[:, None], (1, len(self.t)))
        return np.linalg.norm(np.asarray(f(self.x[:, :n].T, P)) -
                              np.asarray(f(self.qd.T, P)), axis=0)

    def metrics(self) -> dict:
        """Tracking error of the joints against the command [rad] (largest, RMS, at the
        end) and of the task frame (the gains' frame for a task-space law) [m], the peak
        torque per joint [N·m], and whether the run reached its target: the last waypoint
        within ``REACHED_RAD`` for a joint-space law, the frame within ``REACHED_M`` of
        where the last waypoint puts it for a task-space law (which leaves the redundant
        self-motion free); a run that never got there says so; the law's state at the end
        (MSAC's integral gains, Slotine–Li's θ̂)."""
        n = self.qd.shape[1]
        err = np.abs(self.qd - self.x[:, :n])
        goal = self.trajectory.final
        final = float(np.abs(self.x[-1, :n] - goal).max())
        task = getattr(self.gains, "space", "joint") == "task"
        tip = self.tip_error_m(self.gains.frame if task else None)
        reached = tip[-1] <= REACHED_M if task else final <= REACHED_RAD
        return {"max_error_rad": float(err.max()),
                "rms_error_rad": float(np.sqrt(np.mean(err ** 2))),
                "final_error_rad": final, "max_tip_error_m": float(tip.max()),
                "final_tip_error_m": float(tip[-1]), "reached": bool(reached),
                "peak_torque_Nm": np.abs(self.tau).max(axis=0).round(6).tolist(),
                "final_law_state": self.law_state[-1].tolist()
                if self.law_state.size else []}


@lru_cache(maxsize=16)
def _loop(model, gains) -> tuple[ca.Function, ca.Function, int]:
    """(ode(X, t, c, P), outputs(X, t, c) -> (tau, qd)) and the size of X, for one model
    and gains; c = [q_a, q_b, q̇_a, q̇_b, q̈_a, q̈_b, t0, T] of the segment, P the plant's
    parameter vector (the law keeps the model's own: it is designed on the nominal
    robot)."""
    n = model.n_links
    nx = model.state.size
    nz, nr = law_state_size(model, gains), reference_size(model, gains)
    X = ca.SX.sym("X", nx + nr + nz)
    t = ca.SX.sym("t")
    c = ca.SX.sym("c", 6 * n + 2)
    x, xr, z = X[:nx], X[nx:nx + nr], X[nx + nr:]
    qd, dqd, ddqd = segment_command(c[:6 * n], n, c[6 * n], c[6 * n + 1], t)
    law = robot_law(model, gains, x, qd, dqd, ddqd, xr, z)
    P = ca.SX.sym("P", model.p.size)
    xdot = model.functions["forward_dynamics"](x, law.tau, P)
    ode = ca.Function("joint_loop", [X, t, c, P],
                      [ca.vertcat(xdot, law.reference_rate, law.state_rate)])
    out = ca.Function("joint_outputs", [X, t, c], [law.tau, qd])
    return ode, out, X.shape[0]


def _grid(t0: float, t1: float, dt: float) -> np.ndarray:
    k = int(np.floor((t1 - t0) / dt + 1e-9))
    g = t0 + dt * np.arange(1, k + 1)
    if k == 0 or t1 - g[-1] > 1e-9:
        g = np.append(g, t1)
    else:
        g[-1] = t1
    return g


def simulate_robot(model, trajectory: JointTrajectory, gains, *, dt_out: float = 0.01,
                   rtol: float | None = None, atol: float | None = None,
                   t_end: float | None = None,
                   integrator: str = "compiled", plant=None) -> RobotRun:
    """Simulate ``model`` (a ``SpatialModel``: ``build_model(kind, robot)``) following
    ``trajectory`` under the joint-space law whose gains are ``gains``
    (``joint_gains(model, "msac" | "nonadaptive" | "sli", q0)`` or your own), from rest on the
    first waypoint (the springs holding gravity, ``model.rest_state``).

    Parameters
    ----------
    model : SpatialModel
        The robot's model (rigid, linear or nonlinear).
    trajectory : JointTrajectory
        The joint-space moves (``read_joint_trajectory``, ``hold``).
    gains : Joint{Nonadaptive,Msac,Sli}Gains or Task{Nonadaptive,Msac}Gains
        The law and its gains (``joint_gains``, ``task_gains``).
    dt_out : float
        Sample period [s].
    rtol, atol : float
        cvodes' tolerances.
    t_end : float, optional
        Stop earlier than the trajectory's end [s].
    integrator : {"compiled", "cvodes"}
        ``"compiled"`` (the default): the closed loop's ODE generated to C and integrated
        there (``sim.compiled``: Dormand–Prince 5(4), the divergence bounds checked at
        every step), built once per robot, law and gains into the cache; CasADi's cvodes
        where no C compiler is found (said once), or when asked for.
    plant : array-like, optional
        The plant's parameter vector (``core.spatial.parameter_names(robot)`` orders it;
        default the model's ``p``): the robot the law runs on, where the law keeps the
        model's own numbers (a sweep's drawn robot under the nominal design).

    Returns
    -------
    RobotRun
        The samples; ``run.metrics()`` the tracking errors and torques.

    Raises
    ------
    SimulationDiverged
        When the run leaves its bounds (the time and the state named).
    """
    from ..core.spatial import SpatialModel
    if not isinstance(model, SpatialModel):
        raise ValueError(f"model must be a robot's model (build_model(kind, robot)); got "
                         f"{type(model).__name__}")
    if not isinstance(trajectory, (JointTrajectory, SampledJointTrajectory)):
        raise ValueError(f"trajectory must be a JointTrajectory (read_joint_trajectory, "
                         f"hold) or a SampledJointTrajectory (task_line, task_circle); got "
                         f"{type(trajectory).__name__}")
    n = model.n_links
    if trajectory.n_joints != n:
        raise ValueError(f"the trajectory has {trajectory.n_joints} joint angles per "
                         f"waypoint; {model.robot.name} has {n} joints "
                         f"({', '.join(model.robot.joint_names)})")
    dt_out = _STEP.check("simulate_robot", "dt_out", dt_out)
    rtol, atol = tolerances("simulate_robot", rtol, atol, range_=_TOL)
    if integrator not in INTEGRATORS:
        raise ValueError(f"integrator {integrator!r}: allowed {', '.join(INTEGRATORS)}")
    from ..core.spatial import parameter_vector
    P = model.p if plant is None else parameter_vector(plant, model.p.size,
                                                        "simulate_robot: plant")
    end = trajectory.duration if t_end is None else \
        Range(0, trajectory.duration, low_open=True, unit="s").check(
            "simulate_robot", "t_end", t_end)
    q0 = trajectory.start
    x0 = model.rest_state(q0, P)
    X0 = np.concatenate([x0, reference_start(model, gains, q0),
                         law_initial_state(model, gains)])
    Xs, ts, cs = [X0[None, :]], [np.array([0.0])], []
    c_first = None
    loop = _compiled(model, gains) if integrator == "compiled" else None
    if loop is not None:
        t, X, C = _integrate_compiled(loop, model, trajectory, end, X0, dt_out, rtol, atol, P)
        return _run(model, gains, trajectory, t, X, C)
    for t0, t_seg, coefficients in trajectory.segments():
        if t0 >= end - 1e-12:
            break
        t1 = min(t_seg, end)
        c = np.concatenate([coefficients, [t0, t_seg - t0]])
        c_first = c if c_first is None else c_first
        grid = _grid(t0, t1, dt_out)
        # in the segment's own time s = (t − t0) / T: segments of one sampling share one
        # integrator (its set-up is what costs, for a large law)
        local = tuple(np.round((grid - t0) / (t_seg - t0), 12))
        try:
            X = np.asarray(_segment_integrator(model, gains, local, rtol, atol)(
                x0=Xs[-1][-1], p=np.r_[c, P])["xf"]).T
        except RuntimeError:          # replay sample by sample: where it left its bounds
            X = _replay(model, gains, rtol, atol, Xs[-1][-1], np.r_[c, P], t0, t_seg - t0,
                        grid)
        _check(model, grid, X)
        Xs.append(X)
        ts.append(grid)
        cs += [c] * len(grid)
    return _run(model, gains, trajectory, np.concatenate(ts), np.vstack(Xs),
                np.vstack([c_first] + cs))


def _run(model, gains, trajectory, t, X, C) -> RobotRun:
    """The run of the samples X at t (C: each sample's segment row): the outputs
    evaluated on all of them at once."""
    _, out, _ = _loop(model, gains)
    nx, nr = model.state.size, reference_size(model, gains)
    tau, qd = (v.T for v in evaluate_columns(out, len(t), X.T, t[None, :], C.T))
    return RobotRun(t, X[:, :nx], tau, qd, X[:, nx:nx + nr], X[:, nx + nr:], gains,
                    trajectory, model)


@lru_cache(maxsize=16)
def _compiled(model, gains):
    """The closed loop's ODE in the segment's own seconds, dX/ds = f(X, t0 + s, c),
    compiled with the integrator (``sim.compiled.compiled_ode``); None without a C
    compiler."""
    from .compiled import compiled_ode
    ode, _, nX = _loop(model, gains)
    n = model.n_links
    X, s, c = ca.SX.sym("X", nX), ca.SX.sym("s"), ca.SX.sym("c", 6 * n + 2)
    P = ca.SX.sym("P", model.p.size)
    f = ca.Function("robot_loop", [X, s, c, P], [ode(X, c[6 * n] + s, c, P)])
    name = f"robot-{model.robot.name}-{model.kind_name}-{getattr(gains, 'space', 'joint')}-{gains.law}"
    return compiled_ode(f, name, 6 * n + 2)


def _integrate_compiled(loop, model, trajectory, end, X0, dt_out, rtol, atol, P):
    """(t, X, C) of the run: every segment in one C call, sampled every ``dt_out``; the
    rates bounded at every accepted step (a run that leaves them stops there and raises)."""
    rows, grids, cs = [], [np.array([0.0])], []
    for t0, t_seg, coefficients in trajectory.segments():
        if t0 >= end - 1e-12:
            break
        c = np.concatenate([coefficients, [t0, t_seg - t0]])
        rows.append(np.concatenate([[t0, min(t_seg, end)], c]))
        grids.append(_grid(t0, min(t_seg, end), dt_out))
        cs += [c] * len(grids[-1])
    t = np.concatenate(grids)
    n, nx = model.n_links, model.state.size
    bound = np.full(len(X0), np.inf)
    bound[n:2 * n] = MAX_RATE
    if model.flexible:
        bound[3 * n:4 * n] = MAX_RATE
    rc, X, t_stop, _ = loop.integrate(X0, np.array(rows), P, t[1:], rtol, atol,
                                      max_steps=50_000_000, y_bound=bound)
    if rc != 0:
        state = X[-1][:nx] if len(X) else X0[:nx]
        why = {1: "non-finite state", 2: "the step size vanished", 3: "a kernel error",
               4: f"a rate beyond {MAX_RATE:g} rad/s"}[rc]
        raise SimulationDiverged(float(t_stop), state, why,
                                 "the gains (too high for the joints' stiffness?) or the "
                                 "robot's drives", None)
    X = np.vstack([X0[None, :], X])
    _check(model, t, X)
    return t, X, np.vstack([cs[0]] + cs)


@lru_cache(maxsize=256)
def _segment_integrator(model, gains, local: tuple, rtol: float, atol: float,
                        start: float = 0.0) -> ca.Function:
    """cvodes over the segment's own time s ∈ [start, 1]: dX/ds = T f(X, t0 + s T, c),
    output at ``local`` (c carries t0 and T)."""
    ode, _, nX = _loop(model, gains)
    n = model.n_links
    X, s, c = ca.SX.sym("X", nX), ca.SX.sym("s"), ca.SX.sym("c", 6 * n + 2)
    T = c[6 * n + 1]
    P = ca.SX.sym("P", model.p.size)
    dae = {"x": X, "t": s, "p": ca.vertcat(c, P), "ode": T * ode(X, c[6 * n] + s * T, c, P)}
    return ca.integrator("joint_segment", "cvodes", dae, start, list(local),
                         {"abstol": atol, "reltol": rtol, "max_num_steps": 20000,
                          "disable_internal_warnings": True})


def _replay(model, gains, rtol, atol, X0, c, t0, T, grid) -> np.ndarray:
    """The segment again, one sample interval at a time, each state checked: the error
    names the last sample before the failure (or the first beyond the bounds)."""
    out, x, t_prev = [], X0, t0
    for t in grid:
        try:
            F = _segment_integrator(model, gains, (round((t - t0) / T, 12),), rtol, atol,
                                    round((t_prev - t0) / T, 12))
            x = np.asarray(F(x0=x, p=c)["xf"]).ravel()
        except RuntimeError:
            raise SimulationDiverged(t_prev, x[:model.state.size],
                                     f"the integrator failed after t = {t_prev:.4f} s",
                                     "the gains (too high for the joints' stiffness?) or "
                                     "the robot's drives", None) from None
        _check(model, [t], x[None, :])
        out.append(x)
        t_prev = t
    return np.array(out)


def _check(model, t, X) -> None:
    """Raise ``SimulationDiverged`` at the first sample beyond the bounds (all checked at
    once)."""
    n, nx = model.n_links, model.state.size
    X = np.asarray(X)
    finite = np.isfinite(X).all(axis=1)
    with np.errstate(invalid="ignore"):
        rate = np.abs(X[:, n:2 * n]).max(axis=1) > MAX_RATE
        torsion = np.zeros(len(X), dtype=bool)
        if model.flexible:
            rate |= np.abs(X[:, 3 * n:4 * n]).max(axis=1) > MAX_RATE
            torsion = np.abs(X[:, 2 * n:3 * n] - X[:, :n]).max(axis=1) > MAX_TORSION
    bad = ~finite | rate | torsion
    if not bad.any():
        return
    i = int(np.argmax(bad))
    why = ("non-finite state" if not finite[i] else
           f"a rate beyond {MAX_RATE:g} rad/s" if rate[i] else
           f"a torsion beyond {MAX_TORSION:g} rad")
    raise SimulationDiverged(float(t[i]), X[i, :nx], why,
                             "the gains (too high for the joints' stiffness?) or the "
                             "robot's drives", None)
