"""Bed solver throughput: steady DOFs solved per second on 1 and 2 ranks, time per transient step.

Problem: a box 0.1 x 0.1 x 0.2 m, P1 on a structured tetrahedral mesh, anisotropic constant K,
a Janssen stress field and exponential near-wall porosity fed through an analytic power law
(so the K evaluation is part of the cost), uniform source, Dirichlet bottom, Robin top.
Solver: CG + BoomerAMG, rtol 1e-10.

    PYTHONPATH=$PWD /usr/bin/python3 benchmarks/bench_continuum.py               # 10k .. 1M dofs, 1 and 2 ranks
    PYTHONPATH=$PWD /usr/bin/python3 benchmarks/bench_continuum.py --sizes 1e4 1e5 --ranks 1

Prints a table and writes benchmarks/results/bench_continuum.json (atomically). Figures depend
on machine load; they are never asserted.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)


class BenchLaw:
    """K = k0 (s/1 kPa)^0.25 (1 - phi)/0.6 diag(1, 1, 1.5) W/(m K)."""

    def K(self, s, phi):
        k = 0.4 * (np.maximum(np.asarray(s, float), 1.0) / 1e3) ** 0.25 * (1 - np.asarray(phi, float)) / 0.6
        return k[..., None, None] * np.diag([1.0, 1.0, 1.5])

    def k(self, s, phi):
        return np.trace(self.K(s, phi), axis1=-2, axis2=-1) / 3

    validity = {"stress": (0.0, 1e7), "porosity": (0.0, 1.0)}

    def to_dict(self):
        return {"form": "bench_power"}


def config(n: int, transient: bool = False):
    from continuum import (BedConfig, BoundaryCondition, Geometry, Material, Output, PorosityField,
                           SolverSettings, Source, StressField, TimeSettings)

    return BedConfig(
        geometry=Geometry(kind="box", lower=(0, 0, 0), upper=(0.1, 0.1, 0.2), cells=(n, n, 2 * n)),
        material=Material(law=BenchLaw()),
        stress=StressField(kind="janssen", surcharge=1e3),
        porosity=PorosityField(kind="exponential", bulk=0.4, particle_diameter=0.005),
        bcs=(BoundaryCondition(tag="bottom", temperature=300.0),
             BoundaryCondition(tag="top", kind="robin", h=10.0, ambient=290.0)),
        source=Source(value=1e4), solver=SolverSettings(rtol=1e-10),
        time=TimeSettings(dt=10.0, t_end=50.0, initial_temperature=300.0) if transient else None,
        output=Output(xdmf=False, plots=False, summary=False), name=f"bench_{n}")


def cells_for(dofs: float) -> int:
    """n with (n+1)^2 (2n+1) ~ dofs."""
    return max(2, int(round((dofs / 2.0) ** (1.0 / 3.0) - 1)))


def worker(n: int, transient: bool) -> None:
    from mpi4py import MPI

    from continuum import solve_steady, solve_transient

    comm = MPI.COMM_WORLD
    solve_steady(config(max(2, n // 8)), write=False)  # JIT warm-up outside the timing
    comm.barrier()
    t0 = time.perf_counter()
    res = solve_steady(config(n), write=False)
    wall = comm.allreduce(time.perf_counter() - t0, op=MPI.MAX)
    s = res.summary
    out = {"n": n, "ranks": comm.size, "n_dofs": s["n_dofs"], "n_cells": s["n_cells"], "wall_s": wall,
           "iterations": s["solver_iterations"], "relative_residual": s["solver"]["relative_residual"],
           "timings": s["timings"], "energy_balance_error": s["energy_balance_error"]}
    t_solve = s["timings"]["assemble"] + s["timings"]["solve"]
    out["dofs_per_s_solve"] = s["n_dofs"] / t_solve
    out["dofs_per_s_total"] = s["n_dofs"] / wall
    if transient:
        tr = solve_transient(config(n, transient=True), write=False)
        out["transient_step_s"] = tr.summary["mean_step_time_s"]
        out["transient_iterations_per_step"] = tr.summary["solver_iterations"] / tr.summary["n_steps"]
    if comm.rank == 0:
        print("RESULT " + json.dumps(out), flush=True)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--sizes", type=float, nargs="+", default=[1e4, 3e4, 1e5, 3e5, 1e6], help="target DOF counts")
    p.add_argument("--ranks", type=int, nargs="+", default=[1, 2], help="MPI rank counts")
    p.add_argument("--no-transient", action="store_true", help="skip the transient step timing")
    p.add_argument("--timeout", type=float, default=900.0, help="per-run timeout (s); larger sizes are skipped after one")
    p.add_argument("--out", default=os.path.join(HERE, "results", "bench_continuum.json"))
    p.add_argument("--worker", type=int, help=argparse.SUPPRESS)
    p.add_argument("--transient", action="store_true", help=argparse.SUPPRESS)
    a = p.parse_args(argv)
    if a.worker is not None:
        worker(a.worker, a.transient)
        return 0
    env = dict(os.environ, PYTHONPATH=ROOT + os.pathsep + os.environ.get("PYTHONPATH", ""),
               OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1", OMP_NUM_THREADS="1")
    rows = []
    print(f"{'ranks':>5} {'dofs':>9} {'iters':>5} {'assemble+solve s':>16} {'total s':>8} {'dofs/s (solve)':>14} "
          f"{'dofs/s (total)':>14} {'step s':>7}")
    for ranks in a.ranks:
        for target in a.sizes:
            n = cells_for(target)
            cmd = [sys.executable, os.path.abspath(__file__), "--worker", str(n)]
            if not a.no_transient:
                cmd.append("--transient")
            if ranks > 1:
                cmd = ["mpirun", "-n", str(ranks), *cmd]
            try:
                out = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=a.timeout)
            except subprocess.TimeoutExpired:
                print(f"{ranks:>5} {int(target):>9}  timed out after {a.timeout:.0f} s; skipping larger sizes")
                break
            line = [ln for ln in out.stdout.splitlines() if ln.startswith("RESULT ")]
            if out.returncode != 0 or not line:
                print(f"{ranks:>5} {int(target):>9}  failed: {out.stderr.strip().splitlines()[-1:]}")
                break
            r = json.loads(line[0][7:])
            rows.append(r)
            t = r["timings"]
            print(f"{ranks:>5} {r['n_dofs']:>9} {r['iterations']:>5} {t['assemble'] + t['solve']:>16.3f} "
                  f"{r['wall_s']:>8.2f} {r['dofs_per_s_solve']:>14.3g} {r['dofs_per_s_total']:>14.3g} "
                  f"{r.get('transient_step_s', math.nan):>7.3f}", flush=True)
    os.makedirs(os.path.dirname(a.out), exist_ok=True)
    tmp = a.out + ".tmp"
    with open(tmp, "w") as f:
        json.dump({"benchmark": "bench_continuum", "load_note": "shared 2-core machine; figures under load",
                   "uname": os.uname().nodename, "results": rows}, f, indent=2)
    os.replace(tmp, a.out)
    print(f"wrote {a.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
