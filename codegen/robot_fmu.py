"""The FMI 2.0 FMU (Model Exchange and Co-Simulation) of a URDF robot's closed loop
(``fjm fmu --urdf ...``): the plant with its parameters as the FMU's (a user changes a
stiffness or a payload in their tool before initialization), the law of ``gains`` on the
nominal robot (its numbers and gains folded into the kernels) and the joint moves of
``trajectory`` built in. No inputs; outputs the joint angles ``q[i]``, the task frame's
position ``tip[x|y|z]``, the motor torques ``tau[i]`` and the command ``qd[i]``. Model
Exchange: the loop's ODE with a time event at each segment's end; Co-Simulation: RK4 steps
of at most ``rk4_step`` (1 ms divided by the plant's fastest mode, ``sim.step_rule``)
restarting there. The wrapper is the planar FMUs' (``codegen/fmu/fj_fmu.c``, the hooks in
``fj_fmu_robot.c``), the tables rendered from ``templates/fmu/``.
"""

from __future__ import annotations

import hashlib
import tempfile
import uuid
from pathlib import Path

import casadi as ca
import numpy as np

from fjmodel.core.choices import Range
from fjmodel.core.spatial import SpatialModel, parameter_names
from fjmodel.sim.robot_run import _loop
from fjmodel.sim.simulate import substep
from fjmodel.sim.step_rule import robot_plant_step

from .fmu import (MAX_STEP, ROLES, Variable, _model_description, build_fmu, copy_wrapper,
                  fmi_headers)
from .precision import Precision
from .render import render

__all__ = ["write_robot_fmu", "robot_fmu_functions"]


def start_function(model: SpatialModel, gains, q0) -> ca.Function:
    """``fj_robot_loop_start(p) -> X0``: the loop at rest in q0 for the plant's parameters
    p (the springs holding gravity: q_m = q0 + K⁻¹ G(q0), then Newton on the spring for the
    nonlinear joint, eight steps unrolled), the reference model and the law's state at
    their start; the FMU calls it at initialization, so a stiffness or a payload changed
    in the tool starts at its own rest."""
    from fjmodel.control.robot_laws import law_initial_state, reference_start
    P = ca.SX.sym("p", model.p.size)
    q = ca.DM(list(q0))
    n = model.n_links
    G = model.functions["gravity"](q, P)
    f, df = model.functions["spring_torque"], model.functions["spring_stiffness"]
    qm = q + G / df(q, q, P)
    if model.kind_name == "nonlinear":
        for _ in range(8):
            qm = qm - (f(q, qm, P) - G) / df(q, qm, P)
    X0 = ca.vertcat(q, ca.DM.zeros(n), qm, ca.DM.zeros(n),
                    ca.DM(reference_start(model, gains, q0).tolist()),
                    ca.DM(law_initial_state(model, gains).tolist()))
    return ca.Function("fj_robot_loop_start", [P], [X0], ["p"], ["x0"], {"cse": True})


def robot_fmu_functions(model: SpatialModel, gains):
    """(ode(X, s, c, P), rk4_step(X, s, c, P, h) -> (X⁺, s + h), outputs(X, s, c, P)) of
    the closed loop, s the time since the segment's start t0 = c[6n]."""
    ode, out, nX = _loop(model, gains)
    n = model.n_links
    X, s, c = ca.SX.sym("X", nX), ca.SX.sym("s"), ca.SX.sym("c", 6 * n + 2)
    P = ca.SX.sym("p", model.p.size)
    t = c[6 * n] + s
    stem = "fj_robot_loop"
    f = ca.Function(f"{stem}_ode", [X, s, c, P], [ode(X, t, c, P)], ["x", "s", "c", "p"],
                    ["xdot"], {"cse": True})
    tau, qd = out(X, t, c)
    tip = model.frame_functions(model.robot.task_frame)["position"](X[:n], P)
    outputs = ca.Function(f"{stem}_outputs", [X, s, c, P], [ca.vertcat(X[:n], tip, tau, qd)],
                          ["x", "s", "c", "p"], ["y"], {"cse": True})
    Xm, sm, cm, Pm, h = (ca.MX.sym("x", nX), ca.MX.sym("s"), ca.MX.sym("c", 6 * n + 2),
                         ca.MX.sym("p", model.p.size), ca.MX.sym("h"))
    k1 = f(Xm, sm, cm, Pm)
    k2 = f(Xm + h / 2 * k1, sm + h / 2, cm, Pm)
    k3 = f(Xm + h / 2 * k2, sm + h / 2, cm, Pm)
    k4 = f(Xm + h * k3, sm + h, cm, Pm)
    step = ca.Function(f"{stem}_rk4_step", [Xm, sm, cm, Pm, h],
                       [Xm + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4), sm + h],
                       ["x", "s", "c", "p", "h"], ["x_next", "s_next"])
    return f, step, outputs


