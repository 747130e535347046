# The two commands a new user needs: `make demo` and `make test`. Each sets up .venv first if missing.
PYTHON ?= python3.11
VENV ?= .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed

.PHONY: demo test lint bench package clean

$(STAMP): requirements.txt
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet -r requirements.txt
	$(PY) -m pip check
	touch $(STAMP)

demo: $(STAMP)
	$(PY) samples/demo.py --out out

test: $(STAMP) lint
	$(PY) -m pytest

lint: $(STAMP)
	$(VENV)/bin/ruff check .
	$(VENV)/bin/ruff format --check .

bench: $(STAMP)
	$(PY) samples/bench_render.py

package: $(STAMP)
	$(PY) samples/build_extension.py --out dist

clean:
	rm -rf out dist .pytest_cache .ruff_cache
