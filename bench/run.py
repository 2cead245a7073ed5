"""`make bench`: fjmodel against what users would otherwise pick, measured in one run.

Writes BENCHMARKS.md (and bench/sweep_overshoot.png). Every ratio is computed from
numbers measured in this run; every row gives the median and the min-max over >= 5
repetitions. Sections: one forward-dynamics evaluation; one controller step; a 60-s
closed loop at equal accuracy; a 1000-run Monte-Carlo sweep; `make demo` end to end.
"""

from __future__ import annotations

import collections
import os
import platform
import subprocess
import sys
import time
from pathlib import Path

import casadi as ca
import numpy as np
import scipy

import fjmodel as fj
from bench.cbench import build_bench, run_bench
from bench.handwritten import handwritten_forward_dynamics
from bench.numpy_loop import numpy_square_run
from fjmodel.codegen.build import build, run_harness
from fjmodel.control.presets import PAPER_NONLINEAR_COUPLING
from fjmodel.codegen.native import run_square
from fjmodel.codegen.resources import source_tree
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


def machine_scaling(rounds: int = 5) -> dict:
    """The machine's own 1 -> 2 core scaling for compute like the sweep's, in this run:
    ``bench/spin.c`` (a fixed sincos loop) alone, then two copies at once, alternating.
    ``ceiling`` = t_alone · (1/t_a + 1/t_b): the two cores' throughput over one's, what a
    sweep balancing its batches across the two could reach at best (a shared VM's two
    vCPUs need not be equal: one copy of a pair may run 1.6x slower than the other)."""
    import random
    exe = ROOT / "build" / "bench" / "spin"
    exe.parent.mkdir(parents=True, exist_ok=True)
    subprocess.run(["gcc", "-std=c99", "-O2", str(ROOT / "bench" / "spin.c"), "-lm", "-o",
                    str(exe)], check=True)

    def timed(copies: int) -> list[float]:
        t0 = time.perf_counter()
        procs = [subprocess.Popen([str(exe), "0.1"], stdout=subprocess.DEVNULL)
                 for _ in range(copies)]
        ends = []
        for p in procs:
            p.wait()
            ends.append(time.perf_counter() - t0)
        return ends

    ceilings, alone, pairs = [], [], []
    for _ in range(rounds):
        order = [1, 2]
        random.shuffle(order)
        got = {n: timed(n) for n in order}
        (a,), (b, c) = got[1], got[2]
        alone.append(a)
        pairs.append((b, c))
        ceilings.append(a * (1 / b + 1 / c))
    return {"ceiling": float(np.median(ceilings)), "ceilings": ceilings, "alone": alone,
            "pairs": pairs}


def machine_line(m: dict) -> str:
    return ("a fixed sincos loop, bench/spin.c, alone " +
            ", ".join(f"{a:.2f}" for a in m["alone"]) + " s and two at once " +
            ", ".join(f"{b:.2f}/{c:.2f}" for b, c in m["pairs"]) +
            " s; the ceiling t_alone·(1/t_a + 1/t_b), median of the rounds")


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


def paper_model(kind: str, params=None):
    """The paper's model: its rotor coupling for the nonlinear joint (the exported kernels',
    the hand-written ones' and the C harness's), not the energy-consistent default."""
    return fj.build_model(kind, params, rotor_coupling=None if kind == "linear" else
                          PAPER_NONLINEAR_COUPLING)


