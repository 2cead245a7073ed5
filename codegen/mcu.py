"""The single-precision controller on a microcontroller: cross-compiled, linked into a
minimal firmware (``harness/mcu_main.c``) and measured (``fjm c-report --target ...``).

For a Cortex-M4F (``arm-none-eabi-gcc`` from Debian's ``gcc-arm-none-eabi``, with newlib):
``-mcpu=cortex-m4 -mfpu=fpv4-sp-d16 -mfloat-abi=hard -mthumb -Os``, sections per function,
``--gc-sections``. From the linked firmware:

* the double-precision helpers linked in (``__aeabi_dmul``, ``__aeabi_f2d``, …): none may
  be, or the FPU is bypassed (``nm``);
* the code of one MSAC step: the functions reachable from ``fj_msac_step`` in GCC's own
  call graph (``-fcallgraph-info=su``) that are ours, their sizes from ``nm``; and the
  float math library (newlib) the firmware links, beside it;
* the controller's state (``sizeof(fj_msac_t)``, the ``controller`` object's size) and its
  parameters (which may live in flash);
* the worst-case stack of a step: the deepest path of that call graph, our frames from
  ``-fstack-usage``, newlib's (precompiled, no .su files) read from the firmware's
  disassembly: prologue pushes and ``sub sp``, calls and tail calls. One newlib path is
  cut, with its reason: ``__ieee754_rem_pio2f`` enters ``__kernel_rem_pio2f`` (a 372-B
  frame) only for |x| > 2⁷·π/2 ≈ 201 rad, and the laws take sines of sums of link angles
  the embedded API wraps to [−π, π) first, so |x| ≤ n·π (n < 64 links). The report gives
  the uncut figure beside it.

Targets the issue set, in single precision: step code ≤ 6 KB, stack ≤ 512 B, state ≤ 256 B.
"""

from __future__ import annotations

import math
import re
import shutil
import subprocess
import tempfile
from contextlib import contextmanager
from dataclasses import dataclass, replace
from pathlib import Path

from .controller_api import api_kernels
from .generate import generate
from .precision import Precision
from .registry import ExportConfig
from .resources import codegen_dir
from .toolchain import GENERATED, SINGLE, STRICT_C, compile_c, compile_object

__all__ = ["Target", "TARGETS", "McuReport", "mcu_report", "robot_mcu_report",
           "format_mcu_report",
           "DOUBLE_HELPER", "STEP_CODE_TARGET", "STACK_TARGET", "STATE_TARGET"]

STEP_CODE_TARGET, STACK_TARGET, STATE_TARGET = 6 * 1024, 512, 256
#: newlib's sinf/cosf reduce |x| > 2^7 pi/2 with __kernel_rem_pio2f
LARGE_ARGUMENT = 2**7 * math.pi / 2
_LARGE_ARGUMENT_EDGE = ("__ieee754_rem_pio2f", "__kernel_rem_pio2f")
#: a software double-precision routine of the ARM EABI / libgcc
DOUBLE_HELPER = re.compile(r"^(__aeabi_(d\w*|[filu]+2d|f2d|ul2d|l2d)|__\w*df[23]|__extendsfdf2|"
                           r"__truncdfsf2|__fix\w*df\w*|__float\w*df)$")


@dataclass(frozen=True)
class Target:
    name: str
    cc: str
    flags: tuple[str, ...]
    link_flags: tuple[str, ...]
    package: str           #: the Debian package that provides the compiler

    def tool(self, name: str) -> str:
        return self.cc.replace("gcc", name)


TARGETS = {"cortex-m4f": Target(
    "cortex-m4f", "arm-none-eabi-gcc",
    ("-mcpu=cortex-m4", "-mfpu=fpv4-sp-d16", "-mfloat-abi=hard", "-mthumb", "-Os",
     "-ffunction-sections", "-fdata-sections", "-fstack-usage", "-fcallgraph-info=su"),
    ("--specs=nosys.specs", "--specs=nano.specs", "-Wl,--gc-sections"),
    "gcc-arm-none-eabi libnewlib-arm-none-eabi")}


