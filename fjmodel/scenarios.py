"""Running the Section VI scenarios under a set of interpretations.

The paper leaves open what each law compares the end effector with, the reference
model's form, ω_n, ξ and initial state, and the elbow of the initial configuration.
``Interpretation`` holds one answer to each. ``paper_interpretation()`` is the answer the
library uses by default (``presets``); ``fjm calibrate`` searches for the answers that
reproduce the paper's numbers and stores its record in ``calibration.json`` beside this
module (``calibrated()`` loads its best), and a test checks that the two agree.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path as FsPath

import numpy as np

from . import presets
from .gains import MsacGains, NonadaptiveGains, ReferenceSettings, Tracks
from .metrics import Metrics, evaluate
from .models import build_model
from .paper import Scenario
from .params import paper_parameters
from .simulate import SimResult, simulate
from .trajectory import PAPER_SQUARE_SIDE, Elbow, square

__all__ = ["LawSettings", "Interpretation", "Outcome", "run_scenario", "score",
           "paper_interpretation", "calibrated", "CALIBRATION_FILE", "LAG_ALLOWANCE_M"]

CALIBRATION_FILE = FsPath(__file__).with_name("calibration.json")
#: the RMS distance to the command [m] the score tolerates before it counts as lag: 2 % of
#: the side. The paper's adaptive arm tracks "close to a straight line along each side";
#: a reading whose end effector trails the square by metres is not the paper's.
LAG_ALLOWANCE_M = 0.02 * PAPER_SQUARE_SIDE


@dataclass(frozen=True)
class LawSettings:
    """What one law tracks, and the reference model it runs beside."""

    tracks: Tracks
    reference: ReferenceSettings

    def as_dict(self) -> dict:
        r = self.reference
        return {"tracks": self.tracks.value, "reference": {
            "form": r.form.value, "wn": r.wn, "xi": r.xi, "initial": r.initial.value}}

    @classmethod
    def from_dict(cls, d: dict) -> "LawSettings":
        return cls(Tracks.parse(d["tracks"]), ReferenceSettings(**d["reference"]))


@dataclass(frozen=True)
class Interpretation:
    elbow: Elbow
    nonadaptive: LawSettings
    adaptive: LawSettings

    def for_law(self, law: str) -> LawSettings:
        return self.adaptive if law == "adaptive" else self.nonadaptive

    def as_dict(self) -> dict:
        return {"elbow": self.elbow.value, "nonadaptive": self.nonadaptive.as_dict(),
                "adaptive": self.adaptive.as_dict()}

    def reading(self) -> dict:
        """What changes the runs: ``as_dict`` without the reference model of a law that
        tracks the raw command (it runs beside such a law but never enters it)."""
        out = self.as_dict()
        for law in ("nonadaptive", "adaptive"):
            if out[law]["tracks"] == Tracks.COMMAND.value:
                out[law].pop("reference")
        return out

    @classmethod
    def from_dict(cls, d: dict) -> "Interpretation":
        return cls(Elbow.parse(d["elbow"]), LawSettings.from_dict(d["nonadaptive"]),
                   LawSettings.from_dict(d["adaptive"]))


def paper_interpretation() -> Interpretation:
    """The reading the library's defaults carry (``presets``)."""
    return Interpretation(Elbow(presets.PAPER_ELBOW),
                          LawSettings(NonadaptiveGains().tracks, ReferenceSettings()),
                          LawSettings(MsacGains().tracks, ReferenceSettings()))


@dataclass
class Outcome:
    scenario: Scenario
    settings: LawSettings
    result: SimResult
    metrics: Metrics

    @property
    def quoted_overshoot(self) -> list[float]:
        """Our overshoot at the corners the paper quotes."""
        return [self.metrics.overshoot_m[i] for i in self.scenario.corners]


def scenario_gains(sc: Scenario, tracks: Tracks, **options) -> MsacGains | NonadaptiveGains:
    """The paper's gains of the scenario's law, tracking ``tracks``."""
    cls = MsacGains if sc.law == "adaptive" else NonadaptiveGains
    return cls(tracks=tracks, **options)


def run_scenario(sc: Scenario, interpretation: Interpretation, *, repetitions: int | None = None,
                 gain_options: dict | None = None, **sim_options) -> Outcome:
    """Simulate one scenario (paper gains) and measure it; ``repetitions`` overrides the
    scenario's number of laps, ``gain_options`` the law's extra settings."""
    params = paper_parameters().with_joints(stiffness=sc.stiffness)
    model = build_model(sc.model, params, rotor_coupling=sc.rotor_coupling)
    law = interpretation.for_law(sc.law)
    gains = scenario_gains(sc, law.tracks, **(gain_options or {}))
    result = simulate(model, square(repetitions=repetitions or sc.repetitions), gains,
                      law.reference, elbow=interpretation.elbow, **sim_options)
    return Outcome(sc, law, result, evaluate(result))


def score(outcome: Outcome) -> tuple[float, dict]:
    """RMS of the relative residuals against the paper's numbers, and each residual.

    Scored: the overshoots the paper quotes, the initial peak torques, the peak torques
    after the initial transient (the paper's "thereafter": 18.0 / 10.5 N·m nonadaptive,
    43.6 / 31.8 N·m adaptive) and the tracking lag, max(0, rms − L) / L with rms the RMS
    distance of the end effector to the command and L = ``LAG_ALLOWANCE_M``.
    """
    sc, m = outcome.scenario, outcome.metrics
    pairs = [(f"overshoot corner {i + 1}", a, b)
             for i, (a, b) in enumerate(zip(outcome.quoted_overshoot, sc.paper_overshoot_m))]
    if sc.paper_peak_torque_Nm is not None:
        pairs += [(f"peak torque joint {j + 1}", a, b)
                  for j, (a, b) in enumerate(zip(m.peak_torque_Nm, sc.paper_peak_torque_Nm))]
    if sc.paper_peak_torque_after_Nm is not None:
        pairs += [(f"later peak torque joint {j + 1}", a, b) for j, (a, b) in
                  enumerate(zip(m.peak_torque_after_transient_Nm, sc.paper_peak_torque_after_Nm))]
    residuals = {name: (a - b) / b for name, a, b in pairs}
    residuals["tracking lag"] = max(0.0, m.rms_error_desired_m - LAG_ALLOWANCE_M) / \
        LAG_ALLOWANCE_M
    rel = np.array(list(residuals.values()))
    return float(np.sqrt(np.mean(rel**2))), {k: round(v, 4) for k, v in residuals.items()}


def calibrated(path: FsPath = CALIBRATION_FILE) -> Interpretation:
    """The best interpretation ``fjm calibrate --write`` stored in calibration.json."""
    try:
        data = json.loads(FsPath(path).read_text())
    except FileNotFoundError:
        raise FileNotFoundError(f"{path} is missing: run 'fjm calibrate --write'") from None
    return Interpretation.from_dict(data["best"])