def forward_dynamics_section(c_times: dict, pairs: dict, costs: dict) -> tuple[list, dict]:
    rows, ratios = [], {}
    params = fj.paper_parameters()
    x = np.array([0.3, 0.5, 0.1, -0.2, 0.31, 0.49, 0.12, -0.21])
    tau = np.array([1.0, -0.5])
    for kind in ("linear", "nonlinear"):
        # the paper's coupling (the exported kernels' and the hand-written ones')
        model = paper_model(kind, params)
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
        model = paper_model(model_name)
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
        entries["fjmodel.simulate, compiled (the default, rtol 1e-8), warm"] = (
            timed(lambda: sim(), reps=9), _dev(sim().end_effector[:, :2], ref))
        # the same rule as scipy's: the loosest tolerance within ACCURACY of the reference
        loose, _ = _loosest(lambda t: _dev(sim(rtol=t, atol=t * 1e-2).end_effector[:, :2], ref),
                            (1e-6, 1e-7, 1e-8))
        entries[f"fjmodel.simulate, compiled (rtol {loose:g}), warm"] = (
            timed(lambda: sim(rtol=loose, atol=loose * 1e-2), reps=9),
            _dev(sim(rtol=loose, atol=loose * 1e-2).end_effector[:, :2], ref))
        entries["fjmodel.simulate, cvodes (rtol 1e-8)"] = (
            timed(lambda: sim(integrator="cvodes")),
            _dev(sim(integrator="cvodes").end_effector[:, :2], ref))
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
        default = entries["fjmodel.simulate, compiled (the default, rtol 1e-8), warm"]
        equal = entries[f"fjmodel.simulate, compiled (rtol {loose:g}), warm"]
        cvodes = entries["fjmodel.simulate, cvodes (rtol 1e-8)"]
        ratio[f"{model_name} {law}"] = {"simulate_vs_lsoda": lsoda / default[0][0],
                                        "simulate_dev": default[1],
                                        "simulate_ms": default[0][0] * 1e3,
                                        "equal_ms": equal[0][0] * 1e3, "equal_dev": equal[1],
                                        "equal_rtol": loose,
                                        "equal_vs_lsoda": lsoda / equal[0][0],
                                        "cvodes_vs_compiled": cvodes[0][0] / default[0][0]}
    ratio["cold_s"] = _cold_compile()
    ratio["process_s"] = timed(lambda: subprocess.run(
        [str(ROOT / ".venv" / "bin" / "fjm"), "simulate", "--model", "nonlinear",
         "--controller", "msac"], check=True, capture_output=True))
    return rows, ratio


def _cold_compile() -> float:
    """The first simulate of a closed loop with an empty cache: generate + compile + load."""
    import os
    import tempfile

    from fjmodel.sim import compiled
    old = os.environ.get("FJMODEL_CACHE")
    with tempfile.TemporaryDirectory() as tmp:
        os.environ["FJMODEL_CACHE"] = tmp
        compiled.compiled_loop.cache_clear()
        model = paper_model("nonlinear")
        gains, s = _gains("msac")
        t0 = time.perf_counter()
        simulate(model, square(), gains, s.reference)
        seconds = time.perf_counter() - t0
    if old is None:
        del os.environ["FJMODEL_CACHE"]
    else:
        os.environ["FJMODEL_CACHE"] = old
    compiled.compiled_loop.cache_clear()
    return seconds


# --- 4. Monte-Carlo sweep on Dask ---------------------------------------------------------

SWEEP_RUNS, BIG_SWEEP_RUNS = 1000, 100_000
#: the sweep's stiffness range and where its accuracy is checked against cvodes
SWEEP_K = (200.0, 800.0)
#: the 2-s sweep target's reference: cf556fb's make bench, 1000 runs in 5.4 s on that day's
#: machine. With BENCH_BASELINE naming a checkout of it (its own .venv), the sweep is also
#: timed against it in alternating processes (bench.trees), and the target read as the ratio
#: 2 / 5.4 of its time in the same run: this VM's speed drifts 2x and more between days.
SWEEP_REFERENCE, SWEEP_REFERENCE_S, SWEEP_TARGET_S = "cf556fb", 5.4, 2.0
#: the sweep's tolerances: the loosest within 1e-6 m of cvodes at rtol 1e-11 over SWEEP_K
RTOL, ATOL = 1e-6, 1e-8


def _sweep_spec(law: str, runs: int, seed: int = 2026):
    from fjmodel.sim.sweep import Distribution, SweepSpec
    return SweepSpec(runs=runs, seed=seed, model="linear", controller=law, rtol=RTOL, atol=ATOL,
                     vary={"joints.stiffness": Distribution("uniform", SWEEP_K)})


def _rss(client) -> list[float]:
    import psutil
    return sorted(v / 2**20 for v in client.run(lambda: psutil.Process().memory_info().rss)
                  .values())


