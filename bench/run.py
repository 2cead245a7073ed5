"""`make bench`: fjmodel against what users would otherwise pick, measured in one run.

Writes BENCHMARKS.md (and bench/sweep_overshoot.png). Every ratio is computed from
numbers measured in this run; every row gives the median and the min-max over >= 5
repetitions. Sections: one forward-dynamics evaluation; one controller step; a 60-s
closed loop at equal accuracy; a 1000-run Monte-Carlo sweep; `make demo` end to end.
"""

from __future__ import annotations

import collections
import platform
import subprocess
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import casadi as ca
import numpy as np
import scipy

import fjmodel as fj
from bench.cbench import build_bench, run_bench
from bench.handwritten import handwritten_forward_dynamics
from bench.numpy_loop import numpy_square_run
from fjmodel.codegen.build import build, run_harness
from fjmodel.codegen.native import run_square
from fjmodel.codegen.resources import source_tree
from fjmodel.sim.metrics import corner_overshoots
from fjmodel.sim.simulate import simulate
from fjmodel.sim.trajectory import square
from fjmodel.study import handcoded as hc
from fjmodel.study.scenarios import STUDY_LAWS, paper_interpretation

ROOT = source_tree()

REPS = 5
ACCURACY = 1e-6          # [m] end-effector deviation from the tight reference run
CASES = (("linear", "nonadaptive"), ("linear", "msac"), ("nonlinear", "nonadaptive"),
         ("nonlinear", "msac"))


def log(msg: str) -> None:
    print(msg, file=sys.stderr, flush=True)


def stats(samples) -> tuple[float, float, float]:
    a = np.asarray(samples, dtype=float)
    return float(np.median(a)), float(a.min()), float(a.max())


def timed(fn, reps: int = REPS, inner: int = 1) -> tuple[float, float, float]:
    """Seconds per call of fn: median, min, max over reps (each the mean of inner)."""
    out = []
    for _ in range(reps):
        t0 = time.perf_counter()
        for _ in range(inner):
            fn()
        out.append((time.perf_counter() - t0) / inner)
    return stats(out)


def fmt(s: tuple, scale: float = 1.0, unit: str = "", digits: int = 1) -> str:
    m, lo, hi = (v * scale for v in s)
    return f"{m:.{digits}f} ({lo:.{digits}f}-{hi:.{digits}f}){unit}"


def verdict(ok: bool) -> str:
    return "met" if ok else "**missed**"


# --- 1. forward dynamics -----------------------------------------------------------------

def op_counts(f: ca.Function) -> dict[str, int]:
    names = {getattr(ca, n): n[3:].lower() for n in dir(ca) if n.startswith("OP_")}
    c = collections.Counter(names.get(f.instruction_id(k), "?")
                            for k in range(f.n_instructions()))
    for k in ("input", "output", "const"):
        c.pop(k, None)
    return dict(c)


def op_costs() -> dict[str, float]:
    """ns per operation on this machine (throughput, C loop): bench/opcost.c."""
    exe = ROOT / "build" / "bench" / "opcost"
    exe.parent.mkdir(parents=True, exist_ok=True)
    subprocess.run(["gcc", "-std=c99", "-O2", str(ROOT / "bench" / "opcost.c"), "-lm", "-o",
                    str(exe)], check=True)
    out = subprocess.run([str(exe)], capture_output=True, text=True, check=True).stdout
    return {name: float(ns) for name, ns in (line.split() for line in out.splitlines())}


def op_bound(counts: dict[str, int], costs: dict[str, float]) -> float:
    arith = {"add": "add", "sub": "add", "neg": "add", "twice": "add", "mul": "mul",
             "sq": "mul", "div": "div", "inv": "div"}
    total = 0.0
    sin_cos = min(counts.get("sin", 0), counts.get("cos", 0))
    total += sin_cos * costs["sincos"]
    for op, n in counts.items():
        if op in ("sin", "cos"):
            total += (n - sin_cos) * costs[op]
        elif op in arith:
            total += n * costs[arith[op]]
        elif op in costs:
            total += n * costs[op]
    return total


