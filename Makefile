# cpgmlp developer commands. `make help` lists them.
#
# The project venv (.venv) is built from environment.lock, then cpgmlp itself goes in editable with
# --no-deps. The stamp file .venv/.installed makes that happen only when the lock or pyproject.toml
# changed since the last install.

SHELL := bash
.SHELLFLAGS := -euo pipefail -c
.DEFAULT_GOAL := help

PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
LOCK := environment.lock
# torch is always installed first and by exact version: left free, pip would pick a multi-GB CUDA build.
TORCH := torch==2.13.0

.PHONY: help system system-test venv test lint lock smoke smoke-slurm clean

help:
	@echo "make system install Debian's libosmesa6 for rendering (as root), or say how"
	@echo "make system-test  the same, and chromium for the report's browser test"
	@echo "make test   build .venv from $(LOCK) if needed, then ruff and pytest"
	@echo "make lint   ruff check src tests bench"
	@echo "make smoke  the embedded default reproduction (config/smoke.yaml) through snakemake"
	@echo "make smoke-slurm  the same through SLURM (scripts/local-slurm.sh start first)"
	@echo "make lock   re-resolve every dependency into $(LOCK) in a throw-away venv"
	@echo "make clean  remove build artefacts (never .venv, data/ or report/)"

# Debian's libosmesa6 for offscreen rendering: installed when run as root on Debian, otherwise
# the one command to run is printed (everything but rendering works without it).
system:
	bash scripts/system-packages.sh

system-test:
	bash scripts/system-packages.sh --test

venv: $(STAMP)

$(STAMP): $(LOCK) pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install -r $(LOCK)
	$(BIN)/python -m pip install --no-deps -e .
	touch $@

lint: $(STAMP)
	$(BIN)/ruff check src tests bench

# The test files run on TEST_WORKERS processes (pytest-xdist; auto: one per core), each file whole
# on one of them, so that a module's expensive fixture (a training run) is made once.
TEST_WORKERS ?= auto
test: system-test $(STAMP)
	$(BIN)/ruff check src tests bench
	$(BIN)/python -m pytest -n $(TEST_WORKERS) --dist loadfile

# The whole workflow on config/smoke.yaml (58 tiny runs, every rule) to report/smoke/index.html, on
# every core (profiles/default), then a check that the report holds every table and figure.
smoke: system $(STAMP)
	$(BIN)/snakemake --profile profiles/default --configfile config/smoke.yaml
	$(BIN)/python -m cpgmlp.report report/smoke

# The smoke workflow through SLURM (profiles/slurm), e.g. on the local cluster of
# scripts/local-slurm.sh. Without an accounting database the plugin must poll with squeue; the
# 58 tiny training runs (every trainer's) go to SLURM as two bundles of 29 run one after another on
# one core each, so the cluster is not flooded with jobs of seconds.
SLURM_SMOKE := --profile profiles/slurm --configfile config/smoke.yaml \
	--slurm-status-command squeue --slurm-init-seconds-before-status-checks 2 --latency-wait 5 \
	--groups $(foreach t,cma ppo sepcma vkd ppocpg,train_$(t)=smoke) --group-components smoke=29 \
	--resources mem_mb=8000 cpus_per_task=1 --set-resource-scopes cpus_per_task=local
smoke-slurm: system $(STAMP)
	$(BIN)/snakemake $(SLURM_SMOKE)
	$(BIN)/python -m cpgmlp.report report/smoke

# Resolve the newest versions allowed by pyproject.toml in a throw-away venv and pin them all.
# The project is built from a copy, so no build/ or egg-info is left in the tree.
# pip freeze --all keeps setuptools (torch needs it at run time); pip itself and cpgmlp are dropped;
# torch's local label (+cpu) is stripped so that `torch==2.13.0` matches the CPU wheel on this
# machine and PyPI's wheel elsewhere (PEP 440: ==2.13.0 matches 2.13.0+cpu).
lock:
	tmp=$$(mktemp -d); trap 'rm -rf "$$tmp"' EXIT; \
	$(PYTHON) -m venv "$$tmp/venv"; \
	py="$$tmp/venv/bin/python"; \
	"$$py" -m pip install -q $(TORCH); \
	mkdir "$$tmp/src"; cp -r pyproject.toml README.md LICENSE src "$$tmp/src/"; \
	"$$py" -m pip install -q "$$tmp/src[dev]"; \
	{ \
	  echo "# environment.lock: every package of cpgmlp (with the dev extra), pinned exactly."; \
	  echo "# Made by \`make lock\` on $$(date -u +%Y-%m-%d), $$("$$py" -c 'import platform; print("Python", platform.python_version(), "on", platform.system(), platform.machine())'), $$("$$py" -m pip --version | cut -d' ' -f1-2):"; \
	  echo "# a fresh venv, pip install $(TORCH), pip install '.[dev]', pip freeze --all --exclude-editable,"; \
	  echo "# minus pip and cpgmlp, torch's +cpu label stripped. Install: pip install -r environment.lock"; \
	  "$$py" -m pip freeze --all --exclude-editable \
	    | grep -v -E '^(pip|cpgmlp)([ =@]|$$)' \
	    | sed -E 's/^(torch==[^+]+)\+.*$$/\1/'; \
	} > "$$tmp/lock"; \
	if grep -v '^#' "$$tmp/lock" | grep -v -E '^[A-Za-z0-9._-]+==[^ ]+$$'; then \
	  echo "make lock: lines above are not name==version" >&2; exit 1; \
	fi; \
	mv "$$tmp/lock" $(LOCK); \
	echo "$(LOCK): $$(grep -vc '^#' $(LOCK)) packages pinned"

clean:
	rm -rf build dist src/*.egg-info .pytest_cache .ruff_cache
	find . -path ./.venv -prune -o -name __pycache__ -type d -prune -exec rm -rf {} +
