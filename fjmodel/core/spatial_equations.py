"""The equations of motion of a spatial robot, printed: every term named (M, C q̇, G, the
springs, the rotors, each friction and the damping), an entry too long to read summarised
by its operation count, one entry in full on demand (``entry="M(2,3)"``).

    M(q) q̈ + C(q, q̇) q̇ + G(q) + f(q̇) + D − τ_k = 0          (the links)
    N² J_m q̈_m + τ_k − D + F = sat(τ)                        (the rotors)

with τ_k = k(q, q_m)(q_m − q) the springs (eq. 9 or 18), D = d (q̇ − q̇_m) the damping,
f the link friction and F = N f_m(N q̇_m) the motor friction (eq. 14); the rigid model is
M q̈ + C q̇ + G + f + F = sat(τ), with the rotors' N² J_m in M.

Examples
--------
>>> from fjmodel.core.urdf import example_urdf, load_robot
>>> from fjmodel.core.spatial import build_spatial_model
>>> text = spatial_equations(build_spatial_model("rigid", load_robot(example_urdf("ur5"))),
...                          entry="M(6,6)")
>>> text.splitlines()[-1].strip().startswith("M66 = ")
True
"""

from __future__ import annotations

import re

import casadi as ca
import sympy as sp

from .equations import Format, latex_name, simplify_entry, to_sympy

__all__ = ["spatial_equations", "MAX_PRINTED_OPERATIONS"]

#: an entry with more operations than this is summarised by its count (ask for it by name)
MAX_PRINTED_OPERATIONS = 120
#: entries up to this many operations are simplified by sympy (beyond, printed as derived:
#: sympy's trigonometric simplification grows too fast)
MAX_SIMPLIFIED_OPERATIONS = 40
_ENTRY = re.compile(r"^\s*([A-Za-z_]+)\s*\(\s*(\d+)\s*(?:,\s*(\d+)\s*)?\)\s*$")


def _operations(expr: ca.SX) -> int:
    return ca.Function("f", [ca.vertcat(*ca.symvar(expr))] if ca.symvar(expr) else [],
                       [expr]).n_instructions()


def _entries(model) -> dict:
    """name → (expression, title) of every printable entry."""
    t = model.functions["_terms"]
    n = model.n_links
    out = {}
    for i in range(n):
        for j in range(i, n):
            out[f"M({i + 1},{j + 1})"] = t["M"][i, j]
    for i in range(n):
        out[f"c({i + 1})"] = t["c"][i]
        out[f"G({i + 1})"] = t["G"][i]
        if "tau_k" in t:
            out[f"tau_k({i + 1})"] = t["tau_k"][i]
            out[f"Jm({i + 1})"] = t["Jm"][i]
        for key, vec in t["forces"].items():
            out[f"{key}({i + 1})"] = vec[i]
    return out


_TITLES = {"M": "Link inertia matrix M(q)", "c": "Coriolis and centrifugal C(q, dq) dq",
           "G": "Gravity G(q) = dU_g/dq", "tau_k": "Joint torque tau_k = k(q, qm)(qm - q)",
           "Jm": "Rotor inertia N^2 Jm", "f": "Link friction f(dq) (eq. 14)",
           "D": "Joint damping d (dq - dqm)", "F": "Motor friction N f_m(N dqm) (eq. 14)"}


def _render(expr: ca.SX, fmt: Format, symbols: dict) -> str:
    e = to_sympy(expr, symbols)
    if _operations(expr) <= MAX_SIMPLIFIED_OPERATIONS:
        e = simplify_entry(e, [])
    if fmt is Format.LATEX:
        return sp.latex(e, symbol_names={s: latex_name(s.name) for s in e.free_symbols})
    return sp.sstr(e)


def _name(key: str, fmt: Format) -> str:
    m = _ENTRY.match(key)
    stem, i, j = m.group(1), m.group(2), m.group(3)
    if fmt is Format.LATEX:
        return f"{stem}_{{{i}{j or ''}}}" if stem != "tau_k" else f"\\tau_{{k,{i}}}"
    return f"{stem}{i}{j or ''}"


