"""Readable equations of motion: the derived CasADi expressions as text or LaTeX.

CasADi has no LaTeX printer and applies no trigonometric identities, so the raw SX graph
of M(q) carries sin² + cos² pairs that a hand derivation cancels. This module walks the
SX graph into sympy (``to_sympy``), simplifies each entry (expand, products of sines and
cosines back to sums of angles, collect on the masses), drops numerical noise by turning
float constants into exact rationals, and prints with the paper's symbols: M(q) (eq. 5), S
(eq. 16), C(q, q̇) (eq. 6), the joint torque k(q, q_m)(q_m − q) (eq. 12/18), friction
f(q̇) (eq. 14) and the equations of motion row by row. ``latex`` output is one ``$…$``
line per equation, renderable by matplotlib's mathtext as well as by LaTeX.
"""

from __future__ import annotations

import re
from fractions import Fraction

import casadi as ca
import sympy as sp
from sympy.simplify.fu import TR10i

from .models import ModelKind, SymbolicModel
from .choices import Choice

__all__ = ["Format", "to_sympy", "equations_text", "simplify_entry", "latex_name"]


class Format(Choice):
    TEXT = "text"
    LATEX = "latex"
    label = classmethod(lambda cls: "format")


_UNARY = {ca.OP_SIN: sp.sin, ca.OP_COS: sp.cos, ca.OP_TAN: sp.tan, ca.OP_TANH: sp.tanh,
          ca.OP_EXP: sp.exp, ca.OP_LOG: sp.log, ca.OP_SQRT: sp.sqrt,
          ca.OP_NEG: lambda a: -a, ca.OP_SQ: lambda a: a**2, ca.OP_TWICE: lambda a: 2 * a,
          ca.OP_INV: lambda a: 1 / a}
_BINARY = {ca.OP_ADD: lambda a, b: a + b, ca.OP_SUB: lambda a, b: a - b,
           ca.OP_MUL: lambda a, b: a * b, ca.OP_DIV: lambda a, b: a / b,
           ca.OP_POW: lambda a, b: a**b, ca.OP_CONSTPOW: lambda a, b: a**b}


def _constant(value: float) -> sp.Expr:
    """Exact rational for 'nice' constants (0.5 → 1/2), so no 1e-17 noise survives."""
    frac = Fraction(value).limit_denominator(10**6)
    if abs(float(frac) - value) <= 1e-12 * max(1.0, abs(value)):
        return sp.Rational(frac.numerator, frac.denominator)
    return sp.Float(value)


def to_sympy(expr: ca.SX, symbols: dict[str, sp.Symbol] | None = None) -> sp.Expr:
    """One scalar SX expression as a sympy expression (symbols matched by name)."""
    symbols = {} if symbols is None else symbols
    memo: dict[int, sp.Expr] = {}

    def walk(e: ca.SX) -> sp.Expr:
        key = e.element_hash()
        if key in memo:
            return memo[key]
        if e.is_symbolic():
            name = e.name()
            out = symbols.setdefault(name, sp.Symbol(name, real=True))
        elif e.is_constant():
            out = _constant(float(e))
        elif e.op() in _UNARY:
            out = _UNARY[e.op()](walk(e.dep(0)))
        elif e.op() in _BINARY:
            out = _BINARY[e.op()](walk(e.dep(0)), walk(e.dep(1)))
        else:
            raise ValueError(f"no sympy translation for CasADi operation {e.op()} in {e}")
        memo[key] = out
        return out

    if expr.numel() != 1:
        raise ValueError(f"to_sympy takes a scalar; got shape {expr.shape}")
    return walk(expr[0, 0] if expr.is_dense() else ca.densify(expr)[0, 0])


#: bump when ``simplify_entry``'s algorithm changes (its cached results are keyed by it)
SIMPLIFY_VERSION = 3


