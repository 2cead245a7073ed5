"""Which reading of the paper reproduces its numbers? A documented search.

Unknowns: the elbow of the initial configuration; per law, the tracked signal (command
u_m or reference output y_m) and the reference model (form, ω_n, ξ, initial state).
Fitted numbers: those of the nominal scenarios only (``paper.FIT_SCENARIOS``: linear
joints, k = 500, one square; overshoot at the three corners and the initial peak
torques); every other number, of these scenarios and of all the others, is left out of
sample and only compared in the report.

1. Grid: every combination of ``SearchGrid`` is simulated (both cores); a candidate's
   score is the RMS relative difference to the paper's numbers (``scenarios.score``); a
   diverging run scores infinity and is counted as evidence.
2. The elbow is chosen by the sum of the two laws' best scores (it is one arm).
3. Refinement: for each law tracking the reference, Nelder–Mead over (log ω_n, ξ) from
   its best grid point.

Nothing is tuned by hand: ``fjm reproduce`` takes its defaults from the stored result.
"""

from __future__ import annotations

import itertools
import json
import math
import sys
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass

import casadi as ca
import numpy as np
from scipy.optimize import minimize

from .gains import ReferenceForm, ReferenceSettings, ReferenceStart, Tracks
from .paper import FIT_SCENARIOS, scenario
from .scenarios import Interpretation, LawSettings, run_scenario, score
from .simulate import SimulationDiverged
from .trajectory import Elbow

__all__ = ["SearchGrid", "calibrate", "evaluate_candidate", "to_json"]

LAWS = ("nonadaptive", "adaptive")
_FIT = {scenario(n).law: scenario(n) for n in FIT_SCENARIOS}
_SIM = {"rtol": 1e-7, "atol": 1e-9}


@dataclass(frozen=True)
class SearchGrid:
    elbows: tuple = (Elbow.UP, Elbow.DOWN)
    forms: tuple = (ReferenceForm.SECOND_ORDER, ReferenceForm.FEEDFORWARD,
                    ReferenceForm.PRINTED)
    initials: tuple = (ReferenceStart.AT_REST, ReferenceStart.ON_COMMAND)
    wn: tuple = tuple(float(w) for w in np.round(np.geomspace(0.25, 8.0, 11), 4))
    xi: tuple = (0.5, 0.6, 0.7, 0.8, 0.9, 1.0, 1.2, 1.5)
    refine: bool = True
    refine_evaluations: int = 50

    def candidates(self) -> list[tuple[str, Elbow, LawSettings]]:
        out = []
        for law, elbow in itertools.product(LAWS, self.elbows):
            out.append((law, elbow, LawSettings(Tracks.COMMAND, ReferenceSettings())))
            for form, init, wn, xi in itertools.product(self.forms, self.initials, self.wn,
                                                        self.xi):
                out.append((law, elbow, LawSettings(Tracks.REFERENCE,
                                                    ReferenceSettings(form, wn, xi, init))))
        return out


def evaluate_candidate(candidate: tuple[str, Elbow, LawSettings]) -> dict:
    """Simulate the law's fit scenario under one candidate; a JSON-ready record."""
    law, elbow, settings = candidate
    record = {"law": law, "elbow": elbow.value, **settings.as_dict()}
    try:
        outcome = run_scenario(_FIT[law], Interpretation(elbow, settings, settings), **_SIM)
    except SimulationDiverged as err:
        return {**record, "score": math.inf, "diverged": f"t = {err.t:.2f} s: {err.reason}"}
    s, residuals = score(outcome)
    return {**record, "score": s, "residuals": residuals, "diverged": None,
            "overshoot_m": [round(v, 4) for v in outcome.quoted_overshoot],
            "peak_torque_after_Nm": [round(v, 3) for v in
                                     outcome.metrics.peak_torque_after_transient_Nm]}


def _refine(best: dict, evaluations: int) -> dict:
    """Nelder–Mead over (log ω_n, ξ) from a reference-tracking grid point."""
    law, elbow = best["law"], Elbow(best["elbow"])
    ref = best["reference"]
    memo: dict[tuple, dict] = {}

    def record(z):
        wn, xi = float(np.exp(z[0])), float(z[1])
        key = (round(wn, 6), round(xi, 6))
        if key not in memo:
            if wn <= 0 or xi <= 0:
                memo[key] = {"score": math.inf}
            else:
                settings = LawSettings(Tracks.REFERENCE, ReferenceSettings(
                    ref["form"], key[0], key[1], ref["initial"]))
                memo[key] = evaluate_candidate((law, elbow, settings))
        return memo[key]

    minimize(lambda z: min(record(z)["score"], 1e3), [math.log(ref["wn"]), ref["xi"]],
             method="Nelder-Mead", options={"maxfev": evaluations, "xatol": 1e-3,
                                            "fatol": 1e-5, "initial_simplex": [
                                                [math.log(ref["wn"]), ref["xi"]],
                                                [math.log(ref["wn"]) + 0.15, ref["xi"]],
                                                [math.log(ref["wn"]), ref["xi"] + 0.05]]})
    return min([best, *memo.values()], key=lambda r: r["score"])


