# fjmodel: make setup · demo · test · figures · calibrate
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed

.PHONY: setup demo test figures calibrate clean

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

test: setup
	$(BIN)/python -m pytest -q

figures: setup
	$(BIN)/fjm figures --out figures

# Re-runs the search behind the defaults of fjm reproduce (a few minutes on 2 cores).
calibrate: setup
	$(BIN)/fjm calibrate --write

clean:
	rm -rf $(VENV) build *.egg-info figures reproduction .pytest_cache
