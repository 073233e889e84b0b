# Entry points of the project. `make test` is the test command (CI runs it).
VENV := .venv
PYTHON := $(abspath $(VENV))/bin/python
VENV_STAMP := $(VENV)/.installed

.PHONY: venv system build run test clean

venv: $(VENV_STAMP)

# Redone only when the pins or the package metadata change.
$(VENV_STAMP): requirements.txt pyproject.toml
	test -x $(PYTHON) || python3 -m venv $(VENV)
	$(PYTHON) -m pip install -r requirements.txt
	$(PYTHON) -m pip install -e . --no-deps
	touch $@

system:
	scripts/setup-system.sh

build: venv
	cmake -S . -B build -DLANDING_PYTHON=$(PYTHON)
	cmake --build build -j2

run: system venv build
	$(VENV)/bin/landing run --scenario calm $(ARGS)

# OpenBLAS would otherwise start a thread per core in every process under test.
test: export OPENBLAS_NUM_THREADS := 1
test: system venv build
	ctest --test-dir build --output-on-failure
	$(PYTHON) -m pytest tests -q

clean:
	rm -rf build
