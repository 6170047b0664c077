# Two commands on a fresh clone: `make demo` and `make test`. Both bootstrap .venv from
# pyproject.toml (python3 -m venv + pip) the first time, and again whenever pyproject changes.
PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed
EXTRAS ?= all,test
# Python caches compiled modules (__pycache__/, ignored by git) even where the environment turns that
# off: otherwise every process the tests start compiles eulerlab again and pytest rewrites every test
# module's asserts in every xdist worker (measured 2026-12-22: 0.19 CPU-s more per `import eulerlab.cli`,
# 4.8 CPU-s more per worker's collection)
export PYTHONDONTWRITEBYTECODE =

.PHONY: demo test test-all adapters matrix bench bench-suites bench-fit bench-posterior bench-cli bench-isolation bench-languages bench-dask bench-install accuracy lint docs dist clean

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e ".[$(EXTRAS)]"
	touch $(STAMP)

# The C kernels are compiled by the install (CMakeLists.txt, run by scikit-build-core: an editable
# install puts the library next to kernels.c); again here, by the same CMakeLists.txt, when kernels.c
# changes. Without a compiler or CMake eulerlab runs its numpy kernels (and says so): the rule then
# does not fail.
CKERNELS := src/eulerlab/_ckernels/libeulerlab_kernels.so
$(CKERNELS): src/eulerlab/_ckernels/kernels.c CMakeLists.txt | $(STAMP)
	(cmake -S . -B build/kernels -DCMAKE_BUILD_TYPE=Release >/dev/null && cmake --build build/kernels) \
	  || echo "eulerlab: numpy kernels only"

demo: $(STAMP) $(CKERNELS)
	$(VENV)/bin/eulerlab demo

# `make test`: every behaviour at a quick budget (goal: 5 min on 2 cores, met only in the machine's faster
# spells; CPU-bound, about 100% of both cores from start to end: measured 2026-12-25, 4,320-4,327
# tests, nothing else running, 5:01-5:34 (578-640 CPU-s) as a 10M-step Python loop took 0.48-0.83 s,
# where the day's earlier head took 5:29-5:50 (614-655 CPU-s) in the same hour, interleaved; 4:48 at 0.2 s;
# 2026-12-24: 4:13-4:47 (454-522 CPU-s) at 0.6-1.3 s, 12:07 at 1.8-2.9 s; 2026-12-22: 6:16-6:43): the
# quick Hypothesis profile (tests/conftest.py) and no test marked `slow` (the long studies, the sweeps,
# every language's build; each has a quick variant here). `make test-all`: every test, the slow ones
# too, under the ci profile with a longer per-test timeout (about 22 min on 2 cores). CI (.ci/run) runs
# `make test`, then `make test-all TEST_ALL_SELECT="-m slow"`: only what `make test` did not run.
# one xdist worker more than there are cores: a third of the tests' time is spent waiting on
# processes, timers and deadlines (measured 2026-12-22: 323 of 924 worker-seconds), which the extra
# worker fills (2 cores: 7:59 with -n 2, 7:18 with -n 3; later, 5:38 with -n 3 and 5:55 with -n 4);
# the tests that mostly wait share one worker (tests/_runs.py's WAITS), so no two sleep at once
JOBS           ?= $(shell echo $$(( $$(nproc) + 1 )))
PYTEST         := $(PY) -m pytest -n $(JOBS) --dist loadgroup
TEST_ALL_SELECT ?=

test: $(STAMP) $(CKERNELS)
	HYPOTHESIS_PROFILE=$${HYPOTHESIS_PROFILE:-quick} $(PYTEST) -m "not slow"

test-all: $(STAMP) $(CKERNELS)
	HYPOTHESIS_PROFILE=$${HYPOTHESIS_PROFILE:-ci} $(PYTEST) --timeout 1200 $(TEST_ALL_SELECT)

adapters: $(STAMP)
	$(VENV)/bin/eulerlab adapters build all

matrix: adapters
	$(VENV)/bin/eulerlab matrix --markdown docs/CONFORMANCE.md

# BENCH_ARGS: the benchmark's options; --docs (every bench-* and accuracy) adds the run's
# figures to its page (docs/performance.md; bench-fit: docs/tutorials/fit-matrices.md),
# dated, as ranges over the day's runs (benchmarks/_docs.py)
BENCH_ARGS ?=
bench: $(STAMP) $(CKERNELS)
	$(PY) benchmarks/bench_core.py $(BENCH_ARGS)

bench-fit: $(STAMP) $(CKERNELS)
	$(PY) benchmarks/bench_fit.py $(BENCH_ARGS)

bench-dask: $(STAMP) $(CKERNELS)
	$(PY) benchmarks/bench_dask.py $(BENCH_ARGS)

bench-posterior: $(STAMP) $(CKERNELS)
	$(PY) benchmarks/bench_posterior.py $(BENCH_ARGS)

bench-cli: $(STAMP) $(CKERNELS)
	$(PY) benchmarks/bench_cli.py $(BENCH_ARGS)

bench-isolation: $(STAMP) $(CKERNELS)
	$(PY) benchmarks/bench_isolation.py $(BENCH_ARGS)

bench-languages: $(STAMP) $(CKERNELS)
	$(PY) benchmarks/bench_languages.py $(BENCH_ARGS)

bench-install: $(STAMP)
	$(PY) benchmarks/bench_install.py $(BENCH_ARGS)

bench-suites: $(STAMP) $(CKERNELS)
	$(PY) benchmarks/bench_suites.py $(BENCH_ARGS)

accuracy: $(STAMP) $(CKERNELS)
	$(PY) benchmarks/accuracy_core.py $(BENCH_ARGS)

lint: $(STAMP)
	$(PY) -m pip install --quiet -e ".[lint]"
	$(PY) -m ruff check src tests benchmarks properties fitting
	$(PY) -m mypy src   # strict (pyproject [tool.mypy])
	$(VENV)/bin/lint-imports   # the import layers (pyproject [tool.importlinter], docs/ARCHITECTURE.md)

# `make docs`: the documentation site (mkdocs.yml; docs/ and the docstrings) into site/, offline, every
# warning an error. Its examples run in `make test` (tests/test_readme.py, tests/test_site.py).
docs: $(STAMP)
	$(PY) -m pip install --quiet -e ".[docs]"
	NO_MKDOCS_2_WARNING=1 $(VENV)/bin/mkdocs build --strict --site-dir site  # (no banner about Material 2)

# `make dist`: the sdist and, built from it, the wheel, repaired by auditwheel to the manylinux tag its
# library's symbols allow (manylinux_2_17: glibc 2.17, the oldest with the IFUNC the kernels' CPU clones
# use; the symbols themselves need 2.2.5). A pure wheel (no C compiler) is left as it is.
DIST ?= dist
MANYLINUX ?= manylinux_2_17_x86_64
dist: $(STAMP)
	rm -rf $(DIST) && $(PY) -m build --outdir $(DIST)
	for w in $(DIST)/eulerlab-*-linux_*.whl; do \
	  [ -e "$$w" ] || continue; \
	  PATH="$(abspath $(VENV))/bin:$$PATH" auditwheel repair --only-plat --plat $(MANYLINUX) -w $(DIST) "$$w" && rm "$$w"; \
	done
	ls -l $(DIST)

clean:
	rm -rf $(VENV) .pytest_cache .hypothesis build dist site
