"""``granetc doctor``: versions, threads, caches, and whether each part works on this machine."""
from __future__ import annotations

import argparse
import importlib
import json
import os
import platform
import shutil
import subprocess
import sys
import tempfile
import time
from typing import Any, Callable

__all__ = ["add_subcommands", "checks"]

#: (module, required) whose versions are reported; a missing required one fails the doctor
MODULES = (("numpy", True), ("scipy", True), ("numba", True), ("matplotlib", True), ("meshio", True),
           ("h5py", True), ("dolfinx", False), ("petsc4py", False), ("mpi4py", False), ("gmsh", False),
           ("hypothesis", False))


def _version(name: str) -> str | None:
    try:
        mod = importlib.import_module(name)
    except Exception:  # a broken optional install is what the doctor reports, not a crash
        return None
    return str(getattr(mod, "__version__", "installed"))


def _numba_compile() -> str:
    from numba import njit

    @njit(cache=False)
    def f(x):  # pragma: no cover - jitted
        s = 0.0
        for i in range(x.shape[0]):
            s += x[i]
        return s

    import numpy as np

    assert f(np.arange(4.0)) == 6.0
    import numba

    return f"compiled; {numba.config.NUMBA_NUM_THREADS} threads, threading layer {numba.config.THREADING_LAYER}"


def _dem_step() -> str:
    import dem

    p = dem.simple_cubic((2, 2, 2), 1e-3)
    res = dem.compress(p, (dem.get_material("zhang2011"),), 1e5, effects=frozenset(),
                       settings=dem.CompressionSettings(max_steps=20000, unbalanced_force_tol=1e-3))
    return f"8-sphere lattice static after {res.n_steps} steps"


def _dolfinx_solve() -> str:
    import continuum

    with tempfile.TemporaryDirectory(prefix="granetc-doctor-") as tmp:
        return _dolfinx_solve_in(continuum, tmp)


def _dolfinx_solve_in(continuum, tmp: str) -> str:
    cfg = continuum.BedConfig.from_mapping({
        "kind": "bed", "geometry": {"kind": "interval", "lower": [0.0, 0.0, 0.0], "upper": [1.0, 0.0, 0.0],
                                    "cells": [8, 1, 1]},
        "material": {"law": {"form": "constant", "k": 1.0}},
        "bc": [{"tag": "xmin", "kind": "dirichlet", "temperature": 1.0},
               {"tag": "xmax", "kind": "dirichlet", "temperature": 0.0}],
        "output": {"directory": tmp, "xdmf": False, "plots": False,
                   "summary": False}})
    s = continuum.solve_steady(cfg).summary
    q = s["heat_flow_W"]
    return f"1-D bar solved, heat flow {q}"


def _mpi_hello() -> str:
    mpirun = shutil.which("mpirun")
    if mpirun is None:
        raise RuntimeError("mpirun is not on PATH")
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
               OMPI_MCA_rmaps_base_oversubscribe="1")
    code = "from mpi4py import MPI; c = MPI.COMM_WORLD; print(c.allreduce(1))"
    r = subprocess.run([mpirun, "-n", "2", sys.executable, "-c", code], capture_output=True, text=True,
                       timeout=60, env=env)
    if r.returncode != 0 or r.stdout.split()[:2] != ["2", "2"]:
        raise RuntimeError(f"mpirun -n 2 failed: {(r.stderr or r.stdout).strip().splitlines()[-1:]}")
    return "2 ranks answered"


#: name -> (check, required)
CHECKS: dict[str, tuple[Callable[[], str], bool]] = {
    "numba compile": (_numba_compile, True),
    "dem step": (_dem_step, True),
    "dolfinx solve": (_dolfinx_solve, False),
    "mpi hello": (_mpi_hello, False),
}


def checks(run: tuple[str, ...] | None = None) -> dict[str, Any]:
    """The doctor's report as a dict; ``ok`` is False when a required part is missing or broken."""
    versions = {"python": platform.python_version()}
    ok = True
    for name, required in MODULES:
        v = _version(name)
        versions[name] = v
        ok &= v is not None or not required
    results = {}
    for name, (fn, required) in CHECKS.items():
        if run is not None and name not in run:
            continue
        t0 = time.perf_counter()
        try:
            results[name] = {"ok": True, "detail": fn(), "required": required}
        except Exception as exc:  # each failure is a finding of the report
            results[name] = {"ok": False, "detail": f"{type(exc).__name__}: {exc}".splitlines()[0],
                             "required": required}
            ok &= not required
        results[name]["seconds"] = round(time.perf_counter() - t0, 3)
    import numba

    return {"ok": bool(ok), "versions": versions, "cpus": os.cpu_count(),
            "numba_threads": int(numba.config.NUMBA_NUM_THREADS),
            "numba_cache_dir": numba.config.CACHE_DIR or "(beside each module, in __pycache__)",
            "checks": results}


def _doctor(args) -> int:
    report = checks(tuple(args.only) if args.only else None)
    if args.json:
        print(json.dumps(report, indent=2))
    else:
        for k, v in report["versions"].items():
            print(f"{k:<12} {v or 'MISSING'}")
        print(f"{'cpus':<12} {report['cpus']} (numba threads {report['numba_threads']}); "
              f"numba cache {report['numba_cache_dir']}")
        for name, r in report["checks"].items():
            mark = "ok  " if r["ok"] else ("FAIL" if r["required"] else "off ")
            print(f"{mark} {name}: {r['detail']} ({r['seconds']:.2f} s)")
        print("granetc doctor: " + ("everything required works" if report["ok"] else "a required part is broken"))
    return 0 if report["ok"] else 1


def add_subcommands(sub: "argparse._SubParsersAction[argparse.ArgumentParser]") -> None:
    p = sub.add_parser("doctor", help="check the installation: versions, threads, and a tiny run of each part",
                       description="Report Python/numpy/numba/scipy/dolfinx/PETSc/MPI/gmsh/h5py versions, the thread "
                                   "count and Numba's cache, and try each part (a Numba compile, a DEM step, a tiny "
                                   "dolfinx solve, an MPI hello). Exit 1 if a required part is broken.")
    p.add_argument("--only", action="append", choices=tuple(CHECKS), help="run only these checks (repeatable)")
    p.add_argument("--json", action="store_true", help="print the report as JSON")
    p.set_defaults(func=_doctor)