def _timed_sweep(spec, client) -> tuple[float, object]:
    import tempfile

    from fjmodel.sim.sweep import read_results, sweep
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        sweep(spec, tmp, client=client, progress=False, figure=False)
        seconds = time.perf_counter() - t0
        return seconds, read_results(tmp)


def _per_run_budget(batches: int = 4) -> dict:
    """One process, one core: ms per run of the sweep's batched path (``run_batch``, in
    the batches of the 1000-run sweep), and of its two C calls (the integration; the bounds
    and figures) timed inside the same runs (``PreparedRuns.seconds``), so the three come
    from one stretch of the machine's time: the rest is Python."""
    from fjmodel.sim.sweep import _runner, batch_size_for, run_batch
    size = batch_size_for(SWEEP_RUNS)
    runs = batches * size
    spec = _sweep_spec("msac", SWEEP_RUNS)
    run_batch(spec, 0, size)                                # warm: derive, compile, load
    spent = _runner(spec).runs.seconds
    before = list(spent)
    t0 = time.perf_counter()
    for b in range(batches):
        run_batch(spec, b, size)
    total = (time.perf_counter() - t0) / runs
    integrate, outputs = ((s - s0) / runs for s, s0 in zip(spent, before))
    return {"total_ms": total * 1e3, "integrate_ms": integrate * 1e3,
            "outputs_ms": outputs * 1e3, "python_ms": (total - integrate - outputs) * 1e3}


def budget_line(b: dict) -> str:
    return (f"{b['total_ms']:.2f} ms: compiled integration {b['integrate_ms']:.2f} ms, "
            f"compiled bounds and figures {b['outputs_ms']:.2f} ms, Python "
            f"{b['python_ms']:.2f} ms (the draw, the arm's model, X(0), the law's checks, "
            "the row)")


def sweep_section() -> tuple[list, dict]:
    from distributed import Client, LocalCluster

    log("bench: sweep, the per-run budget (one process)")
    budget = _per_run_budget()
    log("bench: the machine's own 1 -> 2 core scaling (bench/spin.c)")
    machine = machine_scaling()
    out = {}
    for workers in (1, 2):
        t0 = time.perf_counter()
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                               dashboard_address=":0")
        client = Client(cluster)
        out[f"startup_{workers}"] = time.perf_counter() - t0
        _timed_sweep(_sweep_spec("msac", 60, seed=1), client)        # warm: derive, load
        for law in ("msac", "nonadaptive") if workers == 2 else ("msac",):
            log(f"bench: sweep, {SWEEP_RUNS} runs, {law}, {workers} worker(s)")
            seconds, table = _timed_sweep(_sweep_spec(law, SWEEP_RUNS), client)
            out[f"{law}_{workers}"] = (seconds, table)
        if workers == 2:
            log(f"bench: sweep, {BIG_SWEEP_RUNS} runs, 2 workers")
            rss0 = _rss(client)
            seconds, table = _timed_sweep(_sweep_spec("msac", BIG_SWEEP_RUNS, seed=7), client)
            out["big"] = (seconds, table.num_rows, rss0, _rss(client))
        client.close()
        cluster.close()
    # accuracy of the sweep's runs (compiled, RTOL) against cvodes at rtol 1e-11
    dev = 0.0
    gains, s = _gains("msac")
    for k in SWEEP_K:
        m = fj.build_model("linear", fj.paper_parameters().with_joints(stiffness=k))
        kw = dict(elbow=paper_interpretation().elbow)
        ref = simulate(m, square(), gains, s.reference, rtol=1e-11, atol=1e-13,
                       integrator="cvodes", **kw)
        r = simulate(m, square(), gains, s.reference, rtol=RTOL, atol=ATOL, **kw)
        dev = max(dev, _dev(r.end_effector[:, :2], ref))
    against = None
    if os.environ.get("BENCH_BASELINE"):
        from bench.trees import compare
        log(f"bench: sweep against {os.environ['BENCH_BASELINE']} (alternating processes)")
        against = compare(Path(os.environ["BENCH_BASELINE"]), ROOT)
    results = {law: out[f"{law}_2"][1] for law in ("msac", "nonadaptive")}
    _histogram({law: _ok_column(t, "overshoot_max_m") for law, t in results.items()})
    rows = []
    for law, t in results.items():
        seconds = out[f"{law}_2"][0]
        v = _ok_column(t, "overshoot_max_m")
        status = t.column("status").to_pylist()
        ks = [k for k, st in zip(t.column("vary:joints.stiffness").to_pylist(), status)
              if st == "diverged"]
        rows.append((law, f"{SWEEP_RUNS / seconds:.0f}", f"{seconds:.2f}",
                     f"{len(ks)}" + (f" (k ≤ {max(ks):.0f})" if ks else ""),
                     *(f"{np.percentile(v, q):.4f}" for q in (5, 50, 95)), f"{v.max():.4f}"))
    big_s, big_n, rss0, rss1 = out["big"]
    return rows, {"seconds": out["msac_2"][0], "seconds_1": out["msac_1"][0],
                  "scaling": out["msac_1"][0] / out["msac_2"][0], "dev": dev,
                  "startup": out["startup_2"], "big_seconds": big_s, "big_runs": big_n,
                  "per_worker": big_n / big_s / 2, "rss_before": rss0, "rss_after": rss1,
                  "budget": budget, "against": against, "machine": machine}