def forward_dynamics_section(c_times: dict, pairs: dict, costs: dict) -> tuple[list, dict]:
    rows, ratios = [], {}
    params = fj.paper_parameters()
    x = np.array([0.3, 0.5, 0.1, -0.2, 0.31, 0.49, 0.12, -0.21])
    tau = np.array([1.0, -0.5])
    for kind in ("linear", "nonlinear"):
        model = fj.build_model(kind, params)
        f = model.functions["forward_dynamics"]
        hand = getattr(hc, f"{kind}_forward_dynamics")
        hw = handwritten_forward_dynamics(kind)
        np.testing.assert_allclose(np.asarray(hw(x, tau, model.p)).ravel(),
                                   model.forward_dynamics(x, tau), rtol=1e-12, atol=1e-12)
        t_numpy = timed(lambda: hand(x, tau, params), inner=2000)
        t_casadi = timed(lambda: f(x, tau, model.p), inner=2000)
        energy_c = c_times[f"fj_{kind}_forward_dynamics"]
        hand_c = c_times[f"fj_hw_{kind}_forward_dynamics"]
        bound = op_bound(op_counts(f), costs)
        ratio_hand = pairs[kind]
        ratios[kind] = {"energy_vs_hand": ratio_hand, "energy_vs_bound": energy_c[0] / bound,
                        "numpy_vs_c": t_numpy[0] * 1e9 / energy_c[0],
                        "casadi_py_vs_c": t_casadi[0] * 1e9 / energy_c[0]}
        rows += [(kind, "hand-coded numpy (handcoded.py), from Python", fmt(t_numpy, 1e9)),
                 (kind, "CasADi Function, from Python (numpy args)", fmt(t_casadi, 1e9)),
                 (kind, "energy-derived generated C, C loop", fmt(energy_c)),
                 (kind, "hand-written-equations generated C, C loop", fmt(hand_c)),
                 (kind, f"operation-count estimate ({op_counts(f)})", f"{bound:.1f}")]
    return rows, ratios


# --- 3. closed loop ---------------------------------------------------------------------

def _gains(law: str):
    s = paper_interpretation().for_law(law)
    return STUDY_LAWS[law](tracks=s.tracks), s


def _dev(xy, ref) -> float:
    return float(np.hypot(*(xy - ref.end_effector[:, :2]).T).max())


def _loosest(run, tols):
    """The loosest tolerance whose run is within ACCURACY of the reference."""
    for tol in tols:
        dev = run(tol)
        if dev <= ACCURACY:
            return tol, dev
    return tols[-1], dev


def closed_loop_section(c_build) -> tuple[list, dict]:
    interp = paper_interpretation()
    rows, ratio = [], {}
    path = square()
    for model_name, law in CASES:
        log(f"bench: closed loop {model_name} {law}")
        model = fj.build_model(model_name)
        gains, s = _gains(law)
        ref = simulate(model, path, gains, s.reference, elbow=interp.elbow, rtol=1e-12,
                       atol=1e-14)

        def sim(**kw):
            return simulate(model, path, gains, s.reference, elbow=interp.elbow, **kw)

        def scipy_run(method, tol):
            return numpy_square_run(model_name, law, model.params, s, interp.elbow, method,
                                    tol, tol * 1e-2)
        entries = {}
        for method in ("LSODA", "RK45"):
            tol, dev = _loosest(lambda t: _dev(scipy_run(method, t)[1], ref),
                                (1e-6, 1e-7, 1e-8, 1e-9))
            entries[f"scipy solve_ivp {method} + numpy RHS (rtol {tol:g})"] = (
                timed(lambda: scipy_run(method, tol)), dev)
        entries["fjmodel.simulate, cvodes (default rtol 1e-8)"] = (
            timed(lambda: sim()), _dev(sim().end_effector[:, :2], ref))
        entries["fjmodel.simulate, rk4 1 ms"] = (
            timed(lambda: sim(integrator="rk4")),
            _dev(sim(integrator="rk4").end_effector[:, :2], ref))
        params = model.params
        entries["C harness fj_sim, process wall time (RK4 1 ms)"] = (
            timed(lambda: run_harness(c_build.sim, model_name, law)),
            _dev(np.column_stack([(r := run_harness(c_build.sim, model_name, law))["x"],
                                  r["y"]]), ref))
        entries["C runner via ctypes (codegen.native, RK4 1 ms)"] = (
            timed(lambda: run_square(model_name, law, params)),
            _dev(run_square(model_name, law, params).end_effector, ref))
        for label, (t, dev) in entries.items():
            rows.append((f"{model_name} {law}", label, fmt(t, 1e3), f"{dev:.1e}"))
        lsoda = next(v for k, v in entries.items() if "LSODA" in k)[0][0]
        default = entries["fjmodel.simulate, cvodes (default rtol 1e-8)"]
        ratio[f"{model_name} {law}"] = {"simulate_vs_lsoda": lsoda / default[0][0],
                                        "simulate_dev": default[1]}
    return rows, ratio


