"""FMI 2.0 FMUs (Model Exchange and Co-Simulation) of the plant, the controller and the
closed loop, for Simulink, OpenModelica, Dymola and FMPy users (``fjm fmu``).

One table of variables per FMU (``fmu_variables``) gives both the ``modelDescription.xml``
and the C header of the FMU's wrapper (``fj_fmu_model.h``: names, value references, roles,
start values, ranges), so the two cannot disagree. Parameters are the arm's packed vector
``p`` (``core.params.ParameterLayout``: names, units, the validated ranges, the arm's
values as start), the law's settings ``g`` and the reference model's ``r``: a user changes
a stiffness in their tool before initialization, and an out-of-range value is an
``fmi2Error`` naming the variable.

An FMU carries ``sources/`` (the generated kernels, the embedded API, the wrapper
``codegen/fmu/*.c`` and the FMI 2.0 headers as FMPy ships them, BSD-licensed: not
retyped) beside ``binaries/linux64/`` (built with gcc at the toolkit's strict flags), so a
Windows or macOS user rebuilds it (``fmpy.build.build_platform_binary``, a test does).

Kinds:

* ``plant``: input the motor torques τ; states and outputs [q, q̇, q_m, q̇_m], outputs the
  end effector (x_p, y_p). ME: the derived forward dynamics; CS: RK4 steps ≤ 1 ms.
* ``controller``: inputs the measured state and the command u_m; outputs τ, sampled every
  ``sample_period`` (ME: a time event per sample; CS: the samples in each step).
* ``closed_loop``: plant + reference + law on the export's square; outputs the end
  effector, the command, τ and the law's gains (ME: its ODE, events at the corners; CS:
  RK4 steps ≤ 1 ms restarting at the corners).
"""

from __future__ import annotations

import hashlib
import math
import os
import shutil
import tempfile
import uuid
import zipfile
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, replace
from pathlib import Path
from xml.sax.saxutils import quoteattr

import casadi as ca

from fjmodel.control.closed_loop import ClosedLoopLayout, closed_loop
from fjmodel.control.law import law_named
from fjmodel.control.limits import OperatingLimits
from fjmodel.control.settings import REFERENCE_SETTINGS
from fjmodel.core.choices import Choice, Range
from fjmodel.core.models import Model, ModelKind
from fjmodel.core.params import ParameterLayout, StateLayout
from fjmodel.files import cache_root, replacing
from fjmodel.sim.compiled import compiler_identity
from fjmodel.sim.simulate import closed_loop_initial_state, initial_state, substep
from fjmodel.sim.step_rule import plant_step, run_step

from .controller_api import api_kernels, controller_api_files
from .generate import config_header, harness_header, write_function
from .precision import Precision
from .registry import Export, ExportConfig, Port, closed_loop_name, registry
from .render import render, xml_number
from .toolchain import PIC, STRICT_C, compile_object, link_shared
from .resources import codegen_dir

__all__ = ["FmuKind", "Variable", "fmu_variables", "write_fmu", "fmi_headers", "build_fmu",
           "copy_wrapper", "MAX_STEP"]

#: the largest internal RK4 step of the plant and closed-loop FMUs in Co-Simulation [s]
MAX_STEP = 1e-3
ROLES = ("parameter", "input", "output", "state", "derivative")
_STRICT = [*STRICT_C, "-O2", *PIC]


class FmuKind(Choice):
    PLANT = "plant"
    CONTROLLER = "controller"
    CLOSED_LOOP = "closed_loop"
    label = classmethod(lambda cls: "FMU kind")


@dataclass(frozen=True)
class Variable:
    name: str
    role: str                  #: one of ROLES
    start: float | None
    unit: str = ""
    range: Range = Range()
    description: str = ""


def _unit(text: str) -> str:
    return text.replace("·", "*").replace("²", "^2").replace("³", "^3")