def _against_row(a: dict | None) -> list[str]:
    """The headline row of the sweep against an older tree timed in the same run (none
    without BENCH_BASELINE); a verdict against cf556fb only, the target's reference."""
    if a is None:
        return []
    ref = a["old_commit"].startswith(SWEEP_REFERENCE)
    limit = SWEEP_TARGET_S / SWEEP_REFERENCE_S
    what = (f"<= {limit:.2f}x {SWEEP_REFERENCE}'s in the same run ({SWEEP_TARGET_S:g} s of its "
            f"{SWEEP_REFERENCE_S:g} s)" if ref else f"against {a['old_commit'] or 'the baseline'}"
            " in the same run")
    return [f"| 1000-run sweep {what} | {a['ratio']:.2f}x "
            f"({', '.join(f'{r:.2f}' for r in a['ratios'])}) | "
            f"{verdict(a['ratio'] <= limit) if ref else '-'} |"]


def _against_text(a: dict | None) -> list[str]:
    if a is None:
        return []
    return [f"Against {a['old_commit'] or 'the baseline'} (BENCH_BASELINE), the same 1000-run "
            f"MSAC sweep on 2 workers timed by `bench.trees` in alternating processes, "
            f"{len(a['ratios'])} rounds of three sweeps each (medians): "
            f"{', '.join(f'{v:.2f}' for v in a['old'])} s at its rtol {a['old_tol'][0]:g} "
            f"against {', '.join(f'{v:.2f}' for v in a['new'])} s at rtol "
            f"{a['new_tol'][0]:g} here; ratio {a['ratio']:.2f}.", ""]


def _ok_column(table, name: str) -> np.ndarray:
    v = np.asarray(table.column(name).to_pylist(), dtype=float)
    return v[np.isfinite(v)]