def simplify_entry(expr: sp.Expr, collect_on: list[sp.Symbol]) -> sp.Expr:
    """Expand, cancel sin² + cos², then the shorter of: collected on ``collect_on`` (the
    masses, as eq. 5 is written) or factored (as eq. 6 is written).

    The result is cached on disk (``files.cache_root()`` / equations, keyed by the entry,
    ``collect_on``, sympy's version and ``SIMPLIFY_VERSION``): ``time fjm equations --model
    nonlinear --params examples/arms/vertical_3link.toml``, run twice, took 2.9 s and
    then 1.5 s here."""
    import hashlib
    key = hashlib.sha256("\n".join([sp.srepr(expr), sp.srepr(list(collect_on)),
                                    sp.__version__, str(SIMPLIFY_VERSION)]).encode()
                         ).hexdigest()[:32]
    cached = _cached(key)
    if cached is not None:
        return cached
    out = _simplify(expr, collect_on)
    _store(key, out)
    return out


def _cache_file(key: str):
    from ..files import cache_root
    return cache_root() / "equations" / f"{key}.txt"


def _cached(key: str) -> sp.Expr | None:
    try:
        return sp.sympify(_cache_file(key).read_text(encoding="utf-8"))
    except (OSError, ValueError, SyntaxError, TypeError, sp.SympifyError):
        return None                      # absent, unreadable or damaged: simplified again


def _store(key: str, expr: sp.Expr) -> None:
    from ..files import write_text
    path = _cache_file(key)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        write_text(path, sp.srepr(expr))
    except OSError:
        pass                             # an unwritable cache costs time, never a result


def _simplify(expr: sp.Expr, collect_on: list[sp.Symbol]) -> sp.Expr:
    e = sp.expand(expr, power_exp=False)
    if e.has(sp.sin, sp.cos):
        # products of sines and cosines back to the sine or cosine of a sum or difference
        # (Fu's rule TR10i): what the kinetic energy of a planar chain needs. trigsimp's
        # full search gave the same text on every arm and model of examples/ (checked
        # once) at 3 to 4 times the time: 5.1 s against 1.25 s for the vertical 3-link
        # arm's nonlinear equations. A square of a sine or cosine left (sin² + cos², which
        # TR10i does not see) takes trigsimp.
        e = sp.expand(TR10i(e), power_exp=False)
        if any(p.base.func in (sp.sin, sp.cos) for p in e.atoms(sp.Pow)):
            e = sp.expand(sp.trigsimp(e), power_exp=False)
    forms = [e, sp.factor(e)]
    if collect_on:
        forms.append(sp.collect(e, collect_on))
    return min(forms, key=lambda f: (sp.count_ops(f), len(str(f))))


_SUBSCRIPT = re.compile(r"^([a-zA-Z]+?)(\d*)_?(\d+)$")


def latex_name(name: str) -> str:
    """LaTeX for a model symbol: lc_2 → l_{c2}, dq1 → \\dot{q}_{1}, ksw_1 → k_{sw,1}."""
    fixed = {"lc": ("l", "c"), "Jm": ("J", "m"), "ksw": ("k", "sw,"), "asw": ("a", "sw,")}
    if name == "gravity":
        return "g"
    dotted = name.startswith("d") and name[1:2] == "q"
    base = name[1:] if dotted else name
    m = re.match(r"^([A-Za-z]+?)(\d?)_(\d+)$", base) or re.match(r"^([A-Za-z]+?)(\d+)$", base)
    if not m:
        return base
    if len(m.groups()) == 3:
        stem, index, link = m.groups()
    else:
        stem, index, link = m.group(1), "", m.group(2)
    if stem in fixed:
        letter, sub = fixed[stem]
        out = f"{letter}_{{{sub}{link}}}"
    elif stem == "qm":
        out = f"q_{{m{link}}}"
    elif stem == "g":
        out = f"\\gamma_{{{index},{link}}}"
    elif stem == "gm":
        out = f"\\gamma_{{m{index},{link}}}"
    elif stem == "taumax":
        out = f"\\tau_{{\\max,{link}}}"
    elif stem in ("tau", "delta"):
        out = f"\\{stem}_{{{link}}}"
    elif index:
        out = f"{stem}_{{{index},{link}}}"
    else:
        out = f"{stem}_{{{link}}}"
    if dotted:
        letter, rest = out.split("_", 1)
        out = f"\\dot{{{letter}}}_{rest}"
    return out