@dataclass(frozen=True)
class McuReport:
    target: str
    compiler: str
    double_helpers: tuple[str, ...]     #: must be empty
    step_functions: dict                #: ours, reachable from fj_msac_step: name -> bytes
    math_library: dict                  #: newlib's float functions linked: name -> bytes
    state_bytes: int                    #: sizeof(fj_msac_t)
    params_bytes: int                   #: sizeof(fj_msac_params_t) (flash-able)
    stack_bytes: int                    #: worst case of a step, newlib's frames included
    stack_path: tuple[str, ...]
    library_stack: dict                 #: newlib's frames on that path: name -> bytes
    stack_uncut_bytes: int              #: the same with newlib's large-argument path
    firmware_text: int
    firmware_data: int
    firmware_bss: int
    step: str = "fj_msac_step"          #: the step function measured
    angles_wrapped: bool = True         #: newlib's large-argument path cut (see above)

    @property
    def step_code_bytes(self) -> int:
        return sum(self.step_functions.values())

    @property
    def math_bytes(self) -> int:
        return sum(self.math_library.values())

    @property
    def meets_targets(self) -> bool:
        return (not self.double_helpers and self.step_code_bytes <= STEP_CODE_TARGET and
                self.stack_bytes <= STACK_TARGET
                and self.state_bytes <= STATE_TARGET)


