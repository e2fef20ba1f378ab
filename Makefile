# Two entry points for a fresh machine:
#   make reproduce   -> reproduce the paper (runs/reproduce/report.md and figures)
#   make test        -> run the test suite (with ruff, the import-layer contract and a
#                       strict build of the docs site)
# Both create .venv from requirements.lock first (test adds requirements-dev.lock);
# nothing installed by hand is used.

PY ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
DEV := $(VENV)/.installed-dev

.PHONY: reproduce test bench docs clean

# pip byte-compiles what it installs one file at a time (half of the set-up's time);
# compileall does it on every core, leaving out the packages' own test suites.
PIP := $(BIN)/pip install --quiet --disable-pip-version-check --no-compile
BYTECOMPILE := $(BIN)/python -m compileall -q -j 0 -x '/tests?/' $(VENV)/lib > /dev/null \
	|| echo "compileall: some files were not byte-compiled (they import from source)"

$(STAMP): requirements.lock pyproject.toml
	$(PY) -m venv $(VENV)
	$(PIP) -r requirements.lock
	$(PIP) --no-deps -e .
	$(BYTECOMPILE)
	touch $(STAMP)

$(DEV): $(STAMP) requirements-dev.lock
	$(PIP) -r requirements-dev.lock
	$(BYTECOMPILE)
	touch $(DEV)

reproduce: $(STAMP)
	$(BIN)/exoarm reproduce --out runs/reproduce

test: $(DEV)
	$(BIN)/ruff check src tests benchmarks examples
	$(BIN)/lint-imports
	$(BIN)/mkdocs build --strict --quiet
	$(BIN)/python -m pytest -q -n auto --dist loadfile

docs: $(DEV)
	$(BIN)/mkdocs build --strict

bench: $(DEV)
	$(BIN)/python benchmarks/run.py

clean:
	rm -rf $(VENV) runs
