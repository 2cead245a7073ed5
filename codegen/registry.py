"""What is exported to C: every Function with the packed order and units of its ports.

Collect, then generate (``generate.py``): the registry is a pure function of an explicit
``ExportConfig`` (which laws, which reading of the reference, how many links, which
parameters and set-up the header carries), and fixes each exported name:

* per model (rigid, linear, nonlinear): forward dynamics, mass matrix; per flexible model
  a fixed-step RK4 step of the plant under a held torque;
* kinematics: Ω(q), J(q), y_p;
* the reference model (eq. 49) in each form and one RK4 step of each (the embedded API
  runs the form its settings name), and its initial state;
* per law: its torque, monitor and state rate at once (``fj_<law>_law``, what the
  embedded step evaluates);
* per flexible model and law: one RK4 step of the whole closed loop (plant + reference +
  law + its state) and its outputs (τ, the law's gains, y_p, the tracked signal), with
  the tracked signal of the law's settings and the configuration's reference form.

Port orders come from ``fjmodel.core.params``, the laws and ``fjmodel.control.settings``,
the single source. ``ExportConfig.paper()`` is the paper's set-up (``control.presets``);
nothing here imports the study.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache

import casadi as ca

from fjmodel.control.closed_loop import ClosedLoopLayout, closed_loop, segment_entries
from fjmodel.control.law import Law
from fjmodel.control.msac import MSAC
from fjmodel.control.nonadaptive import NONADAPTIVE
from fjmodel.control.sli import SLI
from fjmodel.control.reference import reference_functions, reference_start_function
from fjmodel.control.settings import REFERENCE_SETTINGS, TASK_SIGNAL, ReferenceForm, \
    ReferenceSettings
from fjmodel.control import presets
from fjmodel.core.energies import RotorCoupling
from fjmodel.core.kinematics import Elbow, kinematics_functions
from fjmodel.core.models import Features, Model, ModelKind, SymbolicModel, symbolic_model
from fjmodel.core.params import ArmParameters, ParameterLayout, StateLayout, paper_parameters
from fjmodel.core.rk4 import rk4_step
from fjmodel.sim.trajectory import Trajectory, fitted_square_dimensions, square

from .precision import Precision

__all__ = ["Port", "Export", "ExportConfig", "registry", "closed_loop_name", "EXPORTED_LAWS"]

#: the laws an export carries by default (those built for the arm and the precision)
EXPORTED_LAWS = (NONADAPTIVE, MSAC, SLI)


#: the harness's fixed step and output period [s] (the step divides where the arm needs it)
HARNESS_DT, HARNESS_OUT_PERIOD = 1e-3, 0.01


@lru_cache(maxsize=None)
def _harness_dt(config: "ExportConfig") -> float:
    from fjmodel.sim.simulate import substep
    from fjmodel.sim.step_rule import run_step
    h = min(run_step(Model(config.model(kind), config.params), config.square, settings,
                     config.reference, config.elbow).h_max
            for kind in (ModelKind.LINEAR, ModelKind.NONLINEAR) for settings in config.settings)
    return substep(HARNESS_DT, h)


@dataclass(frozen=True)
class ExportConfig:
    """What to export, and the numbers ``fj_config.h`` carries.

    laws: the laws to export (their settings objects: their defaults go into the header);
    reference: the reference model beside every law; params: the arm (its packed vector
    goes into the header; the kernels take any ``p`` at run time, and the effects it uses,
    ``Features``, are in their graphs); couplings: the rotor coupling of each flexible
    model; elbow and the square (side, time per side): what the harness runs; precision:
    the real type of the C (``codegen.precision``: double, or single for an MCU).
    ``for_arm(params)`` is the set-up for your arm.
    """

    #: None: the defaults of every law of ``EXPORTED_LAWS`` built for the arm's links and
    #: offered at the precision
    settings: tuple | None = None
    reference: ReferenceSettings = field(default_factory=ReferenceSettings)
    params: ArmParameters = field(default_factory=paper_parameters)
    nonlinear_coupling: RotorCoupling = RotorCoupling(presets.PAPER_NONLINEAR_COUPLING)
    elbow: Elbow = Elbow(presets.PAPER_ELBOW)
    square_side: float = presets.PAPER_SQUARE_SIDE
    time_per_side: float = presets.PAPER_TIME_PER_SIDE
    precision: Precision = Precision.DOUBLE

    def __post_init__(self) -> None:
        object.__setattr__(self, "precision", Precision.parse(self.precision))
        if self.settings is None:
            object.__setattr__(self, "settings", tuple(
                law.settings_type() for law in EXPORTED_LAWS
                if law.supports(self.n_links) and not (
                    self.precision is Precision.SINGLE and law.double_only)))
        names = [s.law.name for s in self.settings]
        if len(set(names)) != len(names):
            raise ValueError(f"ExportConfig.settings: one settings object per law; got {names}")
        if not self.settings:
            raise ValueError("ExportConfig.settings: export at least one law")
        if self.precision is Precision.SINGLE:
            for law in self.laws:
                if law.double_only:
                    raise ValueError(f"the {law.name} law is exported in double precision "
                                     f"only: {law.double_only}")

    @classmethod
    def paper(cls) -> "ExportConfig":
        """The paper's set-up: both laws with the paper's gains and reading."""
        return cls()

    @classmethod
    def for_arm(cls, params: ArmParameters, settings: tuple | None = None,
                reference: ReferenceSettings | None = None,
                precision: Precision | str = Precision.DOUBLE) -> "ExportConfig":
        """Your arm: its parameters and effects, the energy-consistent rotor coupling, the
        given laws' settings (default: the defaults of every law built for its number of
        links and the precision) and the square fitted to its reach
        (``sim.trajectory.fitted_square``) for the harness."""
        side, time_per_side = fitted_square_dimensions(params)
        return cls(settings=settings, reference=reference or
                   ReferenceSettings(), params=params, nonlinear_coupling=RotorCoupling.ENERGY,
                   square_side=side, time_per_side=time_per_side, precision=precision)

    @property
    def square(self) -> Trajectory:
        """The square the harness runs and ``fjm check-c`` checks (one lap)."""
        return square(self.square_side, self.time_per_side)

    @property
    def n_links(self) -> int:
        return self.params.n_links

    @property
    def laws(self) -> tuple[Law, ...]:
        return tuple(s.law for s in self.settings)

    def coupling(self, kind: ModelKind) -> RotorCoupling:
        return self.nonlinear_coupling if kind is ModelKind.NONLINEAR else RotorCoupling.NONE

    @property
    def harness_dt(self) -> float:
        """The harness's fixed step [s]: ``HARNESS_DT`` (1 ms), divided into equal sub-steps
        where the arm's fastest mode needs it (``fjmodel.sim.step_rule``: every exported
        closed loop at its law's settings, at rest over the square)."""
        return _harness_dt(self)

    @property
    def features(self) -> Features:
        """The effects beyond the paper the exported models include: those ``params`` use."""
        return Features.of(self.params)

    def model(self, kind: ModelKind) -> SymbolicModel:
        return symbolic_model(kind, self.n_links, self.coupling(kind), False, self.features)

    @property
    def paper_laws(self) -> bool:
        """True when the export carries the paper's two laws: the harness's contract test,
        fuzz target and MCU firmware, which exercise MSAC's adaptation, build on it (the
        embedded API itself serves every exported law, ``codegen.controller_api``)."""
        return {NONADAPTIVE, MSAC} <= set(self.laws)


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


