# Shipboard manipulator simulator: `make demo`, `make test`, `make bench`, `make lint`.
# Each creates .venv when missing and installs the pinned dependencies and the packages.
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
PACKAGES := shipsim_common ship_motion_pkg arm_dynamics_pkg controllers_pkg recording_pkg bringup_scripts
STAMP := $(VENV)/.installed
# Every test run gets its own DDS domain and stays on loopback (tests/conftest.py refines).
export ROS_AUTOMATIC_DISCOVERY_RANGE := LOCALHOST

.PHONY: demo test test-fast bench soak lint install lock clean

install: $(STAMP)

# A real (not editable) install: editable wheels skip data_files, and lib/<pkg>/<exe>,
# the ament marker and share/ are data files. Any source change reinstalls the packages.
SOURCES := $(shell find $(PACKAGES) -type f -not -path '*/build/*' -not -path '*.egg-info*' -not -name '*.pyc')
DEPS_STAMP := $(VENV)/.dependencies

$(DEPS_STAMP): requirements.txt
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --disable-pip-version-check -r requirements.txt
	touch $@

# The compiled RK4 step, built in place (about 2 min: Pinocchio's headers) for the tests,
# which run the sources, whenever its source, its build or the dependencies change; the
# install below reuses it (arm_dynamics_pkg/setup.py). Where a C++ compiler and Python's
# headers are found it must build (make stops otherwise); elsewhere it is skipped and the
# Python path runs.
COMPILED_STAMP := $(VENV)/.compiled
COMPILED_SOURCES := $(wildcard arm_dynamics_pkg/src/*.cpp arm_dynamics_pkg/src/*.hpp)
CAN_COMPILE = $(shell command -v c++ >/dev/null 2>&1 && test -f "$$($(PY) -c 'import sysconfig; print(sysconfig.get_paths()["include"])')/Python.h" && echo 1)

$(COMPILED_STAMP): $(DEPS_STAMP) $(COMPILED_SOURCES) arm_dynamics_pkg/setup.py
	rm -f arm_dynamics_pkg/arm_dynamics_pkg/_moving_base_rk4*.so
	cd arm_dynamics_pkg && ../$(PY) setup.py --quiet build_ext --inplace --force
	@if [ -n "$(CAN_COMPILE)" ] && ! ls arm_dynamics_pkg/arm_dynamics_pkg/_moving_base_rk4*.so >/dev/null 2>&1; then \
	  echo "make: the compiled RK4 step did not build (see above): fix that, or run make CAN_COMPILE= to go on with the Python path" >&2; exit 1; fi
	touch $@

$(STAMP): $(DEPS_STAMP) $(COMPILED_STAMP) $(SOURCES)
	$(PY) -m pip install --quiet --disable-pip-version-check --no-deps --no-build-isolation --force-reinstall $(foreach p,$(PACKAGES),./$(p))
	touch $@

# The typed public API mypy checks (what it imports is read for its types only).
TYPED_API := arm_dynamics_pkg/arm_dynamics_pkg/arm.py ship_motion_pkg/ship_motion_pkg/deck_motion.py \
	controllers_pkg/controllers_pkg/laws/__init__.py controllers_pkg/controllers_pkg/laws/base.py \
	controllers_pkg/controllers_pkg/controller_core.py bringup_scripts/bringup_scripts/inprocess_runner.py \
	recording_pkg/recording_pkg/run_file/writer.py

# Lint, format and types (settings in pyproject.toml); part of `make test`.
lint: $(DEPS_STAMP)
	$(VENV)/bin/ruff check .
	$(VENV)/bin/ruff format --check .
	$(VENV)/bin/mypy $(TYPED_API)

# Where it can be compiled the compiled step must have been built: a missing one fails
# its test instead of skipping.
test: $(STAMP) lint
	SHIPSIM_EXPECT_COMPILED_RK4=$(CAN_COMPILE) ./env.sh $(PY) -m pytest -q tests $(PYTEST_ARGS)

# The unit tests alone: no test that starts processes (graph) or takes long (slow).
test-fast: $(STAMP)
	SHIPSIM_EXPECT_COMPILED_RK4=$(CAN_COMPILE) ./env.sh $(PY) -m pytest -q tests -m "not graph and not slow" $(PYTEST_ARGS)

# Then the paper's experiments with hydraulic joints beside ideal torque, in process.
demo: $(STAMP)
	./env.sh $(PY) -m bringup_scripts.demo_command --output runs/demo
	./env.sh $(PY) -m bringup_scripts.hydraulic_comparison --output runs/demo/hydraulic

bench: $(STAMP)
	./env.sh $(PY) -m bench.run --output bench/results.json

# Half an hour of the real-time graph (not part of `make test`): memory, deadlines, the recording.
SOAK_MINUTES ?= 30
SOAK_RATE ?= 1000
soak: $(STAMP)
	./env.sh $(PY) -m bench.soak --minutes $(SOAK_MINUTES) --rate $(SOAK_RATE) --output runs/soak

lock:
	rm -rf /tmp/shipsim-lock && $(PYTHON) -m venv /tmp/shipsim-lock
	/tmp/shipsim-lock/bin/pip install --quiet --dry-run --ignore-installed --report /tmp/shipsim-lock/report.json -r requirements.in
	{ echo "# Exact versions of every dependency: what pip resolves for requirements.in."; \
	  echo "# Regenerate with 'make lock'; install only from this file."; \
	  /tmp/shipsim-lock/bin/python -c "import json; r = json.load(open('/tmp/shipsim-lock/report.json')); \
	  print('\n'.join(sorted((i['metadata']['name'] + '==' + i['metadata']['version'] for i in r['install']), key=str.lower)))"; \
	} > requirements.txt

clean:
	rm -rf $(VENV) build */build */*.egg-info arm_dynamics_pkg/arm_dynamics_pkg/*.so
