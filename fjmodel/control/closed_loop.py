"""The closed loop as one ODE: plant + reference model + law (+ the law's state).

State X = [x, x_m, z] (``ClosedLoopLayout``): the plant state, the reference-model state
(eq. 49) and the law's state (the MSAC integral gains; none for a static law). On one
segment of the path the command is a polynomial of degree d in local time s,
u_m(s) = [Σ a_k s^k, Σ k a_k s^(k−1)], so the ODE takes the segment
``c = [a_0x, a_0y, a_1x, a_1y, …, a_dx, a_dy]`` as a parameter and the simulator restarts
at every breakpoint. The paper's constant-velocity pieces are d = 1, c = [p0x, p0y, vx, vy],
u_m(s) = [p0 + v s, v]; smooth moves and sampled paths use d = 5 (``sim.trajectory``).
Parameters P = [p (arm), g (law), r (reference: ω_n, ξ)].

Built once per (model, law, tracked signal, reference form) and cached; everything is an
SX expression, so the same graph serves cvodes, the fixed-step RK4 below and the C export.
Nothing here depends on which law it is: the law object says (``law.Law``).
"""

from __future__ import annotations

import inspect
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import casadi as ca

from ..core.derived_cache import disk_cached
from ..core.kinematics import kinematics_functions
from ..core.models import SymbolicModel
from ..core.params import ParameterLayout, StateLayout
from ..core.rk4 import rk4_step
from .composite import tracked_signal
from .law import Law
from .reference import reference_functions
from .settings import REFERENCE_SETTINGS, TASK_SIGNAL, ReferenceForm, Tracks

__all__ = ["ClosedLoop", "ClosedLoopLayout", "closed_loop", "segment_command",
           "segment_entries"]


def segment_entries(degree: int) -> tuple[str, ...]:
    """Names of the segment parameter c of a degree-d closed loop."""
    if degree == 1:
        return ("p0x", "p0y", "vx", "vy")
    return tuple(f"a{k}{axis}" for k in range(degree + 1) for axis in "xy")


def segment_command(c, s, degree: int):
    """u_m(s) = [x, y, ẋ, ẏ] of the segment c (Horner; for d = 1 exactly
    [p0 + v s, v])."""
    out = []
    for axis in range(2):
        a = [c[2 * k + axis] for k in range(degree + 1)]
        pos = a[degree]
        for k in range(degree - 1, -1, -1):
            pos = a[k] + pos * s
        vel = degree * a[degree] if degree > 1 else a[1]
        for k in range(degree - 1, 0, -1):
            vel = (k * a[k] if k > 1 else a[k]) + vel * s
        out.append((pos, vel))
    return ca.vertcat(out[0][0], out[1][0], out[0][1], out[1][1])


@dataclass(frozen=True)
class ClosedLoopLayout:
    """Order of the closed-loop state X = [x, x_m, z] and of its parameters
    P = [p, g, r]."""

    n_links: int
    law: Law
    degree: int = 1         #: the polynomial degree of the path's segments

    @property
    def n_segment(self) -> int:
        return 2 * (self.degree + 1)

    @property
    def n_plant(self) -> int:
        return StateLayout(self.n_links, True).size

    @property
    def plant(self) -> slice:
        return slice(0, self.n_plant)

    @property
    def reference(self) -> slice:
        return slice(self.n_plant, self.n_plant + 4)

    @property
    def law_state(self) -> slice:
        return slice(self.n_plant + 4, self.size)

    @property
    def size(self) -> int:
        return self.n_plant + 4 + len(self.law.state)

    @property
    def names(self) -> list[str]:
        return (StateLayout(self.n_links, True).names + [f"{v}_m" for v in TASK_SIGNAL]
                + list(self.law.state))

    @property
    def parameter_names(self) -> list[str]:
        return (ParameterLayout(self.n_links).names + list(self.law.settings)
                + [n for n, _ in REFERENCE_SETTINGS])

    @property
    def n_params(self) -> int:
        return len(self.parameter_names)


