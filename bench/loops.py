"""Fast loops in `make bench`: what a diverging run costs beside a normal one, and how fast
`fjm` starts as a process beside `python -c "import casadi, numpy"`; writes
BENCHMARKS-loops.md. (The 1000-run sweep, its per-run budget and its scaling are in
BENCHMARKS.md, section 4.)

    python -m bench.loops
"""

from __future__ import annotations

import platform
import statistics
import subprocess
import sys
import time
from pathlib import Path

import fjmodel as fj
from fjmodel.sim.diverged import SimulationDiverged

ROOT = Path(__file__).resolve().parents[1]
BIN = Path(sys.executable).parent


def _median_ms(fn, reps: int = 21) -> float:
    fn()                                              # warm: derived, compiled, loaded
    times = []
    for _ in range(reps):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return statistics.median(times) * 1e3


def divergence_rows() -> list[tuple[str, float, str]]:
    """(run, ms, where it stopped) for a normal 60-s MSAC run and two that diverge."""
    m = fj.build_model("linear")
    path = fj.square()
    rows = []

    def normal():
        fj.simulate(m, path, fj.MsacSettings())
    rows.append(("paper's MSAC run, 60 s", _median_ms(normal), "runs to 60 s"))
    for kd, label in ((1e4, "K_d = 1e4 (joint vibration)"), (30.0, "K_d = 30 (beyond the "
                                                                    "stable band)")):
        stopped = []

        def bad():
            try:
                fj.simulate(m, path, fj.NonadaptiveSettings(kd=kd))
            except SimulationDiverged as err:
                stopped[:] = [err.t]
        ms = _median_ms(bad)
        rows.append((f"nonadaptive, {label}", ms, f"stopped at t = {stopped[0]:.4f} s"))
    return rows


def start_times(reps: int = 15) -> dict[str, tuple[float, float]]:
    """Each process's median wall time [s] and the median over the repetitions of its time
    divided by the baseline's in the same repetition (paired: this VM's speed drifts by
    tens of percent within a minute, so a ratio of two medians taken at different moments
    can move by as much as the target). The order of the three runs is shuffled in each
    repetition (seeded), so neither one always meets the machine in the same state."""
    import random
    base = 'python -c "import casadi, numpy"'
    commands = {
        base: [sys.executable, "-c", "import casadi, numpy"],
        "fjm --version": [str(BIN / "fjm"), "--version"],
        "fjm simulate (the paper's MSAC run)": [str(BIN / "fjm"), "simulate", "--model",
                                                "linear", "--controller", "msac"],
    }
    for cmd in commands.values():                     # warm: the page cache, the .pyc files
        subprocess.run(cmd, check=True, capture_output=True)
    rng = random.Random(0)
    times: dict[str, list[float]] = {k: [] for k in commands}
    for _ in range(reps):
        order = list(commands)
        rng.shuffle(order)
        for name in order:
            t = time.perf_counter()
            subprocess.run(commands[name], check=True, capture_output=True)
            times[name].append(time.perf_counter() - t)
    return {k: (statistics.median(v),
                statistics.median(a / b for a, b in zip(v, times[base])))
            for k, v in times.items()}


def main() -> int:
    rows = divergence_rows()
    starts = start_times()
    L = ["# Benchmarks: fast loops", "",
         f"Measured by `python -m bench.loops` (part of `make bench`) on {platform.machine()}, "
         f"Python {platform.python_version()}; one run, a shared machine (ratios from the "
         "same run).", "", "## A run that diverges stops inside the integrator", "",
         "The compiled closed loop checks the divergence bounds at every accepted step and "
         "returns with the time and the state; `simulate` raises `SimulationDiverged` from "
         "there. Median of 21 warm runs.", "", "| run | ms | |", "|---|---|---|"]
    L += [f"| {name} | {ms:.2f} | {where} |" for name, ms, where in rows]
    L += ["", "## Process start", "",
          "Median wall time of 15 runs of each process, the three interleaved in a shuffled "
          "order; the ratio is the median over the 15 rounds of each process's time over "
          "`python -c \"import casadi, numpy\"`'s in the same round.", "",
          "| process | s | × `import casadi, numpy` |", "|---|---|---|"]
    L += [f"| {name} | {s:.3f} | {r:.2f} |" for name, (s, r) in starts.items()]
    (ROOT / "BENCHMARKS-loops.md").write_text("\n".join(L) + "\n")
    print("\n".join(L))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
