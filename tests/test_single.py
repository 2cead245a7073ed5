"""Single precision for an MCU: float C throughout, its accuracy against double, and the
Cortex-M4F firmware with no double-precision routine linked."""

import re
import shutil

import pytest

from fjmodel.codegen.build import build
from fjmodel.codegen.check import api_contract
from fjmodel.codegen.generate import generate
from fjmodel.codegen.precision import MATH_FUNCTIONS, Precision
from fjmodel.codegen.registry import ExportConfig, registry
from fjmodel.codegen.single import (OVERSHOOT_TOLERANCE_M, PEAK_TORQUE_TOLERANCE,
                                    float_kernel_differences, precision_effect)

#: the C builds, the wheel, the FMUs and the long runs: make test, not make test-fast
pytestmark = pytest.mark.slow

SINGLE = ExportConfig(precision="single")


@pytest.fixture(scope="module")
def single_build(tmp_path_factory):
    if shutil.which("gcc") is None:
        pytest.skip("gcc not installed")
    gen = tmp_path_factory.mktemp("single") / "gen"
    generate(gen, SINGLE)
    # -Wdouble-promotion -Wfloat-conversion -Werror on every kernel and the embedded API
    return gen, build("c", generated=gen, target="single")


@pytest.fixture(scope="module")
def double_shared(tmp_path_factory):
    gen = tmp_path_factory.mktemp("double") / "gen"
    generate(gen, ExportConfig.paper())
    return build("c", generated=gen, target="shared").shared


def test_the_generated_c_has_one_real_type(single_build):
    gen, _ = single_build
    double_call = re.compile(r"\b(" + "|".join(MATH_FUNCTIONS) + r")\(")
    for e in registry(SINGLE):
        code = (gen / f"{e.name}.c").read_text()
        assert "#define casadi_real float" in code and "#define casadi_int int" in code
        body = code[code.index("static int casadi_f0"):]
        assert not double_call.search(body), e.name
        assert not re.search(r"(?<![\w.])\d+\.\d*(?:[eE][-+]?\d+)?(?![\w.f])", body), e.name
    config = (gen / "fj_config.h").read_text()
    assert "typedef float fj_real;" in config and "FJ_R(4.5)" in config


def test_float_kernels_against_casadi(single_build):
    """At random arms, states and steps (h ≤ 1 ms, the export's): every float kernel
    within 2e-3 relative of CasADi's double. The worst are the nonlinear closed loop's RK4
    steps at stiff random arms (measured over 8 seeds of 100 inputs: up to 1.1e-3; the
    typical draw 2e-5); each kernel's inputs are its own (seeded by its name)."""
    _, c = single_build
    for seed in range(3):
        diffs = float_kernel_differences(c.shared, SINGLE, n=100, seed=seed)
        assert len(diffs) == len(registry(SINGLE))
        assert max(diffs.values()) < 2e-3, (seed, max(diffs.items(), key=lambda kv: kv[1]))


def test_the_embedded_api_contract_in_single_precision(single_build):
    _, c = single_build
    r = api_contract(c, SINGLE)
    assert r.returncode == 0 and re.search(r"^\d+ passed, 0 failed$", r.stdout, re.M), r.stdout


def test_single_precision_moves_the_paper_numbers_by_less_than_stated(single_build,
                                                                       double_shared):
    """The float controller at 1 kHz on the double plant, against the double controller:
    the paper's overshoots within 1 mm, the torque peaks within 0.5 %."""
    _, c = single_build
    effects = precision_effect(double_shared, c.shared, SINGLE,
                               cases=(("linear", "msac"), ("nonlinear", "msac")))
    for e in effects:
        assert e.overshoot_shift_m <= OVERSHOOT_TOLERANCE_M, e
        assert e.peak_torque_shift <= PEAK_TORQUE_TOLERANCE, e
        assert e.overshoot_double_m[0] == pytest.approx(0.107, abs=5e-3)   # the paper's run
    assert max(e.overshoot_shift_m for e in effects) < 1e-4       # measured: 1.6e-5 m


def test_precision_is_a_checked_choice():
    with pytest.raises(ValueError, match="unknown precision 'half'"):
        ExportConfig(precision="half")
    assert Precision.SINGLE.integer == "int" and Precision.DOUBLE.real == "double"


@pytest.fixture(scope="module")
def cortex_m4f():
    if shutil.which("arm-none-eabi-gcc") is None:
        pytest.skip("arm-none-eabi-gcc not installed (Debian: gcc-arm-none-eabi "
                    "libnewlib-arm-none-eabi; .ci/run installs it)")
    from fjmodel.codegen.mcu import mcu_report
    return mcu_report


def test_cortex_m4f_links_no_double_routine_and_meets_its_targets(cortex_m4f, tmp_path):
    from fjmodel.codegen.mcu import STACK_TARGET, STATE_TARGET, STEP_CODE_TARGET
    r = cortex_m4f("cortex-m4f", work=tmp_path)
    assert r.double_helpers == ()
    assert r.step_code_bytes <= STEP_CODE_TARGET and r.state_bytes <= STATE_TARGET
    assert r.stack_bytes <= STACK_TARGET < r.stack_uncut_bytes
    assert "fj_msac_law" in r.step_functions and "sinf" in r.math_library
    assert r.meets_targets


def test_a_double_export_on_the_m4f_would_link_software_doubles(cortex_m4f, tmp_path):
    """The check can fail: the double build of the same controller pulls in __aeabi_*."""
    r = cortex_m4f("cortex-m4f", work=tmp_path, precision="double")
    assert {"__aeabi_dmul", "__aeabi_dadd"} <= set(r.double_helpers)
    assert not r.meets_targets


def test_c_report_target(cortex_m4f, capsys):
    from fjmodel.cli import main
    assert main(["c-report", "--target", "cortex-m4f"]) == 0
    out = capsys.readouterr().out
    assert "double-precision helpers linked      none" in out and "targets met" in out
