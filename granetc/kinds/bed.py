"""Kind ``bed``: bed-scale heat conduction (dolfinx) with a conductivity law K(stress, porosity).

The scene's tables are handed whole to ``continuum.BedConfig.from_mapping`` (docs/continuum.md);
this module checks the effects against them and runs the solver, on one rank or under mpirun.
"""
from __future__ import annotations

import os
import sys
from pathlib import Path
from typing import Any

from dem.effects import EFFECTS as REGISTRY
from dem.effects import effects_of_layers

from ..scene.options import add_common_arguments, overrides

NAME = "bed"
SUMMARY = "bed-scale heat conduction (dolfinx) with a conductivity law"
SECTIONS = None  # continuum.BedConfig checks its own tables
#: the layers this kind runs (dem.effects.LAYERS)
LAYERS = ("continuum",)
EFFECTS = effects_of_layers(*LAYERS)
#: the ``granetc bed`` command writes the scene's output directory (else only what its options ask for)
CLI_OUT_DIR = True


def _tables(effect: str) -> tuple[str, ...]:
    return REGISTRY[effect].sections


def build(data, effects, *, name, base_dir) -> dict:
    from continuum import BedConfig

    if "effects" in data:
        for effect in sorted(EFFECTS):
            for table in _tables(effect):
                if table in data and effect not in effects:
                    raise ValueError(f"[{table}] is used only by effect {effect!r}, which is off; "
                                     f"add {effect!r} to effects or remove the table")
                if effect in effects and table not in data:
                    raise ValueError(f"effect {effect!r} needs a [{table}] table")
    else:  # no effects list: the tables given say which effects are on
        effects = frozenset(e for e in EFFECTS if any(t in data for t in _tables(e)))
    table = {k: v for k, v in data.items() if k not in ("effects", "title", "description")}
    try:
        bed = BedConfig.from_mapping(table, base_dir=base_dir)
    except (TypeError, ValueError) as exc:
        msg = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise ValueError(f"bed scene: {msg}") from None
    return {"bed": bed, "effects": effects}


def default_out_dir(scene):
    return scene.bed.output.directory


def _rank_and_size() -> tuple[int, int]:
    try:
        from mpi4py import MPI
    except ImportError:  # a serial run needs no MPI
        return 0, 1
    return MPI.COMM_WORLD.rank, MPI.COMM_WORLD.size


def run(scene, out: Path | None, progress: bool) -> dict[str, Any]:
    """Solve; under MPI an error on one rank aborts all ranks (after a one-line message), so mpirun never
    hangs on a rank that gave up."""
    rank, size = _rank_and_size()
    show = None
    if progress and rank == 0 and "transient" in scene.effects and scene.bed.time is not None:
        from ..scene.progress import printer

        show = printer(f"transient bed '{scene.bed.name}'", lambda st, info: f"step {st}/{info['n_steps']}, "
                       f"t = {info['t']:.4g} s", total_steps=scene.bed.time.n_steps)
    if size == 1:
        return _solve(scene, out, show)
    try:
        return _solve(scene, out, show)
    except Exception as exc:
        from mpi4py import MPI

        msg = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        print(f"granetc bed: error (rank {rank}): {msg}", file=sys.stderr, flush=True)
        MPI.COMM_WORLD.Abort(2)
        raise


def _solve(scene, out: Path | None, show=None) -> dict[str, Any]:
    import dataclasses

    from continuum import solve_steady, solve_transient

    cfg = scene.bed
    if out is not None:
        cfg = cfg.replace(output=dataclasses.replace(cfg.output, directory=str(out)))
    else:
        cfg = cfg.replace(output=dataclasses.replace(cfg.output, xdmf=False, plots=False, summary=False))
    result = solve_transient(cfg, progress=show) if "transient" in scene.effects else solve_steady(cfg)
    if show is not None and sys.stderr.isatty():
        print(file=sys.stderr)
    s = result.summary
    rank, _ = _rank_and_size()
    flows = ", ".join(f"{k} {v:.6g} W" for k, v in s["heat_flow_W"].items())
    report = [f"{s['kind']} bed '{s['name']}': {s['n_dofs']} dofs on {s['n_ranks']} rank(s); "
              f"T {s['min_T']:.6g} .. {s['max_T']:.6g} K",
              f"heat out: {flows}; source {s['source_W']:.6g} W; energy balance error {s['energy_balance_error']:.2e}",
              f"solver {s['solver'].get('ksp')}/{s['solver'].get('pc')}: {s['solver_iterations']} iterations, "
              f"relative residual {s['solver'].get('relative_residual', float('nan')):.2e}; "
              f"total {s['timings']['total']:.3g} s"]
    files = [os.path.basename(str(p)) for p in result.files.values()]
    return {"bed": s, "timings": {"bed": s["timings"]["total"]}, "report": report, "files": files, "rank": rank}


