"""``granetc rve``: the effective thermal conductivity tensor of a packing (file or generated)."""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from .pack_cli import add_packing_options

__all__ = ["add_subcommands", "build_parser", "main", "run", "load_state"]


def build_parser(parser: argparse.ArgumentParser | None = None) -> argparse.ArgumentParser:
    from .thermal.settings import ThermalSettings

    d = ThermalSettings()
    p = parser or argparse.ArgumentParser(prog="granetc rve")
    p.add_argument("file", nargs="?", metavar="FILE",
                   help="packing file (.npz with positions, radii, box and contacts); omit to generate one")
    add_packing_options(p)
    t = p.add_argument_group("thermal")
    t.add_argument("--bc", choices=("walls", "border"), default=d.bc,
                   help="walls: hot/cold walls normal to the gradient (paper's set-up); border: linear field "
                        "imposed on an outer shell, averages over the inner box (default: %(default)s)")
    t.add_argument("--border-thickness", default=None, metavar="T",
                   help="border shell thickness: metres (e.g. 8e-3) or a multiple of the mean diameter "
                        "(e.g. 2d) (default: 2d)")
    t.add_argument("--direction", default="all", metavar="x|y|z|all",
                   help="gradient direction(s), e.g. x, xz or all (full tensor) (default: %(default)s)")
    t.add_argument("--solver", choices=("steady", "explicit"), default=d.solver,
                   help="steady: sparse direct solve; explicit: Eq. (8) integrated to Eq. (21) (default: %(default)s)")
    rough = t.add_mutually_exclusive_group()
    rough.add_argument("--rough", dest="rough", action="store_true",
                       help="add the rough-contact effect (Bahrami R_s in series, Eqs. 16-19)")
    rough.add_argument("--smooth", dest="rough", action="store_false", help="smooth Hertzian contacts only (default)")
    p.set_defaults(rough=False)
    t.add_argument("--modulus-form", choices=("standard", "paper"), default=d.modulus_form,
                   help="Eq. (15b): standard (1-nu^2) or the paper's printed (1-nu) (default: %(default)s)")
    t.add_argument("--delta-t", type=float, default=d.delta_t, help="temperature difference (K) (default: %(default)g)")
    t.add_argument("--t0", type=float, default=d.t0, help="reference temperature (K) (default: %(default)g)")
    t.add_argument("--zeta", type=float, default=d.zeta, help="Eq. (21) tolerance, explicit solver (default: %(default)g)")
    t.add_argument("--thermal-max-steps", type=int, default=d.max_steps,
                   help="explicit solver step limit (default: %(default)d)")
    t.add_argument("--linear-solver", choices=("auto", "direct", "cg"), default=d.linear_solver,
                   help="steady linear solver: auto (LU up to 4000 unknowns, else IC(0)-CG), direct, cg "
                        "(default: %(default)s)")
    t.add_argument("--explicit-initial", choices=("uniform", "linear"), default=d.explicit_initial,
                   help="explicit initial field (default: %(default)s)")
    o = p.add_argument_group("output")
    o.add_argument("--json", action="store_true", help="print a JSON summary")
    o.add_argument("--export-network", metavar="FILE.npz", help="write the network, conductances and temperatures")
    o.add_argument("--vtu", metavar="FILE.vtu", help="ParaView file: particles (temperature), contacts (heat flow)")
    o.add_argument("--plot", metavar="PREFIX", help="PNGs PREFIX_profile.png and PREFIX_network.png")
    return p


def add_subcommands(sub: "argparse._SubParsersAction[argparse.ArgumentParser]") -> None:
    p = sub.add_parser("rve", help="effective thermal conductivity tensor of a packing (RVE)",
                       description="Compute the ETC tensor of a sphere packing: from a packing FILE, or from a "
                                   "packing generated with the pack options. SI units.",
                       epilog="example: granetc rve --lattice sc --cells 4 4 4 --diameter 4e-3 --stress 1e5 --json")
    build_parser(p)
    p.set_defaults(func=run)