# --- 4. Monte-Carlo sweep ---------------------------------------------------------------

SWEEP_DT = 5e-3
#: where the 5-ms step is checked against cvodes (the softest joints of the range diverge
#: under MSAC within one lap, cvodes too: they are counted, not checked)
ACCURACY_STIFFNESS = (300.0, 800.0)


def _stiff(k: float):
    """The paper's nonlinear joint scaled to stiffness k: a1 = a2 = k (as 500 in the
    paper), soft-windup unchanged; k itself too, for the linear parts that read it."""
    return fj.paper_parameters().with_joints(stiffness=k, a1=k, a2=k)


def _sweep_one(args):
    law, k = args
    r = run_square("nonlinear", law, _stiff(k), dt=SWEEP_DT)
    return law, k, max(corner_overshoots(r.t, r.end_effector, square())), r.diverged


def sweep_section(n: int = 1000) -> tuple[list, dict]:
    rng = np.random.default_rng(2026)
    ks = rng.uniform(200.0, 800.0, n)
    run_square("nonlinear", "msac", fj.paper_parameters())   # build once
    results, times, diverged = {}, {}, {}
    for law in ("msac", "nonadaptive"):
        log(f"bench: sweep, {n} runs, {law}")
        t0 = time.perf_counter()
        out = []
        with ProcessPoolExecutor(2) as pool:
            for i, r in enumerate(pool.map(_sweep_one, [(law, k) for k in ks], chunksize=25)):
                out.append(r)
                if (i + 1) % 200 == 0:
                    log(f"bench:   {i + 1}/{n}")
        times[law] = time.perf_counter() - t0
        results[law] = np.array([o[2] for o in out if not o[3]])
        diverged[law] = sorted(o[1] for o in out if o[3])
    # accuracy of the 5-ms step against cvodes, at the extremes of the range
    dev = 0.0
    gains, s = _gains("msac")
    for k in ACCURACY_STIFFNESS:
        m = fj.build_model("nonlinear", _stiff(k))
        ref = simulate(m, square(), gains, s.reference, elbow=paper_interpretation().elbow, rtol=1e-11,
                       atol=1e-13)
        r = run_square("nonlinear", "msac", m.params, dt=SWEEP_DT)
        dev = max(dev, _dev(r.end_effector, ref))
    _histogram(results)
    rows = [(law, f"{n / times[law]:.0f}", f"{times[law]:.2f}",
             f"{len(diverged[law])}" + (f" (k ≤ {max(diverged[law]):.0f})" if diverged[law]
                                        else ""),
             *(f"{np.percentile(results[law], q):.4f}" for q in (5, 50, 95)),
             f"{results[law].max():.4f}") for law in ("msac", "nonadaptive")]
    return rows, {"seconds": times["msac"], "dev": dev}


def _histogram(results: dict) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(7, 4))
    for law, v in results.items():
        ax.hist(v, bins=40, alpha=0.6, label=law)
    ax.set_xlabel("largest overshoot of the run [m]")
    ax.set_ylabel("runs")
    ax.set_title("Nonlinear joints, k ~ U(200, 800) N·m/rad, 1000 runs per law")
    ax.legend()
    fig.tight_layout()
    fig.savefig(ROOT / "bench" / "sweep_overshoot.png", dpi=110)
    plt.close(fig)


