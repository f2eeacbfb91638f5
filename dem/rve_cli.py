"""``granetc rve``: the effective thermal conductivity tensor of a packing (file or generated)."""
from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np

__all__ = ["add_subcommands", "build_parser", "main", "run", "love_weber_stress", "load_state"]


def _pack_cli():
    """``(add_packing_options, state_from_args)`` from dem.pack_cli once mechanics provide them, else None."""
    try:
        from . import pack_cli
    except ImportError:  # pragma: no cover
        return None
    if hasattr(pack_cli, "add_packing_options") and hasattr(pack_cli, "state_from_args"):
        return pack_cli.add_packing_options, pack_cli.state_from_args
    return None


def _add_fallback_packing_options(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("generated packing (lattice with prescribed forces; used until dem.compress exists)")
    g.add_argument("--lattice", choices=("sc", "bcc", "fcc", "chain"), default="sc",
                   help="lattice to generate when no FILE is given (default: %(default)s)")
    g.add_argument("--cells", type=int, nargs=3, metavar=("NX", "NY", "NZ"), default=(4, 4, 4),
                   help="lattice cells per axis (chain: NX spheres) (default: 4 4 4)")
    g.add_argument("--diameter", type=float, default=4e-3, help="sphere diameter (m) (default: %(default)g)")
    g.add_argument("--stress", type=float, default=1e5,
                   help="confining wall stress (Pa); sets the contact forces (SC: F = sigma d^2) (default: %(default)g)")
    g.add_argument("--material", default="zhang2011", help="material preset or .toml/.json file (default: %(default)s)")


def build_parser(parser: argparse.ArgumentParser | None = None) -> argparse.ArgumentParser:
    from .thermal.settings import ThermalSettings

    d = ThermalSettings()
    p = parser or argparse.ArgumentParser(prog="granetc rve")
    p.add_argument("file", nargs="?", metavar="FILE",
                   help="packing file (.npz with positions, radii, box and contacts); omit to generate one")
    pc = _pack_cli()
    if pc is not None:
        pc[0](p)
    else:
        _add_fallback_packing_options(p)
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
    t.add_argument("--max-steps", type=int, default=d.max_steps, help="explicit step limit (default: %(default)d)")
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


def love_weber_stress(packing, contacts) -> np.ndarray:
    """Love-Weber stress (1/V) sum F l (x) l / |l| over sphere and wall contacts (Pa, compression > 0)."""
    s = np.zeros((3, 3))
    for f, l in ((contacts.normal_force, contacts.branch), (contacts.wall_normal_force, contacts.wall_branch)):
        if f.size:
            ln = np.linalg.norm(l, axis=1)
            ok = ln > 0
            s += np.einsum("c,ca,cb->ab", f[ok] / ln[ok], l[ok], l[ok])
    return s / packing.volume


def _load_npz(path: Path):
    from .network import ContactNetwork
    from .packing import Packing

    try:
        z = np.load(path, allow_pickle=False)
    except (OSError, ValueError) as exc:
        raise ValueError(f"cannot read packing file {str(path)!r}: {exc}") from None
    need = ("positions", "radii", "box_lo", "box_hi")
    miss = [k for k in need if k not in z]
    if miss:
        raise ValueError(f"packing file {str(path)!r} lacks {', '.join(miss)}")
    pk = Packing(z["positions"], z["radii"], z["box_lo"], z["box_hi"],
                 z["periodic"] if "periodic" in z else np.zeros(3, bool),
                 z["material_ids"] if "material_ids" in z else None)
    if "pairs" in z:
        ci, cj = z["pairs"][:, 0], z["pairs"][:, 1]
    elif "i" in z:
        ci, cj = z["i"], z["j"]
    else:
        return pk, None
    m = len(ci)
    br = z["branch"]
    ov = z["overlap"] if "overlap" in z else pk.radii[ci] + pk.radii[cj] - np.linalg.norm(br, axis=1)
    w = {k: z[k] for k in ("wall_particle", "wall_id", "wall_branch", "wall_normal_force", "wall_overlap") if k in z}
    nw = len(w.get("wall_particle", []))
    net = ContactNetwork(ci, cj, br, z["normal_force"], ov, w.get("wall_particle", np.zeros(0, int)),
                         w.get("wall_id", np.zeros(0, int)), w.get("wall_branch", np.zeros((0, 3))),
                         w.get("wall_normal_force", np.zeros(0)), w.get("wall_overlap", np.zeros(nw)))
    del m
    return pk, net


def load_state(args) -> dict:
    """Packing, contacts, materials and mechanical figures for ``args`` (file or generated)."""
    from . import materials as mat_mod
    from .thermal.testing import lattice_network

    material_spec = getattr(args, "material", None) or "zhang2011"
    materials = None
    pc = _pack_cli()
    if pc is not None:
        state = pc[1](args, packing_file=args.file)
        packing, contacts = state.packing, state.contacts
        materials = getattr(state, "materials", None)
        out = dict(packing=packing, contacts=contacts, source="file" if args.file else "dem.compress",
                   stress_tensor=np.asarray(getattr(state, "stress_tensor", love_weber_stress(packing, contacts))),
                   solid_fraction=float(getattr(state, "solid_fraction", packing.solid_fraction)),
                   coordination_number=float(getattr(state, "coordination_number",
                                                     2 * np.count_nonzero(contacts.normal_force) / packing.n)))
    elif args.file:
        path = Path(args.file)
        if not path.is_file():
            raise ValueError(f"packing file {args.file!r} does not exist")
        try:
            from .io import load_packing  # provided by the mechanics layer
        except ImportError:
            load_packing = None
        if load_packing is not None:
            packing, contacts, materials = load_packing(path)
        else:
            packing, contacts = _load_npz(path)
        if contacts is None:
            raise ValueError(f"packing file {args.file!r} has no contact network (pairs/branch/normal_force); "
                             "run 'granetc pack' on it first")
        out = dict(packing=packing, contacts=contacts, source="file")
    else:
        from .packing import LATTICES

        if not (args.diameter > 0 and math.isfinite(args.diameter)):
            raise ValueError(f"--diameter must be > 0 m, got {args.diameter!r}")
        if not (args.stress >= 0 and math.isfinite(args.stress)):
            raise ValueError(f"--stress must be >= 0 Pa, got {args.stress!r}")
        r = 0.5 * args.diameter
        if args.lattice == "chain":
            packing = LATTICES["chain"](args.cells[0], r)
        else:
            packing = LATTICES[args.lattice](tuple(args.cells), r)
        unit = lattice_network(packing, 1.0)
        # uniform contact force that carries the wall stress (exact for SC; mean for BCC/FCC)
        s1 = np.trace(love_weber_stress(packing, unit)) / 3.0
        if args.lattice == "sc":
            s1 = love_weber_stress(packing, unit)[0, 0]
        contacts = lattice_network(packing, args.stress / s1)
        out = dict(packing=packing, contacts=contacts, source=f"{args.lattice} lattice with prescribed forces")
    out.setdefault("stress_tensor", love_weber_stress(out["packing"], out["contacts"]))
    out.setdefault("solid_fraction", out["packing"].solid_fraction)
    out.setdefault("coordination_number", 2.0 * np.count_nonzero(out["contacts"].normal_force) / out["packing"].n)
    if materials is None:
        materials = (mat_mod.load_material(material_spec),)
    out["materials"] = materials
    return out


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
                               zeta=args.zeta, delta_t=args.delta_t, t0=args.t0, max_steps=args.max_steps,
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
