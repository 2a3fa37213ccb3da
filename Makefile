# pympm build: C core (csrc/) -> build/libmpm.so for the C tests; the cffi
# extension pympm/_mpm*.so (the C core compiled in) through the editable
# install of .venv.  Main job: `make report`; tests: `make test`.

SHELL   := /bin/bash
PYTHON  ?= python3
VENV    := .venv
VPY     := $(VENV)/bin/python
STAMP   := $(VENV)/requirements.stamp
SUDO    := $(shell [ "$$(id -u)" = 0 ] || echo sudo)

CC      := gcc
# Everything `make` builds is for this CPU (-march=native, PYMPM_NATIVE=1);
# pip's default build is portable (pympm/_build.py).
WFLAGS  := -std=c99 -O3 -march=native -fno-trapping-math -Wall -Wextra -Wpedantic -Werror -fPIC
# gsl-config is looked up when a recipe runs, so `make setup lib` works on a
# machine where setup has just installed GSL.
GSL_CFLAGS = $(shell gsl-config --cflags)
GSL_LIBS   = $(shell gsl-config --libs)

SRCS    := $(wildcard csrc/*.c)
HDRS    := $(wildcard csrc/*.h)
OBJS    := $(patsubst csrc/%.c,build/obj/%.o,$(SRCS))
CTESTS  := $(patsubst csrc/tests/%.c,build/tests/%,$(wildcard csrc/tests/t*.c))
PYSTAMP := build/py.stamp
NOOMP   := build/noomp/site
PIP     := $(VPY) -m pip install -q --no-build-isolation --no-deps
NOTEBOOKS := $(wildcard verification/notebooks/*.py)
NB_DEPS := $(wildcard verification/cases/*.py pympm/*.py)
TESTDIRS := $(wildcard tests verification casestudy benchmarks)
HTML    := $(patsubst verification/notebooks/%.py,docs/%.html,$(NOTEBOOKS))
INTERPS := mpm ugimp gauss1 gauss2 gauss3 gauss4 bspline2 bspline3

.PHONY: all setup gsl venv lib py py-noomp ctest test wheel-check report casestudy bench clean \
        distclean paraview-check sanitize fuzz

all: lib py

# ------------------------------------------------------------------ setup
setup: gsl venv

gsl:
	@command -v gsl-config >/dev/null 2>&1 || { \
	  echo "GSL not found: installing libgsl-dev"; \
	  $(SUDO) apt-get update && $(SUDO) apt-get install -y libgsl-dev; }

venv: $(STAMP)

$(STAMP): requirements.txt
	@test -x $(VPY) || $(PYTHON) -m venv $(VENV)
	$(VPY) -m pip install -q -r requirements.txt
	@touch $@

# ------------------------------------------------------------------ C library
lib: build/libmpm.so

build/libmpm.so: $(OBJS) | gsl
	$(CC) -shared -o $@ $(OBJS) $(GSL_LIBS) -lm -fopenmp

build/obj/%.o: csrc/%.c $(HDRS) | gsl
	@mkdir -p $(@D)
	$(CC) $(WFLAGS) -fopenmp $(GSL_CFLAGS) -c $< -o $@

# ------------------------------------------------------------------ C tests
ctest: $(CTESTS)
	@set -e; for t in $(CTESTS); do echo "== $$t"; ./$$t; done

build/tests/%: csrc/tests/%.c build/libmpm.so $(HDRS)
	@mkdir -p $(@D)
	$(CC) $(WFLAGS) -fopenmp -Icsrc $(GSL_CFLAGS) $< -o $@ \
	  -Lbuild -lmpm -Wl,-rpath,'$$ORIGIN/..' $(GSL_LIBS) -lm -fopenmp

# ------------------------------------------------------------------ Python extension
# `pip install -e .` into .venv, native flags: setuptools compiles csrc/ into
# pympm/_mpm*.so in place (the only in-place build, so nothing else writes
# that file), and .venv imports pympm (and runs `pympm`) from this folder.
PKG_DEPS := setup.py pyproject.toml MANIFEST.in pympm/_build.py $(SRCS) $(HDRS)
py: $(PYSTAMP)

$(PYSTAMP): $(PKG_DEPS) $(STAMP) | gsl
	rm -f pympm/_mpm*.so
	PYMPM_NATIVE=1 $(PIP) -e .
	@mkdir -p $(@D) && touch $@

# The same sources without OpenMP threads, in $(NOOMP), to check that the
# threaded build is not slower on one thread (`make bench`; run from outside
# the repository with PYTHONPATH=$(NOOMP)).  -fopenmp-simd keeps the
# `omp simd` loops vectorised, so that the two builds differ by the
# threading only.
py-noomp: $(NOOMP)/.stamp

$(NOOMP)/.stamp: $(PKG_DEPS) $(STAMP) | gsl
	rm -rf $(NOOMP)
	PYMPM_NATIVE=1 PYMPM_OPENMP=0 $(PIP) --target $(NOOMP) .
	@touch $@

# ------------------------------------------------------------------ tests
# pytest-xdist: one worker per core (PYTEST_WORKERS); a worker that runs
# out of tests takes queued ones from the other (worksteal).  Each worker
# runs one OpenMP thread by default (OMP_NUM_THREADS=1): two workers of two
# threads each on two cores made the threaded tests wait at every barrier
# (the footing case took 50 s instead of 6 s).  Tests that ask for threads
# explicitly (the determinism tests) still get them.
PYTEST_WORKERS ?= auto
test: setup lib py ctest
	OMP_NUM_THREADS=1 $(VPY) -m pytest -q -n $(PYTEST_WORKERS) --dist worksteal --durations=15 -m "not slow" $(TESTDIRS)
	$(MAKE) --no-print-directory wheel-check

# The package as a user gets it: `pip wheel .` (portable build), installed
# with the pinned numpy, h5py and cffi into a new venv, the falling block run
# by the `pympm` command in a temporary folder outside the repository.
wheel-check: $(STAMP) | gsl
	@start=$$(date +%s); tmp=$$(mktemp -d); trap 'rm -rf "$$tmp"' EXIT; set -e; \
	$(VPY) -m pip wheel -q --no-build-isolation --no-deps -w "$$tmp/dist" .; \
	$(PYTHON) -m venv "$$tmp/venv"; \
	"$$tmp/venv/bin/pip" install -q -c requirements.txt "$$tmp"/dist/pympm-*.whl; \
	cd "$$tmp" && "$$tmp/venv/bin/pympm" run --quiet --output run.h5 \
	  $(CURDIR)/examples/falling_block.toml > run.json; \
	"$$tmp/venv/bin/python" -c "import json, os, pympm; \
	  r = json.load(open('run.json')); assert r['steps'] == 500, r; \
	  assert os.path.getsize('run.h5') > 0; \
	  assert pympm.__file__.startswith('$$tmp/venv/'), pympm.__file__"; \
	echo "wheel-check: $$(basename "$$tmp"/dist/*.whl) built, installed and run in $$(( $$(date +%s) - start )) s"

# ------------------------------------------------------------------ sanitizers
# The C core with AddressSanitizer and UndefinedBehaviorSanitizer, in
# build/asan/ only (build/ and pympm/_mpm*.so stay as they are): the C tests
# against build/asan/libmpm.so, then pytest against a sanitized copy of the
# package in build/asan/site (PYMPM_SANITIZE=1), run from that folder so that
# it, not the in-place build, is imported (the repository root comes after it
# on PYTHONPATH, for verification/).  UBSan aborts on its first report
# (-fno-sanitize-recover), ASan on its first error, both printing a stack.
# The interpreter is not instrumented: it loads the ASan runtime through
# LD_PRELOAD, and leak detection is off (Python keeps its objects at exit by
# design).  pytest runs with -s so that nothing a report prints is captured.
# SAN_SKIP: the slowest test files, left to `make test`.
ASAN     := build/asan
ASAN_SITE := $(ASAN)/site
SANFLAGS := -O1 -g -fno-omit-frame-pointer -fsanitize=address,undefined \
            -fno-sanitize-recover=undefined
ASAN_OBJS := $(patsubst csrc/%.c,$(ASAN)/obj/%.o,$(SRCS))
ASAN_CTESTS := $(patsubst csrc/tests/%.c,$(ASAN)/tests/%,$(wildcard csrc/tests/t*.c))
# GOMP_SPINCOUNT as pympm/_core.py sets it for Python: the C tests' 2-thread
# runs otherwise spin-wait for their partner on a loaded machine.
# MPM_TEST_SHORT: the C tests' long determinism runs take a tenth of their
# steps (csrc/tests/check.h); every code path still runs.
ASAN_ENV  = ASAN_OPTIONS=detect_leaks=0:abort_on_error=1 \
            UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 GOMP_SPINCOUNT=10000 \
            MPM_TEST_SHORT=1
# test_walls: minutes even unsanitized; test_package: the installed package
# and wheel, not the copy in $(ASAN_SITE).
SAN_SKIP := test_walls.py test_package.py
SAN_TESTS = $(filter-out $(addprefix tests/,$(SAN_SKIP) paraview_check.py),$(wildcard tests/test_*.py))

# The sanitized C tests and package are built side by side (-j2) once setup
# has installed GSL and the venv.
sanitize: setup
	@$(MAKE) --no-print-directory -j2 $(ASAN_CTESTS) $(ASAN_SITE)/.stamp
	@start=$$(date +%s); set -e; \
	for t in $(ASAN_CTESTS); do echo "== $$t"; $(ASAN_ENV) ./$$t; done; \
	echo "sanitize: C tests passed in $$(( $$(date +%s) - start )) s"; \
	cd $(ASAN_SITE) && $(ASAN_ENV) LD_PRELOAD=$$($(CC) -print-file-name=libasan.so) \
	  PYTHONPATH=$(CURDIR)/$(ASAN_SITE) $(CURDIR)/$(VPY) -c "import pympm; assert pympm.__file__.startswith('$(CURDIR)/$(ASAN_SITE)/'), pympm.__file__" && \
	$(ASAN_ENV) LD_PRELOAD=$$($(CC) -print-file-name=libasan.so) PYTHONPATH=$(CURDIR)/$(ASAN_SITE):$(CURDIR) \
	  $(CURDIR)/$(VPY) -m pytest -q -s -p no:cacheprovider -m "not slow" --rootdir=$(CURDIR) \
	  $(addprefix $(CURDIR)/,$(SAN_TESTS)); \
	echo "sanitize: C tests and $(words $(SAN_TESTS)) pytest files passed in $$(( $$(date +%s) - start )) s"

$(ASAN)/libmpm.so: $(ASAN_OBJS) | gsl
	$(CC) -shared $(SANFLAGS) -o $@ $(ASAN_OBJS) $(GSL_LIBS) -lm -fopenmp

$(ASAN)/obj/%.o: csrc/%.c $(HDRS) | gsl
	@mkdir -p $(@D)
	$(CC) $(WFLAGS) $(SANFLAGS) -fopenmp $(GSL_CFLAGS) -c $< -o $@

$(ASAN)/tests/%: csrc/tests/%.c $(ASAN)/libmpm.so $(HDRS)
	@mkdir -p $(@D)
	$(CC) $(WFLAGS) $(SANFLAGS) -fopenmp -Icsrc $(GSL_CFLAGS) $< -o $@ \
	  -L$(ASAN) -lmpm -Wl,-rpath,'$$ORIGIN/..' $(GSL_LIBS) -lm -fopenmp

$(ASAN_SITE)/.stamp: $(PKG_DEPS) $(STAMP) | gsl
	rm -rf $(ASAN_SITE)
	PYMPM_NATIVE=1 PYMPM_SANITIZE=1 $(PIP) --target $(ASAN_SITE) .
	@touch $@

# ------------------------------------------------------------------ fuzzing
# tests/test_fuzz.py (part of `make test`, a few hundred examples, fixed
# seed) with the hypothesis profile "fuzz": 25 500 examples in all, still
# derandomized so that a failure is reproduced by the same command.
fuzz: setup py
	@start=$$(date +%s); \
	PYMPM_FUZZ=fuzz $(VPY) -m pytest -q -s -p no:cacheprovider tests/test_fuzz.py && \
	echo "fuzz: $$(( $$(date +%s) - start )) s"

# ------------------------------------------------------------------ report
report: setup lib py casestudy $(HTML)
	@echo "report: $(words $(HTML)) notebook(s) in docs/"

docs/%.html: verification/notebooks/%.py $(NB_DEPS) $(PYSTAMP)
	@mkdir -p build/notebooks docs
	$(VENV)/bin/jupytext --quiet --to ipynb -o build/notebooks/$*.ipynb $<
	PYTHONPATH=$(CURDIR) $(VENV)/bin/jupyter nbconvert --to html --execute \
	  --ExecutePreprocessor.kernel_name=python3 --ExecutePreprocessor.timeout=1800 \
	  --output-dir docs --output $* build/notebooks/$*.ipynb

# The Lønstrup case study: scene, initial stress, trigger bisection, slide with
# HDF5 + XDMF snapshots (build/casestudy/), sensitivity, rendered to
# docs/casestudy.html.  Regenerates everything on every call.
CS_NB   := casestudy/lonstrup/report.py
casestudy: setup lib py
	@mkdir -p build/notebooks build/casestudy docs
	@start=$$(date +%s); \
	$(VENV)/bin/jupytext --quiet --to ipynb -o build/notebooks/casestudy.ipynb $(CS_NB) && \
	PYTHONPATH=$(CURDIR) $(VENV)/bin/jupyter nbconvert --to html --execute \
	  --ExecutePreprocessor.kernel_name=python3 --ExecutePreprocessor.timeout=1800 \
	  --output-dir docs --output casestudy build/notebooks/casestudy.ipynb && \
	echo "casestudy: docs/casestudy.html, runs in build/casestudy/; $$(( $$(date +%s) - start )) s"

# ------------------------------------------------------------------ benchmark
# Particle-steps per second for every interpolation at 10k and 100k particles
# on 1 and 2 threads, and on 1 thread against the build without OpenMP: one
# JSON line each, also kept in build/bench.jsonl.  Then the sweeps of
# benchmarks/ (run time against error, stability, scaling and savings) into
# docs/benchmarks.json, rendered by benchmarks/notebooks/benchmarks.py into
# docs/benchmarks.html.  Everything runs one job at a time (timings).
BENCH_NB := benchmarks/notebooks/benchmarks.py
bench: setup lib py py-noomp
	@start=$$(date +%s); \
	rm -f build/bench.jsonl; set -e; for n in 10000 100000; do for i in $(INTERPS); do \
	  for t in 1 2; do $(VPY) -m pympm bench --particles $$n --interp $$i --threads $$t \
	    | tee -a build/bench.jsonl; done; \
	  (cd $(NOOMP) && PYTHONPATH=. $(CURDIR)/$(VPY) -m pympm bench --particles $$n --interp $$i \
	    --threads 1) | tee -a build/bench.jsonl; done; done; \
	echo "bench: build/bench.jsonl, $$(( $$(date +%s) - start )) s"; \
	mkdir -p build/notebooks docs; \
	PYTHONPATH=$(CURDIR) $(VPY) -m benchmarks --out docs/benchmarks.json; \
	$(VENV)/bin/jupytext --quiet --to ipynb -o build/notebooks/benchmarks.ipynb $(BENCH_NB); \
	PYTHONPATH=$(CURDIR) $(VENV)/bin/jupyter nbconvert --to html --execute \
	  --ExecutePreprocessor.kernel_name=python3 --ExecutePreprocessor.timeout=1800 \
	  --output-dir docs --output benchmarks build/notebooks/benchmarks.ipynb; \
	echo "bench: docs/benchmarks.json, docs/benchmarks.html; $$(( $$(date +%s) - start )) s in all"

# ------------------------------------------------------------------ ParaView
# A small run opened by ParaView's default XDMF reader (OpenDataFile in pvbatch)
# and its other two: point count, array names and values asserted, the last
# snapshot rendered into docs/paraview.png.  Installs Debian's paraview and
# python3-paraview when pvbatch is absent, and xvfb to render without a display.
PV_RUN := build/paraview/sand.h5
paraview-check: setup lib py
	@command -v pvbatch >/dev/null 2>&1 && { [ -n "$$DISPLAY" ] || command -v xvfb-run >/dev/null 2>&1; } || { \
	  echo "paraview-check: installing paraview python3-paraview xvfb"; \
	  $(SUDO) apt-get update && $(SUDO) env DEBIAN_FRONTEND=noninteractive \
	    apt-get install -y paraview python3-paraview xvfb xauth; }
	@mkdir -p $(dir $(PV_RUN)) docs
	PYTHONPATH=$(CURDIR) $(VPY) tests/paraview_check.py write $(PV_RUN)
	$$([ -n "$$DISPLAY" ] || echo xvfb-run -a) pvbatch tests/paraview_check.py check \
	  $(PV_RUN:.h5=.xdmf) docs/paraview.png

# ------------------------------------------------------------------ clean
clean:
	rm -rf build pympm/_mpm* pympm/__pycache__ tests/__pycache__ .pytest_cache docs/*.html docs/benchmarks.json \
	  pympm.egg-info

distclean: clean
	rm -rf $(VENV)