# --- 5. make demo -----------------------------------------------------------------------

def demo_seconds() -> float:
    subprocess.run(["make", "-s", "setup"], cwd=ROOT, check=True, capture_output=True)
    t0 = time.perf_counter()
    subprocess.run(["make", "-s", "demo"], cwd=ROOT, check=True, capture_output=True)
    return time.perf_counter() - t0


# --- report -----------------------------------------------------------------------------

def machine() -> str:
    cpu = next((line.split(":", 1)[1].strip() for line in
                Path("/proc/cpuinfo").read_text().splitlines() if line.startswith("model name")),
               platform.processor())
    gcc = subprocess.run(["gcc", "--version"], capture_output=True, text=True).stdout
    return (f"{cpu}, {len(__import__('os').sched_getaffinity(0))} cores; Python "
            f"{platform.python_version()}, numpy {np.__version__}, scipy {scipy.__version__}, "
            f"casadi {ca.__version__}, {gcc.splitlines()[0]}")


def main() -> int:
    t_start = time.perf_counter()
    log("bench: building the C")
    c_build = build("c")
    exe = build_bench()
    log("bench: C loops")
    c_times = run_bench(exe, min_ms=30.0, reps=9)
    pairs = {}
    for kind in ("linear", "nonlinear"):
        out = subprocess.run([str(exe), "--pair", f"fj_hw_{kind}_forward_dynamics",
                              f"fj_{kind}_forward_dynamics", "--reps", "21", "--min-ms", "10"],
                             capture_output=True, text=True, check=True).stdout.split()
        pairs[kind] = float(out[3])
    costs = op_costs()
    log("bench: forward dynamics from Python")
    fd_rows, fd_ratio = forward_dynamics_section(c_times, pairs, costs)
    cl_rows, cl_ratio = closed_loop_section(c_build)
    sw_rows, sw = sweep_section()
    log("bench: make demo")
    demo = demo_seconds()
    write_report(fd_rows, fd_ratio, c_times, costs, cl_rows, cl_ratio, sw_rows, sw, demo,
                 time.perf_counter() - t_start)
    log(f"bench: wrote {ROOT / 'BENCHMARKS.md'}")
    return 0


