"""``granetc pack``: build or load a packing, compress it to a target stress, write and summarise it.

``add_packing_options(parser)`` and ``state_from_args(args, packing_file=None)`` are shared with
``granetc rve``.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from .compress import CompressionResult, CompressionSettings, compress

__all__ = ["add_packing_options", "state_from_args", "frozen_state", "add_subcommands", "run_pack"]

_DEFAULTS = CompressionSettings()


def add_packing_options(parser: argparse.ArgumentParser) -> None:
    """Add the packing, material and compression options (shared by ``pack`` and ``rve``)."""
    g = parser.add_argument_group("packing (pick one of --lattice, --random; or a packing file where the command takes one)")
    g.add_argument("--lattice", choices=("chain", "sc", "bcc", "fcc"),
                   help="regular lattice of touching spheres: chain (along x, --cells NX), simple cubic, BCC, FCC")
    g.add_argument("--cells", type=int, nargs=3, metavar=("NX", "NY", "NZ"), default=None,
                   help="lattice size in unit cells (chain: NX spheres) [default: 4 4 4]")
    g.add_argument("--random", type=int, metavar="N", default=None,
                   help="N random polydisperse spheres placed loosely, then compressed")
    g.add_argument("--diameter", type=float, metavar="D", default=6e-3,
                   help="(mean) sphere diameter in m [default: 6e-3]")
    g.add_argument("--diameter-std", type=float, metavar="FRACTION", default=0.25,
                   help="standard deviation of random diameters as a fraction of --diameter, normal distribution "
                        "truncated at +-2 std [default: 0.25]")
    g.add_argument("--solid-fraction", type=float, metavar="PHI", default=None,
                   help="solid fraction of the loose random packing before compression [default: 0.35]")
    g.add_argument("--periodic", default="", metavar="AXES",
                   help="periodic axes, e.g. 'xy' (no walls there; stress is applied on the other axes) [default: none]")
    g.add_argument("--seed", type=int, default=0, help="random seed of --random [default: 0]")
    m = parser.add_argument_group("material and loading")
    m.add_argument("--material", default="zhang2011", metavar="NAME|FILE",
                   help="material preset or a .toml/.json file of Material keys (density, youngs_modulus, "
                        "poisson_ratio, friction, restitution, ...) [default: zhang2011, the paper's Table 1]")
    s = m.add_mutually_exclusive_group()
    s.add_argument("--stress", type=float, metavar="PA", default=None,
                   help="isotropic target stress in Pa applied by the walls [default: 1e5 unless a packing file "
                        "with contact forces is given, which is then used frozen]")
    s.add_argument("--stress-xyz", type=float, nargs=3, metavar=("SX", "SY", "SZ"), default=None,
                   help="target stress per axis in Pa")
    m.add_argument("--contact-model", choices=("hertz", "linear"), default=_DEFAULTS.contact_model,
                   help=f"contact law of Eq. (2) [default: {_DEFAULTS.contact_model}]")
    fr = m.add_mutually_exclusive_group()
    fr.add_argument("--friction", dest="friction", action="store_true", default=True,
                    help="Coulomb friction (Eq. 3) on [default]")
    fr.add_argument("--no-friction", dest="friction", action="store_false", help="frictionless contacts")
    m.add_argument("--gravity", action="store_true", help="gravity along -z (the lower z wall is then fixed)")
    m.add_argument("--rolling-resistance", action="store_true",
                   help="rolling-resistance torque with the material's rolling_friction")
    n = parser.add_argument_group("numerics")
    n.add_argument("--time-step-factor", type=float, default=_DEFAULTS.time_step_factor, metavar="B",
                   help=f"b in dt = b r_min / lambda_Rayleigh, <= 1 [default: {_DEFAULTS.time_step_factor}]")
    n.add_argument("--max-steps", type=int, default=_DEFAULTS.max_steps,
                   help=f"give up after this many steps [default: {_DEFAULTS.max_steps}]")
    n.add_argument("--unbalanced-force-tol", type=float, default=_DEFAULTS.unbalanced_force_tol,
                   help=f"static when mean |net force| / mean |contact force| < this "
                        f"[default: {_DEFAULTS.unbalanced_force_tol}]")
    n.add_argument("--threads", type=int, default=None, help="Numba threads [default: all]")


def _effects(args) -> frozenset:
    eff = set()
    if getattr(args, "friction", True):
        eff.add("friction")
    if getattr(args, "gravity", False):
        eff.add("gravity")
    if getattr(args, "rolling_resistance", False):
        eff.add("rolling-resistance")
    return frozenset(eff)


def _periodic(spec: str):
    spec = (spec or "").lower().replace(",", "")
    bad = set(spec) - set("xyz")
    if bad:
        raise ValueError(f"--periodic takes axis letters from 'xyz', got {spec!r}")
    return tuple(a in spec for a in "xyz")


def _stress(args):
    if getattr(args, "stress_xyz", None) is not None:
        return tuple(args.stress_xyz)
    if getattr(args, "stress", None) is not None:
        return args.stress
    return None


def _settings(args) -> CompressionSettings:
    return CompressionSettings(contact_model=args.contact_model, time_step_factor=args.time_step_factor,
                               max_steps=args.max_steps, unbalanced_force_tol=args.unbalanced_force_tol,
                               threads=args.threads)


def frozen_state(packing, contacts, materials, *, contact_model: str = "hertz") -> CompressionResult:
    """A CompressionResult for a packing with known contact forces, without running mechanics."""
    import numpy as np

    from . import averages

    sigma = averages.love_weber_stress(packing, contacts)
    z, nr = averages.coordination_number(packing.n, contacts)
    return CompressionResult(packing, contacts, sigma, packing.solid_fraction, packing.porosity, z, nr,
                             averages.fabric_tensor(contacts), float("nan"), 0.0, 0.0, True, 0, 0.0,
                             contact_model=contact_model, frozen=True,
                             target_stress=np.full(3, np.nan), wall_stress=np.full(3, np.nan))


def _build_packing(args, packing_file):
    from . import generate, io, packing as pk

    periodic = _periodic(getattr(args, "periodic", ""))
    sources = [x for x in (args.lattice, args.random, packing_file) if x is not None]
    if len(sources) > 1:
        raise ValueError("give only one of --lattice, --random or a packing file")
    if not (args.diameter > 0):
        raise ValueError(f"--diameter must be > 0 m, got {args.diameter!r}")
    r = 0.5 * args.diameter
    if packing_file is not None:
        path = Path(packing_file)
        if path.suffix.lower() == ".npz":
            return io.load_packing(path)
        return io.read_lammps_dump(path), None, None
    if args.random is not None:
        if args.random < 1:
            raise ValueError(f"--random needs N >= 1 particles, got {args.random}")
        kw = {} if args.solid_fraction is None else {"solid_fraction": args.solid_fraction}
        return generate.random_loose(args.random, args.diameter, diameter_std=args.diameter_std,
                                     periodic=periodic, seed=args.seed, **kw), None, None
    lattice = args.lattice or "sc"
    cells = args.cells or ([11, 1, 1] if lattice == "chain" else [4, 4, 4])
    if lattice == "chain":
        if any(periodic):
            raise ValueError("--periodic does not apply to --lattice chain")
        return pk.chain(cells[0], r), None, None
    return pk.LATTICES[lattice](tuple(cells), r, periodic if any(periodic) else None), None, None


def state_from_args(args: argparse.Namespace, packing_file=None, *, progress=None) -> CompressionResult:
    """Build (or load) the packing the options describe and compress it to the target stress.

    A loaded file that carries contact forces, with no ``--stress``/``--stress-xyz`` given, is used as a
    frozen state: no mechanics run. Otherwise the packing is compressed (default 1e5 Pa).
    """
    from .materials import load_material

    packing, contacts, file_materials = _build_packing(args, packing_file)
    stress = _stress(args)
    material_given = getattr(args, "material", "zhang2011")
    if file_materials is not None and material_given == "zhang2011":
        materials = file_materials
    else:
        materials = (load_material(material_given),)
    if int(packing.material_ids.max()) >= len(materials):
        if len(materials) == 1:
            materials = materials * (int(packing.material_ids.max()) + 1)
        else:
            raise ValueError(f"packing uses material id {int(packing.material_ids.max())} but only "
                             f"{len(materials)} materials are known")
    if contacts is not None and stress is None:
        return frozen_state(packing, contacts, materials, contact_model=args.contact_model)
    stress = 1e5 if stress is None else stress
    if getattr(args, "lattice", None) == "chain" and packing_file is None and not isinstance(stress, tuple):
        stress = (stress, 0.0, 0.0)  # a chain is loaded along its axis; lateral walls stay put
    return compress(packing, materials, stress, effects=_effects(args),
                    settings=_settings(args), progress=progress)


def run_pack(args: argparse.Namespace) -> int:
    from . import io

    out = Path(args.out) if args.out else None
    if out is not None and out.suffix.lower() not in (".npz", ".vtu"):
        raise ValueError(f"--out must end in .npz or .vtu, got {str(out)!r}")
    progress = None
    if args.verbose_progress:
        def progress(step, info):
            print(f"step {step}: unbalanced {info['unbalanced_force_ratio']:.3g} kinetic "
                  f"{info['kinetic_energy_ratio']:.3g} stress error {info['stress_error']:.3g}", file=sys.stderr)
    res = state_from_args(args, getattr(args, "file", None), progress=progress)
    if out is not None:
        from .materials import load_material

        if out.suffix.lower() == ".npz":
            io.save_packing(out, res.packing, res.contacts, (load_material(args.material),))
        else:
            import numpy as np

            fn = np.zeros(res.packing.n)
            np.add.at(fn, res.contacts.i, res.contacts.normal_force)
            np.add.at(fn, res.contacts.j, res.contacts.normal_force)
            io.write_vtu(out, res.packing, {"sum_normal_force": fn})
    summary = res.summary()
    if out is not None:
        summary["out"] = str(out)
    if args.json:
        print(json.dumps(summary, indent=2))
    else:
        s = res.stress_tensor
        print(f"{res.packing.n} spheres, solid fraction {res.solid_fraction:.4f} (porosity {res.porosity:.4f}), "
              f"coordination number {res.coordination_number:.3f} ({res.n_rattlers} rattlers)")
        print(f"stress (Pa): xx {s[0, 0]:.5g} yy {s[1, 1]:.5g} zz {s[2, 2]:.5g}; unbalanced force ratio "
              f"{res.unbalanced_force_ratio:.3g}; {'static' if res.converged else 'NOT static'} after "
              f"{res.n_steps} steps of {res.time_step:.3g} s in {res.timings.get('total', 0.0):.2f} s")
        if out is not None:
            print(f"wrote {out}")
    return 0 if res.converged else 1


def add_subcommands(sub: "argparse._SubParsersAction[argparse.ArgumentParser]") -> None:
    """Register ``granetc pack``."""
    p = sub.add_parser(
        "pack", help="pack spheres and compress them to a target stress (DEM)",
        description="Build a packing (a lattice, random polydisperse spheres, or a file: granetc .npz or a "
                    "LAMMPS/LIGGGHTS dump), compress it with servo walls to a target stress until static, and "
                    "report solid fraction, coordination number and the Love-Weber stress. SI units.",
        epilog="Examples: granetc pack --lattice sc --cells 4 4 4 --diameter 2e-3 --stress 1e6 --json\n"
               "          granetc pack --random 2000 --stress 1e5 --out bed.npz",
        formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("file", nargs="?", default=None,
                   help="packing to start from: a granetc .npz file or a LAMMPS/LIGGGHTS text dump")
    add_packing_options(p)
    p.add_argument("--out", metavar="FILE", help="write the final packing: .npz (with contacts) or .vtu (ParaView)")
    p.add_argument("--json", action="store_true", help="print a JSON summary")
    p.add_argument("--progress", dest="verbose_progress", action="store_true",
                   help="print convergence measures while compressing")
    p.set_defaults(func=run_pack)
