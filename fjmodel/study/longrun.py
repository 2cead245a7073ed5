"""After the paper stops: the reproduced MSAC law over many laps, and why it diverges.

The paper runs five laps (Fig. 11). ``long_runs`` runs ``LONG_RUN_LAPS`` laps of each
plant of its adaptive scenarios (linear k = 500, linear k = 200, the nonlinear joint)
under the paper's law and again under the bounded adaptation (``MsacSettings`` with the
bounds ``analysis.msac_integral_bound`` derives), and records for each run: whether and
when it diverges, the peak integral gains per lap, and the frozen-gain spectral
abscissa along the run (``analysis.spectral_abscissa_along``), whose first positive value
marks where the gains the adaptation has built stop stabilizing the arm.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..control.analysis import STABILITY_TOLERANCE, msac_integral_bound, spectral_abscissa_along
from ..control.msac import MSAC
from ..core.models import Model, build_model
from ..core.params import paper_parameters
from ..sim.metrics import evaluate
from ..sim.simulate import SimResult, SimulationDiverged
from ..sim.trajectory import path_configurations, square
from .paper import Scenario, scenario
from .scenarios import Interpretation, run_scenario

__all__ = ["LONG_RUN_LAPS", "LONG_RUN_SCENARIOS", "LongRun", "long_run", "long_runs",
           "remedy_bounds", "scenario_model", "square_configurations"]

LONG_RUN_LAPS = 20
#: the plants of the paper's adaptive scenarios (one lap each in the paper)
LONG_RUN_SCENARIOS = ("linear_adaptive", "uncertain_adaptive", "nonlinear_adaptive")
#: the design plants of the remedy: the linear joint over the paper's stiffness range
_DESIGN_STIFFNESS = (500.0, 200.0)


@dataclass
class LongRun:
    scenario: Scenario
    bounds: tuple[float, float] | None      #: (K̄_Ip, K̄_Id) of the projection, or None
    laps: int
    result: SimResult                       #: the whole run, or the samples before it failed
    diverged_at: float | None
    reason: str
    cause: str
    abscissa_t: np.ndarray
    abscissa: np.ndarray

    @property
    def first_unstable_s(self) -> float | None:
        """First time the frozen integral gains give a positive abscissa (t > 0: at t = 0
        K_Ie = 0 leaves the rigid mode at exactly zero)."""
        bad = (self.abscissa > STABILITY_TOLERANCE) & (self.abscissa_t > 0)
        return float(self.abscissa_t[np.argmax(bad)]) if bad.any() else None

    def lap_peaks(self) -> np.ndarray:
        """Peak K_Ie [K_Ie11, K_Ie22, K_Ie13, K_Ie24] of each lap run (laps × 4)."""
        t, k = self.result.t, self.result.law_state
        period = self.result.path.duration / self.laps
        n = int(math.ceil(t[-1] / period - 1e-9))
        return np.array([k[(t >= i * period) & (t <= (i + 1) * period)].max(axis=0)
                         for i in range(max(n, 1))])

    def last_lap_overshoot_m(self) -> list[float] | None:
        """Overshoots at the four corners of the last lap (None if it diverged)."""
        if self.diverged_at is not None:
            return None
        return evaluate(self.result).overshoot_m[-3:]


def scenario_model(sc: Scenario) -> Model:
    return build_model(sc.model, paper_parameters().with_joints(stiffness=sc.stiffness),
                       rotor_coupling=sc.rotor_coupling)


def square_configurations(model: Model, interpretation: Interpretation,
                          n_points: int = 24) -> np.ndarray:
    """Configurations along the paper's square, on the interpretation's elbow."""
    return path_configurations(square(), tuple(link.length for link in model.params.links),
                               interpretation.elbow, n_points)


def remedy_bounds(interpretation: Interpretation) -> tuple[float, float]:
    """(K̄_Ip, K̄_Id) for the paper's law, from the linear plants k = 500 and 200."""
    designs = [build_model("linear", paper_parameters().with_joints(stiffness=k))
               for k in _DESIGN_STIFFNESS]
    return msac_integral_bound(designs, square_configurations(designs[0], interpretation))


def long_run(sc: Scenario, interpretation: Interpretation, laps: int = LONG_RUN_LAPS,
             bounds: tuple[float, float] | None = None, every: float = 0.25,
             **sim_options) -> LongRun:
    """``laps`` laps of an adaptive scenario; a divergence is recorded, not raised."""
    if sc.law is not MSAC:
        raise ValueError(f"long runs are of the MSAC law; {sc.name} is {sc.law.name}")
    if not (isinstance(laps, int) and laps >= 1):
        raise ValueError(f"laps = {laps!r}: allowed range [1, inf) (an integer)")
    options = {} if bounds is None else {"kp_integral_max": bounds[0],
                                         "kd_integral_max": bounds[1]}
    diverged_at, reason, cause = None, "", ""
    try:
        result = run_scenario(sc, interpretation, repetitions=laps, gain_options=options,
                              **sim_options).result
    except SimulationDiverged as err:
        if err.partial is None:
            raise
        result, diverged_at, reason, cause = err.partial, err.t, err.reason, err.cause
    t, a = spectral_abscissa_along(scenario_model(sc), result, every=every)
    return LongRun(sc, bounds, laps, result, diverged_at, reason, cause, t, a)


def long_runs(interpretation: Interpretation, laps: int = LONG_RUN_LAPS,
              progress=None, **sim_options) -> tuple[list[LongRun], tuple[float, float]]:
    """Every plant under the paper's law and under the bounded adaptation."""
    bounds = remedy_bounds(interpretation)
    out = []
    for name in LONG_RUN_SCENARIOS:
        for b in (None, bounds):
            if progress:
                progress(f"reproduce: {laps} laps of {name}"
                         f"{'' if b is None else ' (bounded adaptation)'}")
            out.append(long_run(scenario(name), interpretation, laps, b, **sim_options))
    return out, bounds


def summary(run: LongRun) -> dict:
    """JSON-ready record of one long run."""
    peaks = run.lap_peaks()
    return {"scenario": run.scenario.name, "laps": run.laps,
            "bounds": None if run.bounds is None else [round(v, 4) for v in run.bounds],
            "diverged_at_s": run.diverged_at,
            "diverged_in_lap": None if run.diverged_at is None else
            int(run.diverged_at // (run.result.path.duration / run.laps)) + 1,
            "reason": run.reason, "cause": run.cause,
            "first_positive_abscissa_s": run.first_unstable_s,
            "max_abscissa_after_start": float(run.abscissa[run.abscissa_t > 0].max())
            if (run.abscissa_t > 0).any() else None,
            "lap_peak_KIe": np.round(peaks, 3).tolist(),
            "last_lap_overshoot_m": None if run.last_lap_overshoot_m() is None else
            [round(v, 4) for v in run.last_lap_overshoot_m()]}


