"""The reproduction end to end (shortened) and the stored calibration."""

import json
import math

import numpy as np
import pytest

from fjmodel.study.calibrate import SearchGrid, calibrate, evaluate_candidate
from fjmodel.control.settings import ReferenceForm, ReferenceStart, Tracks
from fjmodel.study.paper import SCENARIOS, scenario
from fjmodel.study.report import TOLERANCE_M, TOLERANCE_REL, reproduce
from fjmodel.study.scenarios import (CALIBRATION_FILE, Reading, calibrated, paper_interpretation,
                                     run_scenario, score)
from fjmodel.core.kinematics import Elbow

#: the C builds, the wheel, the FMUs and the long runs: make test, not make test-fast
pytestmark = pytest.mark.slow


def test_shortened_reproduce_writes_report_json_and_figures(tmp_path):
    only = ["linear_nonadaptive", "linear_adaptive", "nonlinear_nonadaptive"]
    res = reproduce(tmp_path, only=only, long=False, progress=lambda msg: None)
    data = json.loads((tmp_path / "results.json").read_text())
    assert [s["name"] for s in data["scenarios"]] == only
    for s in data["scenarios"]:
        for key in ("name", "model", "stiffness", "rotor_coupling", "controller",
                    "repetitions", "tracks", "reference", "overshoot_m", "peak_torque_Nm",
                    "paper"):
            assert key in s
        assert set(s["reference"]) == {"form", "wn", "xi", "initial"}
        assert s["tracks"] in ("command", "reference", "reference_position")
        assert len(s["overshoot_m"]) == len(s["paper"]["overshoot_m"]) == 3
    nl = data["scenarios"][2]
    np.testing.assert_allclose(nl["overshoot_m"], [0.207] * 3, rtol=0.02)
    report = (tmp_path / "report.md").read_text()
    assert "| linear_nonadaptive (fitted) | Figs. 6, 8, 9 | 1 | 0.553 |" in report
    assert "Errata" in report and "swapped" in report
    for png in ("fig04_stiffness.png", "fig06_nonadaptive_linear.png", "fig08_joint1_torque.png",
                "fig14_nonadaptive_nonlinear.png"):
        assert (tmp_path / png).read_bytes()[:4] == b"\x89PNG"
    assert res["figures"] and "seconds" not in res
    again = tmp_path / "again"
    reproduce(again, only=only, long=False, figures=False, progress=lambda msg: None)
    first = json.loads((tmp_path / "results.json").read_text())
    second = json.loads((again / "results.json").read_text())
    assert first["scenarios"] == second["scenarios"]          # no wall time, same numbers


def test_long_runs_section(tmp_path):
    """Two laps instead of twenty: the k = 200 plant already diverges in its second lap
    under the paper's law, and stays bounded under the bounded adaptation."""
    res = reproduce(tmp_path, only=["linear_adaptive"], laps=2, progress=lambda msg: None)
    runs = {(r["scenario"], r["bounds"] is None): r for r in res["long_runs"]}
    paper_k200 = runs[("uncertain_adaptive", True)]
    assert paper_k200["diverged_in_lap"] == 2
    assert paper_k200["first_positive_abscissa_s"] <= paper_k200["diverged_at_s"]
    for name in ("linear_adaptive", "uncertain_adaptive", "nonlinear_adaptive"):
        assert runs[(name, False)]["diverged_at_s"] is None
    rem = res["remedy"]
    assert rem["kp_integral_max"] == 10.0 and 0 < rem["kd_integral_max"] < 20
    linear_rows = [s for s in rem["one_lap"] if s["model"] == "linear"]
    assert linear_rows and all(all(s["overshoot_within_tolerance"]) for s in linear_rows)
    report = (tmp_path / "report.md").read_text()
    for heading in ("## After the paper stops: long runs", "## Stability map",
                    "## A remedy: bounded adaptation", "rejected: ",
                    "## The comparison with Slotine–Li (ref. [56])", "| k500 | sli | "):
        assert heading in report
    for png in ("long_runs.png", "stability_maps.png", "sli_comparison.png"):
        assert (tmp_path / png).read_bytes()[:4] == b"\x89PNG"
    # the comparison rides along with the long runs (both in results.json)
    laws = {(r["plant"], r["law"]) for r in res["sli_comparison"]["rows"]}
    assert ("k200", "sli") in laws and ("nonlinear", "msac") in laws


