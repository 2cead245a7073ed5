"""Running the Section VI scenarios under a set of interpretations.

The paper leaves open what each law compares the end effector with, the reference
model's form, ω_n, ξ and initial state, and the elbow of the initial configuration.
``Interpretation`` holds one answer to each; ``fjm calibrate`` searches for the answers
that reproduce the paper's numbers and stores them in ``calibration.json`` beside this
module, which ``calibrated()`` loads (the defaults of ``fjm reproduce``).
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path as FsPath

import numpy as np

from .gains import MsacGains, NonadaptiveGains, ReferenceSettings, Tracks
from .metrics import Metrics, evaluate
from .models import build_model
from .paper import Scenario
from .params import paper_parameters
from .simulate import SimResult, simulate
from .trajectory import Elbow, square

__all__ = ["LawSettings", "Interpretation", "Outcome", "run_scenario", "calibrated",
           "CALIBRATION_FILE"]

CALIBRATION_FILE = FsPath(__file__).with_name("calibration.json")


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
        return cls(Tracks(d["tracks"]), ReferenceSettings(**d["reference"]))


@dataclass(frozen=True)
class Interpretation:
    elbow: Elbow
    nonadaptive: LawSettings
    adaptive: LawSettings

    def for_law(self, law: str) -> LawSettings:
        return self.adaptive if law == "adaptive" else self.nonadaptive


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


def run_scenario(sc: Scenario, interpretation: Interpretation, **sim_options) -> Outcome:
    """Simulate one scenario (paper gains) and measure it."""
    params = paper_parameters().with_joints(stiffness=sc.stiffness)
    model = build_model(sc.model, params, rotor_coupling=sc.rotor_coupling)
    law = interpretation.for_law(sc.law)
    gains = MsacGains(tracks=law.tracks) if sc.law == "adaptive" else \
        NonadaptiveGains(tracks=law.tracks)
    result = simulate(model, square(repetitions=sc.repetitions), gains, law.reference,
                      elbow=interpretation.elbow, **sim_options)
    return Outcome(sc, law, result, evaluate(result))


def score(outcome: Outcome) -> tuple[float, dict]:
    """RMS relative difference to the paper's overshoots and initial peak torques, and
    each residual. The torques 'after the transient' are compared in the report but not
    scored: the paper does not say where its transient ends."""
    sc, m = outcome.scenario, outcome.metrics
    pairs = list(zip(outcome.quoted_overshoot, sc.paper_overshoot_m))
    names = [f"overshoot corner {i + 1}" for i in range(len(pairs))]
    if sc.paper_peak_torque_Nm is not None:
        pairs += list(zip(m.peak_torque_Nm, sc.paper_peak_torque_Nm))
        names += [f"peak torque joint {j + 1}" for j in range(2)]
    rel = np.array([(a - b) / b for a, b in pairs])
    return float(np.sqrt(np.mean(rel**2))), dict(zip(names, rel.round(4).tolist()))


def calibrated(path: FsPath = CALIBRATION_FILE) -> Interpretation:
    """The interpretation ``fjm calibrate`` found (stored in calibration.json)."""
    try:
        data = json.loads(FsPath(path).read_text())
    except FileNotFoundError:
        raise FileNotFoundError(f"{path} is missing: run 'fjm calibrate --write'") from None
    best = data["best"]
    return Interpretation(Elbow(best["elbow"]), LawSettings.from_dict(best["nonadaptive"]),
                          LawSettings.from_dict(best["adaptive"]))
