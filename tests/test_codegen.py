"""The generated C: fresh, strict, heap-free, equal to the Python model, memory-clean."""

import json
import re
import shutil
import subprocess

import numpy as np
import pytest

from fjmodel import NonadaptiveSettings, build_model, paper_parameters
from fjmodel.codegen.build import build, run_harness
from fjmodel.codegen.check import (CVODES_TOLERANCE, KERNEL_TOLERANCE, RK4_TOLERANCE,
                                   api_contract, api_expected_torques,
                                   closed_loop_differences, kernel_differences)
from fjmodel.codegen.generate import check_fresh
from fjmodel.codegen.registry import ExportConfig, registry
from fjmodel.codegen.resources import codegen_dir, generated_dir
from fjmodel.sim.simulate import simulate
from fjmodel.sim.trajectory import square

#: the C builds, the wheel, the FMUs and the long runs: make test, not make test-fast
pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def gcc_build():
    if shutil.which("gcc") is None:
        pytest.skip("gcc not installed")
    return build("c", cc="gcc")        # content-keyed: the CLI's and the wheel's build of it


def test_an_export_generated_again_compiles_nothing(gcc_build, tmp_path):
    """A byte-identical export generated again (newer files: make alone would compile it
    all again) builds in the same content-keyed folder without touching an object."""
    from fjmodel.codegen.generate import generate
    objects = sorted(gcc_build.directory.glob("*/*.o"))
    before = [p.stat().st_mtime_ns for p in objects]
    generate(tmp_path / "gen", ExportConfig.paper())
    again = build("c", cc="gcc", generated=tmp_path / "gen", target="shared")
    assert again.directory == gcc_build.directory and again.shared.is_file()
    assert [p.stat().st_mtime_ns for p in objects] == before


def test_generated_c_is_fresh():
    stale = check_fresh()
    assert not stale, f"generated_c/ is stale: {', '.join(stale)}; run make generate"


def test_manifest_records_version_and_hashes():
    import casadi as ca
    m = json.loads((generated_dir() / "MANIFEST.json").read_text())
    assert m["casadi"] == ca.__version__
    names = {e.name for e in registry()}
    assert set(m["functions"]) == names
    for entry in m["functions"].values():
        assert re.fullmatch(r"[0-9a-f]{64}", entry["c_sha256"]) and entry["n_instructions"] > 0
    assert m["configuration"]["laws"] == ["nonadaptive", "msac", "sli"]


def test_headers_document_every_port():
    for e in registry():
        text = (generated_dir() / f"{e.name}.h").read_text()
        assert "Inputs (arg[i], in this order):" in text and "do not edit" in text
        for port in e.inputs + e.outputs:
            assert f"{port.name}[{len(port.entries)}] = [{', '.join(port.entries)}]" in text


@pytest.mark.parametrize("cc", ["gcc", "clang"])
def test_strict_build_without_warnings(cc):
    """-std=c99 -Wall -Wextra -Werror -pedantic (plus -Wno-unused-parameter for the
    generated files): any warning fails the build. The build is the shared one of the
    other C tests: its folder is keyed by all it reads (the C, the Makefile and so its
    flags, the compiler's version), and an object is there only if its compile passed
    those flags, so a complete folder is the proof (one build per configuration)."""
    if shutil.which(cc) is None:
        pytest.skip(f"{cc} not installed (.ci/run installs it from Debian)")
    c = build("c", cc=cc)
    for artefact in (c.static, c.shared, c.harness_library, c.sim, c.bench, c.api_test):
        assert artefact.exists()
    assert len(list(c.directory.glob("gen/*.o"))) >= len(registry())    # all compiled


def test_library_has_no_heap_no_io_no_mutable_globals(gcc_build):
    assert len(gcc_build.objects()) == len(registry()) + 1   # kernels and the embedded API
    forbidden = {"malloc", "calloc", "realloc", "free", "fopen", "fprintf", "printf", "puts",
                 "fwrite", "fputs", "putchar"}
    for obj in gcc_build.objects():
        out = subprocess.run(["nm", str(obj)], capture_output=True, text=True,
                             check=True).stdout
        undefined = {line.split()[-1] for line in out.splitlines() if " U " in line}
        assert not undefined & forbidden, f"{obj.name} uses {undefined & forbidden}"
        writable = [line for line in out.splitlines() if re.search(r" [bBdDcC] ", line)]
        assert not writable, f"{obj.name} has mutable globals: {writable}"


def test_kernels_equal_casadi(gcc_build):
    diffs = kernel_differences(gcc_build, n=1000, seed=3)
    assert len(diffs) == len(registry())
    bad = {k: v for k, v in diffs.items() if not v <= KERNEL_TOLERANCE}
    assert not bad, bad


def test_harness_equals_python(gcc_build):
    for r in closed_loop_differences(gcc_build):
        assert r.vs_python_rk4_m <= RK4_TOLERANCE, r
        assert r.vs_cvodes_m <= CVODES_TOLERANCE, r
        # every law has its embedded API: sampling at 1 kHz with zero-order hold costs
        # under 5 mm, and the overshoots move by under 2 mm (reported by fjm check-c: 1.5 mm
        # at the first corner of the adaptive linear run, where the command's velocity
        # step enters K_pe at full size)
        assert 0 < r.sampled_vs_continuous_m < 5e-3, r
        for a, b in zip(r.overshoot_continuous_m, r.overshoot_sampled_m):
            assert abs(a - b) < 2e-3, r


def test_harness_csv_columns(gcc_build):
    run = run_harness(gcc_build.sim, "linear", "nonadaptive", stiffness=200.0)
    for col in ("t", "x", "y", "x_d", "y_d", "tau1", "tau2", "x_m", "y_m"):
        assert col in run
    assert run["t"][-1] == pytest.approx(60.0) and len(run["t"]) == 6001


