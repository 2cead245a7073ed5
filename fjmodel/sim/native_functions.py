"""A model's CasADi Function compiled to C and called from Python (``native``): one state
at a few µs instead of a CasADi call's ~12, or N states in one call.

The Function is generated with CasADi's code generator beside a loop over rows, compiled
once with the compiled simulate's compiler and flags and cached by a hash of the source
(``sim.compiled.cache_dir``), and loaded with ctypes. Inputs and outputs are float64 rows:
``f.many(X, TAU)`` takes (N, n_in) arrays (the parameters ``p`` fixed at load) and returns
(N, n_out).

Examples
--------
>>> import numpy as np, fjmodel as fj
>>> m = fj.build_model("linear")
>>> fd = native(m, "forward_dynamics")               # doctest: +SKIP
>>> np.allclose(fd(np.zeros(8), [1.0, 0.0]), m.forward_dynamics(np.zeros(8), [1.0, 0.0]))
... # doctest: +SKIP
True
"""

from __future__ import annotations

import ctypes
import hashlib
import subprocess
import tempfile
from pathlib import Path

import casadi as ca
import numpy as np

from .compiled import cache_dir, compiler

__all__ = ["NativeFunction", "native"]

_FLAGS = ("-O2", "-fno-math-errno", "-std=c99", "-fPIC", "-fno-semantic-interposition",
          "-shared")


def _source(f: ca.Function) -> str:
    name = f.name()
    with tempfile.TemporaryDirectory() as tmp:
        cg = ca.CodeGenerator(f"{name}.c", {"with_header": False, "casadi_int": "long long"})
        cg.add(f)
        cg.generate(tmp + "/")
        kernel = "#include <math.h>\n" + (Path(tmp) / f"{name}.c").read_text()
    n_in = [f.numel_in(i) for i in range(f.n_in())]
    n_out = [f.numel_out(i) for i in range(f.n_out())]
    ins = ", ".join(f"const double *in{i}" for i in range(f.n_in()))
    outs = ", ".join(f"double *out{i}" for i in range(f.n_out()))
    args = "; ".join(f"arg[{i}] = in{i} + (strides[{i}] ? k * {n} : 0)"
                     for i, n in enumerate(n_in))
    res = "; ".join(f"res[{i}] = out{i} + k * {n}" for i, n in enumerate(n_out))
    checks = "\n".join(f"      for (j = 0; j < {n}; ++j) if (!isfinite(res[{i}][j])) return 2;"
                       for i, n in enumerate(n_out))
    return kernel + f"""
static long long fj_iw[{max(f.sz_iw(), 1)}];
static double fj_w[{max(f.sz_w(), 1)}];
/* rows k = 0 .. n-1: input i is row-strided where strides[i] != 0, else shared; with
   check, 2 when an output is not finite (a non-finite input gives one) */
int fj_rows({ins}, {outs}, const int *strides, long n, int check) {{
  const double *arg[{max(f.sz_arg(), 1)}];
  double *res[{max(f.sz_res(), 1)}];
  long k;
  int j;
  for (k = 0; k < n; ++k) {{
    {args};
    {res};
    if ({name}(arg, res, fj_iw, fj_w, 0)) return 1;
    if (check) {{
{checks}
    }}
  }}
  return 0;
}}
"""


