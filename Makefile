# granetc: make demo | make test | make bench
# Everything runs in .venv, a venv over Debian's python3 with system site
# packages (dolfinx, numba, scipy come from Debian, not from pip).
SHELL := /bin/bash
VENV ?= .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.granetc-installed
DEB_PACKAGES := python3-dolfinx python3-numba python3-gmsh python3-meshio \
  python3-scipy python3-pytest python3-matplotlib python3-venv python3-pip \
  python3-h5py python3-mpi4py python3-hypothesis python3-petsc4py python3-setuptools python3-wheel liggghts
PYTEST_ARGS ?= -m "not slow"
MPI_ENV := OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1

.PHONY: setup demo test test-slow bench clean

setup: $(STAMP)

$(STAMP): pyproject.toml
	@if ! /usr/bin/python3 -c "import dolfinx, numba, scipy, gmsh, meshio, matplotlib, h5py, mpi4py, hypothesis, pytest, petsc4py, ensurepip, setuptools, wheel" 2>/dev/null || ! command -v liggghts >/dev/null; then \
	  echo "granetc: installing Debian packages"; \
	  if [ "$$(id -u)" != 0 ]; then SUDO=sudo; fi; \
	  $$SUDO apt-get update -q && DEBIAN_FRONTEND=noninteractive $$SUDO apt-get install -y -q --no-install-recommends $(DEB_PACKAGES); \
	fi
	@[ -x $(PY) ] || /usr/bin/python3 -m venv --system-site-packages $(VENV)
	$(PY) -m pip install -q --no-deps --no-build-isolation -e .
	@touch $(STAMP)

demo: setup
	$(VENV)/bin/granetc run examples/default.toml

test: setup
	$(MPI_ENV) $(PY) -m pytest -q $(PYTEST_ARGS)

test-slow: setup
	$(MPI_ENV) $(PY) -m pytest -q -m slow

bench: setup
	$(PY) benchmarks/run_all.py $(BENCH_ARGS)

clean:
	rm -rf $(VENV) .pytest_cache build *.egg-info
