"""Which reading of the paper reproduces its numbers? A documented search.

Unknowns: the elbow of the initial configuration; per law, the tracked signal (the
command u_m, the reference output y_m, or the reference position with the command's
velocity) and the reference model (form, ω_n, ξ, initial state). Fitted numbers: those
of the nominal scenarios only (``paper.FIT_SCENARIOS``: linear joints, k = 500, one
square): the overshoot at the three corners, the initial peak torques, the peak torques
after the initial transient, and the tracking lag (``scenarios.score``). Every other
number, of these scenarios and of all the others, is left out of sample and only compared
in the report.

1. Grid: every combination of ``SearchGrid`` is simulated (both cores); a diverging run
   scores infinity and is counted as evidence.
2. The elbow is chosen by the sum of the two laws' best scores (it is one arm).
3. Refinement: for each law tracking a reference, Nelder–Mead over (log ω_n, ξ) from each
   of its best ``refine_starts`` grid points of the chosen reading (the overshoots pin a
   long, curved valley of (ω_n, ξ); the torques pick a point along it); the best result,
   rounded to 4 decimals, is what ``presets`` carries. Ties (scores within 0.1 % of the
   best) go to the simpler reading (the command before a reference model).
4. Evidence: for every reading (law, tracked signal, form) its runs, divergences, best
   score, and why it was not chosen (the residuals that rule it out).

Nothing is tuned by hand: the defaults in ``presets`` are this search's best, and a test
holds them to ``calibration.json``.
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

from ..control.settings import ReferenceForm, ReferenceSettings, ReferenceStart, Tracks
from ..core.kinematics import Elbow
from ..sim.simulate import SimulationDiverged
from .paper import FIT_SCENARIOS, scenario
from .scenarios import LAG_ALLOWANCE_M, STUDY_LAWS, Interpretation, Reading, run_scenario, score

__all__ = ["SearchGrid", "calibrate", "evaluate_candidate", "to_json", "reading_of"]

LAWS = tuple(STUDY_LAWS)
_FIT = {scenario(n).law.name: scenario(n) for n in FIT_SCENARIOS}
_SIM = {"rtol": 1e-7, "atol": 1e-9, "integrator": "cvodes"}
#: a residual larger than this (relative) is named as a reason to reject a reading
_REASON_THRESHOLD = 0.1


@dataclass(frozen=True)
class SearchGrid:
    elbows: tuple = (Elbow.UP, Elbow.DOWN)
    tracks: tuple = (Tracks.REFERENCE, Tracks.REFERENCE_POSITION)
    forms: tuple = (ReferenceForm.SECOND_ORDER, ReferenceForm.FEEDFORWARD,
                    ReferenceForm.PRINTED)
    initials: tuple = (ReferenceStart.AT_REST, ReferenceStart.ON_COMMAND)
    wn: tuple = tuple(float(w) for w in np.round(np.geomspace(0.2, 30.0, 13), 4))
    xi: tuple = (0.3, 0.5, 0.7, 0.85, 1.0, 1.3, 1.6, 2.0)
    refine: bool = True
    refine_evaluations: int = 150
    refine_starts: int = 3

    def __post_init__(self) -> None:
        for name in ("elbows", "tracks", "forms", "initials", "wn", "xi"):
            if not getattr(self, name):
                raise ValueError(f"SearchGrid.{name} is empty; give at least one value")
        if min(self.wn) <= 0 or min(self.xi) <= 0:
            raise ValueError("SearchGrid.wn and SearchGrid.xi must be > 0")

    def candidates(self) -> list[tuple[str, Elbow, Reading]]:
        out = []
        for law, elbow in itertools.product(LAWS, self.elbows):
            out.append((law, elbow, Reading(Tracks.COMMAND, ReferenceSettings())))
            for tracks, form, init, wn, xi in itertools.product(
                    self.tracks, self.forms, self.initials, self.wn, self.xi):
                out.append((law, elbow, Reading(tracks, ReferenceSettings(form, wn, xi,
                                                                              init))))
        return out


def reading_of(record: dict) -> str:
    """The reading a candidate belongs to: law/tracked signal[/reference form]."""
    if record["tracks"] == Tracks.COMMAND.value:
        return f"{record['law']}/command"
    return f"{record['law']}/{record['tracks']}/{record['reference']['form']}"


def evaluate_candidate(candidate: tuple[str, Elbow, Reading]) -> dict:
    """Simulate the law's fit scenario under one candidate; a JSON-ready record."""
    law, elbow, settings = candidate
    record = {"law": law, "elbow": elbow.value, **settings.as_dict()}
    try:
        outcome = run_scenario(_FIT[law], Interpretation(elbow, {law: settings}), **_SIM)
    except SimulationDiverged as err:
        return {**record, "score": math.inf, "diverged": f"t = {err.t:.2f} s: {err.reason}"}
    s, residuals = score(outcome)
    m = outcome.metrics
    return {**record, "score": s, "residuals": residuals, "diverged": None,
            "overshoot_m": [round(v, 4) for v in outcome.quoted_overshoot],
            "peak_torque_Nm": [round(v, 3) for v in m.peak_torque_Nm],
            "peak_torque_after_Nm": [round(v, 3) for v in m.peak_torque_after_transient_Nm],
            "lag_rms_m": round(m.rms_error_desired_m, 4),
            "corner_distance_m": [round(v, 4) for v in m.corner_distance_m]}


