# Entry points of the project. `make test` is the test command (CI runs it).
VENV := .venv
PYTHON := $(abspath $(VENV))/bin/python
VENV_STAMP := $(VENV)/.installed

.PHONY: venv system acados build run test check clean

venv: $(VENV_STAMP)

# Redone only when the pins or the package metadata change.
$(VENV_STAMP): requirements.txt pyproject.toml
	test -x $(PYTHON) || python3 -m venv $(VENV)
	$(PYTHON) -m pip install -r requirements.txt
	$(PYTHON) -m pip install -e . --no-deps
	touch $@

system:
	scripts/setup-system.sh

ACADOS_DIR := build/acados
ACADOS_STAMP := $(ACADOS_DIR)/.installed

acados: $(ACADOS_STAMP)

$(ACADOS_STAMP): requirements-acados.txt | $(VENV_STAMP)
	rm -rf $(ACADOS_DIR)
	$(PYTHON) -m pip install --no-deps --target $(ACADOS_DIR) -r requirements-acados.txt
	rm -rf $(ACADOS_DIR)/casadi
	touch $@

build: venv acados
	cmake -S . -B build -DLANDING_PYTHON=$(PYTHON)
	cmake --build build -j2

run: system venv build
	$(VENV)/bin/landing run --scenario calm $(ARGS)

# pytest on both cores, each test file on one worker (its module's runs made once); the tests paced
# by the wall clock run after the rest, alone on the machine.
PYTEST := $(PYTHON) -m pytest tests -q -n 2 --dist loadfile

# OpenBLAS would otherwise start a thread per core in every process under test.
test check: export OPENBLAS_NUM_THREADS := 1

# The whole suite; CI runs this.
test: system venv build
	ctest --test-dir build --output-on-failure
	$(PYTEST) -m "not realtime"
	$(PYTHON) -m pytest tests -q -m realtime

# The fast part, for the edit-test loop: the C++ tests and every test that starts no whole system.
check: system venv build
	ctest --test-dir build --output-on-failure
	$(PYTEST) -m "not system"

clean:
	rm -rf build