def _run(args: list[str], cwd: Path) -> str:
    r = subprocess.run(args, cwd=cwd, capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError(f"{' '.join(args[:2])} failed:\n{r.stdout}\n{r.stderr}")
    return r.stdout


def _symbols(nm: str, elf: Path, cwd: Path) -> dict[str, tuple[str, int]]:
    """{name: (type, size)} of the sized symbols of the ELF."""
    out = {}
    for line in _run([nm, "-S", "--size-sort", str(elf)], cwd).splitlines():
        parts = line.split()
        if len(parts) == 4:
            out[parts[3]] = (parts[2], int(parts[1], 16))
    return out


def _call_graph(folder: Path) -> tuple[dict, dict]:
    """(edges {caller: {callee}}, frames {function: bytes}) from the .ci files; names
    without their file prefix."""
    edges: dict[str, set] = {}
    frames: dict[str, int] = {}
    short = lambda title: title.rsplit(":", 1)[-1]
    for ci in folder.glob("*.ci"):
        text = ci.read_text()
        for m in re.finditer(r'node: \{ title: "([^"]+)" label: "([^"]*)"', text):
            size = re.search(r"\\n(\d+) bytes \((static|dynamic)", m.group(2))
            if size:
                frames[short(m.group(1))] = int(size.group(1))
        for m in re.finditer(r'edge: \{ sourcename: "([^"]+)" targetname: "([^"]+)"', text):
            edges.setdefault(short(m.group(1)), set()).add(short(m.group(2)))
    return edges, frames


def _reachable(edges: dict, root: str) -> set:
    seen, todo = set(), [root]
    while todo:
        f = todo.pop()
        if f not in seen:
            seen.add(f)
            todo += sorted(edges.get(f, ()))
    return seen


def _deepest(edges: dict, frames: dict, root: str) -> tuple[int, tuple[str, ...]]:
    """The largest sum of known frames along a call path from ``root`` (no recursion)."""
    best: dict[str, tuple[int, tuple]] = {}

    def visit(f: str, stack: tuple) -> tuple[int, tuple]:
        if f in best:
            return best[f]
        below = [visit(g, stack + (f,)) for g in sorted(edges.get(f, ())) if g not in stack]
        deepest = max(below, default=(0, ()))
        best[f] = (frames.get(f, 0) + deepest[0], (f,) + deepest[1])
        return best[f]
    return visit(root, ())


def _library_graph(target: Target, names: set, work: Path) -> tuple[dict, dict]:
    """(edges, frames) of the precompiled library functions (newlib carries no .su or .ci
    files): from the firmware's disassembly, each function's frame from its prologue
    (``push``, ``vpush``, ``sub sp``) and its calls (``bl``, and ``b`` to another function:
    a tail call, counted as a call, conservatively)."""
    text = _run([target.tool("objdump"), "-d", "--no-show-raw-insn", str(work / "fw.elf")],
                work)
    bodies = dict(re.findall(r"^[0-9a-f]+ <([\w.]+)>:\n((?:.+\n)*)", text, flags=re.M))
    edges, frames = {}, {}
    todo, seen = sorted(names), set()
    while todo:
        name = todo.pop()
        if name in seen or name not in bodies:
            continue
        seen.add(name)
        body = bodies[name]
        head = "\n".join(body.splitlines()[:12])
        push = re.search(r"\bpush(?:\.w)?\s*\{([^}]*)\}", head)
        vpush = re.search(r"\bvpush\s*\{([^}]*)\}", head)
        sub = re.search(r"\bsub(?:\.w)?\s+sp,\s*(?:sp,\s*)?#(\d+)", head)
        frames[name] = 4 * (_count_regs(push.group(1)) if push else 0) + \
            4 * (_count_regs(vpush.group(1)) if vpush else 0) + (int(sub.group(1)) if sub else 0)
        calls = set(re.findall(r"\bb(?:l|\.w|)\s+[0-9a-f]+ <([\w.]+)>", body)) - {name}
        calls = {c for c in calls if "+" not in c and c in bodies}
        edges[name] = calls
        todo += sorted(calls - seen)
    return edges, frames


def _count_regs(text: str) -> int:
    n = 0
    for part in text.split(","):
        part = part.strip()
        if "-" in part:
            a, b = (int(re.sub(r"\D", "", x)) for x in part.split("-"))
            n += b - a + 1
        elif part:
            n += 1
    return n


def mcu_report(target: str = "cortex-m4f", config: ExportConfig | None = None,
               work: Path | None = None,
               precision: Precision | str = Precision.SINGLE) -> McuReport:
    """Cross-compile the controller of ``config`` (default the paper's set-up) for
    ``target`` and measure it: in single precision (``precision="double"`` only to show
    what it would cost, the software double routines the FPU cannot run)."""
    t = _target(target)
    precision = Precision.parse(precision)
    config = config or ExportConfig()
    config = replace(config, precision=precision, settings=tuple(
        s for s in config.settings
        if precision is Precision.DOUBLE or not s.law.double_only))
    with _work_folder(work) as work:
        gen = work / "gen"
        generate(gen, config)
        kernels = api_kernels(config.laws)
        elf = _firmware(t, work, [gen / f"{k}.c" for k in kernels],
                        [gen / "fj_controller.c", codegen_dir() / "harness" / "mcu_main.c"],
                        (gen,))
        return _measure(t, work, elf, "fj_msac_step", kernels, "controller", "params",
                        angles_wrapped=config.n_links * math.pi < LARGE_ARGUMENT)


@contextmanager
def _work_folder(work: Path | None):
    """``work`` when given (kept for the caller), else a temporary folder removed after
    the report."""
    if work is not None:
        yield Path(work)
        return
    with tempfile.TemporaryDirectory(prefix="fjmodel-mcu-") as tmp:
        yield Path(tmp)


def _target(target: str) -> Target:
    if target not in TARGETS:
        raise ValueError(f"--target {target}: allowed {', '.join(TARGETS)}")
    t = TARGETS[target]
    if shutil.which(t.cc) is None:
        raise FileNotFoundError(f"{t.cc} not found: install Debian's {t.package}")
    return t


def _firmware(t: Target, work: Path, casadi, ours, includes) -> Path:
    """Compile CasADi's sources ``casadi`` (with its one relaxation, ``GENERATED``) and
    ``ours`` for ``t`` under the strict and single-precision flags and link them: the
    firmware's ELF."""
    warn = [*STRICT_C, *SINGLE, *(f"-I{d}" for d in includes)]
    objects = []
    for src in [*casadi, *ours]:
        obj = work / f"{src.stem}.o"
        extra = list(GENERATED) if src in casadi else []
        compile_object(t.cc, [*t.flags, *warn, *extra], src, obj,
                       what=f"compiling {src.name} for {t.name}")
        objects.append(obj)
    return compile_c(t.cc, [*t.flags[:5], *t.link_flags], objects, work / "fw.elf",
                     what=f"linking the firmware for {t.name}")


def robot_mcu_report(target: str, model, gains, work: Path | None = None) -> McuReport:
    """Cross-compile a spatial robot's single-precision embedded controller
    (``spatial_controller``: the joint-space law ``gains``, its numbers folded in) into a
    minimal firmware (``templates/robot_controller/mcu_main.c.j2``) and measure it. The
    robot's API does not wrap angles, so newlib's large-argument path of sinf/cosf stays
    in the worst-case stack."""
    from .render import render
    from .spatial_controller import command_inputs, controller_stem, generate_controller
    t = _target(target)
    with _work_folder(work) as work:
        gen = work / "gen"
        generate_controller(gen, model, gains, precision=Precision.SINGLE)
        stem = controller_stem(model, gains)
        main = gen / "mcu_main.c"
        main.write_text(render("robot_controller/mcu_main.c.j2", stem=stem, UP=stem.upper(),
                               q0=[0.0] * model.n_links,
                               commands=command_inputs(model, gains)))
        elf = _firmware(t, work, [gen / f"{stem}_kernel.c"], [gen / f"{stem}.c", main],
                        (gen,))
        return _measure(t, work, elf, f"{stem}_step", (f"{stem}_kernel",), "controller",
                        None, angles_wrapped=False)


def _measure(t: Target, work: Path, elf: Path, root: str, kernels, state: str,
             params: str | None, angles_wrapped: bool) -> McuReport:
    """The report of the linked firmware ``elf`` (its objects' .ci/.su files in ``work``)
    for the step function ``root``; ``kernels``: the CasADi Functions it may call (their
    static helpers count as its code); ``state``/``params``: the firmware's objects holding
    them; ``angles_wrapped``: newlib's large-argument path is unreachable (cut)."""
    symbols = _symbols(t.tool("nm"), elf, work)
    undefined = _run([t.tool("nm"), "-u", str(elf)], work).split()
    doubles = tuple(sorted(s for s in set(symbols) | set(undefined) if DOUBLE_HELPER.match(s)))
    edges, frames = _call_graph(work)
    ours = {f for f in frames}                     # every function compiled from our sources
    reach = _reachable(edges, root)
    step = {f: symbols[f][1] for f in sorted(reach) if f in ours and f in symbols}
    for name, (kind, size) in symbols.items():     # CasADi's static helpers (fj_<k>_sq, ...)
        if any(name.startswith(k + "_") for k in kernels if k in reach) and \
                kind in "tT" and name not in step and name.endswith(("_sq", "_fmax", "_fmin")):
            step[name] = size
    libm = {n: s for n, (kind, s) in symbols.items()
            if kind in "tTrR" and n not in ours and not n.startswith(("_", "FJ_")) or
            n.startswith(("__kernel_", "__ieee754_"))}
    libm = {n: s for n, s in libm.items() if not re.match(r"^(main|control_tick|memcpy|memset|"
                                                          r"_?exit|atexit|_init|_fini)", n)}
    leaves = {f for f in reach if f not in ours}
    lib_edges, lib_frames = _library_graph(t, leaves & set(symbols), work)
    graph, all_frames = {**edges, **lib_edges}, {**lib_frames, **frames}
    uncut, _ = _deepest(graph, all_frames, root)
    if angles_wrapped:
        graph = {f: {g for g in callees if (f, g) != _LARGE_ARGUMENT_EDGE}
                 for f, callees in graph.items()}
    depth, path = _deepest(graph, all_frames, root)
    library_stack = {f: lib_frames[f] for f in path if f in lib_frames}
    sizes = _run([t.tool("size"), str(elf)], work).splitlines()[1].split()
    return McuReport(t.name, _run([t.cc, "--version"], work).splitlines()[0], doubles, step,
                     libm, symbols[state][1], symbols[params][1] if params else 0, depth,
                     tuple(path), library_stack, uncut, int(sizes[0]), int(sizes[1]),
                     int(sizes[2]), root, angles_wrapped)


def format_mcu_report(r: McuReport) -> str:
    """The report as the text ``fjm c-report --target`` prints. The paper's controller
    (``fj_msac_step``) is held to the targets above; a robot's controller is reported
    (its one hard requirement: no double-precision helper)."""
    paper = r.step == "fj_msac_step"
    lib_stack = sum(r.library_stack.values())
    target = (lambda v: v) if paper else (lambda v: "")
    rows = [
        ("double-precision helpers linked", ", ".join(r.double_helpers) or "none", "none"),
        ("MSAC step code (ours, reachable)" if paper else "step code (ours, reachable)",
         f"{r.step_code_bytes} B", target(f"<= {STEP_CODE_TARGET} B")),
        ("  float math library (newlib)", f"{r.math_bytes} B", ""),
        ("controller state sizeof(fj_msac_t)" if paper else "controller state (its struct)",
         f"{r.state_bytes} B", target(f"<= {STATE_TARGET} B")),
        ("parameters sizeof(fj_msac_params_t)", f"{r.params_bytes} B", "(may be const, flash)")
        if paper else ("parameters", "folded into the code", ""),
        ("worst-case stack of a step", f"{r.stack_bytes} B ({lib_stack} in newlib)",
         target(f"<= {STACK_TARGET} B")),
        ("  with newlib's |x| > 201 rad path", f"{r.stack_uncut_bytes} B",
         "(unreachable: angles wrapped)" if r.angles_wrapped else
         "(included above: the API does not wrap angles)"),
        ("firmware text / data / bss", f"{r.firmware_text} / {r.firmware_data} / "
         f"{r.firmware_bss} B", ""),
    ]
    width = max(len(a) for a, _, _ in rows)
    out = [f"{r.target} ({r.compiler}), single precision, -Os: {r.step}"]
    out += [f"  {a:<{width}}  {b:<28} {c}".rstrip() for a, b, c in rows]
    out.append("  deepest path: " + " -> ".join(r.stack_path))
    if paper:
        out.append("  targets " + ("met" if r.meets_targets else "NOT met"))
    else:
        out.append("  no double-precision helper: " + ("met" if not r.double_helpers else
                                                      "NOT met (the FPU is bypassed)"))
    out.append("  step code by function: " + ", ".join(f"{k} {v}" for k, v in sorted(
        r.step_functions.items(), key=lambda kv: -kv[1])))
    return "\n".join(out)
