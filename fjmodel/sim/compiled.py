"""The closed loop compiled to C for ``simulate`` (integrator ``"compiled"``, the default
where a C compiler is found).

The closed loop's ODE and its output map (``control.closed_loop``) are generated to C once
per model, law, tracked signal, reference form and path degree, compiled with
``native/dopri5.c`` (Dormand–Prince 5(4) with dense output, a restart at every
breakpoint) into a shared library, and cached on disk under a hash of the generated source,
the compiler and its flags (``FJMODEL_CACHE`` or ``~/.cache/fjmodel/compiled``): a warm
process loads it with ctypes and integrates a 60-s run in one C call, then evaluates every
output at every sample in a second. Without a C compiler ``simulate`` falls back to CasADi's
cvodes, saying so once.
"""

from __future__ import annotations

import ctypes
import hashlib
import os
import shutil
import sys
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from time import perf_counter

import casadi as ca
import numpy as np

from ..control.closed_loop import ClosedLoop

try:
    import fcntl
except ImportError:                                       # pragma: no cover (Windows)
    fcntl = None

__all__ = ["CompiledLoop", "PreparedRuns", "compiled_loop", "compiled_ode", "cache_dir",
           "compiler", "compiler_identity", "CompileError", "COMPILER_FLAGS", "unavailable_reason"]

#: -fno-semantic-interposition: CasADi's helpers (casadi_sq, casadi_fmax) are global
#: functions, which -fPIC otherwise calls through the PLT instead of inlining, and each such
#: call kept gcc from pairing sin and cos of one angle into one sincos (the same values);
#: the paper's MSAC sweep run integrates ~15 % faster with it (2.7-3.1 ms against
#: 3.3-3.6 ms, bench.run._per_run_budget, A/B back to back; the same numbers, bit for bit)
COMPILER_FLAGS = ("-O2", "-fno-math-errno", "-fno-semantic-interposition", "-std=c99",
                  "-fPIC", "-shared")
#: a generated source beyond this many characters is built at -O1: a robot's closed loop
#: (72-131 kB for a 6- or 7-joint arm's joint- and task-space loops, 0.55 MB for its
#: Slotine–Li loop), one long straight-line function for which -O2's extra passes buy no
#: speed. The Panda's joint-space MSAC loop (110 kB) compiled in ~1.6 s against 2.4-3.0 s
#: at -O2 and integrated its moves in the same time (median 26 against 33 ms over five A/B
#: pairs, within this machine's noise); its Slotine–Li loop in 6.4 s against 10.3 s. The
#: same arithmetic, no floating-point option changes: the same numbers, bit for bit
#: (compared). The paper's planar loops (12-30 kB) stay at -O2.
LARGE_SOURCE = 64_000
#: and, with gcc, a register allocator bounded for one huge straight-line function: on that
#: loop gcc spent 7 of its 12 s in IRA and LRA; with these the compile took 10.4 s against
#: 17.4 s for a cold run (derivation included), the warm runs 0.27 s either way, the same
#: result (register allocation moves values, it computes nothing)
GCC_LARGE_SOURCE_FLAGS = ("-fira-region=one", "--param=lra-max-considered-reload-pseudos=50")


def compiler_flags(source: str, cc: str | None = None) -> tuple[str, ...]:
    """``COMPILER_FLAGS``, at -O1 for a source beyond ``LARGE_SOURCE`` characters (with
    ``GCC_LARGE_SOURCE_FLAGS`` when ``cc`` is gcc)."""
    if len(source) > LARGE_SOURCE:
        extra = GCC_LARGE_SOURCE_FLAGS if cc is not None and _is_gcc(cc) else ()
        return ("-O1",) + COMPILER_FLAGS[1:] + extra
    return COMPILER_FLAGS


@lru_cache(maxsize=None)
def _is_gcc(cc: str) -> bool:
    """Whether ``cc`` is GCC (its ``--version`` names the Free Software Foundation; clang's
    does not): asked only before a large source is compiled."""
    import subprocess
    try:
        r = subprocess.run([cc, "--version"], capture_output=True, text=True, timeout=60)
    except (OSError, subprocess.SubprocessError):
        return False
    return r.returncode == 0 and "Free Software Foundation" in r.stdout


