# Two commands for a new user: `make run` (the main job) and `make test` (the whole suite).
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin

.PHONY: run test bench fuzz soak lint clean graphviz browser

$(BIN)/activate:
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip

# A stamp per extra, so that `make run` after `make test` (or the reverse) installs only what is missing.
$(VENV)/.installed: pyproject.toml | $(BIN)/activate
	$(BIN)/pip install --quiet -e .
	touch $@

$(VENV)/.installed-dev: pyproject.toml | $(BIN)/activate
	$(BIN)/pip install --quiet -e '.[dev,plot]'
	touch $(VENV)/.installed $@

run: $(VENV)/.installed
	$(BIN)/btnav run missions/mall.yaml --scenario missions/scenarios/mall-crowd.yaml

# Graphviz's `dot` renders trees as svg/png; install it where we can (root with apt), else those tests skip.
graphviz:
	@command -v dot >/dev/null 2>&1 || { [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1 && \
	  (apt-get update -qq && apt-get install -y -qq graphviz >/dev/null) || \
	  echo "graphviz not installed: svg/png tests will be skipped"; }

# Headless Chromium and its driver run the live view's browser tests (Selenium is in the dev extra); installed
# where we can (root with apt), else those tests skip and say why.
browser:
	@{ command -v chromium >/dev/null 2>&1 && command -v chromedriver >/dev/null 2>&1; } || \
	  { [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1 && \
	  (apt-get update -qq && apt-get install -y -qq chromium chromium-driver fonts-dejavu-core >/dev/null) || \
	  echo "chromium not installed: the browser tests will be skipped"; }

# The suite, and mypy over the package (CI runs this target).
test: $(VENV)/.installed-dev graphviz browser
	$(BIN)/mypy
	$(BIN)/pytest -q

bench: $(VENV)/.installed-dev
	$(BIN)/pip install --quiet -e '.[bench]'
	$(BIN)/python -m bench

# The hypothesis fuzz tests of the loaders (missions, scenarios, checkpoints, traces), 25 times larger.
fuzz: $(VENV)/.installed-dev
	BTNAV_FUZZ_SCALE=25 $(BIN)/pytest -q tests/formats/test_*_fuzz.py

# 1,000 random missions and scenarios on the simulator: outcomes, reasons, crashes, collisions.
soak: $(VENV)/.installed-dev
	$(BIN)/python -m bench.soak --count 1000

lint: $(VENV)/.installed-dev
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .
	$(BIN)/mypy

clean:
	rm -rf $(VENV) build *.egg-info .pytest_cache .hypothesis