def _progress(done: int, total: int) -> None:
    print(f"\rcalibrate: {done}/{total} candidates", end="" if done < total else "\n",
          file=sys.stderr, flush=True)


def calibrate(grid: SearchGrid = SearchGrid(), workers: int = 2, progress=_progress) -> dict:
    """Run the search; returns the JSON-ready calibration record."""
    cands = grid.candidates()
    records = []
    if workers > 1:
        with ProcessPoolExecutor(workers) as pool:
            for r in pool.map(evaluate_candidate, cands, chunksize=8):
                records.append(r)
                if progress and (len(records) % 25 == 0 or len(records) == len(cands)):
                    progress(len(records), len(cands))
    else:
        for c in cands:
            records.append(evaluate_candidate(c))
            if progress and (len(records) % 25 == 0 or len(records) == len(cands)):
                progress(len(records), len(cands))
    best_of = {(law, e.value): min((r for r in records if r["law"] == law and
                                    r["elbow"] == e.value), key=lambda r: r["score"])
               for law in LAWS for e in grid.elbows}
    elbow = min(grid.elbows, key=lambda e: sum(best_of[(law, e.value)]["score"]
                                               for law in LAWS))
    best = {}
    for law in LAWS:
        b = best_of[(law, elbow.value)]
        if grid.refine and b["tracks"] == Tracks.REFERENCE.value and math.isfinite(b["score"]):
            b = _refine(b, grid.refine_evaluations)
        best[law] = b
    return {
        "best": {"elbow": elbow.value, **{law: _settings_only(best[law]) for law in LAWS}},
        "fit": {law: {k: best[law].get(k) for k in ("score", "residuals", "overshoot_m")}
                for law in LAWS},
        "per_elbow": {f"{law}/{e}": round(r["score"], 5) for (law, e), r in best_of.items()},
        "evidence": _evidence(records),
        "top": {law: sorted((r for r in records if r["law"] == law),
                            key=lambda r: r["score"])[:8] for law in LAWS},
        "search": {"candidates": len(cands), "fit_scenarios": list(FIT_SCENARIOS),
                   "grid": {"elbows": [e.value for e in grid.elbows],
                            "forms": [f.value for f in grid.forms],
                            "initials": [i.value for i in grid.initials],
                            "wn": list(grid.wn), "xi": list(grid.xi)},
                   "refine": grid.refine, "simulation": _SIM, "casadi": ca.__version__},
    }


def _settings_only(record: dict) -> dict:
    return {"tracks": record["tracks"], "reference": record["reference"]}


def _evidence(records: list[dict]) -> dict:
    """How many runs of each reading diverged, and the best score of each (the errata
    and the report cite these)."""
    out = {}
    for r in records:
        kind = "command_tracking" if r["tracks"] == "command" else \
            f"reference_{r['reference']['form']}"
        e = out.setdefault(f"{r['law']}/{kind}", {"runs": 0, "diverged": 0, "best_score": None})
        e["runs"] += 1
        e["diverged"] += r["diverged"] is not None
        if math.isfinite(r["score"]) and (e["best_score"] is None or r["score"] < e["best_score"]):
            e["best_score"] = r["score"]
    for law in LAWS:
        paper = np.array(_FIT[law].paper_overshoot_m)
        close = [r for r in records if r["law"] == law and r["diverged"] is None and
                 np.all(np.abs(np.array(r["overshoot_m"]) - paper) <= 0.2 * paper)]
        out[f"{law}/overshoots_within_20pct"] = {
            "runs": len(close),
            "max_peak_torque_after_Nm": np.max([r["peak_torque_after_Nm"] for r in close],
                                               axis=0).tolist() if close else None,
            "paper_peak_torque_after_Nm": list(_FIT[law].paper_peak_torque_after_Nm)}
    return out


def to_json(record) -> str:
    """JSON with infinities as null."""
    def clean(o):
        if isinstance(o, float) and not math.isfinite(o):
            return None
        if isinstance(o, dict):
            return {k: clean(v) for k, v in o.items()}
        if isinstance(o, (list, tuple)):
            return [clean(v) for v in o]
        return o
    return json.dumps(clean(record), indent=1) + "\n"
