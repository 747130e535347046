# The two commands a new user needs: `make demo` and `make test`. Each sets up .venv first if missing.
PYTHON ?= python3.11
VENV ?= .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed

.PHONY: demo test lint stress bench package test-compat dask test-dask mitsuba test-mitsuba clean

$(STAMP): requirements.txt
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet -r requirements.txt
	$(PY) -m pip check
	touch $(STAMP)

# The deck at the README picture's cells (256 x 128); `samples/demo.py --size 512 256` is the detailed one.
demo: $(STAMP)
	$(PY) samples/demo.py --out out

test: $(STAMP) lint
	$(PY) -m pytest

# The stress suite at length: many more random scenes and models than `make test` draws (docs/testing.md).
STRESS_TESTS := tests/test_light_group_edges.py tests/test_scene_edges.py tests/test_random_scenes.py \
	tests/test_scene_gate.py tests/test_cli_fuzz.py tests/test_interrupted_writes.py \
	tests/test_illumination_properties.py tests/test_describe.py tests/test_energy.py \
	tests/test_cycles.py::test_every_deck_cell_stopped_by_noise_reaches_its_target
stress: $(STAMP)
	STRESS=1 $(PY) -m pytest -q $(STRESS_TESTS)

lint: $(STAMP)
	$(VENV)/bin/ruff check .
	$(VENV)/bin/ruff format --check .

# Run time against error for every render path -> out/bench/ (docs/bench.md). QUICK=1: CI's small version.
bench: $(STAMP)
	$(PY) samples/bench_render.py $(if $(QUICK),--quick) $(BENCH_ARGS)

# The extension zip in dist/, with the OpenImageIO wheels the manifest lists (downloaded into wheels/).
package: $(STAMP)
	$(PY) samples/build_extension.py --out dist

# The suite against the oldest Blender the manifest claims and the newest bpy there is, each in its own
# venv: bpy 4.2 on CPython 3.11 (numpy < 2, OpenImageIO < 3.1), bpy 5.3 on CPython 3.13 (numpy 2,
# OpenImageIO 3.2). Both run even if the first fails; the target fails if either does.
PYTHON313 ?= $(firstword $(wildcard $(HOME)/.pyenv/versions/3.13*/bin/python3.13) python3.13)
COMPAT := 4.2 5.3
COMPAT_PYTHON_4.2 := $(PYTHON)
COMPAT_PYTHON_5.3 := $(PYTHON313)

# requirements.txt less its Blender-bound pins (bpy, numpy, OpenImageIO), then that version's pins.
.venv-%/.installed: requirements.txt requirements-%.txt
	$(COMPAT_PYTHON_$*) -m venv .venv-$*
	grep -v -E '^(bpy|numpy|OpenImageIO)[=<>!~ ]' requirements.txt > .venv-$*/requirements-shared.txt
	.venv-$*/bin/python -m pip install --quiet -r .venv-$*/requirements-shared.txt -r requirements-$*.txt
	.venv-$*/bin/python -m pip check
	touch $@

test-compat: $(foreach v,$(COMPAT),.venv-$(v)/.installed)
	@status=0; for v in $(COMPAT); do \
		echo "== bpy $$v: $$(.venv-$$v/bin/python -c 'import sys; print(sys.version.split()[0])') =="; \
		.venv-$$v/bin/python -m pytest -q -p no:cacheprovider || status=1; \
	done; exit $$status

# The optional Dask executor (docs/dask.md): dask and distributed into .venv, beside bpy's numpy.
DASK_STAMP := $(VENV)/.installed-dask
$(DASK_STAMP): $(STAMP) requirements-dask.txt
	$(PY) -m pip install --quiet -r requirements-dask.txt
	$(PY) -m pip check
	touch $@

dask: $(DASK_STAMP)

# The tests that start a real Dask cluster on loopback (a scheduler, 2 workers; `make test` skips them).
test-dask: $(DASK_STAMP)
	$(PY) -m pytest -q -m dask tests/test_dask.py

# The optional Mitsuba 3 renderers (docs/mitsuba.md): mitsuba and drjit into .venv, beside bpy's numpy. Their
# LLVM variant needs libLLVM 19 (Debian 12's default LLVM 15 aborts in it): installed with apt where this
# runs as root and it is missing; without it the renderers run Mitsuba's scalar variant.
MITSUBA_STAMP := $(VENV)/.installed-mitsuba
LIBLLVM19 := $(firstword $(wildcard /usr/lib/llvm-19/lib/libLLVM.so.19.1 /usr/lib/*/libLLVM.so.19.1))
$(MITSUBA_STAMP): $(STAMP) requirements-mitsuba.txt
	$(PY) -m pip install --quiet -r requirements-mitsuba.txt
	$(PY) -m pip check
	@if [ -z "$(LIBLLVM19)" ] && [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null; then \
		apt-get update -qq && apt-get install -y -qq libllvm19 || echo "no libllvm19: Mitsuba's scalar variant"; \
	fi
	touch $@

mitsuba: $(MITSUBA_STAMP)

# Mitsuba against the numpy reference and Cycles (tests/test_mitsuba*.py), and each model's Mitsuba BSDF
# against its numpy and its sampling (tests/test_mitsuba_bsdfs.py), on a Dask cluster too where Dask is
# installed; `make test` skips them without the extra.
test-mitsuba: $(MITSUBA_STAMP)
	$(PY) -m pytest -q -m mitsuba tests/test_mitsuba.py tests/test_mitsuba_bsdfs.py tests/test_mitsuba_path.py \
		tests/test_renderers_sheet.py tests/test_bench.py tests/test_dask.py

clean:
	rm -rf out dist .pytest_cache .ruff_cache
