"""Command-line options shared by the DEM kinds, and their translation into scene tables.

The options only *name* scene keys: an option not given leaves its key out, so the defaults are the
ones of the scene specs and package dataclasses, the same as for a TOML file (one set of defaults).
"""
from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from .schema import DEFAULT_DIAMETER, DEFAULT_STRESS

__all__ = ["add_common_arguments", "add_packing_arguments", "packing_scene", "overrides", "add_thermal_arguments",
           "thermal_scene", "add_path_arguments", "path_scene"]


def add_common_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                   help="set any scene key the options do not cover, e.g. --set compression.local_damping=0.5 "
                        "(VALUE is a TOML value); repeatable")
    p.add_argument("--json", action="store_true", help="print the run summary as JSON on stdout")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress lines on stderr")


def add_packing_arguments(parser: argparse.ArgumentParser) -> None:
    """Packing, material and compression options (``granetc pack`` and ``granetc rve``)."""
    g = parser.add_argument_group("packing (one of a packing FILE, --lattice or --random) -> [packing]")
    g.add_argument("--lattice", choices=("chain", "sc", "bcc", "fcc"),
                   help="regular lattice of touching spheres: chain (along x, --cells NX), simple cubic, BCC, FCC "
                        "[default: sc]")
    g.add_argument("--cells", type=int, nargs=3, metavar=("NX", "NY", "NZ"), default=None,
                   help="lattice size in unit cells (chain: NX spheres) [default: 4 4 4; chain 11]")
    g.add_argument("--random", type=int, metavar="N", default=None,
                   help="N random polydisperse spheres placed loosely, then compressed")
    g.add_argument("--diameter", type=float, metavar="D", default=None,
                   help=f"(mean) sphere diameter in m [default: {DEFAULT_DIAMETER:g}]")
    g.add_argument("--diameter-std", type=float, metavar="FRACTION", default=None,
                   help="standard deviation of random diameters as a fraction of --diameter, normal distribution "
                        "truncated at +-2 std [default: 0.25]")
    g.add_argument("--solid-fraction", type=float, metavar="PHI", default=None,
                   help="solid fraction of the loose random packing before compression [default: 0.35]")
    g.add_argument("--periodic", default=None, metavar="AXES",
                   help="periodic axes, e.g. 'xy' or 'xyz' (no walls there: a target stress > 0 servo-controls the "
                        "periodic length, 0 keeps it) [default: none]")
    g.add_argument("--seed", type=int, default=None, help="random seed of --random [default: 0]")
    m = parser.add_argument_group("material and loading -> [material], [loading], effects")
    m.add_argument("--material", default=None, metavar="NAME|FILE",
                   help="material preset or a .toml/.json file of Material keys [default: the packing file's "
                        "materials if it stores them, else zhang2011, the paper's Table 1]")
    s = m.add_mutually_exclusive_group()
    s.add_argument("--stress", type=float, metavar="PA", default=None,
                   help=f"compress: isotropic target stress in Pa applied by servo walls [default: {DEFAULT_STRESS:g} "
                        "for generated packings; a packing file needs one of --stress, --frozen, --relax unless it "
                        "is a .npz with contact forces, which is used frozen]")
    s.add_argument("--stress-xyz", type=float, nargs=3, metavar=("SX", "SY", "SZ"), default=None,
                   help="compress: target stress per axis in Pa")
    s.add_argument("--frozen", action="store_const", const="frozen", dest="mode", default=None,
                   help="use the packing file as it is ([loading].mode = \"frozen\"): contacts from the overlaps "
                        "with forces from the material's elastic law, or from --contacts FILE; no mechanics runs")
    s.add_argument("--relax", action="store_const", const="relax", dest="mode",
                   help="re-equilibrate the packing as it is with the walls fixed ([loading].mode = \"relax\")")
    m.add_argument("--steps", type=int, default=None, metavar="N",
                   help="run exactly N time steps ([loading].steps, dem.simulate): walls fixed, or servo walls with "
                        "--stress [default: until static]")
    m.add_argument("--contacts", default=None, metavar="FILE",
                   help="with --frozen: per-contact file next to the dump (LIGGGHTS compute pair/gran/local id force "
                        "[contactArea] + dump local) -> [packing].contacts")
    m.add_argument("--gap-tolerance", type=float, default=None, metavar="M",
                   help="with --frozen: spheres closer than this gap (m) touch, with zero force [default: 0]")
    g.add_argument("--region", type=float, nargs=6, default=None, metavar=("XLO", "YLO", "ZLO", "XHI", "YHI", "ZHI"),
                   help="packing file: the spheres whose centres are in this box (m) are the RVE; its faces are the "
                        "RVE's box [default: a dump's particle extent; a .npz file's box]")
    fr = m.add_mutually_exclusive_group()
    fr.add_argument("--friction", dest="friction", action="store_true", default=None,
                    help="effect friction: Coulomb friction (Eq. 3) [default: on when the packing is compressed, "
                         "off for a packing file used as it is]")
    fr.add_argument("--no-friction", dest="friction", action="store_false", help="frictionless contacts")
    m.add_argument("--gravity", action="store_true", help="effect gravity: along -z (the lower z wall is then fixed)")
    m.add_argument("--rolling-resistance", action="store_true",
                   help="effect rolling-resistance, with the material's rolling_friction")
    n = parser.add_argument_group("numerics -> [compression] (dem.CompressionSettings)")
    from dem.contact import CONTACT_MODELS

    n.add_argument("--contact-model", default=None, help=f"contact law of Eq. (2): {' or '.join(CONTACT_MODELS)} "
                   "[default: hertz]")
    n.add_argument("--time-step-factor", type=float, default=None, metavar="B",
                   help="b in dt = b r_min / lambda_Rayleigh, <= 1 [default: 0.7]")
    n.add_argument("--max-steps", type=int, default=None, help="give up after this many steps [default: 2000000]")
    n.add_argument("--unbalanced-force-tol", type=float, default=None,
                   help="static when mean |net force| / mean |contact force| < this [default: 0.005]")
    n.add_argument("--threads", type=int, default=None, help="Numba threads [default: all]")