_SOURCE = Path(__file__).parent / "native" / "dopri5.c"
#: this module: how the C is generated and compiled (part of the libraries' index key)
_THIS = Path(__file__)
#: why the compiled path is unavailable, once known (the notice is printed once)
_UNAVAILABLE: list[str] = []


class CompileError(RuntimeError):
    pass


def cache_dir() -> Path:
    """Where compiled closed loops are kept (``files.cache_root()`` / compiled)."""
    from ..files import cache_root
    return cache_root() / "compiled"


@lru_cache(maxsize=None)
def compiler() -> str | None:
    """The C compiler (``CC`` or gcc, cc, clang), or None."""
    for name in filter(None, (os.environ.get("CC"), "gcc", "cc", "clang")):
        if shutil.which(name):
            return name
    return None


@lru_cache(maxsize=None)
def compiler_identity(cc: str) -> str:
    """The compiler's identity in the cache key: its resolved binary, size and time (a
    ``--version`` subprocess at every process start cost ~10 ms; an upgrade replaces the
    binary, so the key changes with it)."""
    path = os.path.realpath(shutil.which(cc) or cc)
    try:
        st = os.stat(path)
    except OSError:
        return cc
    return f"{path}:{st.st_size}:{st.st_mtime_ns}"


def _kernel_source(*functions: tuple[ca.Function, str]) -> str:
    """The C of the Functions, each renamed (as one SX Function: no work arrays)."""
    def renamed(f: ca.Function, name: str) -> ca.Function:
        args = [ca.SX.sym(f.name_in(i), f.sparsity_in(i)) for i in range(f.n_in())]
        out = f(*args)
        out = list(out) if isinstance(out, (list, tuple)) else [out]
        return ca.Function(name, args, out, f.name_in(), f.name_out(), {"cse": True})
    import tempfile                   # (here: a warm start generates and compiles nothing)
    with tempfile.TemporaryDirectory() as tmp:
        cg = ca.CodeGenerator("fj_loop.c", {"with_header": False, "casadi_real": "double"})
        for f, name in functions:
            cg.add(renamed(f, name))
        cg.generate(tmp + "/")
        return (Path(tmp) / "fj_loop.c").read_text()


