"""Fold the powers of two that differentiation leaves in an SX graph, exactly.

Differentiating ½ m v² gives (0.5 m)(2 v): CasADi keeps both factors, and a hand
derivation would not. Scaling by a power of two is exact in binary floating point (barring
overflow and underflow), so the factors can be collected and applied once without
changing a single bit of the result:

    (c·a)(d·b) = (cd)·ab,   c·a ± c·b = c·(a ± b),   (c·a)/(d·b) = (c/d)·(a/b),

for c, d powers of two. ``fold_powers_of_two`` rebuilds the graph with each node carried
as (power-of-two factor, expression) and applies the factor only where it must: before a
non-linear operation, or where two sums of different factors meet. Other constants are
left where they are.
"""

from __future__ import annotations

import math

import casadi as ca

__all__ = ["fold_powers_of_two"]

#: the graph is rebuilt with ``SX.binary`` and ``SX.unary``: the same nodes as CasADi's
#: Python operators make (the same simplifications), at a seventh of the time (a scalar
#: ``a * b`` cost 45 µs of SWIG dispatch here, ``SX.binary(OP_MUL, a, b)`` 6 µs; the
#: Panda's derivation spent two thirds of its time in this module)
_BIN, _UN = ca.SX.binary, ca.SX.unary
_ONE = ca.SX(1.0)
_UNARY = {ca.OP_SIN, ca.OP_COS, ca.OP_TAN, ca.OP_TANH, ca.OP_EXP, ca.OP_LOG, ca.OP_SQRT,
          ca.OP_FABS}


def _power_of_two(c: float) -> bool:
    if c == 0 or not math.isfinite(c):
        return False
    m, _ = math.frexp(abs(c))
    return m == 0.5


def fold_powers_of_two(expr: ca.SX) -> ca.SX:
    """The same values (bit for bit), with power-of-two factors collected.

    The graph is read as the algorithm of a Function of it (each node once, operands
    first: no recursion, so no depth limit) rather than node by node through ``SX.dep``:
    a third of the time, the same nodes built in the same way."""
    rows, cols = expr.shape
    syms = ca.symvar(expr)
    f = ca.Function("fold", syms, [ca.vec(ca.densify(expr))], {"live_variables": False})
    constants: dict[float, ca.SX] = {}

    def constant(c: float) -> ca.SX:
        if c not in constants:
            constants[c] = ca.SX(c)
        return constants[c]

    def emit(node: tuple[float, ca.SX | None]) -> ca.SX:
        c, e = node
        if e is None:
            return constant(c)
        if c == 1:
            return e
        if c == -1:
            return _UN(ca.OP_NEG, e)
        return _BIN(ca.OP_MUL, constant(c), e)

    # each work element (one per node: no live-variable reuse) as (factor, expression)
    work: dict[int, tuple[float, ca.SX | None]] = {}
    out: list[ca.SX | None] = [None] * (rows * cols)
    op_of, inputs_of, outputs_of = f.instruction_id, f.instruction_input, f.instruction_output
    for k in range(f.n_instructions()):
        op = op_of(k)
        if op == ca.OP_OUTPUT:
            out[outputs_of(k)[1]] = emit(work[inputs_of(k)[0]])
            continue
        w = outputs_of(k)[0]
        if op == ca.OP_CONST:
            v = f.instruction_constant(k)
            work[w] = (v, None) if _power_of_two(v) else (1.0, constant(v))
            continue
        if op == ca.OP_INPUT:
            work[w] = (1.0, syms[inputs_of(k)[0]])
            continue
        deps = [work[i] for i in inputs_of(k)]
        if op == ca.OP_MUL:
            (ca_, ea), (cb, eb) = deps
            e = ea if eb is None else eb if ea is None else _BIN(ca.OP_MUL, ea, eb)
            node = (ca_ * cb, e)
        elif op == ca.OP_TWICE:
            c, x = deps[0]
            node = (2 * c, x)
        elif op == ca.OP_NEG:
            c, x = deps[0]
            node = (-c, x)
        elif op == ca.OP_SQ:
            c, x = deps[0]
            node = (c * c, None if x is None else _UN(ca.OP_SQ, x))
        elif op == ca.OP_DIV:
            (ca_, ea), (cb, eb) = deps
            if eb is None:
                node = (ca_ / cb, ea)
            else:
                node = (ca_ / cb, _BIN(ca.OP_DIV, _ONE, eb) if ea is None else
                        _BIN(ca.OP_DIV, ea, eb))
        elif op in (ca.OP_ADD, ca.OP_SUB):
            a, b = deps
            sign = 1 if op == ca.OP_ADD else -1
            if a[1] is not None and b[1] is not None and abs(a[0]) == abs(b[0]):
                s = a[0] / abs(a[0]) * 1.0, b[0] / abs(b[0]) * sign
                left = a[1] if s[0] > 0 else _UN(ca.OP_NEG, a[1])
                node = (abs(a[0]), _BIN(ca.OP_ADD if s[1] > 0 else ca.OP_SUB, left, b[1]))
            else:
                node = (1.0, _BIN(op, emit(a), emit(b)))
        elif op in _UNARY:
            node = (1.0, _UN(op, emit(deps[0])))
        elif op == ca.OP_INV:
            node = (1.0, _BIN(ca.OP_DIV, _ONE, emit(deps[0])))
        elif len(deps) == 2:
            node = (1.0, _BIN(op, emit(deps[0]), emit(deps[1])))
        elif len(deps) == 1:
            node = (1.0, _UN(op, emit(deps[0])))
        else:                                    # pragma: no cover - no such SX operation
            raise ValueError(f"fold_powers_of_two: an operation of {len(deps)} operands")
        work[w] = node
    if not out:
        return ca.SX.zeros(rows, cols)
    return ca.reshape(ca.vertcat(*out), rows, cols)
