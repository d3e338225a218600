# Two commands a new user needs: `make run` and `make test`.
# Both create .venv when it is missing and (re)install when pyproject.toml changed.
PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed

.PHONY: run test bench clean

$(STAMP): pyproject.toml
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e '.[test]'
	$(PY) -m pip install --quiet --no-deps 'inkex>=1.2,<1.5'   # deps in the test extra (pyproject.toml)
	touch $(STAMP)

run: $(STAMP)
	$(PY) tools/preflight.py
	$(VENV)/bin/splineskin sample_svgs/shell.svg

test: $(STAMP)
	QT_QPA_PLATFORM=offscreen OPENBLAS_NUM_THREADS=1 $(PY) -m pytest -q

bench: $(STAMP)
	$(PY) bench/run_all.py
	$(PY) bench/adaptive_table.py
	$(PY) bench/bench3d.py

clean:
	rm -rf $(VENV) build *.egg-info
