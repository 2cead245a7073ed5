"""The commands that generate and build C for a report or a check in a temporary folder
remove it after them: a user's temporary directory does not fill up run after run."""

import shutil
import tempfile
from importlib.util import find_spec
from pathlib import Path

import pytest

from fjmodel.cli import main

ROOT = Path(__file__).resolve().parents[1]
pytestmark = pytest.mark.slow


@pytest.fixture
def temporary(tmp_path, monkeypatch):
    """An empty folder as tempfile's, and as the processes' (TMPDIR)."""
    folder = tmp_path / "tmp"
    folder.mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(folder))
    monkeypatch.setenv("TMPDIR", str(folder))
    return folder


def test_c_report_of_an_arm_leaves_no_folder(temporary, capsys):
    assert main(["c-report", "--params", str(ROOT / "examples" / "arms" / "lab_2link.toml"),
                 "--min-ms", "1"]) == 0
    assert "fj_linear_forward_dynamics" in capsys.readouterr().out
    assert list(temporary.iterdir()) == []


@pytest.mark.skipif(find_spec("example_robot_data") is None and
                    find_spec("cmeel") is None, reason="example-robot-data not installed")
def test_a_robots_check_and_report_leave_no_folder(temporary, tmp_path, capsys):
    from fjmodel.core.urdf import example_urdf
    urdf = str(example_urdf("ur5"))
    gen = tmp_path / "gen"
    assert main(["codegen", "--urdf", urdf, "--out", str(gen)]) == 0
    assert main(["check-c", "--urdf", urdf, "--generated", str(gen), "--samples", "10"]) == 0
    assert main(["c-report", "--urdf", urdf, "--generated", str(gen)]) == 0
    assert "all met" in capsys.readouterr().out
    assert list(temporary.iterdir()) == []


def test_the_mcu_report_leaves_no_folder(temporary, capsys):
    if shutil.which("arm-none-eabi-gcc") is None:
        pytest.skip("arm-none-eabi-gcc not installed (Debian: gcc-arm-none-eabi "
                    "libnewlib-arm-none-eabi; .ci/run installs it)")
    assert main(["c-report", "--target", "cortex-m4f"]) == 0
    assert "fj_msac_step" in capsys.readouterr().out
    assert list(temporary.iterdir()) == []


def test_the_single_precision_check_leaves_no_folder(temporary, tmp_path, capsys):
    gen = tmp_path / "single"
    assert main(["codegen", "--precision", "single", "--out", str(gen)]) == 0
    assert main(["check-c", "--generated", str(gen), "--precision", "single",
                 "--samples", "20"]) == 0
    assert "all met" in capsys.readouterr().out
    assert list(temporary.iterdir()) == []
