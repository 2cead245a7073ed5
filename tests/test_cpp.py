"""The export's templates and toolchain: the C++17 wrapper of the embedded controller
(generated from templates/cpp/) compiled strictly and checked against the C API, and the
Makefile's flags equal to the one list of them (codegen/toolchain.py)."""

import re
import shutil
import subprocess

import pytest

from fjmodel.codegen import toolchain
from fjmodel.codegen.build import build
from fjmodel.codegen.resources import codegen_dir, generated_dir

pytestmark = pytest.mark.slow


@pytest.mark.parametrize("cxx", ["g++", "clang++"])
def test_the_cpp_wrapper_equals_the_c_api(cxx, tmp_path):
    """fj::MsacController, fj::NonadaptiveController and fj::SliController (generated
    with the C API from the law objects): 2000 steps bit-identical to the C
    API, statuses as fj::Status, a refused init as fj::Error; -std=c++17 -Wall -Wextra
    -Werror -pedantic."""
    if shutil.which(cxx) is None:
        pytest.skip(f"{cxx} not installed")
    lib = build("c", cc="gcc", target="library")   # the shared build of generated_c
    exe = tmp_path / "fj_cpp_test"
    toolchain.compile_c(cxx, [*toolchain.STRICT_CXX, f"-I{generated_dir()}",
                              f"-I{codegen_dir() / 'harness'}"],
                        [codegen_dir() / "harness" / "fj_cpp_test.cpp", lib.static], exe)
    r = subprocess.run([str(exe)], capture_output=True, text=True)
    assert r.returncode == 0, r.stdout
    assert re.search(r"^\d+ passed, 0 failed$", r.stdout, re.M), r.stdout


def test_the_makefile_restates_the_toolchains_flags():
    text = (codegen_dir() / "Makefile").read_text()
    assert re.search(r"^STRICT\s*:=\s*(.*)$", text, re.M).group(1).split() == \
        list(toolchain.STRICT_C)
    assert re.search(r"^GENFLAGS\s*:=\s*(.*)$", text, re.M).group(1).split() == \
        list(toolchain.GENERATED)
    single = re.search(r'WARN="([^"]*)"', text).group(1).split()
    assert single == list(toolchain.SINGLE)


def test_a_template_with_a_missing_value_is_an_error():
    import jinja2

    from fjmodel.codegen.render import render
    with pytest.raises(jinja2.UndefinedError):
        render("spatial/fj_robot.h.j2", robot="r")