class _Printer:
    def __init__(self, model: SymbolicModel, fmt: Format) -> None:
        self.model, self.fmt = model, fmt
        self.symbols: dict[str, sp.Symbol] = {}
        n = model.n_links
        self.masses = [self.symbol(f"m_{i + 1}") for i in range(n)]

    def symbol(self, name: str) -> sp.Symbol:
        return self.symbols.setdefault(name, sp.Symbol(name, real=True))

    def entry(self, expr: ca.SX) -> sp.Expr:
        return simplify_entry(to_sympy(expr, self.symbols), self.masses)

    def torsion_entry(self, expr: ca.SX, i: int) -> sp.Expr:
        """An entry written in the torsion δ_i = q_mi − q_i (q_mi eliminated)."""
        delta = self.symbol(f"delta_{i + 1}")
        e = to_sympy(expr, self.symbols).subs(self.symbol(f"qm{i + 1}"),
                                              self.symbol(f"q{i + 1}") + delta)
        return simplify_entry(e, [])

    def render(self, expr: sp.Expr) -> str:
        if self.fmt is Format.LATEX:
            names = {s: latex_name(s.name) for s in expr.free_symbols}
            return sp.latex(expr, symbol_names=names)
        return sp.sstr(expr)

    def line(self, lhs_text: str, lhs_latex: str, expr: sp.Expr) -> str:
        if self.fmt is Format.LATEX:
            return f"${lhs_latex} = {self.render(expr)}$"
        return f"  {lhs_text} = {self.render(expr)}"

    def heading(self, text: str) -> str:
        return f"% {text}" if self.fmt is Format.LATEX else text


def _matrix_lines(pr: _Printer, title: str, name: str, M: ca.SX, symmetric: bool) -> tuple:
    """Lines for each non-zero entry of M, and the set of (i, j) that are non-zero."""
    lines, nonzero = [pr.heading(title)], set()
    for i in range(M.shape[0]):
        for j in range(M.shape[1]):
            if symmetric and j < i:
                if (j, i) in nonzero:
                    nonzero.add((i, j))
                    lines.append(pr.line(f"{name}{i + 1}{j + 1}", f"{name}_{{{i + 1}{j + 1}}}",
                                         sp.Symbol(f"{name}{j + 1}{i + 1}" if pr.fmt is
                                                   Format.TEXT else
                                                   f"{name}_{{{j + 1}{i + 1}}}")))
                continue
            e = pr.entry(M[i, j])
            if e == 0:
                continue
            nonzero.add((i, j))
            lines.append(pr.line(f"{name}{i + 1}{j + 1}", f"{name}_{{{i + 1}{j + 1}}}", e))
    if len(lines) == 1:
        lines.append("  (all zero)" if pr.fmt is Format.TEXT else "% (all zero)")
    return lines, nonzero


class _Names:
    """Names of the printed entries, as text or LaTeX."""

    def __init__(self, tex: bool) -> None:
        self.tex = tex

    def entry(self, s: str, i: int, j: int) -> str:
        return f"{s}_{{{i + 1}{j + 1}}}" if self.tex else f"{s}{i + 1}{j + 1}"

    def one(self, text: str, tex: str, i: int) -> str:
        return tex.format(i + 1) if self.tex else f"{text}{i + 1}"

    def ddq(self, i): return self.one("ddq", "\\ddot{{q}}_{{{}}}", i)
    def ddqm(self, i): return self.one("ddqm", "\\ddot{{q}}_{{m{}}}", i)
    def dq(self, i): return self.one("dq", "\\dot{{q}}_{{{}}}", i)
    def f(self, i): return self.one("f", "f_{{{}}}", i)
    def tau(self, i): return self.one("tau", "\\tau_{{{}}}", i)
    def tau_k(self, i): return self.one("tau_k", "\\tau_{{k,{}}}", i)
    def jm(self, i): return self.one("Jm", "J_{{m{}}}", i)