def _periodic(spec: str) -> list[bool]:
    spec = spec.lower().replace(",", "")
    bad = set(spec) - set("xyz")
    if bad:
        raise ValueError(f"--periodic takes axis letters from 'xyz', got {spec!r}")
    return [a in spec for a in "xyz"]


def packing_scene(args: argparse.Namespace, kind: str) -> dict[str, Any]:
    """The scene mapping the packing options describe (``[packing]``, ``[loading]``, ``[material]``, ...)."""
    file = getattr(args, "file", None)
    sources = [x for x in (args.lattice, args.random, file) if x is not None]
    if len(sources) > 1:
        raise ValueError("give only one of a packing FILE, --lattice or --random")
    packing: dict[str, Any] = {}
    if file is not None:
        packing = {"lattice": "file", "file": str(Path(file).resolve())}
    elif args.random is not None:
        packing = {"lattice": "random", "n": args.random}
    else:
        lattice = args.lattice or "sc"
        cells = args.cells or ([11, 1, 1] if lattice == "chain" else [4, 4, 4])
        packing = {"lattice": lattice, **({"n": cells[0]} if lattice == "chain" else {"cells": list(cells)})}
    for key, value in (("diameter", args.diameter), ("diameter_std", args.diameter_std),
                       ("solid_fraction", args.solid_fraction), ("seed", args.seed)):
        if value is not None:
            packing[key] = value
    if args.periodic is not None:
        packing["periodic"] = _periodic(args.periodic)
    if getattr(args, "region", None) is not None:
        packing["region"] = list(args.region)
    if getattr(args, "contacts", None) is not None:
        packing["contacts"] = str(Path(args.contacts).resolve())
    data: dict[str, Any] = {"kind": kind, "packing": packing}
    stress = args.stress_xyz if args.stress_xyz is not None else args.stress
    loading = {k: v for k, v in (("mode", args.mode), ("stress", stress), ("steps", args.steps),
                                 ("gap_tolerance", args.gap_tolerance)) if v is not None}
    if loading:
        data["loading"] = loading
    if args.material is not None:
        m = args.material
        data["material"] = str(Path(m).resolve()) if Path(m).suffix.lower() in (".toml", ".json") else m
    compression = {k: v for k, v in (("contact_model", args.contact_model), ("time_step_factor", args.time_step_factor),
                                     ("max_steps", args.max_steps), ("unbalanced_force_tol", args.unbalanced_force_tol),
                                     ("threads", args.threads)) if v is not None}
    if compression:
        data["compression"] = compression
    # friction is on whenever mechanics runs; a file used as it is (frozen, or a .npz with forces) has none
    runs = stress is not None or args.steps is not None or args.mode == "relax"
    friction = args.friction if args.friction is not None else (file is None or runs)
    data["effects"] = [e for e, on in (("friction", friction), ("gravity", args.gravity),
                                       ("rolling-resistance", args.rolling_resistance)) if on]
    return data