def _parameters(config: ExportConfig, law=None) -> list[Variable]:
    lay = ParameterLayout(config.n_links)
    p = config.params.pack()
    out = [Variable(name, "parameter", float(v), _unit(f.unit), f.range,
                    f"{f.owner}.{f.attr}") for name, f, v in zip(lay.names, lay.fields, p)]
    if law is not None:
        settings = {s.law.name: s for s in config.settings}[law.name]
        what = {d.name: f"{d.symbol}: {d.doc}" for d in law.declared}
        out += [Variable(name, "parameter", float(v), _unit(rng.unit), rng,
                         f"the {law.name} law's " + what.get(name, f"setting {name}"))
                for name, rng, v in zip(law.settings, law.settings_ranges, settings.pack())]
        out += [Variable(name, "parameter", float(v), _unit(rng.unit), rng,
                         "the reference model, eq. (49)")
                for (name, rng), v in zip(REFERENCE_SETTINGS, config.reference.pack())]
    return out


#: the controller FMU's sample period [s]: 1 µs (a 1 MHz loop) to the limits' max_dt
SAMPLE_PERIOD_RANGE = Range(1e-6, OperatingLimits().max_dt, unit="s")


def _rk4_step(rule) -> Variable:
    """The Co-Simulation step parameter: at most ``MAX_STEP``, by default the step the
    arm's fastest mode allows (``fjmodel.sim.step_rule``, 1 ms divided into equal parts)."""
    return Variable("rk4_step", "parameter", substep(MAX_STEP, rule.h_max), "s",
                    Range(0, MAX_STEP, low_open=True),
                    "Co-Simulation: the largest RK4 step [s] (default: "
                    f"{rule.describe()})")


def _states(names, units, starts) -> tuple[list[Variable], list[Variable]]:
    states = [Variable(n, "state", float(v), u, Range(), "state") for n, u, v in
              zip(names, units, starts)]
    ders = [Variable(f"der({n})", "derivative", None, f"{u}/s" if u else "1/s", Range(),
                     f"d({n})/dt") for n, u in zip(names, units)]
    return states, ders