def _refine(best: dict, evaluations: int) -> dict:
    """Nelder–Mead over (log ω_n, ξ) from a reference-tracking grid point."""
    from scipy.optimize import minimize      # ~1 s to import: only the search needs it
    law, elbow = best["law"], Elbow(best["elbow"])
    ref = best["reference"]
    memo: dict[tuple, dict] = {}

    def record(z):
        wn, xi = float(np.exp(z[0])), float(z[1])
        key = (round(wn, 4), round(xi, 4))
        if key not in memo:
            if key[0] <= 0 or key[1] <= 0:
                memo[key] = {"score": math.inf}
            else:
                settings = Reading(Tracks(best["tracks"]), ReferenceSettings(
                    ref["form"], key[0], key[1], ref["initial"]))
                memo[key] = evaluate_candidate((law, elbow, settings))
        return memo[key]

    z0 = [math.log(ref["wn"]), ref["xi"]]
    minimize(lambda z: min(record(z)["score"], 1e3), z0, method="Nelder-Mead",
             options={"maxfev": evaluations, "xatol": 1e-4, "fatol": 1e-6,
                      "initial_simplex": [z0, [z0[0] + 0.15, z0[1]], [z0[0], z0[1] + 0.05]]})
    return min([best, *memo.values()], key=lambda r: r["score"])


#: scores within this relative distance of the best are a tie, won by the simpler reading
_TIE = 1e-3


def _pick(records) -> dict:
    """The best record; a record within ``_TIE`` of the best score that tracks the raw
    command (the simpler reading) wins the tie."""
    records = list(records)
    best = min(records, key=lambda r: r["score"])
    if not math.isfinite(best["score"]):
        return best
    ties = [r for r in records if r["score"] <= best["score"] * (1 + _TIE)]
    return min(ties, key=lambda r: (r["tracks"] != Tracks.COMMAND.value, r["score"]))


def _refined(records: list[dict], best: dict, grid: SearchGrid) -> dict:
    """The best of Nelder–Mead runs from the best distinct grid points of ``best``'s reading."""
    same = sorted((r for r in records if r["law"] == best["law"] and
                   r["elbow"] == best["elbow"] and reading_of(r) == reading_of(best) and
                   math.isfinite(r["score"])), key=lambda r: r["score"])
    starts, seen = [], set()
    for r in same:
        key = (r["reference"]["wn"], r["reference"]["xi"])
        if key not in seen:
            seen.add(key)
            starts.append(r)
        if len(starts) == grid.refine_starts:
            break
    return min([best] + [_refine(r, grid.refine_evaluations) for r in starts],
               key=lambda r: r["score"])


def _progress(done: int, total: int) -> None:
    print(f"\rcalibrate: {done}/{total} candidates", end="" if done < total else "\n",
          file=sys.stderr, flush=True)


def _run_all(cands: list, workers: int, progress) -> list[dict]:
    records = []

    def tick():
        if progress and (len(records) % 25 == 0 or len(records) == len(cands)):
            progress(len(records), len(cands))

    if workers > 1:
        with ProcessPoolExecutor(workers) as pool:
            for r in pool.map(evaluate_candidate, cands, chunksize=8):
                records.append(r)
                tick()
    else:
        for c in cands:
            records.append(evaluate_candidate(c))
            tick()
    return records


