# Two set-up commands (README): `make demo` runs the main job, `make test` the test suite.
# Each creates or updates the virtual environment in .venv first.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed-stamp

.PHONY: venv demo test lint test-slow test-hil bench clean

$(STAMP): pyproject.toml constraints.txt
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install -q --upgrade pip
	$(BIN)/python -m pip install -q -c constraints.txt -e '.[dev]'
	$(BIN)/python -c "import pinocchio, placo; assert pinocchio.__version__ == '3.8.0', pinocchio.__version__"
	$(BIN)/anthro-stack compile
	touch $(STAMP)

venv: $(STAMP)

demo: venv
	$(BIN)/anthro-stack deploy --episodes 5

lint: venv
	$(BIN)/ruff check anthro_stack tests
	$(BIN)/mypy

test: lint
	$(BIN)/python -m pytest -q

test-slow: venv
	$(BIN)/python -m pytest -q -m slow

test-hil: venv
	$(BIN)/python -m pytest -q -m hil

bench: venv
	$(BIN)/anthro-stack bench ik

clean:
	rm -rf $(VENV) .pytest_cache .mypy_cache .ruff_cache