def load_state(args) -> dict:
    """Packing, contacts, materials and mechanical figures for ``args`` (FILE or generated).

    Uses ``dem.pack_cli.state_from_args``: a FILE with contact forces and no ``--stress`` is used
    frozen; otherwise the packing is compressed by ``dem.compress``.
    """
    from .materials import load_material
    from .pack_cli import state_from_args

    if args.file is not None and not Path(args.file).is_file():
        raise ValueError(f"packing file {args.file!r} does not exist")
    state = state_from_args(args, packing_file=args.file)
    if state.contacts is None:
        raise ValueError("the packing has no contact network; give --stress to compress it")
    materials = getattr(state, "materials", None) or _file_materials(args) or (load_material(args.material),)
    frozen = bool(getattr(state, "frozen", False))
    return dict(packing=state.packing, contacts=state.contacts, materials=materials,
                stress_tensor=np.asarray(state.stress_tensor), solid_fraction=float(state.solid_fraction),
                coordination_number=float(state.coordination_number),
                source=("file (frozen forces)" if frozen else ("file, compressed" if args.file else "dem.compress")))


def _file_materials(args):
    if args.file is None or getattr(args, "material", "zhang2011") != "zhang2011":
        return None
    from .io import load_packing

    try:
        return load_packing(args.file)[2]
    except (ValueError, OSError):
        return None


def _thickness(spec, packing):
    if spec is None:
        return None
    s = str(spec).strip()
    try:
        if s.endswith("d"):
            return float(s[:-1]) * 2.0 * float(packing.radii.mean())
        return float(s)
    except ValueError:
        raise ValueError(f"--border-thickness must be metres (e.g. 8e-3) or a multiple of the mean diameter "
                         f"(e.g. 2d), got {spec!r}") from None


def run(args) -> int:
    from .thermal import ThermalSettings, compute_etc
    from .thermal.export import export_network, plot_result, write_vtu

    st = load_state(args)
    packing, contacts = st["packing"], st["contacts"]
    direction = "xyz" if args.direction == "all" else args.direction
    settings = ThermalSettings(bc=args.bc, border_thickness=_thickness(args.border_thickness, packing),
                               directions=direction, solver=args.solver, modulus_form=args.modulus_form,
                               zeta=args.zeta, delta_t=args.delta_t, t0=args.t0, max_steps=args.thermal_max_steps,
                               explicit_initial=args.explicit_initial, linear_solver=args.linear_solver)
    effects = {"contact-conduction"} | ({"rough-contact"} if args.rough else set())
    res = compute_etc(packing, contacts, st["materials"], settings, effects=effects)
    summary = res.summary()
    summary.update(stress_tensor=np.asarray(st["stress_tensor"]).tolist(), solid_fraction=float(st["solid_fraction"]),
                   coordination_number=float(st["coordination_number"]), packing_source=st["source"])
    if args.export_network:
        export_network(args.export_network, packing, contacts, res)
    if args.vtu:
        write_vtu(args.vtu, packing, contacts, res)
    if args.plot:
        plot_result(args.plot, packing, contacts, res)
    if args.json:
        print(json.dumps(summary, indent=2))
    else:
        print(f"packing: {packing.n} particles, {contacts.n_contacts} contacts ({st['source']}), "
              f"solid fraction {summary['solid_fraction']:.4f}, coordination {summary['coordination_number']:.3f}")
        print(f"bc={res.bc} solver={res.solver} modulus_form={res.modulus_form} effects={','.join(res.effects)}")
        for k, v in res.k_e.items():
            print(f"k_e[{k}] = {v:.6g} W/m/K")
        if np.all(np.isfinite(res.eigenvalues)):
            print("ETC tensor (W/m/K):")
            for row in res.tensor:
                print("  " + "  ".join(f"{v: .6g}" for v in row))
            print(f"eigenvalues {', '.join(f'{v:.6g}' for v in res.eigenvalues)}; asymmetry {res.asymmetry:.2e}")
        print(f"floating particles: {res.n_floating}; time {res.timings['total']:.3g} s")
    return 0


def main(argv=None) -> int:  # pragma: no cover - convenience
    from granetc.cli import main as gmain

    return gmain(["rve", *(argv if argv is not None else sys.argv[1:])])