def calibrate(grid: SearchGrid = SearchGrid(), workers: int = 2, progress=_progress) -> dict:
    """Run the search; returns the JSON-ready calibration record."""
    cands = grid.candidates()
    records = _run_all(cands, workers, progress)
    best_of = {(law, e.value): _pick(r for r in records if r["law"] == law and
                                     r["elbow"] == e.value)
               for law in LAWS for e in grid.elbows}
    elbow = min(grid.elbows, key=lambda e: sum(best_of[(law, e.value)]["score"]
                                               for law in LAWS))
    best = {}
    for law in LAWS:
        b = best_of[(law, elbow.value)]
        if grid.refine and b["tracks"] != Tracks.COMMAND.value and math.isfinite(b["score"]):
            b = _refined(records, b, grid)
        best[law] = b
    chosen = {law: reading_of(best[law]) for law in LAWS}
    return {
        "best": {"elbow": elbow.value, **{law: _settings_only(best[law]) for law in LAWS}},
        "fit": {law: {k: best[law].get(k) for k in
                      ("score", "residuals", "overshoot_m", "peak_torque_Nm",
                       "peak_torque_after_Nm", "lag_rms_m", "corner_distance_m")}
                for law in LAWS},
        "per_elbow": {f"{law}/{e}": round(r["score"], 5) for (law, e), r in best_of.items()},
        "readings": _readings(records, chosen),
        "top": {law: sorted((r for r in records if r["law"] == law),
                            key=lambda r: r["score"])[:8] for law in LAWS},
        "search": {"candidates": len(cands), "fit_scenarios": list(FIT_SCENARIOS),
                   "grid": {"elbows": [e.value for e in grid.elbows],
                            "tracks": [t.value for t in grid.tracks],
                            "forms": [f.value for f in grid.forms],
                            "initials": [i.value for i in grid.initials],
                            "wn": list(grid.wn), "xi": list(grid.xi)},
                   "lag_allowance_m": LAG_ALLOWANCE_M,
                   "refine": grid.refine, "refine_evaluations": grid.refine_evaluations,
                   "refine_starts": grid.refine_starts, "simulation": _SIM, "casadi": ca.__version__},
    }


def _settings_only(record: dict) -> dict:
    return {"tracks": record["tracks"], "reference": record["reference"]}


def _reason(best: dict | None, n_runs: int, n_diverged: int) -> str:
    """Why a reading's best candidate does not reproduce the paper."""
    if best is None:
        return f"diverged in all {n_runs} runs"
    bad = sorted(((abs(v), k, v) for k, v in best["residuals"].items()
                  if abs(v) > _REASON_THRESHOLD), reverse=True)
    if not bad:
        return f"every residual within {_REASON_THRESHOLD:.0%}, but a worse score"
    named = ", ".join(f"{k} {v:+.0%}" for _, k, v in bad[:3])
    lag = f"; lags the command by {best['lag_rms_m']:.2f} m RMS" \
        if best["residuals"].get("tracking lag", 0) > _REASON_THRESHOLD else ""
    return f"best candidate misses: {named}{lag}"


def _readings(records: list[dict], chosen: dict[str, str]) -> dict:
    """Per reading: runs, divergences, the best candidate, and the verdict with its reason."""
    out = {}
    for name in sorted({reading_of(r) for r in records}):
        rs = [r for r in records if reading_of(r) == name]
        finite = [r for r in rs if math.isfinite(r["score"])]
        best = min(finite, key=lambda r: r["score"]) if finite else None
        diverged = sum(r["diverged"] is not None for r in rs)
        law = rs[0]["law"]
        entry = {"runs": len(rs), "diverged": diverged,
                 "best_score": best["score"] if best else None,
                 "best": None if best is None else {
                     k: best.get(k) for k in ("elbow", "reference", "overshoot_m",
                                              "peak_torque_after_Nm", "lag_rms_m")}}
        entry["verdict"] = "chosen" if chosen[law] == name else \
            "rejected: " + _reason(best, len(rs), diverged)
        out[name] = entry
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