def write_robot_fmu(path, model: SpatialModel, gains, trajectory, cc: str = "gcc") -> Path:
    """Write the closed-loop FMU of ``model`` under ``gains`` along ``trajectory`` (a
    ``JointTrajectory``) to ``path`` (``.fmu``, atomically), from rest on its first
    waypoint."""
    from fjmodel.control.robot_laws import law_initial_state, reference_start
    if not isinstance(model, SpatialModel) or not model.flexible:
        raise ValueError("the robot's FMU is of its flexible-joint model: build_model("
                         "'linear' | 'nonlinear', robot)")
    path = Path(path)
    if path.suffix != ".fmu":
        raise ValueError(f"{path}: an FMU file ends in .fmu")
    headers = fmi_headers()
    n = model.n_links
    ode, step, outputs = robot_fmu_functions(model, gains)
    q0 = trajectory.start
    xr0, z0 = reference_start(model, gains, q0), law_initial_state(model, gains)
    X0 = np.concatenate([model.rest_state(q0), xr0, z0])
    nX = X0.size
    names = [*model.state.names, *(f"xr[{i}]" for i in range(xr0.size)),
             *(f"z[{i}]" for i in range(z0.size))]
    states = [Variable(v, "state", float(x0), "", Range(),
                       "state (at initialization: at rest for the parameters given)")
              for v, x0 in zip(names, X0)]
    ders = [Variable(f"der({v})", "derivative", None, "", Range(), f"d({v})/dt")
            for v in names]
    outs = [*(Variable(f"q[{i}]", "output", None, "rad", Range(), f"joint {j}")
              for i, j in enumerate(model.robot.joint_names)),
            *(Variable(f"tip_{a}", "output", None, "m", Range(),
                       f"{model.robot.task_frame}'s position") for a in "xyz"),
            *(Variable(f"tau[{i}]", "output", None, "N*m", Range(), "motor torque")
              for i in range(n)),
            *(Variable(f"qd[{i}]", "output", None, "rad", Range(), "the command")
              for i in range(n))]
    params = [Variable(name, "parameter", float(v), "", Range(),
                       "the plant's parameter (core.spatial.parameter_names)")
              for name, v in zip(parameter_names(model.robot), model.p)]
    rule = robot_plant_step(model, list(trajectory.waypoints))
    rk4 = Variable("rk4_step", "parameter", substep(MAX_STEP, rule.h_max), "s",
                   Range(0, MAX_STEP, low_open=True),
                   f"Co-Simulation: the largest RK4 step [s] (default: {rule.describe()})")
    variables, offsets = [], {}
    for block, vs in (("STATES", states), ("DERIVATIVES", ders), ("OUTPUTS", outs),
                      ("P", params), ("RK4_STEP", [rk4])):
        offsets[block] = len(variables)
        variables += vs
    rows = [np.concatenate([[t0, t1], c, [t0, t1 - t0]])
            for t0, t1, c in trajectory.segments()]
    ident = f"fjm_{model.robot.name}_{model.kind_name}_{getattr(gains, 'space', 'joint')}_" \
        f"{gains.law}".replace("-", "_")
    digest = hashlib.sha256(repr((ident, [(v.name, v.start) for v in variables],
                                  [r.tolist() for r in rows])).encode()).hexdigest()
    guid = "{" + str(uuid.UUID(digest[:32])) + "}"
    lines = ["#define FJ_FMU_ODE fj_robot_loop_ode", "#define FJ_FMU_RK4_STEP fj_robot_loop_rk4_step",
             "#define FJ_FMU_OUTPUTS fj_robot_loop_outputs",
             "#define FJ_FMU_START fj_robot_loop_start",
             f"#define FJ_FMU_RK4_SZ_ARG {max(step.sz_arg(), 5)}",
             f"#define FJ_FMU_RK4_SZ_RES {max(step.sz_res(), 2)}",
             f"#define FJ_FMU_RK4_SZ_IW {step.sz_iw()}", f"#define FJ_FMU_RK4_SZ_W {step.sz_w()}",
             '#include "fj_robot_loop.h"',
             f"#define FJ_ROBOT_N_SEGMENTS {len(rows)}",
             f"static const double FJ_ROBOT_SEGMENTS[{len(rows)}][{rows[0].size}] = {{"] + \
        ["  {" + ", ".join(repr(float(v)) for v in r) + "}," for r in rows] + ["};"]
    header = render("fmu/fj_fmu_model.h.j2", ident=ident, guid=guid, config_header=False,
                    kind_code=4, max_step=MAX_STEP, n=len(variables), n_states=nX,
                    n_outputs=len(outs), offsets=offsets, kind_lines=lines,
                    names=[v.name for v in variables],
                    roles=[ROLES.index(v.role) for v in variables],
                    starts=[0.0 if v.start is None else v.start for v in variables],
                    lows=[v.range.low for v in variables],
                    highs=[v.range.high for v in variables],
                    flags=[int(v.range.low_open) + 2 * int(v.range.high_open)
                           for v in variables])
    with tempfile.TemporaryDirectory() as tmp:
        root = Path(tmp) / "fmu"
        src = root / "sources"
        src.mkdir(parents=True)
        cg = ca.CodeGenerator("fj_robot_loop.c", Precision.DOUBLE.codegen_options)
        for f in (ode, step, outputs, start_function(model, gains, q0)):
            cg.add(f)
        cg.generate(str(src) + "/")
        (src / "fj_fmu_model.h").write_text(header)
        sources = copy_wrapper(src, "robot", headers)
        description = (f"{model.robot.name}, the {model.kind_name} model, under the "
                       f"{getattr(gains, 'space', 'joint')}-space {gains.law} law along "
                       f"{trajectory.name}")
        (root / "modelDescription.xml").write_text(_model_description(
            None, ident, guid, variables, sources, description, trajectory.duration))
        build_fmu(root, src, ident, ["fj_robot_loop.c"], path, cc)
    return path
