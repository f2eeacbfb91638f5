"""CLI subcommands (registered by granetc.cli): ``granetc bed SCENE.toml``."""
from __future__ import annotations

import argparse
import dataclasses
import json
import sys
from typing import Any

from .config import Output, SolverSettings


def add_subcommands(sub: "argparse._SubParsersAction[argparse.ArgumentParser]") -> None:
    """Register this module's subcommands; each sets ``func(args) -> int``."""
    sd = SolverSettings()
    p = sub.add_parser(
        "bed", help="bed-scale heat conduction (dolfinx) with an upscaled law K(stress, porosity)",
        description="Solve steady (or, with a [time] table or --transient, transient) heat conduction "
                    "rho c dT/dt = div(K grad T) + Q in a packed bed described by a TOML scene "
                    "(see docs/continuum.md). Runs under mpirun. SI units.")
    p.add_argument("scene", help="bed scene TOML file (kind = \"bed\")")
    p.add_argument("--out", metavar="DIR", help=f"output directory (default: [output] directory, '{Output().directory}')")
    p.add_argument("--json", action="store_true", help="print the JSON summary on stdout")
    p.add_argument("--mesh-size", type=float, metavar="H", help="override geometry.mesh_size (m)")
    p.add_argument("--degree", type=int, choices=(1, 2, 3), help=f"Lagrange degree of T (default {sd.degree})")
    p.add_argument("--pc", choices=("hypre", "gamg", "jacobi", "lu"), help=f"preconditioner (default {sd.pc})")
    p.add_argument("--rtol", type=float, help=f"relative solver tolerance (default {sd.rtol:g})")
    p.add_argument("--law", metavar="FILE", help="law file from 'granetc' upscaling (overrides material.law)")
    p.add_argument("--transient", action="store_true", help="time-step with the [time] table (default if present)")
    p.add_argument("--steady", action="store_true", help="ignore a [time] table and solve the steady problem")
    p.add_argument("--no-xdmf", action="store_true", help="do not write the XDMF file")
    p.add_argument("--no-plots", action="store_true", help="do not write PNG profiles")
    p.set_defaults(func=run_bed)


def _override(cfg: Any, args: argparse.Namespace) -> Any:
    import os

    if args.mesh_size is not None:
        if args.mesh_size <= 0:
            raise ValueError(f"--mesh-size must be > 0 m, got {args.mesh_size}")
        cfg = cfg.replace(geometry=cfg.geometry.with_mesh_size(args.mesh_size))
    solver_kw = {k: v for k, v in (("degree", args.degree), ("pc", args.pc), ("rtol", args.rtol)) if v is not None}
    if solver_kw:
        cfg = cfg.replace(solver=dataclasses.replace(cfg.solver, **solver_kw))
    if args.law:
        cfg = cfg.replace(material=dataclasses.replace(cfg.material, law=os.path.abspath(args.law)))
    out_kw: dict[str, Any] = {}
    if args.out:
        out_kw["directory"] = args.out
    if args.no_xdmf:
        out_kw["xdmf"] = False
    if args.no_plots:
        out_kw["plots"] = False
    if out_kw:
        cfg = cfg.replace(output=dataclasses.replace(cfg.output, **out_kw))
    return cfg


def run_bed(args: argparse.Namespace) -> int:
    """``granetc bed``: solve and print a short report (or the JSON summary with --json).

    Under MPI an error on one rank aborts all ranks (after the one-line message), so mpirun
    never hangs on a rank that gave up.
    """
    from mpi4py import MPI

    comm = MPI.COMM_WORLD
    if comm.size == 1:
        return _run_bed(args)
    try:
        return _run_bed(args)
    except Exception as exc:
        msg = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        print(f"granetc bed: error (rank {comm.rank}): {msg}", file=sys.stderr, flush=True)
        comm.Abort(2)
        return 2


def _run_bed(args: argparse.Namespace) -> int:
    from . import load_config
    from .output import summary_json
    from .solver import solve_steady, solve_transient

    if args.transient and args.steady:
        raise ValueError("give at most one of --transient and --steady")
    cfg = _override(load_config(args.scene), args)
    transient = (cfg.time is not None and not args.steady) or args.transient
    if args.transient and cfg.time is None:
        raise ValueError("--transient needs a [time] table in the scene (dt, t_end, ...)")
    result = solve_transient(cfg) if transient else solve_steady(cfg)
    from mpi4py import MPI

    if MPI.COMM_WORLD.rank != 0:
        return 0
    s = result.summary
    if args.json:
        print(summary_json(result))
    else:
        flows = ", ".join(f"{k} {v:.6g} W" for k, v in s["heat_flow_W"].items())
        print(f"{s['kind']} bed '{s['name']}': {s['n_dofs']} dofs on {s['n_ranks']} rank(s); "
              f"T {s['min_T']:.6g} .. {s['max_T']:.6g} K")
        print(f"heat out: {flows}; source {s['source_W']:.6g} W; energy balance error {s['energy_balance_error']:.2e}")
        print(f"solver {s['solver'].get('ksp')}/{s['solver'].get('pc')}: {s['solver_iterations']} iterations, "
              f"relative residual {s['solver'].get('relative_residual', float('nan')):.2e}; "
              f"total {s['timings']['total']:.3g} s")
        for name, path in result.files.items():
            print(f"wrote {name}: {path}")
    sys.stdout.flush()
    return 0


def main(argv: "list[str] | None" = None) -> int:
    """``python -m continuum bed ...``: the bed command without the other packages' subcommands.

    Same behaviour as ``granetc bed`` (one-line errors, exit code 2).
    """
    from granetc.cli import run  # the dispatcher's error handling; granetc imports nothing at import time

    parser = argparse.ArgumentParser(prog="python -m continuum", description="granetc continuum commands")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    add_subcommands(sub)
    return run(parser, argv)
