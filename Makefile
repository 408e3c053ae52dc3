# Set-up and checks. `make train` and `make test` each install everything into .venv first.
SHELL := /bin/bash
PYTHON ?= python3
VENV ?= .venv
PY := $(VENV)/bin/python
PIP := $(VENV)/bin/pip

.PHONY: setup train test pytest lint format benchmark rllte-venv benchmark-rllte clean

$(VENV)/.installed: pyproject.toml constraints.txt
	$(PYTHON) -m venv $(VENV)
	$(PIP) install --quiet --upgrade pip
	# torch first, from the pinned CPU build, so nothing later pulls a CUDA build
	$(PIP) install --quiet -c constraints.txt torch==2.13.0
	$(PIP) install --quiet -c constraints.txt -e ".[dev]"
	touch $@

setup: $(VENV)/.installed

# The main job: the built-in default config (PPO + count bonus on deep sea 20, under a minute on two cores).
train: setup
	$(PY) -m sb3_intrinsic.train $(ARGS)

test: setup lint pytest

# Two runs, both in CI: everything but the `slow` tests (pyproject's addopts), then the slow ones alone
# (the 160k-step learning test, the rl-zoo3 train/enjoy runs).
pytest: setup
	$(PY) -m pytest -q
	$(PY) -m pytest -q -m slow

lint: setup
	$(VENV)/bin/ruff check sb3_intrinsic tests benchmarks

format: setup
	$(VENV)/bin/ruff format sb3_intrinsic tests benchmarks

# Speed of PPO/DQN with each bonus against plain SB3, side by side (see README).
benchmark: setup
	$(PY) benchmarks/overhead.py

# RLLTE's RND and ICM beside ours (benchmarks/rllte_overhead.py), in a venv of their own: rllte-core 1.0.1 pins
# old packages (matplotlib 3.6.0, huggingface-hub 0.14.1, seaborn, pynvml 11.5.0, torchvision) that its reward
# modules do not import, so it is installed without them; termcolor and pynvml are what its import needs.
RLLTE_VENV ?= .venv-rllte
$(RLLTE_VENV)/.installed: pyproject.toml constraints.txt
	$(PYTHON) -m venv $(RLLTE_VENV)
	$(RLLTE_VENV)/bin/pip install --quiet --upgrade pip
	$(RLLTE_VENV)/bin/pip install --quiet -c constraints.txt torch==2.13.0
	$(RLLTE_VENV)/bin/pip install --quiet -c constraints.txt -e .
	$(RLLTE_VENV)/bin/pip install --quiet --no-deps rllte-core==1.0.1
	$(RLLTE_VENV)/bin/pip install --quiet -c constraints.txt termcolor pynvml
	touch $@

rllte-venv: $(RLLTE_VENV)/.installed

benchmark-rllte: rllte-venv
	$(RLLTE_VENV)/bin/python benchmarks/rllte_overhead.py $(ARGS)

clean:
	rm -rf $(VENV) $(RLLTE_VENV) .pytest_cache .ruff_cache
