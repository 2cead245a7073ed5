"""Your model against ours (``fjmodel.compare``, ``fjm compare --against``): a hand-coded
model that agrees, and planted bugs that are named by quantity, entry and sample."""

import dataclasses
import importlib.util
from pathlib import Path

import numpy as np
import pytest

import fjmodel as fj
from fjmodel.cli import main
from fjmodel.study.candidate import compare, format_departures, load_callable

ROOT = Path(__file__).resolve().parents[1]
HANDCODED = ROOT / "examples" / "handcoded_arm.py"


@pytest.fixture(scope="module")
def hc():
    spec = importlib.util.spec_from_file_location("handcoded_arm", HANDCODED)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.fixture(scope="module")
def vertical():
    return fj.load_parameters(ROOT / "examples" / "arms" / "vertical_3link.toml")


def test_the_handcoded_arm_agrees_with_the_energies(hc, vertical):
    rows = compare(hc.xdot, vertical, kind="linear", mass_matrix=hc.mass_matrix,
                   n_samples=100)
    assert [(r.quantity, r.verdict) for r in rows] == [("xdot", "agree"), ("M", "agree")]
    assert max(r.max_rel for r in rows) < 1e-13 and format_departures(rows) == ""


@pytest.mark.parametrize("n", [1, 2, 4])
def test_any_number_of_links_with_random_arms(hc, n):
    (row,) = compare(hc.xdot, kind="linear", n_links=n, n_samples=30, seed=n)
    assert row.verdict == "agree", row


def test_a_planted_gravity_typo_is_named(hc, vertical):
    """g = 9.80 instead of 9.81 in the candidate: the link accelerations depart, the
    motor ones and the rates do not."""
    def planted(x, tau, params):
        return hc.xdot(x, tau, dataclasses.replace(params, gravity=9.80))
    (row,) = compare(planted, vertical, kind="linear", n_samples=40)
    assert row.verdict == "MISMATCH"
    assert row.entries == ("d(dq1)/dt", "d(dq2)/dt", "d(dq3)/dt")
    assert row.samples == (0, 1, 2, 3, 4) and 0 <= row.worst_sample < 40
    assert "departs in d(dq1)/dt, d(dq2)/dt, d(dq3)/dt at samples 0, 1, 2, 3, 4" in \
        format_departures([row])


def test_a_planted_mass_matrix_entry_is_named(hc, vertical):
    def planted(q, params):
        M = hc.mass_matrix(q, params)
        M[1, 2] *= 1 + 1e-6
        return M
    rows = compare(hc.xdot, vertical, kind="linear", mass_matrix=planted, n_samples=10)
    assert rows[0].verdict == "agree" and rows[1].verdict == "MISMATCH"
    assert rows[1].entries == ("M23",)


def test_a_candidate_of_the_wrong_model_is_refused_by_its_numbers(hc, vertical):
    """The hand-coded Spong model is not the nonlinear model (cubic springs, link
    friction, the rotors' inertial coupling): every acceleration departs but the first
    rotor's, which sits on the base (no coupling) and has a linear joint in this file."""
    (row,) = compare(hc.xdot, vertical, kind="nonlinear", n_samples=10)
    assert row.verdict == "MISMATCH"
    assert row.entries == ("d(dq1)/dt", "d(dq2)/dt", "d(dq3)/dt", "d(dqm2)/dt", "d(dqm3)/dt")


@pytest.mark.parametrize("candidate, message", [
    (lambda x, tau, p: np.zeros(3), r"returned shape \(3,\); expected \(12,\)"),
    (lambda x, tau, p: 1 / 0, "raised ZeroDivisionError"),
    (lambda x, tau, p: "fast", "not numbers"),
    ("xdot", "must be a callable"),
])
def test_bad_candidates_are_one_line(vertical, candidate, message):
    with pytest.raises(ValueError, match=message) as err:
        compare(candidate, vertical, kind="linear", n_samples=2)
    assert "\n" not in str(err.value)


def test_a_nan_from_the_candidate_is_a_mismatch(hc, vertical):
    def nan_at_two(x, tau, params):
        out = hc.xdot(x, tau, params)
        out[4] = np.nan
        return out
    (row,) = compare(nan_at_two, vertical, kind="linear", n_samples=3)
    assert row.verdict == "MISMATCH" and row.entries == ("d(dq2)/dt",)


def test_load_callable(tmp_path):
    assert load_callable(f"{HANDCODED}:xdot").__name__ == "xdot"
    bad = tmp_path / "bad.py"
    bad.write_text("def f(:\n")
    for spec, exc, msg in ((f"{HANDCODED}:nope", ValueError, "has no function 'nope'"),
                           (f"{HANDCODED}", ValueError, "FILE.py:FUNCTION"),
                           (f"{tmp_path}/none.py:f", OSError, "no such file"),
                           (f"{bad}:f", ValueError, "line 1: SyntaxError")):
        with pytest.raises(exc, match=msg):
            load_callable(spec)


def test_the_cli(capsys, vertical):
    args = ["compare", "--against", f"{HANDCODED}:xdot", "--mass-matrix",
            f"{HANDCODED}:mass_matrix", "--model", "linear", "--params",
            str(ROOT / "examples" / "arms" / "vertical_3link.toml"), "--samples", "20"]
    assert main(args) == 0
    out = capsys.readouterr().out
    assert "candidate vs linear" in out and "MISMATCH" not in out
    assert main(args[:5] + ["--model", "nonlinear", "--samples", "5"]) == 1
    assert "departs in" in capsys.readouterr().out
    assert main(["compare", "--params", "x.toml"]) == 2
    assert "needs --against" in capsys.readouterr().err