def closed_loop_name(kind: ModelKind, law: Law, suffix: str) -> str:
    """``fj_<model>_<law>_<suffix>``: the exported closed-loop kernels."""
    return f"fj_{kind.value}_{law.name}_{suffix}"


class _Ports:
    """The ports of one configuration (n links)."""

    def __init__(self, n: int) -> None:
        self.n = n
        lay = ParameterLayout(n)
        self.p = Port("p", tuple(lay.names), "per name: " + ", ".join(
            f"{f.short} {f.unit}" for f in lay.FIELDS) + "; every link likewise")
        self.h = Port("h", ("h",), "s")
        self.r = Port("r", tuple(n for n, _ in REFERENCE_SETTINGS), "rad/s, 1")

    def x(self, flexible: bool = True, name: str = "x") -> Port:
        return Port(name, tuple(StateLayout(self.n, flexible).names), "rad, rad/s")

    def vec(self, name: str, prefix: str, units: str) -> Port:
        return Port(name, tuple(f"{prefix}{i + 1}" for i in range(self.n)), units)

    def matrix(self, name: str, rows: int, cols: int, units: str) -> Port:
        """Dense, column-major as CasADi stores it."""
        return Port(name, tuple(f"{name}{i + 1}{j + 1}" for j in range(cols)
                                for i in range(rows)), units + ", column-major")

    @staticmethod
    def task(name: str, suffix: str = "") -> Port:
        return Port(name, tuple(f"{e}{suffix}" for e in TASK_SIGNAL), "m, m, m/s, m/s")