@dataclass(frozen=True, eq=False)
class CompiledLoop:
    """A compiled closed loop: ``integrate`` and ``outputs`` (ctypes over the library)."""

    library: Path
    nx: int
    nc: int
    ntau: int
    nmon: int

    def __post_init__(self) -> None:
        lib = ctypes.CDLL(str(self.library))
        dp, ip, lp = (ctypes.POINTER(t) for t in (ctypes.c_double, ctypes.c_int, ctypes.c_long))
        lib.fj_integrate.restype = ctypes.c_int
        lib.fj_integrate.argtypes = [dp, ctypes.c_int, dp, dp, dp, ctypes.c_int, dp,
                                     ctypes.c_int, dp, ctypes.c_double, ctypes.c_double,
                                     ctypes.c_double, ctypes.c_long, dp, dp, ip, dp, lp]
        lib.fj_rk4.restype = ctypes.c_int
        lib.fj_rk4.argtypes = [dp, dp, dp, ctypes.c_long, ctypes.c_double, ctypes.c_int, lp,
                               dp, lp]
        lib.fj_sample_peaks.restype = None
        lib.fj_sample_peaks.argtypes = [ctypes.c_int, dp, ctypes.c_int, ip, dp, dp]
        if hasattr(lib, "fj_outputs"):
            lib.fj_outputs.restype = ctypes.c_int
            lib.fj_outputs.argtypes = [ctypes.c_int, dp, dp, dp, ctypes.c_int, dp, dp, dp, dp,
                                       dp]
            lib.fj_run_figures.restype = ctypes.c_int
            lib.fj_run_figures.argtypes = [ctypes.c_int, dp, dp, dp, ctypes.c_int, dp, dp,
                                           ctypes.c_int, ip, ctypes.c_int, ip, dp, ctypes.c_int,
                                           dp, ip, ctypes.c_int, ctypes.c_int, dp, dp]
        object.__setattr__(self, "_lib", lib)

    def integrate(self, x0, segments: np.ndarray, P, t_samples, rtol: float, atol: float,
                  h_max: float = np.inf, max_steps: int = 50_000_000, y_bound=None,
                  out: np.ndarray | None = None):
        """(status, X at the samples reached, t_stop, number of right-hand sides) for the
        segment rows [a, b, c...]; ``y_bound``: |X_i| past which an accepted step stops the
        run (status 4, the offending state last; default none); ``out``: a C-contiguous
        (samples + 1, nx) array to write X into (many runs reuse one: no allocation)."""
        dp = ctypes.POINTER(ctypes.c_double)
        seg = np.ascontiguousarray(segments, dtype=float)
        a, b = np.ascontiguousarray(seg[:, 0]), np.ascontiguousarray(seg[:, 1])
        c = np.ascontiguousarray(seg[:, 2:])
        x0, P = (np.ascontiguousarray(v, dtype=float) for v in (x0, P))
        ts = np.ascontiguousarray(t_samples, dtype=float)
        X = np.empty((len(ts) + 1, self.nx)) if out is None else out
        if X.shape != (len(ts) + 1, self.nx) or not X.flags.c_contiguous:
            raise ValueError(f"out must be a C-contiguous ({len(ts) + 1}, {self.nx}) array")
        bound = np.ascontiguousarray(np.full(self.nx, np.inf) if y_bound is None else
                                     np.minimum(np.asarray(y_bound, dtype=float), 1e300))
        n_out, t_stop, n_rhs = ctypes.c_int(0), ctypes.c_double(np.nan), ctypes.c_long(0)
        rc = self._lib.fj_integrate(x0.ctypes.data_as(dp), len(seg), a.ctypes.data_as(dp),
                                    b.ctypes.data_as(dp), c.ctypes.data_as(dp), c.shape[1],
                                    P.ctypes.data_as(dp), len(ts), ts.ctypes.data_as(dp),
                                    rtol, atol, h_max if np.isfinite(h_max) else 1e300,
                                    max_steps, bound.ctypes.data_as(dp), X.ctypes.data_as(dp),
                                    ctypes.byref(n_out),
                                    ctypes.byref(t_stop), ctypes.byref(n_rhs))
        n = n_out.value
        return rc, X[:n + (1 if rc in (1, 4) else 0)], t_stop.value, n_rhs.value

    def rk4(self, x0, c, P, n_steps: int, h: float, at) -> np.ndarray:
        """The states after the steps ``at + 1`` (sorted step indices) of ``n_steps``
        fixed RK4 steps of ``h`` over one segment of parameter row ``c`` from ``x0``
        (``core.rk4.rk4_step``'s arithmetic, its order)."""
        dp, lp = ctypes.POINTER(ctypes.c_double), ctypes.POINTER(ctypes.c_long)
        x0, c, P = (np.ascontiguousarray(v, dtype=float) for v in (x0, c, P))
        at = np.ascontiguousarray(at, dtype=ctypes.c_long)
        if x0.shape != (self.nx,) or at.ndim != 1 or (len(at) and (
                at[0] < 0 or at[-1] >= n_steps or np.any(np.diff(at) < 0))):
            raise ValueError(f"rk4: x0 must have {self.nx} entries and the steps be sorted "
                             f"in [0, {n_steps})")
        X = np.empty((len(at), self.nx))
        n_rhs = ctypes.c_long(0)
        rc = self._lib.fj_rk4(x0.ctypes.data_as(dp), c.ctypes.data_as(dp),
                              P.ctypes.data_as(dp), n_steps, h, len(at), at.ctypes.data_as(lp),
                              X.ctypes.data_as(dp), ctypes.byref(n_rhs))
        if rc != 0:
            raise CompileError("the compiled closed loop's kernel failed in an RK4 step")
        return X

    def sample_peaks(self, X: np.ndarray, pairs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(max |X_i| per column, max |X_a − X_b| per pair (a, b) of ``pairs``) over the
        rows of X, in one pass in C (a NaN anywhere shows as a NaN peak)."""
        dp, ip = ctypes.POINTER(ctypes.c_double), ctypes.POINTER(ctypes.c_int)
        X = np.ascontiguousarray(X, dtype=float)
        pairs = np.ascontiguousarray(pairs, dtype=np.intc)
        peak, pair_peak = np.empty(self.nx), np.empty(max(len(pairs), 1))
        self._lib.fj_sample_peaks(len(X), X.ctypes.data_as(dp), len(pairs),
                                  pairs.ctypes.data_as(ip), peak.ctypes.data_as(dp),
                                  pair_peak.ctypes.data_as(dp))
        return peak, pair_peak[:len(pairs)]

    def outputs(self, X, S, C, P, out: tuple | None = None):
        """(tau, monitor, y_p, target) at every sample; ``out``: the four arrays to write
        them into ((n, ntau), (n, max(nmon, 1)), (n, 4), (n, 4), C-contiguous)."""
        dp = ctypes.POINTER(ctypes.c_double)
        n = len(X)
        X, S, C, P = (np.ascontiguousarray(v, dtype=float) for v in (X, S, C, P))
        if out is None:
            tau, mon = np.empty((n, self.ntau)), np.empty((n, max(self.nmon, 1)))
            y, target = np.empty((n, 4)), np.empty((n, 4))
        else:
            tau, mon, y, target = out
        rc = self._lib.fj_outputs(n, X.ctypes.data_as(dp), S.ctypes.data_as(dp),
                                  C.ctypes.data_as(dp), C.shape[1], P.ctypes.data_as(dp),
                                  tau.ctypes.data_as(dp), mon.ctypes.data_as(dp),
                                  y.ctypes.data_as(dp), target.ctypes.data_as(dp))
        if rc != 0:
            raise CompileError("the compiled outputs failed")
        return tau, mon[:, :self.nmon], y, target


class PreparedRuns:
    """Runs of one compiled loop (with outputs) along one sample grid, differing only in X(0)
    and P: the grid's arrays converted for C once, each run two C calls, the integration
    and its figures (``fj_run_figures``: the bounds checked and a sweep's figures taken in
    one pass over the samples, no output stored), with no numpy pass over the samples.

    ``rows``, ``t_samples``: ``integrate``'s segments and samples after t = 0; ``S``, ``C``:
    the local time and segment row of every sample (t = 0 first); ``desired``: the command's
    x, y there; ``y_bound``: the integrator's per-step |X_i| bounds; ``rates``, ``pairs``: the
    columns bounded by ``bounds[0]`` and the (a, b) columns whose difference is bounded by
    ``bounds[1]``; ``bounds``: (rate, torsion, tracking error, monitored gain); ``corners``:
    rows (x, y, direction x, direction y) and ``windows`` their samples' [first, stop);
    ``late``: the [first, stop) of the peak torque after the transient; ``n_params``: the
    length of P. Every size and index is checked here, once: the C reads what they say.
    ``seconds``: the time spent in the two C calls so far (integration, figures), for
    ``make bench``'s per-run budget.
    """

    def __init__(self, loop: "CompiledLoop", rows, t_samples, S, C, desired, y_bound, rates,
                 pairs, bounds, corners, windows, late, rtol: float, atol: float,
                 n_params: int) -> None:
        dp, ip = ctypes.POINTER(ctypes.c_double), ctypes.POINTER(ctypes.c_int)
        seg = np.asarray(rows, dtype=float)
        self.loop, self.n, self.n_params = loop, len(S), int(n_params)
        n, nx = self.n, loop.nx
        checks = [(seg.ndim == 2 and seg.shape[1] == 2 + loop.nc,
                   f"rows: (segments, {2 + loop.nc})"),
                  (len(t_samples) + 1 == n, "S: t = 0 and every sample of t_samples"),
                  (np.shape(C) == (n, loop.nc), f"C: ({n}, {loop.nc})"),
                  (np.shape(desired) == (n, 2), f"desired: ({n}, 2)"),
                  (np.shape(y_bound) == (nx,), f"y_bound: ({nx},)"),
                  (np.size(bounds) == 4, "bounds: 4 numbers"),
                  (np.all((np.asarray(rates) >= 0) & (np.asarray(rates) < nx)) and
                   np.all((np.asarray(pairs) >= 0) & (np.asarray(pairs) < nx)),
                   f"rates, pairs: columns in [0, {nx})"),
                  (np.size(corners) == 2 * np.size(windows) and
                   np.all((np.asarray(windows) >= 0) & (np.asarray(windows) <= n)),
                   f"corners: 4 numbers and windows 2 samples in [0, {n}] each"),
                  (len(late) == 2 and 0 <= late[0] <= late[1] <= n, f"late: in [0, {n}]")]
        for ok, what in checks:
            if not ok:
                raise ValueError(f"PreparedRuns: {what} expected")
        self._keep = [np.ascontiguousarray(v, dtype=float) for v in
                      (seg[:, 0], seg[:, 1], seg[:, 2:], t_samples, S, C, desired, y_bound,
                       bounds, np.reshape(corners, (-1, 4)))]
        self._keep += [np.ascontiguousarray(v, dtype=np.intc) for v in
                       (rates, np.reshape(pairs, (-1, 2)), np.reshape(windows, (-1, 2)))]
        a, b, c, ts, S, C, desired, y_bound, bounds, corners, rates, pairs, windows = self._keep
        self.X, self.P = np.empty((self.n, loop.nx)), np.empty(self.n_params)
        self.figures, self.monitor = np.empty(5), np.empty(max(loop.nmon, 1))
        self._counts = (ctypes.c_int(0), ctypes.c_double(np.nan), ctypes.c_long(0))
        self.seconds = [0.0, 0.0]
        ptr = (lambda v, t=dp: v.ctypes.data_as(t))
        self._integrate = (len(seg), ptr(a), ptr(b), ptr(c), c.shape[1], len(ts), ptr(ts),
                           float(rtol), float(atol), 1e300, 50_000_000, ptr(y_bound),
                           ctypes.cast(self.X.ctypes.data + self.X.strides[0], dp))
        self._x0, self._p = ptr(self.X), ptr(self.P)
        self._outputs = (self.n, ptr(self.X), ptr(S), ptr(C), C.shape[1])
        self._figure_args = (ptr(desired), len(rates), ptr(rates, ip), len(pairs),
                             ptr(pairs, ip), ptr(bounds), len(corners), ptr(corners),
                             ptr(windows, ip), int(late[0]), int(late[1]),
                             ptr(self.figures), ptr(self.monitor))

    def run(self, x0: np.ndarray, P: np.ndarray) -> bool:
        """One run from X(0) = ``x0`` with parameters ``P``: True when it stayed inside its
        bounds (its states in ``X``, its figures in ``figures`` (overshoot, RMS and largest
        error to the command, peak |τ|, peak |τ| after the transient) and its last monitor in
        ``monitor``), False when it left them (or its integration failed)."""
        lib = self.loop._lib
        if np.shape(x0) != (self.loop.nx,) or np.shape(P) != (self.n_params,):
            raise ValueError(f"x0 must have {self.loop.nx} entries and P {self.n_params}")
        self.X[0] = x0
        self.P[:] = P                           # into the buffer C reads (its pointer kept)
        p = self._p
        n_out, t_stop, n_rhs = self._counts
        (n_seg, a, b, c, nc, n_ts, ts, rtol, atol, h_max, steps, bound, X1) = self._integrate
        t0 = perf_counter()
        rc = lib.fj_integrate(self._x0, n_seg, a, b, c, nc, p, n_ts, ts,
                              rtol, atol, h_max, steps, bound, X1, ctypes.byref(n_out),
                              ctypes.byref(t_stop), ctypes.byref(n_rhs))
        t1 = perf_counter()
        self.seconds[0] += t1 - t0
        if rc != 0:
            return False
        rc = lib.fj_run_figures(*self._outputs, p, *self._figure_args)
        self.seconds[1] += perf_counter() - t1
        if rc == 3:
            raise CompileError("the compiled outputs failed")
        return rc == 0


def _build(source: str, sizes: dict, cc: str, target: Path) -> None:
    import subprocess
    import tempfile
    target.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(dir=target.parent) as tmp:
        src = Path(tmp) / "fj_loop.c"
        src.write_text(source)
        defines = [f"-D{k}={v}" for k, v in sizes.items()]
        out = Path(tmp) / target.name
        r = subprocess.run([cc, *compiler_flags(source, cc), *defines, "-o", str(out), str(src),
                            str(_SOURCE), "-lm"], capture_output=True, text=True)
        if r.returncode != 0:
            raise CompileError(f"compiling the closed loop failed: {r.stderr.strip()[:500]}")
        os.replace(out, target)                   # atomic: a reader never sees half a file


def _unavailable(why: str) -> None:
    """Record why the compiled path is off and say so once on stderr; None."""
    if not _UNAVAILABLE:
        print(f"fjmodel: {why}: simulate uses CasADi's integrators (cvodes, its RK4), "
              "slower", file=sys.stderr)
    _UNAVAILABLE[:] = [why]
    return None


def unavailable_reason() -> str:
    """Why ``compiled_loop`` last returned None ('' when it never did)."""
    return _UNAVAILABLE[0] if _UNAVAILABLE else ""


@lru_cache(maxsize=64)
def compiled_loop(cl: ClosedLoop) -> CompiledLoop | None:
    """The compiled closed loop (built, or loaded from the cache), or None without a C
    compiler (with a one-line notice, once)."""
    cc = compiler()
    if cc is None:
        return _unavailable("no C compiler found (gcc, cc, clang or $CC)")
    lay = cl.layout
    sizes = {"FJ_ODE": "fj_loop_ode", "FJ_OUTPUTS": "fj_loop_outputs", "FJ_NX": lay.size,
             "FJ_NC": lay.n_segment, "FJ_NTAU": lay.n_links, "FJ_NMON": len(lay.law.monitor)}
    library = _indexed_library(cc, cl.name, ((cl.ode, "fj_loop_ode"),
                                             (cl.outputs, "fj_loop_outputs")), sizes)
    return library and CompiledLoop(library, lay.size, lay.n_segment, lay.n_links,
                                    len(lay.law.monitor))


def _indexed_library(cc: str, name: str, functions: tuple, sizes: dict) -> Path | None:
    """``_library`` of the Functions' generated C, found without generating it when an
    earlier process did: an index file, keyed by the Functions' serialization, the CasADi
    version, the integrator's source, this module's (its generation and flags), the
    compiler and the sizes, names the library (the C's generation took ~40 ms of every
    ``fjm simulate``)."""
    h = hashlib.sha256()
    for f, fname in functions:
        h.update(f.serialize().encode() + b"\0" + fname.encode() + b"\0")
    h.update("\n".join([ca.__version__, _SOURCE.read_text(), _THIS.read_text(),
                        compiler_identity(cc), repr(sorted(sizes.items()))]).encode())
    index = cache_dir() / f"{name}-{h.hexdigest()[:24]}.index"
    try:
        library = cache_dir() / index.read_text(encoding="utf-8").strip()
        if library.is_file():
            return library
    except OSError:
        pass
    library = _library(cc, name, _kernel_source(*functions), sizes)
    if library is not None:
        try:
            from ..files import write_text
            write_text(index, library.name)
        except OSError:
            pass                          # an unwritable index costs time, never a result
    return library


def _library(cc: str, name: str, source: str, sizes: dict) -> Path | None:
    """The shared library of ``source`` with the integrator, built once into the cache
    (keyed by the source, the integrator's, the compiler and its flags), or None."""
    key = hashlib.sha256("\n".join([source, _SOURCE.read_text(), compiler_identity(cc),
                                    " ".join(compiler_flags(source, cc)),
                                    repr(sorted(sizes.items()))])
                         .encode()).hexdigest()[:24]
    library = cache_dir() / f"{name}-{key}.so"
    if not library.is_file():
        try:
            library.parent.mkdir(parents=True, exist_ok=True)
            # one build per library: a process that finds another building it waits for
            # that build (test workers, sweep workers) instead of compiling it again
            with open(library.with_suffix(".lock"), "w") as lock:
                if fcntl is not None:
                    fcntl.flock(lock, fcntl.LOCK_EX)
                if not library.is_file():
                    _build(source, sizes, cc, library)
        except OSError as err:
            return _unavailable(f"cannot write the compiled closed loop into {library.parent} "
                                f"({err.strerror or err}); set FJMODEL_CACHE to a writable "
                                "folder")
    return library


@lru_cache(maxsize=64)
def compiled_ode(ode: ca.Function, name: str, nc: int) -> CompiledLoop | None:
    """An ODE ``ode(X, s, c, P) -> Ẋ`` (s the time since its segment's start, c the
    segment's row of ``nc`` numbers) compiled with the integrator, its outputs left to
    CasADi: ``integrate`` only. None without a C compiler (with the notice, once)."""
    cc = compiler()
    if cc is None:
        return _unavailable("no C compiler found (gcc, cc, clang or $CC)")
    nx = ode.numel_in(0)
    sizes = {"FJ_ODE": "fj_loop_ode", "FJ_NX": nx, "FJ_NC": nc, "FJ_NTAU": 0, "FJ_NMON": 0}
    library = _indexed_library(cc, name, ((ode, "fj_loop_ode"),), sizes)
    return library and CompiledLoop(library, nx, nc, 0, 0)
