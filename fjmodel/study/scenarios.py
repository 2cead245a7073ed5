"""Running the Section VI scenarios under a set of interpretations.

The paper leaves open what each law compares the end effector with, the reference
model's form, ω_n, ξ and initial state, and the elbow of the initial configuration.
``Interpretation`` holds one answer to each (a ``Reading`` per law). ``paper_interpretation()``
is the answer the library uses by default (``control.presets``); ``fjm calibrate``
searches for the answers that reproduce the paper's numbers and stores its record in
``calibration.json`` beside this module (``calibrated()`` loads its best), and a test
checks that the two agree.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path as FsPath

import numpy as np

from ..control import presets
from ..control.law import Law, law_named
from ..control.msac import MSAC
from ..control.nonadaptive import NONADAPTIVE
from ..control.settings import ReferenceSettings, Tracks
from ..core.kinematics import Elbow
from ..core.models import build_model
from ..core.params import paper_parameters
from ..sim.metrics import Metrics, evaluate
from ..sim.simulate import SimResult, simulate
from ..sim.trajectory import PAPER_SQUARE_SIDE, square
from .paper import Scenario

__all__ = ["Reading", "Interpretation", "Outcome", "run_scenario", "score",
           "scenario_settings", "paper_interpretation", "calibrated", "CALIBRATION_FILE",
           "LAG_ALLOWANCE_M", "STUDY_LAWS"]

CALIBRATION_FILE = FsPath(__file__).with_name("calibration.json")
#: the RMS distance to the command [m] the score tolerates before it counts as lag: 2 % of
#: the side. The paper's adaptive arm tracks "close to a straight line along each side";
#: a reading whose end effector trails the square by metres is not the paper's.
LAG_ALLOWANCE_M = 0.02 * PAPER_SQUARE_SIDE
#: the laws of the study, each with its settings type (the paper's gains as defaults)
STUDY_LAWS = {law.name: law.settings_type for law in (NONADAPTIVE, MSAC)}


@dataclass(frozen=True)
class Reading:
    """What one law tracks, and the reference model it runs beside."""

    tracks: Tracks
    reference: ReferenceSettings

    def as_dict(self) -> dict:
        return {"tracks": self.tracks.value, "reference": self.reference.as_dict()}

    @classmethod
    def from_dict(cls, d: dict) -> "Reading":
        return cls(Tracks.parse(d["tracks"]), ReferenceSettings.from_dict(d["reference"]))


@dataclass(frozen=True)
class Interpretation:
    """The elbow, and a ``Reading`` per law (by law name)."""

    elbow: Elbow
    readings: dict = field(default_factory=dict)

    def for_law(self, law: Law | str) -> Reading:
        name = law_named(law).name
        if name not in self.readings:
            raise ValueError(f"the interpretation has no reading for law {name!r}; it has "
                             f"{', '.join(self.readings)}")
        return self.readings[name]

    def as_dict(self) -> dict:
        return {"elbow": self.elbow.value,
                **{name: r.as_dict() for name, r in self.readings.items()}}

    def reading(self) -> dict:
        """What changes the runs: ``as_dict`` without the reference model of a law that
        tracks the raw command (it runs beside such a law but never enters it)."""
        out = self.as_dict()
        for name in self.readings:
            if out[name]["tracks"] == Tracks.COMMAND.value:
                out[name].pop("reference")
        return out

    @classmethod
    def from_dict(cls, d: dict) -> "Interpretation":
        return cls(Elbow.parse(d["elbow"]), {name: Reading.from_dict(v) for name, v in
                                             d.items() if name != "elbow"})


def paper_interpretation() -> Interpretation:
    """The reading the library's defaults carry (``control.presets``)."""
    return Interpretation(Elbow(presets.PAPER_ELBOW), {
        name: Reading(cls().tracks, ReferenceSettings()) for name, cls in STUDY_LAWS.items()})


@dataclass
class Outcome:
    scenario: Scenario
    reading: Reading
    result: SimResult
    metrics: Metrics

    @property
    def quoted_overshoot(self) -> list[float]:
        """Our overshoot at the corners the paper quotes."""
        return [self.metrics.overshoot_m[i] for i in self.scenario.corners]


def scenario_settings(sc: Scenario, tracks: Tracks, **options):
    """The paper's settings of the scenario's law, tracking ``tracks``."""
    return STUDY_LAWS[sc.law.name](tracks=tracks, **options)


def run_scenario(sc: Scenario, interpretation: Interpretation, *, repetitions: int | None = None,
                 gain_options: dict | None = None, **sim_options) -> Outcome:
    """Simulate one scenario (paper gains) and measure it; ``repetitions`` overrides the
    scenario's number of laps, ``gain_options`` the law's extra settings."""
    params = paper_parameters().with_joints(stiffness=sc.stiffness)
    model = build_model(sc.model, params, rotor_coupling=sc.rotor_coupling)
    reading = interpretation.for_law(sc.law)
    gains = scenario_settings(sc, reading.tracks, **(gain_options or {}))
    result = simulate(model, square(repetitions=repetitions or sc.repetitions), gains,
                      reading.reference, elbow=interpretation.elbow, **sim_options)
    return Outcome(sc, reading, result, evaluate(result))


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
