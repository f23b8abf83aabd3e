# Two commands on a fresh machine: `make demo` and `make test`.
# Both create .venv (if missing) and install qtraj into it.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed

.PHONY: demo test bench lint circuits reproduce docs clean

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip

$(STAMP): pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install --quiet -e ".[test,dev,optimization,docs,stacks,polish,cluster,algorithms,devices,estimators]"
	touch $(STAMP)

demo: $(STAMP)
	$(BIN)/qtraj solve paper-A --method exhaustive

test: $(STAMP)
	$(BIN)/python -m pytest -n 2 -q

bench: $(STAMP)
	$(BIN)/python benchmarks/run_all.py

lint: $(STAMP)
	$(BIN)/ruff check src tests benchmarks examples
	$(BIN)/mypy

reproduce: $(STAMP)
	$(BIN)/qtraj reproduce

circuits: $(STAMP)
	$(BIN)/qtraj export-reference circuits

# API reference, CLI, notebooks (run; outputs cached in build/jupyter_cache) and the
# reproduction, warnings as errors -> build/docs/index.html
docs: $(STAMP)
	$(BIN)/sphinx-build -W --keep-going -E -b html -d build/doctrees docs/site build/docs
	@echo "open build/docs/index.html"

clean:
	rm -rf $(VENV) build src/*.egg-info .pytest_cache docs/site/_generated
