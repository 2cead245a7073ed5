"""A wheel that works: built from the sources, installed into a fresh venv, used from a
folder outside the checkout, it carries the C runtime, the Makefile and generated_c/."""

import os
import shutil
import subprocess
import sys
import venv
from pathlib import Path

import pytest

from fjmodel.codegen.resources import generated_dir, source_tree

#: the C builds, the wheel, the FMUs and the long runs: make test, not make test-fast
pytestmark = pytest.mark.slow

ROOT = source_tree()


def _copy_sources(dst: Path) -> None:
    shutil.copytree(ROOT, dst, ignore=shutil.ignore_patterns(
        ".venv", "build", ".git", "__pycache__", "*.egg-info", "reproduction", "figures",
        ".pytest_cache"))


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    if ROOT is None:
        pytest.skip("not a source checkout: no wheel to build")
    if shutil.which("gcc") is None or shutil.which("make") is None:
        pytest.skip("gcc and make are needed to use the wheel's C")
    tmp = tmp_path_factory.mktemp("wheel")
    src = tmp / "src"
    _copy_sources(src)
    r = subprocess.run([sys.executable, "-m", "pip", "wheel", "-q", "--no-deps",
                        "--no-build-isolation", "-w", str(tmp / "dist"), str(src)],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    (wheel,) = (tmp / "dist").glob("fjmodel-*.whl")
    env_dir = tmp / "venv"
    venv.create(env_dir, with_pip=False)   # no ensurepip (12 s): this pip installs into it
    py = env_dir / "bin" / "python"
    # the dependencies come from this environment's site-packages (no download); the
    # fjmodel under test is the wheel's, installed in the new venv's own site-packages
    site = subprocess.run([str(py), "-c", "import sysconfig; print(sysconfig.get_paths()"
                           "['purelib'])"], capture_output=True, text=True).stdout.strip()
    deps = [p for p in sys.path if p.endswith("site-packages")]
    Path(site, "zz_dependencies.pth").write_text("\n".join(deps) + "\n")
    r = subprocess.run([sys.executable, "-m", "pip", "--python", str(py), "install", "-q",
                        "--no-deps", "--no-index", str(wheel)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    work = tmp / "work"
    work.mkdir()
    # the checkout's build root: its folders are keyed by the digest of every C file, the
    # Makefile and the harness a build reads (codegen.build.content_key), so the wheel's C
    # reuses a build only where its files are byte-identical to the checkout's, and builds
    # its own where one is missing or differs
    from fjmodel.codegen.resources import build_root
    env = {**os.environ, "FJMODEL_BUILD_DIR": str(build_root())}
    env.pop("PYTHONPATH", None)
    return env_dir / "bin" / "fjm", work, env


def _fjm(installed, *args, check=True):
    fjm, work, env = installed
    r = subprocess.run([str(fjm), *args], capture_output=True, text=True, cwd=work, env=env)
    if check:
        assert r.returncode == 0, r.stdout + r.stderr
    return r


def test_wheel_runs_outside_the_checkout(installed):
    fjm, work, env = installed
    out = _fjm(installed, "--version").stdout
    assert "fjmodel" in out
    where = subprocess.run([str(fjm.parent / "python"), "-c", "import fjmodel; "
                            "print(fjmodel.__file__)"], capture_output=True, text=True,
                           cwd=work, env=env).stdout
    assert str(ROOT) not in where and "site-packages" in where


def test_wheel_codegen_check_c_and_c_report(installed):
    _, work, _ = installed
    r = _fjm(installed, "codegen", check=False)
    assert r.returncode == 2 and "needs --out DIR" in r.stderr
    _fjm(installed, "codegen", "--out", "gen")
    committed = {p.name: p.read_bytes() for p in generated_dir().iterdir() if p.is_file()}
    fresh = {p.name: p.read_bytes() for p in (work / "gen").iterdir()}
    assert fresh == committed                 # the wheel generates what the checkout holds
    r = _fjm(installed, "check-c", "--generated", "gen", "--samples", "20")
    assert "all met" in r.stdout
    r = _fjm(installed, "c-report", "--min-ms", "1")
    assert "fj_msac_step" in r.stdout
