"""The reproduction end to end (shortened) and the stored calibration."""

import json
import math

import numpy as np
import pytest

from fjmodel.calibrate import SearchGrid, calibrate, evaluate_candidate
from fjmodel.gains import ReferenceForm, ReferenceStart
from fjmodel.paper import SCENARIOS, scenario
from fjmodel.report import reproduce
from fjmodel.scenarios import CALIBRATION_FILE, calibrated, run_scenario, score
from fjmodel.trajectory import Elbow


def test_shortened_reproduce_writes_report_json_and_figures(tmp_path):
    only = ["linear_nonadaptive", "linear_adaptive", "nonlinear_nonadaptive"]
    res = reproduce(tmp_path, only=only, progress=lambda msg: None)
    data = json.loads((tmp_path / "results.json").read_text())
    assert [s["name"] for s in data["scenarios"]] == only
    for s in data["scenarios"]:
        for key in ("name", "model", "stiffness", "rotor_coupling", "controller",
                    "repetitions", "tracks", "reference", "overshoot_m", "peak_torque_Nm",
                    "paper"):
            assert key in s
        assert set(s["reference"]) == {"form", "wn", "xi", "initial"}
        assert s["tracks"] in ("command", "reference")
        assert len(s["overshoot_m"]) == len(s["paper"]["overshoot_m"]) == 3
    nl = data["scenarios"][2]
    np.testing.assert_allclose(nl["overshoot_m"], [0.207] * 3, rtol=0.02)
    report = (tmp_path / "report.md").read_text()
    assert "| linear_nonadaptive (fitted) | Figs. 6, 8, 9 | 1 | 0.553 |" in report
    assert "Errata" in report and "swapped" in report
    for png in ("fig04_stiffness.png", "fig06_nonadaptive_linear.png", "fig08_joint1_torque.png",
                "fig14_nonadaptive_nonlinear.png"):
        assert (tmp_path / png).read_bytes()[:4] == b"\x89PNG"
    assert res["figures"] and res["seconds"] > 0


def test_unknown_scenario_is_an_error(tmp_path):
    with pytest.raises(ValueError, match="allowed: linear_nonadaptive"):
        reproduce(tmp_path, only=["square_dance"])


def test_stored_calibration_reproduces_its_own_score():
    """calibration.json was written by `fjm calibrate --write`, not by hand: its best
    settings, simulated again, give the score it records."""
    data = json.loads(CALIBRATION_FILE.read_text())
    interp = calibrated()
    for law in ("nonadaptive", "adaptive"):
        sc = scenario(f"linear_{law}")
        outcome = run_scenario(sc, interp, **data["search"]["simulation"])
        s, residuals = score(outcome)
        assert s == pytest.approx(data["fit"][law]["score"], rel=1e-6, abs=1e-9)
        assert residuals == data["fit"][law]["residuals"]
    assert data["search"]["candidates"] > 1000


def test_stored_calibration_beats_its_neighbours():
    data = json.loads(CALIBRATION_FILE.read_text())
    interp = calibrated()
    law = interp.adaptive
    if law.tracks.value != "reference":
        pytest.skip("the adaptive law does not track the reference model")
    best = data["fit"]["adaptive"]["score"]
    ref = law.reference
    for dwn, dxi in ((1.1, 0), (1 / 1.1, 0), (1, 0.05), (1, -0.05)):
        settings = law.__class__(law.tracks, ref.__class__(ref.form, ref.wn * dwn,
                                                           ref.xi + dxi, ref.initial))
        r = evaluate_candidate(("adaptive", interp.elbow, settings))
        assert r["score"] >= best - 1e-9


def test_calibrate_on_a_tiny_grid():
    grid = SearchGrid(elbows=(Elbow.UP,), forms=(ReferenceForm.SECOND_ORDER,),
                      initials=(ReferenceStart.ON_COMMAND,), wn=(1.0,), xi=(0.8,), refine=False)
    rec = calibrate(grid, workers=1, progress=None)
    assert rec["search"]["candidates"] == 4
    assert rec["best"]["elbow"] == "up"
    assert rec["best"]["nonadaptive"]["tracks"] == "command"     # exact: 0.553 m, 52.9 N·m
    assert rec["fit"]["nonadaptive"]["score"] < 0.01
    ev = rec["evidence"]["adaptive/command_tracking"]
    assert ev["runs"] == 1 and ev["diverged"] == 1
    assert math.isinf(evaluate_candidate(
        ("adaptive", Elbow.UP, calibrated().nonadaptive.__class__.from_dict(
            {"tracks": "command", "reference": {"form": "second_order", "wn": 1, "xi": 1,
                                                "initial": "at_rest"}})))["score"])


def test_every_paper_scenario_has_numbers():
    assert len(SCENARIOS) == 8
    for s in SCENARIOS:
        assert len(s.corners) == len(s.paper_overshoot_m)
