PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
TEST_STAMP := $(VENV)/.installed-test

.PHONY: demo test test-fast bench study clean

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip

# the editable install leaves the package's own modules uncompiled: compileall writes their
# bytecode once, so a process that may not write it (PYTHONDONTWRITEBYTECODE) does not compile
# them from source at every start (0.4 s of each command and worker, issue 32)
$(STAMP): $(BIN)/python pyproject.toml
	$(BIN)/python -m pip install --quiet -e .
	$(BIN)/python -m compileall -q src
	touch $@

$(TEST_STAMP): $(BIN)/python pyproject.toml
	$(BIN)/python -m pip install --quiet -e '.[test]'
	$(BIN)/python -m compileall -q src
	touch $@ $(STAMP)

## make demo: install, then reproduce the paper's figures into results/
demo: $(STAMP)
	$(BIN)/fuzzadapt reproduce --out results --force

## make test: install with the test extras, then run the whole suite (two workers, a module or
## class per worker at a time, the modules with a `slow` test first: tests/conftest.py)
test: $(TEST_STAMP)
	$(BIN)/python -m pytest -q -n 2 --dist loadscope --no-loadscope-reorder

## make test-fast: the suite without the long closed-loop runs
test-fast: $(TEST_STAMP)
	$(BIN)/python -m pytest -q -m "not slow"

## make bench: the speed benchmark
bench: $(STAMP)
	$(BIN)/python benchmarks/bench_simulate.py

clean:
	rm -rf $(VENV) results build src/*.egg-info
