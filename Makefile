# One-command entry points. Each target creates .venv in the repo root when missing.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: demo test bench lint setup clean mutants

# pip's own progress is shown (no --quiet): the first install takes 1-3 min.
$(STAMP): pyproject.toml
	@echo "hipexo: creating $(VENV) and installing hipexo with its dependencies (1-3 min the first time)"
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --progress-bar on -e '.[dev]'
	touch $(STAMP)
	@echo "hipexo: ready. Run commands as $(BIN)/hipexo ..., or 'source $(BIN)/activate' first (README.md)"

setup: $(STAMP)

demo: $(STAMP)
	$(BIN)/hipexo study --out runs/demo

test: $(STAMP)
	$(BIN)/python -m pytest -n 2 --dist loadfile -m 'not realtime'
	$(BIN)/python -m pytest -m realtime

# opensourceleg pins numpy<2 in its metadata; its loop and logger run fine on numpy 2, and the
# benchmarks only compare against them, so it is installed without its pins.
bench: $(STAMP)
	$(BIN)/python -m pip install --quiet --no-deps 'opensourceleg>=3'
	$(BIN)/python -m benchmarks

lint: $(STAMP)
	$(BIN)/ruff check src tests benchmarks

# Also every __pycache__ (bytecode and the numba caches, hipexo.control.jit_cache).
clean:
	rm -rf $(VENV) runs .pytest_cache .mutants
	find src tests benchmarks -name __pycache__ -type d -prune -exec rm -rf {} +

# Mutation testing of control/ and analysis/tracking.py with cosmic-ray (installed here, not a
# dependency of make test), in copies under .mutants/ with MUTANTS_WORKERS parallel workers,
# bounded by MUTANTS_BUDGET_S seconds (a rerun continues what is pending; sessions are kept per
# module source); prints killed/survived/equivalent/timeout, every survivor and a markdown table.
MUTANTS_BUDGET_S ?= 3600
MUTANTS_WORKERS ?= 2
mutants: $(STAMP)
	$(BIN)/python -m pip install --quiet 'cosmic-ray>=8.4'
	PATH="$(CURDIR)/$(BIN):$$PATH" $(BIN)/python tools/mutants.py --budget-s $(MUTANTS_BUDGET_S) \
		--workers $(MUTANTS_WORKERS)
