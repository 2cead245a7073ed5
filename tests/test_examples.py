"""The examples a user starts from (examples/*.py) run, and say what they should."""

import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

#: the C builds, the wheel, the FMUs and the long runs: make test, not make test-fast
pytestmark = pytest.mark.slow

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def _run(script: str, *args) -> str:
    r = subprocess.run([sys.executable, str(EXAMPLES / script), *map(str, args)],
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stdout + r.stderr
    return r.stdout


def test_equations_of_the_vertical_arm(tmp_path):
    out = _run("equations_vertical_3link.py", tmp_path)
    assert "M33 = I_3 + lc_3**2*m_3" in out and "rotor_coupling='energy'" in out
    tex = (tmp_path / "vertical_3link_equations.tex").read_text()
    assert "\\cos" in tex and "g" in tex


def test_check_my_model():
    out = _run("check_my_model.py")
    assert out.count("agree") == 2 and "departs in d(dq1)/dt, d(dq2)/dt, d(dq3)/dt" in out


def test_linearize_my_arm(tmp_path):
    pytest.importorskip("control")
    out = _run("linearize_my_arm.py", tmp_path)
    assert "12 poles" in out and "DC gain x -> x: 1.0000" in out
    assert (tmp_path / "bode_vertical_3link.png").stat().st_size > 10_000


def test_pick_and_place(tmp_path):
    out = _run("pick_and_place.py", tmp_path)
    assert "at the 5 stops" in out and out.count("max error") == 2
    for law in ("nonadaptive", "msac"):
        assert (tmp_path / f"pick_and_place_{law}.png").exists()
        assert (tmp_path / f"pick_and_place_{law}.csv").stat().st_size > 100_000


def test_c_controller(tmp_path):
    if shutil.which("gcc") is None and shutil.which("cc") is None:
        pytest.skip("no C compiler")
    out = _run("c_controller.py", tmp_path)
    assert "largest gap to Python's continuous-time run" in out
    assert (tmp_path / "gen" / "MANIFEST.json").exists() and (tmp_path / "c_loop").exists()


def test_panda_elastic(tmp_path):
    pytest.importorskip("yourdfpy")
    pytest.importorskip("pinocchio")
    out = _run("robots/panda_elastic.py", tmp_path)
    assert "panda: 7 joints" in out and (tmp_path / "panda_torsions.png").exists()
    worst = float(out.split("random states): ")[1].split(" relative")[0])
    assert worst < 1e-10


def test_panda_pick_place(tmp_path):
    pytest.importorskip("yourdfpy")
    out = _run("robots/panda_pick_place.py", tmp_path)
    assert out.count("(reached)") == 3 and "lowest joint resonance" in out
    assert "panda_hand_tcp along a 22-cm line in 2 s (task-space msac)" in out
    for name in ("panda_pick_place.png", "panda_task_line.png"):
        assert (tmp_path / name).read_bytes()[:4] == b"\x89PNG"


def test_panda_c_loop(tmp_path):
    """The Panda's C loop at 1 kHz: equal to the same sampled loop in Python to
    floating-point order, and within the 1-kHz hold's effect of the continuous loop."""
    pytest.importorskip("yourdfpy")
    if shutil.which("gcc") is None:
        pytest.skip("gcc not installed")
    out = _run("robots/panda_c_loop.py", tmp_path)
    python = float(re.search(r"sampled loop: ([\d.e+-]+) rad", out).group(1))
    continuous = float(re.search(r"continuous loop \(simulate_robot\): ([\d.e+-]+) rad",
                                 out).group(1))
    assert python < 1e-10 and 0 < continuous < 5e-3, out


def test_panda_fmu(tmp_path):
    pytest.importorskip("fmpy")
    pytest.importorskip("yourdfpy")
    out = _run("robots/panda_fmu.py", tmp_path)
    worst = [float(v) for v in re.findall(r"within ([\d.e+-]+) m", out)]
    assert len(worst) == 3 and max(worst) < 1e-6, out