def _force_name(tex: bool, key: str, k: int, n: int) -> str:
    """The name of entry k (over z) of a generalized force: G1, Dm2 (a rotor's row)."""
    rotor, i = k >= n, (k - n if k >= n else k) + 1
    if tex:
        sub = f"m{i}" if rotor else f"{i}"
        return f"{_FORCE_TEX.get(key, key)}_{{{sub}}}"
    return f"{key}{'m' if rotor else ''}{i}"


_FORCE_TEX = {"G": "G", "f": "f", "D": "D", "F": "F"}


def _eom_lines(pr: _Printer, m: SymbolicModel, nz: dict) -> list[str]:
    """Equations of motion row by row, in terms of the named entries (eqs. 4, 10-11, 16-17)
    and of every generalized force the model has (gravity, frictions, damping)."""
    n, nm = m.n_links, _Names(pr.fmt is Format.LATEX)
    tau = "sat(tau{})" if m.features.torque_limits else "tau{}"
    tau_tex = "\\mathrm{{sat}}(\\tau_{{{}}})" if m.features.torque_limits else "\\tau_{{{}}}"

    def rhs(i):
        return tau_tex.format(i + 1) if nm.tex else tau.format(i + 1)

    def forces(k):
        return [_force_name(nm.tex, f.key, k, n) for f in m.forces if (f.key, k) in nz["forces"]]

    lines = [pr.heading("Equations of motion")]
    for i in range(n):
        terms = [f"{nm.entry('M', i, j)} {nm.ddq(j)}" for j in range(n) if (i, j) in nz["M"]]
        if m.kind.flexible:
            terms += [f"{nm.entry('S', i, j)} {nm.ddqm(j)}" for j in range(n)
                      if (i, j) in nz["S"]]
        terms += [f"{nm.entry('C', i, j)} {nm.dq(j)}" for j in range(n) if (i, j) in nz["C"]]
        terms += forces(i)
        if m.kind.flexible:
            lines.append(_row(nm.tex, terms, [nm.tau_k(i)], "0"))
        else:
            lines.append(_row(nm.tex, terms, [], rhs(i)))
    if m.kind.flexible:
        for i in range(n):
            terms = [f"{nm.entry('S', j, i)} {nm.ddq(j)}" for j in range(n) if (j, i) in nz["S"]]
            terms += [f"{nm.jm(i)} {nm.ddqm(i)}", nm.tau_k(i)] + forces(n + i)
            lines.append(_row(nm.tex, terms, [], rhs(i)))
    return lines


def _force_lines(pr: _Printer, m: SymbolicModel) -> tuple[list[str], set]:
    """Each generalized force's non-zero entries, and the set of (key, row) printed."""
    out, printed = [], set()
    n = m.n_links
    for force in m.forces:
        out.append(pr.heading(force.title))
        for k in range(force.value.shape[0]):
            e = pr.entry(force.value[k])
            if e == 0:
                continue
            printed.add((force.key, k))
            out.append(pr.line(_force_name(False, force.key, k, n),
                               _force_name(True, force.key, k, n), e))
        out.append("")
    return out, printed


