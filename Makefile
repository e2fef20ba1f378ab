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

# The pinned wheels go in with uv (under a second from its cache, where pip takes about
# 25 s); pip installs uv itself, and installs everything where uv cannot. Neither
# byte-compiles: compileall does it on every core, leaving out the packages' own tests.
UV_VERSION := 0.13.15
PIP := $(BIN)/pip install --quiet --disable-pip-version-check --no-compile
UV := $(BIN)/uv pip install --quiet --native-tls --python $(BIN)/python
INSTALL = { $(UV) $(1) 2> $(VENV)/uv.log || { echo "uv could not install ($(VENV)/uv.log); pip does"; $(PIP) $(1); }; }
BYTECOMPILE := $(BIN)/python -m compileall -q -j 0 -x '/tests?/' $(VENV)/lib > /dev/null \
	|| echo "compileall: some files were not byte-compiled (they import from source)"
# exoarm's own sources too (installed editable, so no installer compiles them), before
# every job: a process started where bytecode is not written (PYTHONDONTWRITEBYTECODE)
# would compile them again at each start, about 0.1 s. Only changed files are rewritten.
SRC_BYTECOMPILE := $(BIN)/python -m compileall -q src > /dev/null || true

$(STAMP): requirements.lock pyproject.toml
	$(PY) -m venv $(VENV)
	$(PIP) uv==$(UV_VERSION) 2> /dev/null || echo "uv: not installed; pip installs instead"
	$(call INSTALL,-r requirements.lock)
	$(call INSTALL,--no-deps -e .)
	$(BYTECOMPILE)
	touch $(STAMP)

$(DEV): $(STAMP) requirements-dev.lock
	$(call INSTALL,-r requirements-dev.lock)
	$(BYTECOMPILE)
	touch $(DEV)

reproduce: $(STAMP)
	@$(SRC_BYTECOMPILE)
	$(BIN)/exoarm reproduce --out runs/reproduce

test: $(DEV)
	$(BIN)/ruff check src tests benchmarks examples
	$(BIN)/lint-imports
	$(BIN)/mkdocs build --strict --quiet
	@$(SRC_BYTECOMPILE)
	$(BIN)/python -m pytest -q -n auto --dist loadfile

docs: $(DEV)
	$(BIN)/mkdocs build --strict

bench: $(DEV)
	@$(SRC_BYTECOMPILE)
	$(BIN)/python benchmarks/run.py

clean:
	rm -rf $(VENV) runs
