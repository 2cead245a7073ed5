"""What is exported to C: every Function with the packed order and units of its ports.

Collect, then generate (``generate.py``): the registry is a pure function of the models,
the controller settings and the calibration, and fixes each exported name:

* per model (rigid, linear, nonlinear; two links): forward dynamics, mass matrix;
  per flexible model a fixed-step RK4 step of the plant under a held torque;
* kinematics: Ω(q), J(q), y_p;
* the reference model (eq. 49) in each form, and one RK4 step of each (the embedded API
  runs the form its settings name);
* the nonadaptive law; the MSAC law (torque and integral-gain rate);
* one RK4 step of the whole closed loop (plant + reference + law + gains) for each
  flexible model and law, with the tracked signal and reference form of the paper's
  set-up (``fjmodel.presets``).

Port orders come from ``fjmodel.params`` / ``fjmodel.gains``, the single source.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import casadi as ca

from fjmodel.closed_loop import Law, closed_loop
from fjmodel.controllers import msac_functions, nonadaptive_functions, reference_functions
from fjmodel.gains import (MSAC_GAIN_STATE, MSAC_SETTINGS, NONADAPTIVE_SETTINGS, TASK_SIGNAL,
                           ClosedLoopLayout, ReferenceForm)
from fjmodel.kinematics import kinematics_functions
from fjmodel.models import ModelKind, symbolic_model
from fjmodel.params import ParameterLayout, StateLayout
from fjmodel.rk4 import rk4_step
from fjmodel.scenarios import paper_interpretation

__all__ = ["Port", "Export", "registry", "N_LINKS"]

N_LINKS = 2


@dataclass(frozen=True)
class Port:
    """One input or output: its name, the names of its entries in packed order, units."""

    name: str
    entries: tuple[str, ...]
    units: str

    def describe(self) -> str:
        return f"{self.name}[{len(self.entries)}] = [{', '.join(self.entries)}]  ({self.units})"


@dataclass(frozen=True, eq=False)
class Export:
    function: ca.Function
    inputs: tuple[Port, ...]
    outputs: tuple[Port, ...]
    summary: str

    @property
    def name(self) -> str:
        return self.function.name()


def _p() -> Port:
    lay = ParameterLayout(N_LINKS)
    return Port("p", tuple(lay.names), "per name: " + ", ".join(
        f"{n} {u}" for n, u in zip(lay.names[:16], lay.units[:16])) + "; link 2 likewise")


def _x(flexible: bool = True, name: str = "x") -> Port:
    s = StateLayout(N_LINKS, flexible)
    return Port(name, tuple(s.names), "rad, rad/s")


def _vec(name: str, prefix: str, units: str, n: int = N_LINKS) -> Port:
    return Port(name, tuple(f"{prefix}{i + 1}" for i in range(n)), units)


def _matrix(name: str, rows: int, cols: int, units: str) -> Port:
    """Dense, column-major as CasADi stores it."""
    return Port(name, tuple(f"{name}{i + 1}{j + 1}" for j in range(cols) for i in range(rows)),
                units + ", column-major")


_TASK_UNITS = "m, m, m/s, m/s"


def _task(name: str, suffix: str = "") -> Port:
    return Port(name, tuple(f"{e}{suffix}" for e in TASK_SIGNAL), _TASK_UNITS)


_G_NONADAPTIVE = Port("g", NONADAPTIVE_SETTINGS, "N/m, N*s/m, N*m*s/rad")
_G_MSAC = Port("g", MSAC_SETTINGS, "adaptation rates, 1/s (sigma), N*m*s/rad (Kv), integral-gain "
               "bounds N/m and N*s/m (inf: none)")
_KI = Port("kI", MSAC_GAIN_STATE, "N/m (K_Ie11, K_Ie22), N*s/m (K_Ie13, K_Ie24)")
_R = Port("r", ("wn", "xi"), "rad/s, 1")
_H = Port("h", ("h",), "s")


def _renamed(f: ca.Function, name: str) -> ca.Function:
    """The same SX Function under another exported name."""
    args = [ca.SX.sym(f.name_in(i), f.sparsity_in(i)) for i in range(f.n_in())]
    return ca.Function(name, args, f(*args), f.name_in(), f.name_out(), {"cse": True})


def _plant_rk4(kind: ModelKind) -> ca.Function:
    """x_next = one RK4 step of the plant with τ held over the step (sampled mode)."""
    m = symbolic_model(kind, N_LINKS, kind.default_coupling)
    f = m.functions["forward_dynamics"]
    x, tau, p, h = ca.SX.sym("x", m.state.size), ca.SX.sym("tau", N_LINKS), \
        ca.SX.sym("p", m.p.shape[0]), ca.SX.sym("h")
    return ca.Function(f"fj_{kind.value}_rk4_step", [x, tau, p, h],
                       [rk4_step(lambda x_: f(x_, tau, p), x, h)], ["x", "tau", "p", "h"],
                       ["x_next"], {"cse": True})


def _reference_rk4(form: ReferenceForm) -> ca.Function:
    f = reference_functions(form)["reference"]
    xm, um, r, h = ca.SX.sym("xm", 4), ca.SX.sym("um", 4), ca.SX.sym("r", 2), ca.SX.sym("h")
    return ca.Function(f"fj_reference_{form.value}_rk4_step", [xm, um, r, h],
                       [rk4_step(lambda x_: f(x_, um, r), xm, h)], ["xm", "um", "r", "h"],
                       ["xm_next"], {"cse": True})


def _closed_loop_ports(law: Law) -> tuple[Port, Port]:
    lay = ClosedLoopLayout(StateLayout(N_LINKS, True).size, law is Law.ADAPTIVE)
    names = list(StateLayout(N_LINKS, True).names) + ["x_m", "y_m", "xdot_m", "ydot_m"]
    if lay.adaptive:
        names += list(MSAC_GAIN_STATE)
    X = Port("X", tuple(names), "plant rad, rad/s; reference m, m/s; gains as kI")
    g = _G_MSAC if lay.adaptive else _G_NONADAPTIVE
    P = Port("P", tuple(ParameterLayout(N_LINKS).names) + g.entries + _R.entries,
             "p, then g, then r (see those ports)")
    return X, P


@lru_cache(maxsize=None)
def registry() -> tuple[Export, ...]:
    """Every exported Function, in generation order."""
    out: list[Export] = []
    for kind in ModelKind:
        m = symbolic_model(kind, N_LINKS, kind.default_coupling)
        fl = kind.flexible
        xdot = Port("xdot", tuple(f"d({e})/dt" for e in StateLayout(N_LINKS, fl).names),
                    "rad/s, rad/s^2")
        out.append(Export(m.functions["forward_dynamics"], (_x(fl), _vec("tau", "tau", "N*m"),
                                                           _p()), (xdot,),
                          f"Forward dynamics of the {kind.value} model (rotor coupling "
                          f"{m.coupling.value}): xdot = f(x, tau, p)."))
        out.append(Export(m.functions["mass_matrix"], (_vec("q", "q", "rad"), _p()),
                          (_matrix("M", N_LINKS, N_LINKS, "kg*m^2"),),
                          f"Link inertia matrix M(q) of the {kind.value} model, eq. (5)."))
        if fl:
            out.append(Export(_plant_rk4(kind), (_x(), _vec("tau", "tau", "N*m"), _p(), _H),
                              (_x(name="x_next"),),
                              f"One RK4 step of the {kind.value} plant, tau held over h."))
    kin = kinematics_functions(N_LINKS)
    q = _vec("q", "q", "rad")
    out += [Export(kin["fj_forward_kinematics"], (q, _p()), (Port("position", ("x", "y"), "m"),),
                   "End-effector position Omega(q), eq. (45)."),
            Export(kin["fj_jacobian"], (q, _p()), (_matrix("J", 2, N_LINKS, "m/rad"),),
                   "Analytical Jacobian J(q), eq. (47)."),
            Export(kin["fj_task_output"], (q, _vec("dq", "dq", "rad/s"), _p()),
                   (_task("y_p", "_p"),), "Task-space output y_p, eq. (48).")]
    for form in ReferenceForm:
        ref = reference_functions(form)["reference"]
        out += [Export(ref, (_task("xm", "_m"), _task("um", "_d"), _R),
                       (_task("xm_dot", "_m'"),),
                       f"Reference model, eq. (49), {form.value} form."),
                Export(_reference_rk4(form), (_task("xm", "_m"), _task("um", "_d"), _R, _H),
                       (_task("xm_next", "_m"),),
                       f"One RK4 step of the reference model ({form.value}), um held.")]
    target = _task("target", "_target")
    out.append(Export(nonadaptive_functions(N_LINKS)["torque"],
                      (_x(), target, _G_NONADAPTIVE, _p()), (_vec("tau", "tau", "N*m"),),
                      "Nonadaptive composite law: tau = J^T [Kp e_pos + Kd e_vel] + Kv (dq - dqm)."))
    ms = msac_functions(N_LINKS)
    ke = Port("Ke", ("Kp11", "Kp22", "Kd11", "Kd22"), "N/m, N/m, N*s/m, N*s/m")
    kdot = Port("kI_dot", tuple(f"d({k})/dt" for k in MSAC_GAIN_STATE), "per s")
    out += [Export(ms["torque"], (_x(), target, _KI, _G_MSAC, _p()),
                   (_vec("tau", "tau", "N*m"), ke), "MSAC composite law, eqs. (39)-(44)."),
            Export(ms["gain_rate"], (_x(), target, _KI, _G_MSAC, _p()), (kdot,),
                   "MSAC integral-gain rate, eq. (43)."),
            Export(ms["law"], (_x(), target, _KI, _G_MSAC, _p()),
                   (_vec("tau", "tau", "N*m"), ke, kdot),
                   "MSAC torque, total gains and integral-gain rate in one call (the "
                   "embedded API's step).")]
    interp = paper_interpretation()
    for kind in (ModelKind.LINEAR, ModelKind.NONLINEAR):
        m = symbolic_model(kind, N_LINKS, kind.default_coupling)
        for law in Law:
            settings = interp.for_law(law.value)
            cl = closed_loop(m, law, settings.tracks, settings.reference.form)
            X, P = _closed_loop_ports(law)
            short = "msac" if law is Law.ADAPTIVE else "nonadaptive"
            seg = Port("c", ("p0x", "p0y", "vx", "vy"), "m, m/s: u_m(s) = [p0 + v s, v]")
            out.append(Export(
                _renamed(cl.rk4_step, f"fj_{kind.value}_{short}_rk4_step"),
                (X, Port("s", ("s",), "s, time since the segment began"), seg, P, _H),
                (Port("X_next", X.entries, X.units), Port("s_next", ("s",), "s")),
                f"One RK4 step of the closed loop: {kind.value} plant, {law.value} law "
                f"tracking the {settings.tracks.value}, reference "
                f"{settings.reference.form.value}."))
    return tuple(out)