def _notes(m: SymbolicModel) -> list[str]:
    """What the model carries beyond the paper's equations, one line each."""
    f, notes = m.features, []
    if f.gears:
        notes.append("Gears: q_m and tau on the link side of the gearbox (q_m = rotor angle / "
                     "N), rotor inertia N^2 Jm" + (" in M(q) (the rigid model's locked rotors, "
                                                  "Pinocchio's armature)"
                                                  if m.kind is ModelKind.RIGID else ""))
    elif m.kind is ModelKind.RIGID and m.rotor_inertia:
        notes.append("Rotors locked to their links: Jm in M(q) (H = M + Jm, eq. 37)")
    if m.kind is ModelKind.RIGID and f.joint_damping:
        notes.append("Joint damping acts on the torsion rate dqm - dq, zero in the rigid "
                     "model (its joints do not twist)")
    if f.torque_limits:
        notes.append("Torque limits: sat(tau_i) = min(max(tau_i, -taumax_i), taumax_i)")
    return notes


def _row(tex: bool, plus: list[str], minus: list[str], rhs: str) -> str:
    text = " + ".join(plus) + "".join(f" - {t}" for t in minus)
    return f"${text} = {rhs}$" if tex else f"  {text} = {rhs}"


#: sympy's simplification of the printed entries grows fast with n (the nonlinear model of
#: 4 links: 7.4 s on this project's 2-core machine, cold)
MAX_PRINTED_LINKS = 4


def equations_text(model: SymbolicModel, fmt: Format | str = Format.TEXT) -> str:
    """M, S, J_m, C, joint torque, friction and the equations of motion, printed."""
    fmt = Format.parse(fmt)
    if model.n_links > MAX_PRINTED_LINKS:
        raise ValueError(f"n_links = {model.n_links}: the equations are printed for at most "
                         f"{MAX_PRINTED_LINKS} links (sympy's simplification grows too fast "
                         "beyond); use the model's CasADi Functions for more")
    pr = _Printer(model, fmt)
    n, m, eom = model.n_links, model, model.eom
    kind_ref = {ModelKind.RIGID: "eq. (4)", ModelKind.LINEAR: "eqs. (10)-(11)",
                ModelKind.NONLINEAR: "eqs. (16)-(18)"}[m.kind]
    state = m.state.names
    out = [pr.heading(f"Model: {m.kind.value} ({kind_ref}), {n} link(s), rotor coupling: "
                      f"{m.coupling.value}"),
           pr.heading(f"State: x = [{', '.join(state)}]"),
           pr.heading("Parameters: " + ", ".join(str(s) for s in m.p.nz))]
    beyond = [f"{f.name} ({f.key})" for f in m.forces]
    if beyond:
        out.append(pr.heading("Generalized forces: " + ", ".join(beyond)))
    out += [pr.heading(note) for note in _notes(m)] + [""]
    nz = {}
    lines, nz["M"] = _matrix_lines(pr, "Link inertia matrix M(q) (eq. 5)", "M", eom.M[:n, :n],
                                   True)
    out += lines + [""]
    lines, nz["C"] = _matrix_lines(pr, "Coriolis matrix C(q, dq), Christoffel form (eq. 6)",
                                   "C", eom.C[:n, :n], False)
    out += lines + [""]
    if m.kind.flexible:
        lines, nz["S"] = _matrix_lines(pr, "Link-rotor coupling S (eq. 16)", "S",
                                       eom.M[:n, n:], False)
        out += lines + [""]
        out.append(pr.heading("Rotor inertia J_m (eq. 8)"))
        out.append(pr.line("Jm", "\\mathbf{J}_m", sp.Function("diag")(
            *[pr.entry(eom.M[n + i, n + i]) for i in range(n)])))
        out.append("")
        out.append(pr.heading("Joint torque tau_k = k(q, qm)(qm - q) (eq. 12/18), "
                              "torsion delta_i = qm_i - q_i"))
        for i in range(n):
            out.append(pr.line(f"tau_k{i + 1}", f"\\tau_{{k,{i + 1}}}",
                               pr.torsion_entry(m.stiffness_torque[i], i)))
        out.append("")
    lines, nz["forces"] = _force_lines(pr, m)
    out += lines
    out += _eom_lines(pr, m, nz)
    return "\n".join(out) + "\n"