def fmu_variables(kind: FmuKind | str, config: ExportConfig, model: ModelKind | str,
                  law: str = "msac", sample_period: float = 1e-3):
    """(variables in value-reference order, offsets {block: first value reference})."""
    kind, model = FmuKind.parse(kind), ModelKind.parse(model)
    n = config.n_links
    lim = OperatingLimits()
    blocks: list[tuple[str, list[Variable]]] = []
    if kind is FmuKind.PLANT:
        m = Model(config.model(model), config.params)
        lay = StateLayout(n, True)
        states, ders = _states(lay.names, lay.units, initial_state(m, config.square,
                                                                   config.elbow))
        states = [Variable(v.name, "state", v.start, v.unit, v.range,
                           "plant state, an output") for v in states]
        taus = [Variable(f"tau{j + 1}", "input", 0.0, "N*m",
                         Range(-lim.max_torque, lim.max_torque), "motor torque (link side)")
                for j in range(n)]
        outs = [Variable(f"{a}_p", "output", None, "m", Range(), "end effector") for a in "xy"]
        blocks = [("STATES", states), ("DERIVATIVES", ders), ("INPUTS", taus),
                  ("OUTPUTS", outs), ("P", _parameters(config)),
                  ("RK4_STEP", [_rk4_step(plant_step(m, config.square))])]
    elif kind is FmuKind.CONTROLLER:
        the_law = law_named(law)
        lay = StateLayout(n, True)
        rate = Range(-lim.max_rate, lim.max_rate)
        angle = Range(-lim.max_angle, lim.max_angle)
        meas = [Variable(f"{name}_meas", "input", None, unit,
                         angle if unit == "rad" else rate, "measured plant state")
                for name, unit in zip(lay.names, lay.units)]
        x0 = initial_state(Model(config.model(model), config.params), config.square,
                           config.elbow)
        meas = [Variable(v.name, v.role, float(s), v.unit, v.range, v.description)
                for v, s in zip(meas, x0)]
        um0 = config.square.command(0.0)
        cmd = [Variable(name, "input", float(v), unit, rng, "command u_m")
               for name, unit, rng, v in zip(("x_d", "y_d", "xdot_d", "ydot_d"),
                                             ("m", "m", "m/s", "m/s"),
                                             (Range(-1e3, 1e3),) * 2 +
                                             (Range(-lim.max_command_speed,
                                                    lim.max_command_speed),) * 2, um0)]
        taus = [Variable(f"tau{j + 1}", "output", None, "N*m", Range(), "motor torque")
                for j in range(n)]
        params = _parameters(config, the_law)
        lp = ParameterLayout(n).size
        blocks = [("INPUTS", meas + cmd), ("OUTPUTS", taus), ("P", params[:lp]),
                  ("G", params[lp:lp + len(the_law.settings)]),
                  ("R", params[lp + len(the_law.settings):]),
                  ("SAMPLE_PERIOD", [Variable("sample_period", "parameter", sample_period,
                                              "s", SAMPLE_PERIOD_RANGE,
                                              "the controller's period")])]
    else:
        the_law = law_named(law)
        settings = {s.law.name: s for s in config.settings}[the_law.name]
        cl_lay = ClosedLoopLayout(n, the_law)
        m = Model(config.model(model), config.params)
        X0 = closed_loop_initial_state(m, config.square, settings, config.reference,
                                       config.elbow)
        units = StateLayout(n, True).units + ["m", "m", "m/s", "m/s"] + \
            list(the_law.state_units or ("1",) * len(the_law.state))
        states, ders = _states(cl_lay.names, units, X0)
        outs = [Variable(name, "output", None, "m", Range(), what) for name, what in
                (("x_p", "end effector"), ("y_p", "end effector"), ("x_d", "command"),
                 ("y_d", "command"))]
        outs += [Variable(f"tau{j + 1}", "output", None, "N*m", Range(), "motor torque")
                 for j in range(n)]
        outs += [Variable(name, "output", None, unit, Range(), f"the {the_law.name} law's gain")
                 for name, unit in zip(the_law.monitor, the_law.monitor_units or
                                       ("1",) * len(the_law.monitor))]
        blocks = [("STATES", states), ("DERIVATIVES", ders), ("OUTPUTS", outs),
                  ("P", _parameters(config, the_law)),
                  ("RK4_STEP", [_rk4_step(run_step(m, config.square, settings,
                                                   config.reference, config.elbow))])]
    variables, offsets = [], {}
    for block, vs in blocks:
        offsets[block] = len(variables)
        variables += vs
    return variables, offsets


def fmi_headers() -> list[Path]:
    """The FMI 2.0 headers FMPy ships (the standard's files, 2-clause BSD)."""
    try:
        import fmpy
    except ImportError:
        raise ImportError("writing FMUs needs the FMI 2.0 headers that FMPy ships: pip "
                          "install 'fjmodel[fmi]'") from None
    folder = Path(fmpy.__file__).parent / "c-code"
    files = [folder / f for f in ("fmi2Functions.h", "fmi2FunctionTypes.h",
                                  "fmi2TypesPlatform.h")]
    missing = [f.name for f in files if not f.is_file()]
    if missing:
        raise FileNotFoundError(f"FMPy at {folder} lacks {', '.join(missing)}")
    return files