@dataclass(frozen=True, eq=False)
class ClosedLoop:
    """Named Functions of one closed loop.

    ``ode(X, s, c, P) -> Xdot``; ``outputs(X, s, c, P) -> (tau, monitor, y_p, target)``
    (monitor: the law's reported signals, ``law.monitor``);
    ``rk4_step(X, s, c, P, h) -> (X_next, s + h)``.
    """

    layout: ClosedLoopLayout
    name: str
    ode: ca.Function
    outputs: ca.Function
    rk4_step: ca.Function

    @property
    def n_params(self) -> int:
        return self.layout.n_params


@lru_cache(maxsize=None)
def closed_loop(model: SymbolicModel, law: Law, tracks: Tracks,
                form: ReferenceForm, degree: int = 1) -> ClosedLoop:
    """The closed loop of ``model`` under ``law`` (module docstring): built once per
    process, and its three Functions once per contents and code on disk
    (``core.derived_cache``: the model's derivation, the law's name, settings and module,
    the tracked signal, the reference form, the path's degree)."""
    if not model.kind.flexible:
        raise ValueError("the composite laws need a flexible-joint model (linear or "
                         "nonlinear); the rigid model has no motor states")
    layout = ClosedLoopLayout(model.n_links, law, degree)
    key = repr((model.kind.value, model.n_links, model.coupling.value, model.rotor_inertia,
                model.features, law.name, law.settings, law.state, law.monitor, tracks.value,
                form.value, degree)).encode()
    try:
        source = inspect.getsourcefile(law.expressions)
    except TypeError:
        source = None
    if source is not None and not Path(source).is_file():
        source = None                    # a notebook cell's name (IPython's linecache)
    if source is None:                   # the law's code unknown: never read back
        fns = _functions(model, law, tracks, form, degree)
    else:
        code = tuple(str(f) for f in Path(__file__).resolve().parent.glob("*.py"))
        fns = disk_cached("closed_loop", key, lambda: _functions(model, law, tracks, form,
                                                                 degree), code + (source,))
    return ClosedLoop(layout, fns["name"], fns["ode"], fns["outputs"], fns["rk4_step"])


def _functions(model: SymbolicModel, law: Law, tracks: Tracks, form: ReferenceForm,
               degree: int) -> dict:
    n = model.n_links
    layout = ClosedLoopLayout(n, law, degree)
    X, s, c = ca.SX.sym("X", layout.size), ca.SX.sym("s"), ca.SX.sym("c", layout.n_segment)
    p = ca.SX.sym("p", model.p.shape[0])
    g, r = ca.SX.sym("g", len(law.settings)), ca.SX.sym("r", len(REFERENCE_SETTINGS))
    P = ca.vertcat(p, g, r)
    x, xm, z = X[layout.plant], X[layout.reference], X[layout.law_state]
    um = segment_command(c, s, degree)
    target = tracked_signal(tracks, xm, um)
    fns = law.functions(n, model.features.gravity, model.features.torque_limits)
    args = fns.call_args(x, target, z, g, p)
    tau, monitor = fns.torque(*args)
    rates = [fns.state_rate(*args)] if law.has_state else []
    xdot = model.functions["forward_dynamics"](x, tau, p)
    xm_dot = reference_functions(form)["reference"](xm, um, r)
    Xdot = ca.vertcat(xdot, xm_dot, *rates)
    y_p = kinematics_functions(n)["fj_task_output"](x[:n], x[n:2 * n], p)
    name = f"fj_{model.kind.value}_{law.name}_{tracks.value}_{form.value}" + \
        (f"_d{degree}" if degree != 1 else "")
    opts = {"cse": True}
    cl_args, names = [X, s, c, P], ["X", "s", "c", "P"]
    ode = ca.Function(f"{name}_ode", cl_args, [Xdot], names, ["Xdot"], opts)
    outputs = ca.Function(f"{name}_outputs", cl_args, [tau, monitor, y_p, target], names,
                          ["tau", "monitor", "y_p", "target"], opts)
    h = ca.SX.sym("h")
    step = ca.Function(f"{name}_rk4_step", [X, s, c, P, h],
                       [rk4_step(lambda X_, s_: ode(X_, s_, c, P), X, h, s), s + h],
                       ["X", "s", "c", "P", "h"], ["X_next", "s_next"], opts)
    return {"name": name, "ode": ode, "outputs": outputs, "rk4_step": step}
