"""``mapped(f, n)``: a CasADi Function's ``map`` over n columns, built once per (f, n);
``evaluate_columns(f, n, *inputs)``: the map evaluated on numpy arrays without converting
them.

Building a map costs milliseconds (the stability maps of ``fjm reproduce`` built hundreds
of them before this cache); calling one costs microseconds, so every repeated map of the
toolkit goes through it. A call on thousands of columns spends most of its time turning
numpy arrays into CasADi matrices and back; ``evaluate_columns`` hands CasADi the arrays'
memory instead (``Function.buffer``) and gives the same numbers.

Examples
--------
>>> import casadi as ca
>>> x = ca.SX.sym("x")
>>> f = ca.Function("sq", [x], [x * x])
>>> mapped(f, 3) is mapped(f, 3), float(mapped(f, 3)([1.0, 2.0, 3.0])[2])
(True, 9.0)
"""

from __future__ import annotations

from functools import lru_cache

import casadi as ca
import numpy as np

__all__ = ["mapped", "evaluate_columns"]


@lru_cache(maxsize=256)
def mapped(f: ca.Function, n: int) -> ca.Function:
    """``f.map(n)``, cached.

    Parameters
    ----------
    f : casadi.Function
        The Function.
    n : int
        The number of columns it is evaluated on at once.
    """
    return f.map(int(n))


def evaluate_columns(f: ca.Function, n: int, *inputs) -> list[np.ndarray]:
    """``mapped(f, n)(*inputs)`` as dense numpy arrays, evaluated in the arrays' own memory
    (no conversion to CasADi matrices: about a third of the time on the 9,624 columns of
    a stability scan, the same numbers).

    Parameters
    ----------
    f : casadi.Function
        The Function of one column.
    n : int
        The number of columns.
    *inputs : array_like
        Each (rows, n × its columns), as the map takes it, or one column's worth, used for
        every column.

    Returns
    -------
    list of numpy.ndarray
        Each output (rows, n × its columns), zeros where its sparsity has none.
    """
    F = mapped(f, n)
    if len(inputs) != F.n_in():
        raise ValueError(f"{f.name()}: {len(inputs)} inputs given, it takes {F.n_in()}")
    args = []
    for i, a in enumerate(inputs):
        a = np.asarray(a, dtype=float)
        a = a[:, None] if a.ndim == 1 else a
        shape = (F.size1_in(i), F.size2_in(i))
        if a.shape == (shape[0], shape[1] // n):
            a = np.tile(a, (1, n))
        if a.shape != shape or not F.sparsity_in(i).is_dense():
            raise ValueError(f"{f.name()}: input {F.name_in(i)} has shape {a.shape}; "
                             f"expected {shape} or {(shape[0], shape[1] // n)}")
        args.append(np.ascontiguousarray(a.T))           # its columns' data, in order
    outs = [np.empty(F.nnz_out(j)) for j in range(F.n_out())]
    buffer, evaluate = F.buffer()
    for i, a in enumerate(args):
        buffer.set_arg(i, memoryview(a))
    for j, o in enumerate(outs):
        buffer.set_res(j, memoryview(o))
    evaluate()
    return [_dense(F, j, o) for j, o in enumerate(outs)]


@lru_cache(maxsize=256)
def _nonzeros(F: ca.Function, j: int) -> tuple | None:
    """The (rows, columns) of output ``j``'s nonzeros, in their order; None if dense."""
    sparsity = F.sparsity_out(j)
    if sparsity.is_dense():
        return None
    rows, cols = sparsity.get_triplet()
    return np.asarray(rows, dtype=np.intp), np.asarray(cols, dtype=np.intp)


def _dense(F: ca.Function, j: int, nonzeros: np.ndarray) -> np.ndarray:
    where = _nonzeros(F, j)
    if where is None:
        return nonzeros.reshape(F.size2_out(j), F.size1_out(j)).T
    out = np.zeros((F.size1_out(j), F.size2_out(j)))
    out[where] = nonzeros
    return out