def _model_header(kind: FmuKind, ident: str, guid: str, variables, offsets, config,
                  model: ModelKind, law: str) -> str:
    """fj_fmu_model.h: the variables as C tables (``templates/fmu/fj_fmu_model.h.j2``)."""
    if kind is FmuKind.PLANT:
        lines = [f"#define FJ_FMU_DYNAMICS fj_{model.value}_forward_dynamics",
                 f"#define FJ_FMU_RK4_STEP fj_{model.value}_rk4_step",
                 f'#include "fj_{model.value}_forward_dynamics.h"',
                 f'#include "fj_{model.value}_rk4_step.h"', '#include "fj_task_output.h"']
    elif kind is FmuKind.CONTROLLER:
        lines = [f"#define FJ_FMU_LAW {law}"]
    else:
        stem = closed_loop_name(model, law_named(law), "")[:-1]
        lines = [f"#define FJ_FMU_ODE {stem}_ode", f"#define FJ_FMU_RK4_STEP {stem}_rk4_step",
                 f"#define FJ_FMU_OUTPUTS {stem}_outputs",
                 "#define FJ_FMU_VR_TAU (FJ_FMU_VR_OUTPUTS + 4)",
                 f"#define FJ_FMU_VR_GAINS (FJ_FMU_VR_OUTPUTS + 4 + {config.n_links})",
                 f'#include "{stem}_ode.h"', f'#include "{stem}_rk4_step.h"',
                 f'#include "{stem}_outputs.h"']
    return render(
        "fmu/fj_fmu_model.h.j2", ident=ident, guid=guid,
        kind_code=list(FmuKind).index(kind) + 1, max_step=MAX_STEP, n=len(variables),
        n_states=sum(v.role == "state" for v in variables),
        n_outputs=sum(v.role == "output" for v in variables), offsets=offsets,
        kind_lines=lines, names=[v.name for v in variables],
        roles=[ROLES.index(v.role) for v in variables],
        starts=[0.0 if v.start is None else v.start for v in variables],
        lows=[v.range.low for v in variables],
        highs=[v.range.high if not v.range.inf_ok else math.inf for v in variables],
        flags=[int(v.range.low_open) + 2 * int(v.range.high_open and not v.range.inf_ok) +
               4 * int(v.range.inf_ok) for v in variables])


#: each role's causality, variability and initial attributes (FMI 2.0)
_ATTRS = {"parameter": 'causality="parameter" variability="fixed" initial="exact"',
          "input": 'causality="input" variability="continuous"',
          "output": 'causality="output" variability="continuous" initial="calculated"',
          "discrete output": 'causality="output" variability="discrete" initial="calculated"',
          "state": 'causality="local" variability="continuous" initial="exact"',
          "plant state": 'causality="output" variability="continuous" initial="exact"',
          "derivative": 'causality="local" variability="continuous" initial="calculated"'}


def _model_description(kind: FmuKind, ident: str, guid: str, variables, sources,
                       description: str, stop_time: float) -> str:
    """modelDescription.xml (``templates/fmu/modelDescription.xml.j2``)."""
    index = {v.name: i + 1 for i, v in enumerate(variables)}
    rows = []
    for v in variables:
        role = {"output": "discrete output" if kind is FmuKind.CONTROLLER else "output",
                "state": "plant state" if kind is FmuKind.PLANT else "state"}.get(v.role,
                                                                                   v.role)
        real = []
        if v.role == "derivative":
            real.append(f'derivative="{index[v.name[4:-1]]}"')
        if v.start is not None and v.role in ("parameter", "input", "state"):
            real.append(f'start="{xml_number(v.start)}"')
        if v.role in ("parameter", "input"):
            if math.isfinite(v.range.low):
                real.append(f'min="{xml_number(v.range.low)}"')
            if math.isfinite(v.range.high):
                real.append(f'max="{xml_number(v.range.high)}"')
        if v.unit:
            real.append(f"unit={quoteattr(v.unit)}")
        rows.append({"name": v.name, "description": v.description, "attrs": _ATTRS[role],
                     "real": " ".join(real)})
    structure = [(tag, indices) for tag, indices in (
        ("Outputs", [i + 1 for i, v in enumerate(variables) if v.role == "output" or
                     (v.role == "state" and kind is FmuKind.PLANT)]),
        ("Derivatives", [i + 1 for i, v in enumerate(variables) if v.role == "derivative"]),
        ("InitialUnknowns", [i + 1 for i, v in enumerate(variables)
                             if v.role in ("output", "derivative")])) if indices]
    return render("fmu/modelDescription.xml.j2", ident=ident, guid=guid,
                  description=description, sources=sources,
                  units=sorted({v.unit for v in variables if v.unit}), stop_time=stop_time,
                  max_step=MAX_STEP, variables=rows, structure=structure)