def add_thermal_arguments(p: argparse.ArgumentParser) -> None:
    """The ``granetc rve`` thermal options -> [thermal] (``dem.thermal.ThermalSettings``) and effects."""
    t = p.add_argument_group("thermal -> [thermal] (dem.thermal.ThermalSettings), effects")
    t.add_argument("--bc", default=None,
                   help="walls: hot/cold walls normal to the gradient (the paper's set-up); border: linear field "
                        "imposed on an outer shell, averages over the inner box; periodic: temperature periodic up "
                        "to the mean gradient (every gradient axis periodic) [default: periodic with --periodic xyz, "
                        "else walls]")
    t.add_argument("--border-thickness", default=None, metavar="T",
                   help="border shell thickness with --bc border: metres (e.g. 8e-3) or a multiple of the mean "
                        "diameter (e.g. 2d) [default: 4 mean radii]")
    t.add_argument("--direction", default=None, metavar="x|y|z|all",
                   help="gradient direction(s), e.g. x, xz or all (the full tensor) [default: x]")
    t.add_argument("--solver", default=None,
                   help="steady: sparse linear solve; explicit: Eq. (8) integrated to Eq. (21) [default: steady]")
    rough = t.add_mutually_exclusive_group()
    rough.add_argument("--rough", dest="rough", action="store_true",
                       help="effect rough-contact: Bahrami R_s in series (Eqs. 16-19)")
    rough.add_argument("--smooth", dest="rough", action="store_false", help="smooth Hertzian contacts only [default]")
    p.set_defaults(rough=False)
    t.add_argument("--slope-convention", default=None,
                   help="with --rough, how Eq. (17) gives the slope from the roughness: physical (eta in um) or "
                        "paper (eta in m, which reproduces the paper's Table 2 rough column) [default: physical]")
    t.add_argument("--modulus-form", default=None,
                   help="Eq. (15b): standard (1-nu^2) or the paper's printed (1-nu) [default: standard]")
    t.add_argument("--delta-t", type=float, default=None, help="temperature difference (K) [default: 1]")
    t.add_argument("--t0", type=float, default=None, help="reference temperature (K) [default: 273]")
    t.add_argument("--zeta", type=float, default=None, help="Eq. (21) tolerance, explicit solver [default: 1e-4]")
    t.add_argument("--thermal-max-steps", type=int, default=None, help="explicit solver step limit [default: 1e7]")
    t.add_argument("--linear-solver", default=None,
                   help="steady linear solver: auto (LU up to 4000 unknowns, else cg), direct, cg (Jacobi-preconditioned CG), amg (PETSc CG + hypre BoomerAMG) [default: auto]")
    t.add_argument("--explicit-initial", default=None, help="explicit initial field: uniform or linear [default: uniform]")


