# The whole set-up: `make demo` (install + the main job) and `make test` (install + the tests).
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
# the package alone (what `make demo` needs) and, on top, the test and sweep extras (`make test`)
BASE_STAMP := $(VENV)/.installed-base
STAMP := $(VENV)/.installed

.PHONY: demo test bench docs designs clean

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)

$(BASE_STAMP): pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install --upgrade pip >/dev/null
	$(BIN)/python -m pip install -e .
	@# the bytecode a wheel install would compile (an editable install does not, and PYTHONDONTWRITEBYTECODE=1
	@# would keep every process compiling chassiskit's sources again: ~0.1 s per command and sweep worker)
	$(BIN)/python -m compileall -q src/chassiskit
	@# compile the numba kernels a single run uses once, at install (cached on disk)
	$(BIN)/chassiskit ride simulate --road-class D --duration-s 0.1 --controller skyhook --json >/dev/null
	$(BIN)/python -m chassiskit.ride.warmup
	touch $(BASE_STAMP)

$(STAMP): pyproject.toml $(BASE_STAMP)
	$(BIN)/python -m pip install -e ".[test,study]"
	@# and the batched kernel that sweeps and the tests use
	$(BIN)/python -m chassiskit.ride.warmup --batch
	touch $(STAMP)

demo: $(BASE_STAMP)
	$(BIN)/chassiskit reproduce --out out/
	@echo "report: $(CURDIR)/out/report.html  (open it in a browser; figures in out/figures/, numbers in out/summary.json)"

test: $(STAMP)
	$(BIN)/python -m pytest

# The verified designs shipped as package data (src/chassiskit/data/designs), made again with this code:
# needed after any change to the code a design's key covers (chassiskit.study.design_cache), else every
# design is synthesized again on first use.
designs: $(BASE_STAMP)
	$(BIN)/python -m chassiskit.reproduce.ship_designs

bench: $(STAMP)
	$(BIN)/python benchmarks/bench_simulate.py
	$(BIN)/python benchmarks/bench_cli.py
	$(BIN)/python benchmarks/bench_sweep.py
	$(BIN)/python benchmarks/bench_control.py
	$(BIN)/python benchmarks/bench_cycle.py
	$(BIN)/python benchmarks/bench_c.py
	$(BIN)/python benchmarks/bench_batch.py
	$(BIN)/python benchmarks/bench_kingpin.py
	$(BIN)/python benchmarks/bench_road_file.py
	$(BIN)/python benchmarks/bench_hinf.py
	$(BIN)/python benchmarks/bench_first_run.py   # a fresh clone's make demo, empty HOME (downloads)
	$(BIN)/python benchmarks/table.py   # docs/benchmarks.md from benchmarks/results/*.json

# The HTML API reference and the guides (docs/*.md) into docs/_build/html/; any Sphinx warning fails it.
DOCS_STAMP := $(VENV)/.docs-installed
$(DOCS_STAMP): pyproject.toml $(STAMP)
	$(BIN)/python -m pip install -e ".[test,study,docs]"
	touch $(DOCS_STAMP)

docs: $(DOCS_STAMP)
	rm -rf docs/_build docs/api/generated
	$(BIN)/python -m sphinx -b html -W --keep-going -q docs docs/_build/html
	@echo "API reference: $(CURDIR)/docs/_build/html/index.html"

clean:
	rm -rf $(VENV) out build src/*.egg-info docs/_build docs/api/generated