def _renamed(f: ca.Function, name: str) -> ca.Function:
    """The same SX Function under another exported name."""
    args = [ca.SX.sym(f.name_in(i), f.sparsity_in(i)) for i in range(f.n_in())]
    return ca.Function(name, args, f(*args), f.name_in(), f.name_out(), {"cse": True})


def _plant_rk4(m: SymbolicModel) -> ca.Function:
    """x_next = one RK4 step of the plant with τ held over the step (sampled mode)."""
    f = m.functions["forward_dynamics"]
    x, tau, p, h = ca.SX.sym("x", m.state.size), ca.SX.sym("tau", m.n_links), \
        ca.SX.sym("p", m.p.shape[0]), ca.SX.sym("h")
    return ca.Function(f"fj_{m.kind.value}_rk4_step", [x, tau, p, h],
                       [rk4_step(lambda x_: f(x_, tau, p), x, h)], ["x", "tau", "p", "h"],
                       ["x_next"], {"cse": True})


def _reference_rk4(form: ReferenceForm) -> ca.Function:
    f = reference_functions(form)["reference"]
    xm, um, h = ca.SX.sym("xm", 4), ca.SX.sym("um", 4), ca.SX.sym("h")
    r = ca.SX.sym("r", len(REFERENCE_SETTINGS))
    return ca.Function(f"fj_reference_{form.value}_rk4_step", [xm, um, r, h],
                       [rk4_step(lambda x_: f(x_, um, r), xm, h)], ["xm", "um", "r", "h"],
                       ["xm_next"], {"cse": True})


def _model_exports(config: ExportConfig, ports: _Ports) -> list[Export]:
    out = []
    n = config.n_links
    for kind in ModelKind:
        m = config.model(kind)
        fl = kind.flexible
        xdot = Port("xdot", tuple(f"d({e})/dt" for e in StateLayout(n, fl).names),
                    "rad/s, rad/s^2")
        tau = ports.vec("tau", "tau", "N*m")
        out.append(Export(m.functions["forward_dynamics"], (ports.x(fl), tau, ports.p), (xdot,),
                          f"Forward dynamics of the {kind.value} model (rotor coupling "
                          f"{m.coupling.value}): xdot = f(x, tau, p)."))
        out.append(Export(m.functions["mass_matrix"], (ports.vec("q", "q", "rad"), ports.p),
                          (ports.matrix("M", n, n, "kg*m^2"),),
                          f"Link inertia matrix M(q) of the {kind.value} model, eq. (5)."))
        if fl:
            out.append(Export(_plant_rk4(m), (ports.x(), tau, ports.p, ports.h),
                              (ports.x(name="x_next"),),
                              f"One RK4 step of the {kind.value} plant, tau held over h."))
    kin = kinematics_functions(n)
    q = ports.vec("q", "q", "rad")
    out += [Export(kin["fj_forward_kinematics"], (q, ports.p),
                   (Port("position", ("x", "y"), "m"),), "End-effector position Omega(q), eq. (45)."),
            Export(kin["fj_jacobian"], (q, ports.p), (ports.matrix("J", 2, n, "m/rad"),),
                   "Analytical Jacobian J(q), eq. (47)."),
            Export(kin["fj_task_output"], (q, ports.vec("dq", "dq", "rad/s"), ports.p),
                   (ports.task("y_p", "_p"),), "Task-space output y_p, eq. (48).")]
    return out