def plan(scene) -> dict[str, Any]:
    e = scene.effects
    return {"continuum": {"transient": "transient" in e, "heat_source": "heat-source" in e},
            "arrays": ["mesh", "temperature (P1)", "conductivity tensor K"]}


def template() -> str:
    return """kind = "bed"
# effects: "transient" (needs [time]) and "heat-source" (needs [source]). Every table is a part of
# continuum.BedConfig (docs/continuum.md); examples/bed_reactor.toml is a full reactor tube.
effects = []

[geometry]
kind = "box"                 # cylinder | box | interval | file
lower = [0.0, 0.0, 0.0]      # m
upper = [0.1, 0.02, 0.02]    # m
cells = [20, 4, 4]

[material]
law = { form = "constant", k = 0.5 }   # W/(m K); or a law file from a sweep (law.json)

[stress]
kind = "uniform"
value = 1.0e5                # Pa

[porosity]
kind = "uniform"
value = 0.4

[[bc]]
tag = "xmin"
kind = "dirichlet"
temperature = 283.0          # K

[[bc]]
tag = "xmax"
kind = "dirichlet"
temperature = 273.0          # K

# [source]                   # needs effect "heat-source"
# value = 1.0e4              # W/m^3
# [time]                     # needs effect "transient"
# dt = 1.0                   # s
# t_end = 60.0

[output]
directory = "out_bed"
"""


# ------------------------------------------------------------------------------------------- CLI
DESCRIPTION = ("Solve steady (or, with the transient effect and a [time] table, transient) heat conduction "
               "rho c dT/dt = div(K grad T) + Q in a packed bed described by a TOML scene (see docs/continuum.md). "
               "Runs under mpirun (mpirun -n 2 granetc bed ...). The options set keys of the same scene granetc run "
               "takes. SI units.")
EPILOG = "example: granetc bed examples/bed_reactor.toml --mesh-size 0.008 --json"


def add_arguments(p) -> None:
    p.add_argument("scene", help="bed scene TOML file (kind = \"bed\")")
    p.add_argument("--out", metavar="DIR", help="output directory [default: [output].directory, 'out_bed']")
    p.add_argument("--mesh-size", type=float, metavar="H", help="set geometry.mesh_size (m) (and drop geometry.cells)")
    p.add_argument("--degree", type=int, choices=(1, 2, 3), help="Lagrange degree of T -> solver.degree [default 1]")
    p.add_argument("--pc", choices=("hypre", "gamg", "jacobi", "lu"), help="preconditioner -> solver.pc [default hypre]")
    p.add_argument("--rtol", type=float, help="relative solver tolerance -> solver.rtol [default 1e-10]")
    p.add_argument("--law", metavar="FILE", help="law file from a sweep (sets material.law)")
    tr = p.add_mutually_exclusive_group()
    tr.add_argument("--transient", action="store_true",
                    help="add the transient effect (needs a [time] table; on by default when the scene has one)")
    tr.add_argument("--steady", action="store_true", help="drop the [time] table and the transient effect")
    p.add_argument("--no-xdmf", action="store_true", help="do not write the XDMF file (output.xdmf = false)")
    p.add_argument("--no-plots", action="store_true", help="do not write PNG profiles (output.plots = false)")
    add_common_arguments(p)


def scene_from_args(args):
    from ..scene.core import read_toml

    path = Path(args.scene)
    data = read_toml(path, "bed scene")
    data.setdefault("kind", NAME)
    if args.mesh_size is not None:
        if not args.mesh_size > 0:
            raise ValueError(f"--mesh-size must be > 0 m, got {args.mesh_size}")
        geo = {k: v for k, v in dict(data.get("geometry") or {}).items() if k != "cells"}
        data["geometry"] = {**geo, "mesh_size": args.mesh_size}
    solver = {k: v for k, v in (("degree", args.degree), ("pc", args.pc), ("rtol", args.rtol)) if v is not None}
    if solver:
        data["solver"] = {**dict(data.get("solver") or {}), **solver}
    if args.law:
        data["material"] = {**dict(data.get("material") or {}), "law": os.path.abspath(args.law)}
    output = {k: v for k, v in (("directory", args.out), ("xdmf", False if args.no_xdmf else None),
                                ("plots", False if args.no_plots else None)) if v is not None}
    if output:
        data["output"] = {**dict(data.get("output") or {}), **output}
    effects = data.get("effects")
    if args.steady:
        data.pop("time", None)
        if isinstance(effects, list):
            data["effects"] = [e for e in effects if e != "transient"]
    if args.transient:
        if "time" not in data:
            raise ValueError("--transient needs a [time] table in the scene (dt, t_end, ...)")
        if isinstance(effects, list) and "transient" not in effects:
            data["effects"] = effects + ["transient"]
    return overrides(data, args), path.stem, path.resolve().parent


def finish_cli(scene, result: dict[str, Any], state: dict[str, Any], args) -> int:
    return 0