def _exports(kind: FmuKind, config: ExportConfig, model: ModelKind, law: str) -> list[Export]:
    by_name = {e.name: e for e in registry(config)}
    names = {FmuKind.PLANT: [f"fj_{model.value}_forward_dynamics", f"fj_{model.value}_rk4_step",
                             "fj_task_output"],
             FmuKind.CONTROLLER: api_kernels([law_named(law)]), FmuKind.CLOSED_LOOP: []}[kind]
    out = [by_name[k] for k in names]
    if kind is FmuKind.CLOSED_LOOP:
        the_law = law_named(law)
        settings = {s.law.name: s for s in config.settings}[the_law.name]
        for suffix in ("rk4_step", "outputs"):
            out.append(by_name[closed_loop_name(model, the_law, suffix)])
        cl = closed_loop(config.model(model), the_law, settings.tracks, config.reference.form)
        X = by_name[closed_loop_name(model, the_law, "rk4_step")].inputs[0]
        ode = cl.ode
        args = [ca.SX.sym(ode.name_in(i), ode.sparsity_in(i)) for i in range(ode.n_in())]
        renamed = ca.Function(closed_loop_name(model, the_law, "ode"), args, [ode(*args)],
                              ode.name_in(), ode.name_out(), {"cse": True})
        ins = by_name[closed_loop_name(model, the_law, "outputs")].inputs
        out.append(Export(renamed, ins, (Port("Xdot", tuple(f"d({e})/dt" for e in X.entries),
                                              "per s"),),
                          "The closed loop's right-hand side (the FMU's Model Exchange)."))
    return out


def copy_wrapper(src: Path, kind: str, headers, extra=()) -> list[str]:
    """Copy the FMI wrapper (``codegen/fmu/``: fj_fmu.c, its helpers, the hooks of
    ``fj_fmu_<kind>.c``), ``extra`` files and the FMI headers into ``src``; the names of
    every C source there."""
    fmu_dir = codegen_dir() / "fmu"
    for f in [fmu_dir / "fj_fmu.c", fmu_dir / "fj_fmu_util.c", fmu_dir / "fj_fmu_kind.h",
              fmu_dir / f"fj_fmu_{kind}.c", *extra, *headers]:
        shutil.copy(f, src / f.name)
    return sorted(p.name for p in src.glob("*.c"))


def build_fmu(root: Path, src: Path, ident: str, kernels, path: Path, cc: str) -> None:
    """Compile ``src``'s C (CasADi's ``kernels`` with their one relaxation, the rest under
    the strict flags) into ``root/binaries/linux64/<ident>.so`` and zip ``root`` into
    ``path`` (atomically). The binary is compiled once per machine: kept in
    ``files.cache_root()`` / fmu under the digest of every file of ``src``, the kernels'
    list, the flags and the compiler (``sim.compiled.compiler_identity``, as the compiled
    simulate's libraries are keyed), so the same FMU written again (another test, a rerun)
    copies it."""
    binary = root / "binaries" / "linux64" / f"{ident}.so"
    binary.parent.mkdir(parents=True)
    h = hashlib.sha256(f"{compiler_identity(cc)}\n{_STRICT}\n{sorted(kernels)}\n{ident}\n"
                       .encode())
    for f in sorted(src.iterdir()):
        h.update(f.name.encode() + b"\0" + f.read_bytes() + b"\0")
    cached = cache_root() / "fmu" / f"{ident}-{h.hexdigest()[:24]}.so"
    if cached.is_file():
        shutil.copyfile(cached, binary)
    else:
        _compile_fmu(src, kernels, binary, root.parent, cc)
        try:
            cached.parent.mkdir(parents=True, exist_ok=True)
            with replacing(cached) as tmp:
                shutil.copyfile(binary, tmp)
        except OSError:
            pass                                # an unwritable cache costs time only
    with replacing(path) as out:
        with zipfile.ZipFile(out, "w", zipfile.ZIP_DEFLATED) as z:
            for f in sorted(root.rglob("*")):
                if f.is_file():
                    z.write(f, f.relative_to(root).as_posix())