def _reference_exports(ports: _Ports) -> list[Export]:
    xm, um = ports.task("xm", "_m"), ports.task("um", "_d")
    out = [Export(reference_start_function(),
                  (um, Port("on_command", ("on_command",), "1: start on the command, 0: at rest")),
                  (ports.task("xm0", "_m"),), "Initial state of the reference model.")]
    for form in ReferenceForm:
        ref = reference_functions(form)["reference"]
        out += [Export(ref, (xm, um, ports.r), (ports.task("xm_dot", "_m'"),),
                       f"Reference model, eq. (49), {form.value} form."),
                Export(_reference_rk4(form), (xm, um, ports.r, ports.h),
                       (ports.task("xm_next", "_m"),),
                       f"One RK4 step of the reference model ({form.value}), um held.")]
    return out


def _law_exports(law: Law, config: ExportConfig, ports: _Ports) -> list[Export]:
    fns = law.functions(ports.n, config.features.gravity, config.features.torque_limits)
    ins = [ports.x(), ports.task("target", "_target")]
    if law.has_state:
        ins.append(Port("z", law.state, f"the {law.name} law's state"))
    ins += [Port("g", law.settings, f"the {law.name} law's settings"), ports.p]
    tau = ports.vec("tau", "tau", "N*m")
    monitor = Port("monitor", law.monitor, f"the {law.name} law's gains")
    zdot = Port("z_dot", tuple(f"d({k})/dt" for k in law.state), "per s")
    return [Export(fns.step, tuple(ins), (tau, monitor, zdot),
                   f"{law.title}: torque, monitor and state rate in one call (what the "
                   "embedded step evaluates).")]


def _closed_loop_exports(config: ExportConfig, ports: _Ports) -> list[Export]:
    out = []
    seg = Port("c", segment_entries(1), "m, m/s: u_m(s) = [p0 + v s, v]")
    s_port = Port("s", ("s",), "s, time since the segment began")
    for kind in (ModelKind.LINEAR, ModelKind.NONLINEAR):
        m = config.model(kind)
        for settings in config.settings:
            law = settings.law
            cl = closed_loop(m, law, settings.tracks, config.reference.form)
            lay = ClosedLoopLayout(config.n_links, law)
            X = Port("X", tuple(lay.names), "plant rad, rad/s; reference m, m/s; law state")
            P = Port("P", tuple(lay.parameter_names), "p, then the law's g, then r")
            what = (f"{kind.value} plant, {law.name} law tracking the {settings.tracks.value}, "
                    f"reference {config.reference.form.value}")
            out.append(Export(_renamed(cl.rk4_step, closed_loop_name(kind, law, "rk4_step")),
                              (X, s_port, seg, P, ports.h),
                              (Port("X_next", X.entries, X.units), Port("s_next", ("s",), "s")),
                              f"One RK4 step of the closed loop: {what}."))
            out.append(Export(_renamed(cl.outputs, closed_loop_name(kind, law, "outputs")),
                              (X, s_port, seg, P),
                              (ports.vec("tau", "tau", "N*m"),
                               Port("monitor", law.monitor, f"the {law.name} law's gains"),
                               ports.task("y_p", "_p"), ports.task("target", "_target")),
                              f"Outputs of the closed loop: {what}."))
    return out


@lru_cache(maxsize=None)
def registry(config: ExportConfig | None = None) -> tuple[Export, ...]:
    """Every exported Function of ``config`` (default: the paper's), in generation order."""
    config = config or ExportConfig.paper()
    ports = _Ports(config.n_links)
    out = _model_exports(config, ports) + _reference_exports(ports)
    for law in config.laws:
        out += _law_exports(law, config, ports)
    return tuple(out + _closed_loop_exports(config, ports))
