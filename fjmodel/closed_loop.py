"""The closed loop as one ODE: plant + reference model + controller (+ adaptive gains).

State X = [x, x_m, k_I] (``gains.ClosedLoopLayout``). On one constant-velocity segment
of the path the command is u_m(s) = [p0 + v s, v] in local time s, so the ODE takes the
segment ``c = [p0x, p0y, vx, vy]`` as a parameter and the simulator restarts at every
breakpoint. Parameters P = [p (arm), g (controller), r (reference: ω_n, ξ)].

Built once per (model, law, tracked signal, reference form) and cached; everything is an
SX expression, so the same graph serves cvodes, the fixed-step RK4 below and the C export.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import casadi as ca

from .controllers import msac_functions, nonadaptive_functions, reference_functions
from .controllers.common import tracked_signal
from .gains import (MSAC_SETTINGS, NONADAPTIVE_SETTINGS, ClosedLoopLayout, MsacGains,
                    NonadaptiveGains, ReferenceForm, Tracks)
from .kinematics import kinematics_functions
from .models import SymbolicModel
from .rk4 import rk4_step
from .params import Choice

__all__ = ["Law", "ClosedLoop", "closed_loop", "law_of"]


class Law(Choice):
    NONADAPTIVE = "nonadaptive"
    ADAPTIVE = "adaptive"
    label = classmethod(lambda cls: "controller")


def law_of(gains: NonadaptiveGains | MsacGains) -> Law:
    if isinstance(gains, MsacGains):
        return Law.ADAPTIVE
    if isinstance(gains, NonadaptiveGains):
        return Law.NONADAPTIVE
    raise ValueError(f"controller gains must be NonadaptiveGains or MsacGains; got "
                     f"{type(gains).__name__}")


@dataclass(frozen=True, eq=False)
class ClosedLoop:
    """Named Functions of one closed loop.

    ``ode(X, s, c, P) -> Xdot``; ``outputs(X, s, c, P) -> (tau, Ke, y_p, target)``,
    Ke = [K_p11, K_p22, K_d11, K_d22] (constant for the nonadaptive law);
    ``rk4_step(X, s, c, P, h) -> (X_next, s + h)``.
    """

    layout: ClosedLoopLayout
    n_params: int
    ode: ca.Function
    outputs: ca.Function
    rk4_step: ca.Function


@lru_cache(maxsize=None)
def closed_loop(model: SymbolicModel, law: Law, tracks: Tracks,
                form: ReferenceForm) -> ClosedLoop:
    if not model.kind.flexible:
        raise ValueError("the composite laws need a flexible-joint model (linear or "
                         "nonlinear); the rigid model has no motor states")
    n = model.n_links
    nx = model.state.size
    layout = ClosedLoopLayout(nx, law is Law.ADAPTIVE)
    X, s, c = ca.SX.sym("X", layout.size), ca.SX.sym("s"), ca.SX.sym("c", 4)
    n_g = len(MSAC_SETTINGS if law is Law.ADAPTIVE else NONADAPTIVE_SETTINGS)
    p, g, r = ca.SX.sym("p", model.p.shape[0]), ca.SX.sym("g", n_g), ca.SX.sym("r", 2)
    P = ca.vertcat(p, g, r)
    x, xm = X[layout.plant], X[layout.reference]
    um = ca.vertcat(c[0] + c[2] * s, c[1] + c[3] * s, c[2], c[3])
    target = tracked_signal(tracks, xm, um)
    if law is Law.ADAPTIVE:
        kI = X[layout.gains]
        fns = msac_functions(n)
        tau, ke = fns["torque"](x, target, kI, g, p)
        extra = [fns["gain_rate"](x, target, kI, g, p)]
    else:
        tau = nonadaptive_functions(n)["torque"](x, target, g, p)
        ke = ca.vertcat(g[0], g[0], g[1], g[1])
        extra = []
    xdot = model.functions["forward_dynamics"](x, tau, p)
    xm_dot = reference_functions(form)["reference"](xm, um, r)
    Xdot = ca.vertcat(xdot, xm_dot, *extra)
    y_p = kinematics_functions(n)["fj_task_output"](x[:n], x[n:2 * n], p)
    name = f"fj_{model.kind.value}_{law.value}_{tracks.value}_{form.value}"
    opts = {"cse": True}
    args, names = [X, s, c, P], ["X", "s", "c", "P"]
    ode = ca.Function(f"{name}_ode", args, [Xdot], names, ["Xdot"], opts)
    outputs = ca.Function(f"{name}_outputs", args, [tau, ke, y_p, target], names,
                          ["tau", "Ke", "y_p", "target"], opts)
    h = ca.SX.sym("h")
    step = ca.Function(f"{name}_rk4_step", [X, s, c, P, h],
                       [rk4_step(lambda X_, s_: ode(X_, s_, c, P), X, h, s), s + h],
                       ["X", "s", "c", "P", "h"], ["X_next", "s_next"], opts)
    return ClosedLoop(layout, int(P.shape[0]), ode, outputs, step)