class NativeFunction:
    """One compiled Function: ``f(*inputs)`` for one row (the model's ``p`` appended),
    ``f.many(*inputs)`` for N rows at once."""

    def __init__(self, f: ca.Function, p: np.ndarray, lib: ctypes.CDLL) -> None:
        self.function, self._lib = f, lib
        self._p = np.ascontiguousarray(p, dtype=float)
        self._n_in = [f.numel_in(i) for i in range(f.n_in())]
        self._n_out = [f.numel_out(i) for i in range(f.n_out())]
        self._rows = lib.fj_rows
        self._rows.restype = ctypes.c_int
        self._rows.argtypes = [ctypes.c_void_p] * (f.n_in() + f.n_out()) + \
            [ctypes.c_void_p, ctypes.c_long, ctypes.c_int]
        # one row: the inputs copied into buffers of fixed address, the call's arguments
        # built once (ctypes then converts nothing per call)
        self._bufs = [np.empty(n) for n in self._n_in[:-1]]
        self._outs = [np.empty(n) for n in self._n_out]
        self._one_strides = np.zeros(f.n_in(), dtype=np.intc)
        self._one = lib["fj_rows"]            # its own object (lib.fj_rows is shared)
        self._one.restype = ctypes.c_int
        self._one.argtypes = None
        self._one_args = tuple(ctypes.c_void_p(a.ctypes.data) for a in
                               [*self._bufs, self._p, *self._outs, self._one_strides]) + \
            (ctypes.c_long(1), ctypes.c_int(1))

    def _inputs(self, args):
        if len(args) != len(self._n_in) - 1:
            raise ValueError(f"{self.function.name()}: expected {len(self._n_in) - 1} inputs "
                             "(the parameters are the model's)")
        out = []
        for i, (a, n) in enumerate(zip(args, self._n_in)):
            arr = np.ascontiguousarray(a, dtype=float)
            if (arr.shape[-1] if arr.ndim else 1) != n or not np.all(np.isfinite(arr)):
                raise ValueError(f"{self.function.name()}: {self.function.name_in(i)} needs "
                                 f"{n} finite numbers per row; got shape {arr.shape}")
            out.append(arr)
        return out

    def __call__(self, *args) -> np.ndarray:
        """One row: sizes checked, and the result (a non-finite input gives a non-finite
        result: refused in C, which costs nothing per input)."""
        if len(args) != len(self._bufs):
            self._inputs(args)                     # the error naming what is wrong
        for buf, a in zip(self._bufs, args):
            try:
                if len(a) != buf.size:
                    self._inputs(args)
                buf[:] = a
            except (TypeError, ValueError):
                self._inputs(args)
                raise
        rc = self._one(*self._one_args)
        if rc:
            self._inputs(args)
            raise ValueError(f"{self.function.name()}: " + (
                "the result is not finite" if rc == 2 else "the compiled kernel failed"))
        out = self._outs[0].copy()
        return out if len(self._outs) == 1 else [o.copy() for o in self._outs]

    def many(self, *args) -> np.ndarray:
        ins = self._inputs(args)
        n = max(a.shape[0] if a.ndim == 2 else 1 for a in ins)
        strides = np.array([1 if a.ndim == 2 else 0 for a in ins] + [0], dtype=np.intc)
        for a in ins:
            if a.ndim == 2 and a.shape[0] != n:
                raise ValueError(f"{self.function.name()}: every row input needs {n} rows")
        outs = [np.empty((n, k)) for k in self._n_out]
        ptrs = [a.ctypes.data for a in ins] + [self._p.ctypes.data]
        if self._rows(*ptrs, *[o.ctypes.data for o in outs], strides.ctypes.data, n, 0):
            raise ValueError(f"{self.function.name()}: the compiled kernel failed")
        return outs[0] if len(outs) == 1 else outs


def native(model, name: str = "forward_dynamics") -> NativeFunction:
    """The model's Function ``name`` compiled (cached on disk by its source's hash)."""
    if name not in model.functions or not isinstance(model.functions[name], ca.Function):
        raise ValueError(f"{name!r}: the model's functions are "
                         f"{', '.join(k for k, v in model.functions.items() if isinstance(v, ca.Function))}")
    f = model.functions[name]
    cc = compiler()
    if cc is None:
        raise FileNotFoundError("no C compiler (gcc, cc or clang) for the compiled path")
    src = _source(f)
    key = hashlib.sha256((src + cc + " ".join(_FLAGS)).encode()).hexdigest()[:16]
    lib_path = cache_dir() / f"fn_{f.name()}_{key}.so"
    if not lib_path.exists():
        lib_path.parent.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryDirectory(dir=lib_path.parent) as tmp:
            c = Path(tmp) / "fn.c"
            c.write_text(src)
            out = Path(tmp) / "fn.so"
            r = subprocess.run([cc, *_FLAGS, str(c), "-o", str(out), "-lm"],
                               capture_output=True, text=True)
            if r.returncode != 0:
                raise RuntimeError(f"compiling {f.name()} failed: {r.stderr[-1000:]}")
            out.replace(lib_path)
    return NativeFunction(f, model.p, ctypes.CDLL(str(lib_path)))
