# bearing_sim_ros: two entry points for a fresh machine with Python 3.11, git and make.
#   make demo   set up .venv (once) and run the demo
#   make test   set up .venv (once) and run lint + the whole test suite
# The venv is project-local and reused: it is rebuilt only when requirements.txt or the
# package metadata change (the stamp file below records the last successful install).

PYTHON ?= $(shell command -v python3.11 || command -v python3)
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
PIP := $(BIN)/python -m pip --disable-pip-version-check --no-input
DEMO_ARGS ?= --duration 20 --record out/demo_bag --plot out/demo.png

.PHONY: setup demo test bench clean

setup: $(STAMP)

$(STAMP): requirements.txt setup.py setup.cfg package.xml
	@test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	@$(BIN)/python -c 'import sys; assert sys.version_info[:2] == (3, 11), \
		"bearing_sim_ros needs Python 3.11 (ROS 2 Jazzy wheels); got " + sys.version'
	$(PIP) install -q -r requirements.txt
	$(PIP) install -q --no-deps --no-build-isolation -e .
	@# ament_python puts executables in lib/<package> (for ros2 run); link them onto PATH too.
	@for exe in $(VENV)/lib/bearing_sim_ros/*; do ln -sf "../lib/bearing_sim_ros/$${exe##*/}" $(BIN)/; done
	@touch $@

demo: $(STAMP)
	@rm -rf out/demo_bag
	$(BIN)/bearing-sim run $(DEMO_ARGS)

test: $(STAMP)
	$(BIN)/python -m pytest

bench: $(STAMP)
	@for b in bench/bench_*.py; do echo "== $$b"; $(BIN)/python $$b || exit 1; done

clean:
	rm -rf $(VENV) build install log .pytest_cache .ruff_cache