@pytest.mark.parametrize("argv", [
    ["--model", "elastic", "--law", "msac"],
    ["--model", "linear", "--law", "msac", "--steps", "0"],
    ["--model", "linear", "--law", "msac", "--laps", "1000"],
    ["--model", "linear", "--law", "msac", "--stiffness", "-3"],
    ["--model", "linear", "--law", "msac", "--every", "20", "--steps", "10"],
])
def test_harness_rejects_bad_arguments(gcc_build, argv):
    r = subprocess.run([str(gcc_build.sim)] + argv, capture_output=True, text=True)
    assert r.returncode == 2 and "usage" in r.stderr


def _first_torques(law: str) -> list[float]:
    """Python's first torques of one law of the paper's export (in FJ_CONTROLLERS order)."""
    config = ExportConfig.paper()
    k = [s.law.name for s in config.settings].index(law)
    return api_expected_torques(config)[2 * k:2 * k + 2]


def _api_test(c, wrapper=()):
    return api_contract(c, ExportConfig.paper(), wrapper)


def test_embedded_api_contract(gcc_build):
    r = _api_test(gcc_build)
    assert r.returncode == 0, r.stdout
    assert re.search(r"^\d+ passed, 0 failed$", r.stdout, flags=re.M), r.stdout
    np.testing.assert_allclose(_first_torques("msac"), [93.4, 53.3], rtol=1e-3)  # the paper's
    for law in ("nonadaptive", "msac", "sli"):   # every exported law has its API, checked
        assert re.search(rf"^controller {law}: 1\d checks$", r.stdout, re.M), r.stdout
    assert subprocess.run([str(gcc_build.api_test)], capture_output=True).returncode == 2


def test_sanitizers_run_clean():
    if shutil.which("gcc") is None:
        pytest.skip("gcc not installed")
    c = build("test-san", cc="gcc", SAN="1")
    for model, law, mode in (("nonlinear", "msac", "sampled"),
                             ("linear", "nonadaptive", "continuous")):
        run = run_harness(c.sim, model, law, mode=mode)
        assert "runtime error" not in run["stderr"] and "Sanitizer" not in run["stderr"]
    r = _api_test(c)
    assert r.returncode == 0 and "Sanitizer" not in r.stderr, r.stderr


def test_valgrind_memcheck_reports_no_errors(gcc_build):
    if shutil.which("valgrind") is None:
        pytest.skip("valgrind not installed (apt-get install valgrind)")
    wrapper = ["valgrind", "--error-exitcode=9", "--leak-check=full", "-q"]
    # a whole lap, every corner, at a 5-ms sample (12,000 controller steps: valgrind runs
    # ~50x slower than the 1-kHz lap's 60,000 would take)
    run = run_harness(gcc_build.sim, "nonlinear", "msac", mode="sampled", steps=3000,
                      wrapper=wrapper)
    assert "ERROR SUMMARY" not in run["stderr"] or "0 errors" in run["stderr"]
    r = _api_test(gcc_build, wrapper)
    assert r.returncode == 0, r.stderr


def test_c_report_table():
    if shutil.which("gcc") is None:
        pytest.skip("gcc not installed")
    from fjmodel.codegen.footprint import footprint, format_footprint
    rows = footprint(min_ms=1.0, reps=3)
    names = {r.name for r in rows}
    assert {"fj_msac_step", "fj_nonlinear_forward_dynamics"} <= names
    for r in rows:
        assert r.ns_median > 0 and r.object_bytes > 0 and r.stack_bytes > 0
    assert "ns/call" in format_footprint(rows)


def test_build_c_needs_no_python():
    """make -C codegen builds from the committed sources with make and a compiler only."""
    recipes = [line for line in (codegen_dir() / "Makefile").read_text().splitlines()
               if line.startswith("\t")]
    assert recipes and not any("python" in line.lower() for line in recipes)


def test_native_runner_equals_python_rk4(gcc_build):
    """codegen.native.run_square (fj_square_run through ctypes) is the same closed loop."""
    from fjmodel.codegen.native import run_square
    p = paper_parameters().with_joints(stiffness=300.0)
    r = run_square("linear", "nonadaptive", p)
    py = simulate(build_model("linear", p), square(), NonadaptiveSettings(), integrator="rk4")
    assert not r.diverged and r.t.shape == py.t.shape
    assert np.abs(r.end_effector - py.end_effector[:, :2]).max() <= RK4_TOLERANCE
    np.testing.assert_allclose(r.tau, py.tau, rtol=1e-9, atol=1e-9)
    with pytest.raises(ValueError, match="closed loops linear|nonlinear"):
        run_square("rigid", "msac", p)
    with pytest.raises(ValueError, match="laps"):
        run_square("linear", "msac", p, laps=0)


@pytest.fixture(scope="module")
def fuzz_build():
    if shutil.which("clang") is None:
        pytest.skip("clang (with libFuzzer) not installed: .ci/run installs it from Debian")
    return build("fuzz", cc="clang", target="fuzz")      # content-keyed, as the others


@pytest.mark.parametrize("target, runs", [("fuzz_controller", 60000), ("fuzz_square", 20000)])
def test_fuzz_smoke(fuzz_build, target, runs):
    """A short, seeded libFuzzer run of each target (make fuzz runs 10 M executions):
    no invariant broken, no sanitizer report."""
    r = subprocess.run([str(fuzz_build.directory / target), f"-runs={runs}", "-seed=1",
                        "-max_total_time=60"], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr[-3000:]
    assert f"Done {runs} runs" in r.stderr
