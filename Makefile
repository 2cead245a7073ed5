# fjmodel: make setup · demo · test · test-fast · docs · figures · calibrate · generate ·
#          check-generated · build-c · check-c · c-report · bench
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed

.PHONY: setup demo test test-fast docs figures calibrate generate check-generated build-c check-c \
        c-report bench fuzz clean

# Creates the venv and installs the package with its dev extra; re-runs only when
# pyproject.toml changes.
setup: $(STAMP)

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[dev]'
	touch $(STAMP)

demo: setup
	$(BIN)/fjm equations --model rigid
	$(BIN)/fjm equations --model linear
	$(BIN)/fjm equations --model nonlinear
	$(BIN)/fjm compare
	$(BIN)/fjm reproduce --out reproduction

# The tests, the docstring examples of the public API, and the examples/ scripts, on every
# core (pytest-xdist; a module's tests share a worker, so its fixtures and in-process
# caches are built once; scheduling each slow test alone, --dist loadgroup, was no faster
# and cost more CPU).
# TESTFLAGS adds pytest options: make test TESTFLAGS="--durations=10". Bytecode is written
# even where PYTHONDONTWRITEBYTECODE is set: the tests start about a hundred Python
# processes, and each would otherwise compile fjmodel from its sources again.
PYTEST := env -u PYTHONDONTWRITEBYTECODE $(BIN)/python -m pytest -q -n auto --dist loadscope $(TESTFLAGS)
test: setup
	$(PYTEST)

# The inner loop (under 30 s): every test but those marked slow (the C builds, the wheel,
# the FMUs, the long runs, sympy's printing), which make test runs.
test-fast: setup
	$(PYTEST) -m "not slow"

# The documentation site into docs/_build/html (Sphinx: the tutorials and the examples'
# gallery executed, the API reference; warnings are errors), then the docstrings'
# examples as doctests (pytest's, in their modules' namespaces; make test runs them too).
# Installs the docs extra once.
DOCS_STAMP := $(VENV)/.docs-installed
$(DOCS_STAMP): $(STAMP)
	$(BIN)/python -m pip install --quiet -e '.[dev,docs]'
	touch $(DOCS_STAMP)

docs: $(DOCS_STAMP)
	$(BIN)/python -m sphinx -b html -W --keep-going -q docs docs/_build/html
	$(BIN)/python -m pytest -q -p no:cacheprovider --doctest-modules fjmodel codegen
	@echo "wrote docs/_build/html/index.html"

figures: setup
	$(BIN)/fjm figures --out figures

# Re-runs the search behind the defaults of fjm reproduce (a few minutes on 2 cores).
calibrate: setup
	$(BIN)/fjm calibrate --write

# The C kernels are committed in generated_c/; regenerate after changing a model.
generate: setup
	$(BIN)/fjm codegen

check-generated: setup
	$(BIN)/python -m pytest -q tests/test_codegen.py -k fresh

# Plain make and a C compiler, no Python: static and shared library, harness, benchmark.
build-c:
	$(MAKE) -C codegen CC=gcc
	@if command -v clang >/dev/null; then $(MAKE) -C codegen CC=clang BUILD=../build/c-clang; \
	else echo "clang not installed: built with gcc only (apt-get install clang)"; fi

# The libFuzzer targets of the embedded API and the square runner, 10 M executions each
# (needs clang; make test runs a short smoke of both).
fuzz:
	$(MAKE) -C codegen fuzz CC=clang BUILD=../build/fuzz
	build/fuzz/fuzz_controller -runs=10000000 -seed=1
	build/fuzz/fuzz_square -runs=10000000 -seed=1

check-c: setup
	$(BIN)/fjm check-c

c-report: setup
	$(BIN)/fjm c-report

# Measures fjmodel against numpy + scipy and CasADi from Python; writes BENCHMARKS.md,
# BENCHMARKS-spatial.md (beside Pinocchio), BENCHMARKS-loops.md and BENCHMARKS-robot.md (the
# Panda's closed loop beside scipy + Pinocchio)
# (a few minutes; not part of make test). Bytecode is written, as a user's install has it:
# the process start it times would otherwise include compiling fjmodel.
# BENCH_BASELINE=DIR (a checkout with its own .venv) also times the sweep against DIR's in
# alternating processes (bench/trees.py): make bench BENCH_BASELINE=../fjmodel-cf556fb
# The bench's temporary folders (its C builds, peers and timing loops) in build/bench-tmp,
# emptied before and removed after the run.
BENCH_TMP := build/bench-tmp
BENCH_ENV := env -u PYTHONDONTWRITEBYTECODE TMPDIR=$(abspath $(BENCH_TMP))
bench: setup
	rm -rf $(BENCH_TMP) && mkdir -p $(BENCH_TMP)
	$(BENCH_ENV) $(BIN)/python -m bench.run
	$(BENCH_ENV) $(BIN)/python -m bench.spatial
	$(BENCH_ENV) $(BIN)/python -m bench.loops
	$(BENCH_ENV) $(BIN)/python -m bench.robot_loop
	rm -rf $(BENCH_TMP)

clean:
	rm -rf $(VENV) build *.egg-info figures reproduction .pytest_cache docs/api