def test_every_adaptive_overshoot_reproduces_the_paper():
    """All 14 adaptive overshoots of Section VI within 3 % or 3 mm, 11 of them out of
    sample (k = 200, the nonlinear joint, laps 2-5)."""
    interp = paper_interpretation()
    for name in ("linear_adaptive", "linear_adaptive_5x", "uncertain_adaptive",
                 "nonlinear_adaptive"):
        o = run_scenario(scenario(name), interp)
        for ours, paper in zip(o.quoted_overshoot, o.scenario.paper_overshoot_m):
            assert abs(ours - paper) <= max(TOLERANCE_M, TOLERANCE_REL * paper), (name, ours)


def test_presets_are_the_calibration():
    """fjmodel.control.presets carries fjm calibrate's best reading, not a hand-tuned one."""
    assert paper_interpretation().reading() == calibrated().reading()


def test_unknown_scenario_is_an_error(tmp_path):
    with pytest.raises(ValueError, match="allowed: linear_nonadaptive"):
        reproduce(tmp_path, only=["square_dance"])


def test_stored_calibration_reproduces_its_own_score():
    """calibration.json was written by `fjm calibrate --write`, not by hand: its best
    settings, simulated again, give the score it records."""
    data = json.loads(CALIBRATION_FILE.read_text())
    interp = calibrated()
    for law, name in (("nonadaptive", "linear_nonadaptive"), ("msac", "linear_adaptive")):
        sc = scenario(name)
        outcome = run_scenario(sc, interp, **data["search"]["simulation"])
        s, residuals = score(outcome)
        assert s == pytest.approx(data["fit"][law]["score"], rel=1e-6, abs=1e-9)
        assert residuals == data["fit"][law]["residuals"]
    assert data["search"]["candidates"] > 1000


def test_stored_calibration_beats_its_neighbours():
    data = json.loads(CALIBRATION_FILE.read_text())
    interp = calibrated()
    law = interp.for_law("msac")
    assert law.tracks is not Tracks.COMMAND        # MSAC tracks a reference model
    best = data["fit"]["msac"]["score"]
    ref = law.reference
    for dwn, dxi in ((1.05, 0), (1 / 1.05, 0), (1, 0.02), (1, -0.02)):
        settings = law.__class__(law.tracks, ref.__class__(ref.form, ref.wn * dwn,
                                                           ref.xi + dxi, ref.initial))
        r = evaluate_candidate(("msac", interp.elbow, settings))
        assert r["score"] >= best - 1e-9


def test_calibrate_on_a_tiny_grid():
    grid = SearchGrid(elbows=(Elbow.UP,), tracks=(Tracks.REFERENCE_POSITION,),
                      forms=(ReferenceForm.SECOND_ORDER,), initials=(ReferenceStart.AT_REST,),
                      wn=(9.0,), xi=(0.85,), refine=False)
    rec = calibrate(grid, workers=1, progress=None)
    assert rec["search"]["candidates"] == 4
    assert rec["best"]["elbow"] == "up"
    assert rec["best"]["nonadaptive"]["tracks"] == "command"     # exact: 0.553 m, 52.9 N·m
    assert rec["fit"]["nonadaptive"]["score"] < 0.02
    assert rec["best"]["msac"]["tracks"] == "reference_position"
    ev = rec["readings"]["msac/command"]
    assert ev["runs"] == 1 and ev["diverged"] == 1 and ev["verdict"].startswith("rejected")
    assert rec["readings"]["msac/reference_position/second_order"]["verdict"] == "chosen"
    assert math.isinf(evaluate_candidate(
        ("msac", Elbow.UP, Reading.from_dict(
            {"tracks": "command", "reference": {"form": "second_order", "wn": 1, "xi": 1,
                                                "initial": "at_rest"}})))["score"])


def test_every_paper_scenario_has_numbers():
    assert len(SCENARIOS) == 8
    for s in SCENARIOS:
        assert len(s.corners) == len(s.paper_overshoot_m)