def _histogram(results: dict) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(7, 4))
    for law, v in results.items():
        ax.hist(v, bins=40, alpha=0.6, label=law)
    ax.set_xlabel("largest overshoot of the run [m]")
    ax.set_ylabel("runs")
    ax.set_title(f"Linear joints, k ~ U(200, 800) N·m/rad, {SWEEP_RUNS} runs per law "
                 "(fjm sweep)")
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
    if os.environ.get("BENCH_BASELINE"):          # refused now, not after the sweeps
        from bench.trees import checkout
        checkout(os.environ["BENCH_BASELINE"])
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
    cases = {k: v for k, v in cl_ratio.items() if isinstance(v, dict)}
    worst_cl = min(r["simulate_vs_lsoda"] for r in cases.values())
    nl = cases["nonlinear msac"]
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
          f"| fjmodel.simulate >= 60x faster than LSODA + numpy, at <= 1e-6 m | "
          f"{worst_cl:.0f}x (worst case) | {verdict(worst_cl >= 60)} |",
          f"| 60-s nonlinear adaptive run through simulate, warm, <= 5 ms, <= 1e-6 m | "
          f"{nl['equal_ms']:.1f} ms at rtol {nl['equal_rtol']:g} (deviation "
          f"{nl['equal_dev']:.1e} m; {nl['simulate_ms']:.1f} ms at the default 1e-8) | "
          f"{verdict(nl['equal_ms'] <= 5 and nl['equal_dev'] <= 1e-6)} |",
          f"| `fjm simulate` as a process, warm cache, <= 0.5 s | "
          f"{cl_ratio['process_s'][0]:.2f} s | {verdict(cl_ratio['process_s'][0] <= 0.5)} |",
          f"| 1000-run sweep <= 2 s on two cores (Dask, warm cluster) | {sw['seconds']:.1f} s | "
          f"{verdict(sw['seconds'] <= SWEEP_TARGET_S)} |", *_against_row(sw["against"]),
          f"| sweep's Python per run <= 0.3 ms (one core) | {sw['budget']['python_ms']:.2f} ms "
          f"(of {sw['budget']['total_ms']:.2f} ms per run; the compiled integration "
          f"{sw['budget']['integrate_ms']:.2f} ms) | "
          f"{verdict(sw['budget']['python_ms'] <= 0.3)} |",
          f"| sweep scaling 1 -> 2 workers >= 1.8x | {sw['scaling']:.2f}x (the machine's own "
          f"in this run: {sw['machine']['ceiling']:.2f}x, `bench/spin.c` alone and two at "
          "once) | "
          f"{verdict(sw['scaling'] >= 1.8)} |",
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
    L += ["", "fjmodel.simulate (defaults: the compiled closed loop, warm cache) against "
          "LSODA + numpy, same run: " + "; ".join(
              f"{k} {v['simulate_vs_lsoda']:.0f}x (deviation {v['simulate_dev']:.1e} m; "
              f"{v['equal_vs_lsoda']:.0f}x at rtol {v['equal_rtol']:g}; "
              f"{v['cvodes_vs_compiled']:.1f}x faster than simulate over cvodes)"
              for k, v in cases.items()) + ".", "",
          f"The first call of a closed loop with an empty cache (generate the C, compile with "
          f"gcc -O2, load): {cl_ratio['cold_s']:.2f} s, once per model, law, reading and "
          f"path degree; later processes load the cached library. `fjm simulate --model "
          f"nonlinear --controller msac` as a whole process (Python start, imports, the "
          f"model's derivation, the run, the printout), warm cache: "
          f"{fmt(cl_ratio['process_s'], 1, ' s', 2)}.", "",
          "## 4. Monte-Carlo robustness sweep (`fjm sweep`, Dask)", "",
          f"{SWEEP_RUNS} closed-loop runs per law on the linear model, joint stiffness "
          f"k ~ U(200, 800) N·m/rad (the paper's 500 ± 60 %, seeded per run), through "
          f"`fjmodel.sweep` on a Dask LocalCluster of 2 worker processes (started in "
          f"{sw['startup']:.1f} s, warmed by one small sweep: not in the times), results "
          f"streamed to Parquet. The runs go through `sim.batch.RunBatch` (the loop compiled "
          f"and the path prepared once per worker, each run one compiled integration and "
          f"one compiled pass over its samples that checks the bounds and takes the "
          f"figures; a draw alone gives the same row bit for bit) at rtol {RTOL:g}, the "
          f"loosest within 1e-6 m: "
          f"{sw['dev']:.1e} m from cvodes at rtol 1e-11 (checked at k = 200 and 800). "
          f"Per run on one core ({budget_line(sw['budget'])}). One worker: "
          f"{sw['seconds_1']:.2f} s for the same {SWEEP_RUNS} "
          f"runs, so two workers scale {sw['scaling']:.2f}x; the machine itself scaled "
          f"{sw['machine']['ceiling']:.2f}x in this run ({machine_line(sw['machine'])}). "
          f"{sw['big_runs']:,} runs: "
          f"{sw['big_seconds']:.0f} s, {sw['per_worker']:.0f} runs/s per worker; worker "
          f"memory {', '.join(f'{v:.0f}' for v in sw['rss_before'])} MiB before it and "
          f"{', '.join(f'{v:.0f}' for v in sw['rss_after'])} MiB after (the rows go to "
          "disk as each batch ends, nothing accumulates). A run that diverges is a row "
          "(counted here), and the overshoot percentiles are over the others.", "",
          *_against_text(sw["against"]),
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