def thermal_scene(args: argparse.Namespace) -> tuple[dict[str, Any], list[str]]:
    """([thermal] table, thermal effects) from the rve options.

    ``--periodic xyz`` (every axis periodic, no walls) without ``--bc`` implies ``bc = "periodic"``.
    """
    table: dict[str, Any] = {}
    bc = args.bc
    if bc is None and getattr(args, "periodic", None) is not None and all(_periodic(args.periodic)):
        bc = "periodic"
    for key, value in (("bc", bc), ("directions", args.direction), ("solver", args.solver),
                       ("modulus_form", args.modulus_form), ("slope_convention", args.slope_convention),
                       ("delta_t", args.delta_t), ("t0", args.t0),
                       ("zeta", args.zeta), ("max_steps", args.thermal_max_steps),
                       ("linear_solver", args.linear_solver), ("explicit_initial", args.explicit_initial)):
        if value is not None:
            table[key] = value
    if args.border_thickness is not None:
        bt = str(args.border_thickness).strip()
        try:
            table["border_thickness"] = float(bt)
        except ValueError:
            table["border_thickness"] = bt  # "2d": a multiple of the mean diameter, checked by the scene
    effects = ["contact-conduction"]
    if args.rough:
        effects.append("rough-contact")
    if table.get("bc", "walls") == "walls":
        effects.append("wall-conduction")
    if table.get("solver") == "explicit":
        effects.append("transient")
    return table, effects


def add_path_arguments(p: argparse.ArgumentParser) -> None:
    """Gas and radiation options of ``granetc rve`` -> [gas] / [radiation] and effects gas-conduction, radiation."""
    g = p.add_argument_group("gas and radiation -> [gas] (dem.thermal.GasSettings), [radiation] "
                             "(dem.thermal.RadiationSettings), effects gas-conduction, radiation")
    gas = g.add_mutually_exclusive_group()
    gas.add_argument("--gas", default=None, metavar="SPECIES",
                     help="effect gas-conduction with this gas: air, nitrogen, helium, argon, hydrogen")
    gas.add_argument("--gas-conductivity", type=float, default=None, metavar="K",
                     help="effect gas-conduction with a continuum gas of conductivity K (W/(m K)), no rarefaction")
    g.add_argument("--gas-pressure", type=float, default=None, metavar="PA",
                   help="gas pressure (Pa) [default: 1e5]; needs --gas")
    g.add_argument("--emissivity", type=float, default=None,
                   help="effect radiation between near neighbours with this grey emissivity (-)")
    g.add_argument("--temperature", type=float, default=None, metavar="K",
                   help="temperature (K) of the gas properties and of the linearised radiation [default: 300]; "
                        "needs --gas, --gas-conductivity or --emissivity")


def path_scene(args: argparse.Namespace) -> tuple[dict[str, Any], list[str]]:
    """({"gas": ..., "radiation": ...} tables, their effects) from the gas/radiation options."""
    tables: dict[str, Any] = {}
    effects: list[str] = []
    if args.gas is not None or args.gas_conductivity is not None:
        gas: dict[str, Any] = {"species": args.gas} if args.gas is not None else {"conductivity": args.gas_conductivity}
        if args.gas is None:
            gas["species"] = "none"
        for key, value in (("pressure", args.gas_pressure), ("temperature", args.temperature)):
            if value is not None:
                gas[key] = value
        tables["gas"] = gas
        effects.append("gas-conduction")
    elif args.gas_pressure is not None:
        raise ValueError("--gas-pressure needs --gas SPECIES (e.g. --gas air)")
    if args.emissivity is not None:
        rad: dict[str, Any] = {"emissivity": args.emissivity}
        if args.temperature is not None:
            rad["temperature"] = args.temperature
        tables["radiation"] = rad
        effects.append("radiation")
    if args.temperature is not None and not tables:
        raise ValueError("--temperature needs --gas, --gas-conductivity or --emissivity")
    return tables, effects


def overrides(data: dict[str, Any], args: argparse.Namespace) -> dict[str, Any]:
    from .core import apply_overrides

    return apply_overrides(data, getattr(args, "overrides", []) or [])