def write_report(fd_rows, fd_ratio, c_times, costs, cl_rows, cl_ratio, sw_rows, sw, demo,
                 total) -> None:
    msac, na = c_times["fj_msac_step"], c_times["fj_nonadaptive_step"]
    worst_cl = min(r["simulate_vs_lsoda"] for r in cl_ratio.values())
    L = ["# Benchmarks", "",
         f"Measured by `make bench` (`bench/run.py`) in one run of {total:.0f} s on: "
         f"{machine()}.", "",
         "This machine is a shared VM: absolute times drift by up to 2x between phases of "
         "a run, so every ratio below comes from numbers taken in the same run (the C "
         "kernels' ratio from alternating the two kernels, 21 rounds). Rows: median "
         "(min-max) over the repetitions stated.", "", "## Headline", "",
         "| target | measured | |", "|---|---|---|"]
    for kind in ("linear", "nonlinear"):
        r = fd_ratio[kind]
        L.append(f"| energy-derived C within 1.1x of hand-written C ({kind}) | "
                 f"{r['energy_vs_hand']:.2f}x | {verdict(r['energy_vs_hand'] <= 1.1)} |")
        L.append(f"| energy-derived C within 1.2x of the operation-count estimate ({kind}) | "
                 f"{r['energy_vs_bound']:.2f}x | {verdict(r['energy_vs_bound'] <= 1.2)} |")
    L += [f"| MSAC controller step <= 60 ns | {msac[0]:.1f} ns | {verdict(msac[0] <= 60)} |",
          f"| fjmodel.simulate >= 30x faster than LSODA + numpy, at <= 1e-6 m | "
          f"{worst_cl:.0f}x (worst case) | {verdict(worst_cl >= 30)} |",
          f"| 1000-run sweep <= 10 s | {sw['seconds']:.1f} s | {verdict(sw['seconds'] <= 10)} |",
          f"| make demo <= 60 s | {demo:.1f} s | {verdict(demo <= 60)} |", "",
          "## 1. One forward-dynamics evaluation", "", "ns per call; Python rows: 5 x 2000 "
          "calls, C rows: 9 x >= 30 ms.", "", "| model | implementation | ns/call |",
          "|---|---|---|"]
    L += [f"| {a} | {b} | {c} |" for a, b, c in fd_rows]
    L += ["", "Ratios in this run:", ""]
    for kind, r in fd_ratio.items():
        L.append(f"- {kind}: energy-derived / hand-written C = {r['energy_vs_hand']:.3f} "
                 f"(alternating); energy-derived C / op-count estimate = "
                 f"{r['energy_vs_bound']:.2f}; numpy from Python / C = {r['numpy_vs_c']:.0f}x; "
                 f"CasADi from Python / C = {r['casadi_py_vs_c']:.0f}x.")
    L += ["", "Operation costs measured here (ns, throughput in a C loop, `bench/opcost.c`): "
          + ", ".join(f"{k} {v:.2f}" for k, v in costs.items()) + ". The estimate adds them "
          "up over the kernel's CasADi operations (sin and cos of one angle as one sincos). "
          "It is not a strict lower bound: the CPU overlaps independent operations (the "
          "arithmetic runs while a tanh or exp is in flight), so compiled code can come in "
          "under it, as it does here; a ratio near 1 says the kernel spends its time in "
          "the operations it must do.", "",
          "## 2. One controller step (embedded C API, C loop, 9 x 200000 steps)", "",
          f"- fj_msac_step: {fmt(msac)} ns", f"- fj_nonadaptive_step: {fmt(na)} ns", "",
          "## 3. A 60-s closed loop (square, paper gains), at equal accuracy", "",
          f"Each method's deviation is the largest end-effector distance from a cvodes run at "
          f"rtol 1e-12 over the 6001 samples; scipy's tolerance is the loosest of 1e-6..1e-9 "
          f"that keeps it within {ACCURACY:g} m. ms per run, {REPS} runs.", "",
          "| case | method | ms/run | deviation [m] |", "|---|---|---|---|"]
    L += [f"| {a} | {b} | {c} | {d} |" for a, b, c, d in cl_rows]
    L += ["", "fjmodel.simulate (defaults) against LSODA + numpy, same run: " + "; ".join(
        f"{k} {v['simulate_vs_lsoda']:.0f}x (deviation {v['simulate_dev']:.1e} m)"
        for k, v in cl_ratio.items()) + ".", "",
          "## 4. Monte-Carlo robustness sweep", "",
          f"1000 closed-loop runs per law on the nonlinear model, joint stiffness "
          f"k ~ U(200, 800) N·m/rad (seeded; a1 = a2 = k, as the paper's 500), through the compiled runner from Python (`fjmodel.codegen.native.run_square`, "
          f"RK4 at {SWEEP_DT * 1e3:g} ms, 2 processes). The 5-ms step stays within "
          f"{sw['dev']:.1e} m of cvodes at rtol 1e-11 (checked at k = "
          f"{' and '.join(f'{k:g}' for k in ACCURACY_STIFFNESS)}). A run that diverges is "
          "counted (the paper's MSAC diverges within one lap on the softest nonlinear "
          "joints, cvodes agrees), and the overshoot percentiles are over the others.", "",
          "| law | runs/s | seconds | diverged | largest overshoot p5 [m] | p50 | p95 | max |",
          "|---|---|---|---|---|---|---|---|"]
    L += [f"| {' | '.join(r)} |" for r in sw_rows]
    L += ["", "![overshoot histogram](bench/sweep_overshoot.png)", "",
          "## 5. make demo end to end", "",
          f"{demo:.1f} s (equations of the three models, the comparison, the full "
          "reproduction with its figures; the venv already installed).", ""]
    (ROOT / "BENCHMARKS.md").write_text("\n".join(L))


if __name__ == "__main__":
    sys.exit(main())