def spatial_equations(model, fmt: Format | str = Format.TEXT, entry: str | None = None,
                      max_operations: int = MAX_PRINTED_OPERATIONS) -> str:
    """The model's equations (module docstring), or one ``entry`` ("M(2,3)", "G(4)",
    "c(1)", "tau_k(2)", "f(3)", ...) in full."""
    fmt = Format.parse(fmt)
    entries = _entries(model)
    symbols: dict = {}
    if entry is not None:
        m = _ENTRY.match(entry)
        key = None
        if m:
            i, j = m.group(2), m.group(3)
            if m.group(1) == "M" and j is not None and int(i) > int(j):
                i, j = j, i                           # M is symmetric
            key = f"{m.group(1)}({i}" + (f",{j})" if j is not None else ")")
        if key not in entries:
            stems = sorted({k.split("(")[0] for k in entries})
            allowed = ", ".join("M(i,j)" if s == "M" else f"{s}(i)" for s in stems)
            raise ValueError(f"--entry {entry!r}: allowed {allowed} with 1 <= i, j <= "
                             f"{model.n_links}")
        expr = entries[key]
        line = f"{_name(key, fmt)} = {_render(expr, fmt, symbols)}"
        head = f"{model.robot.name}, {model.kind_name} model: {key}, " \
               f"{_operations(expr)} operations"
        return (f"% {head}\n${line}$\n" if fmt is Format.LATEX else f"{head}\n  {line}\n")
    comment = "% " if fmt is Format.LATEX else ""
    t = model.functions["_terms"]
    lines = [f"{comment}Model: {model.kind_name}, robot {model.robot.name} "
             f"({model.n_links} joints: {', '.join(model.robot.joint_names)})",
             f"{comment}State: x = [{', '.join(model.state.names)}]",
             f"{comment}Gravity g = {[float(v) for v in model.robot.gravity]} m/s^2 in the base "
             "frame"]
    if t["forces"]:
        lines.append(f"{comment}Generalized forces: " + ", ".join(
            _TITLES[k].split(" (")[0].lower() + f" ({k})" for k in t["forces"]))
    if t.get("saturated"):
        lines.append(f"{comment}Torque limits: sat(tau_i) = min(max(tau_i, -taumax_i), "
                     "taumax_i)")
    lines.append("")
    current = None
    for key, expr in entries.items():
        stem = key.split("(")[0]
        if stem != current:
            lines += ["", f"{comment}{_TITLES[stem]}"] if current else [f"{comment}{_TITLES[stem]}"]
            current = stem
        ops = _operations(expr)
        if expr.is_zero():
            continue
        if ops > max_operations:
            lines.append(f"{comment}  {_name(key, fmt)}: {ops} operations (--entry {key})")
        else:
            text = f"{_name(key, fmt)} = {_render(expr, fmt, symbols)}"
            lines.append(f"${text}$" if fmt is Format.LATEX else f"  {text}")
    n = model.n_links
    force_keys = list(t["forces"])
    rhs = "sat(tau{})" if t.get("saturated") else "tau{}"
    lines += ["", f"{comment}Equations of motion"]
    for i in range(n):
        terms = [f"M{i + 1}{j + 1} ddq{j + 1}" if i <= j else f"M{j + 1}{i + 1} ddq{j + 1}"
                 for j in range(n)] + [f"c{i + 1}", f"G{i + 1}"] + \
            [f"{k}{i + 1}" for k in force_keys if k != "F" or not model.flexible]
        if model.flexible:
            lines.append(f"{comment}  " + " + ".join(terms) + f" - tau_k{i + 1} = 0")
        else:
            lines.append(f"{comment}  " + " + ".join(terms) + f" = {rhs.format(i + 1)}")
    if model.flexible:
        for i in range(n):
            extra = (" - D{0}".format(i + 1) if "D" in force_keys else "") + \
                (f" + F{i + 1}" if "F" in force_keys else "")
            lines.append(f"{comment}  Jm{i + 1} ddqm{i + 1} + tau_k{i + 1}{extra} = "
                         f"{rhs.format(i + 1)}")
    return "\n".join(lines) + "\n"