def _compile_fmu(src: Path, kernels, binary: Path, work: Path, cc: str) -> None:
    """Every C file of ``src`` compiled into ``work`` (one compiler per core) and linked
    into ``binary``."""
    names = sorted(p.name for p in src.glob("*.c"))
    objects = [work / f"{i}.o" for i in range(len(names))]

    def compile_one(name: str, obj: Path) -> Path:
        extra = ["-Wno-unused-parameter"] if name in kernels else []
        return compile_object(cc, [*_STRICT, *extra, f"-I{src}"], src / name, obj,
                              what=f"compiling {name} for the FMU")
    with ThreadPoolExecutor(os.cpu_count() or 1) as pool:      # one compiler per file
        list(pool.map(compile_one, names, objects))
    link_shared(cc, objects, binary, what="linking the FMU")


def write_fmu(path, kind: FmuKind | str = FmuKind.PLANT, config: ExportConfig | None = None,
              model: ModelKind | str = ModelKind.NONLINEAR, law: str = "msac",
              sample_period: float = 1e-3, cc: str = "gcc") -> Path:
    """Write one FMU (``.fmu``, atomically) of ``kind`` for ``config`` (default the paper's
    set-up): the model ``model`` and, for a controller or closed loop, the law ``law``."""
    kind, model = FmuKind.parse(kind), ModelKind.parse(model)
    config = config or ExportConfig.paper()
    if config.precision is not Precision.DOUBLE:
        raise ValueError("FMUs are double precision (FMI 2.0 Reals are doubles)")
    if not model.flexible:
        raise ValueError("the FMUs are of the flexible-joint models: linear or nonlinear")
    law_named(law)
    if law not in [s.law.name for s in config.settings]:
        raise ValueError(f"law {law!r} is not in the export ({', '.join(s.law.name for s in config.settings)})")
    SAMPLE_PERIOD_RANGE.check("fmu", "sample_period", sample_period)
    path = Path(path)
    if path.suffix != ".fmu":
        raise ValueError(f"{path}: an FMU file ends in .fmu")
    if shutil.which(cc) is None:
        raise FileNotFoundError(f"C compiler {cc!r} not found")
    headers = fmi_headers()
    variables, offsets = fmu_variables(kind, config, model, law, sample_period)
    ident = "fjm_" + kind.value + ("" if kind is FmuKind.CONTROLLER else f"_{model.value}") + \
        ("" if kind is FmuKind.PLANT else f"_{law}")
    digest = hashlib.sha256(repr((ident, [(v.name, v.role, v.start) for v in variables],
                                  config.params.pack().tolist())).encode()).hexdigest()
    guid = "{" + str(uuid.UUID(digest[:32])) + "}"
    with tempfile.TemporaryDirectory() as tmp:
        root = Path(tmp) / "fmu"
        src = root / "sources"
        src.mkdir(parents=True)
        for e in _exports(kind, config, model, law):
            write_function(e, src, Precision.DOUBLE)
        (src / "fj_config.h").write_text(config_header(config))
        (src / "fj_harness.h").write_text(harness_header(config))
        (src / "fj_fmu_model.h").write_text(_model_header(kind, ident, guid, variables,
                                                          offsets, config, model, law))
        if kind is FmuKind.CONTROLLER:             # the embedded API of its one law
            one = replace(config, settings=tuple(s for s in config.settings
                                                 if s.law.name == law))
            for name, text in controller_api_files(one).items():
                if name in ("fj_controller.c", "fj_controller.h"):
                    (src / name).write_text(text)
        sources = copy_wrapper(src, kind.value, headers, [])
        description = {FmuKind.PLANT: f"flexible-joint arm, {model.value} model",
                       FmuKind.CONTROLLER: f"the {law} law, sampled",
                       FmuKind.CLOSED_LOOP: f"{model.value} arm under the {law} law on the "
                                            "square"}[kind]
        (root / "modelDescription.xml").write_text(_model_description(
            kind, ident, guid, variables, sources, description, config.square.duration))
        kernels = [s for s in sources if s.startswith("fj_") and
                   not s.startswith(("fj_fmu", "fj_controller"))]
        build_fmu(root, src, ident, kernels, path, cc)
    return path
