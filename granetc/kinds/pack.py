"""Kind ``pack``: generate (or import) a packing and compress it to a target stress."""
from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

import numpy as np

from dem.effects import effects_of_layers

from ..scene import stages
from ..scene.options import add_common_arguments, add_packing_arguments, overrides, packing_scene
from ..scene.templates import MATERIAL, OUTPUT, commented_fields

NAME = "pack"
SUMMARY = "generate (or import) a packing and compress it to a target stress (or relax it, or take it as it is)"
SECTIONS = ("material", "packing", "loading", "compression", "output")
#: the layers this kind runs (dem.effects.LAYERS)
LAYERS = ("mechanics",)
EFFECTS = effects_of_layers(*LAYERS)
#: the ``granetc pack`` command writes the scene's output directory (else only what its options ask for)
CLI_OUT_DIR = False


def build(data, effects, *, name, base_dir) -> dict:
    from ..scene.core import check_effect_parameters

    check_effect_parameters(NAME, data, effects)
    out = stages.mechanics_sections(data, effects, base_dir, NAME)
    if out["packing"].rough_pairs is not None:
        raise ValueError("[packing].rough_pairs is only used by kind = 'rve'")
    return out


def default_out_dir(scene):
    return scene.output.dir


def mechanics_report(s: dict[str, Any]) -> list[str]:
    """Lines about a packing's mechanical state (pack and rve)."""
    st = np.asarray(s["stress_tensor"])
    lines = [f"{s['n_particles']} spheres, {s['n_contacts']} contacts ({s['packing_source']}); solid fraction "
             f"{s['solid_fraction']:.4f} (porosity {s['porosity']:.4f}); coordination number "
             f"{s['coordination_number']:.3f} ({s['n_rattlers']} rattlers)",
             f"stress (Pa): xx {st[0, 0]:.5g} yy {st[1, 1]:.5g} zz {st[2, 2]:.5g}"]
    if not s["frozen"]:
        ufr = s["unbalanced_force_ratio"]
        state = "static" if s["converged"] else "not static" if s.get("steps_requested") is not None else "NOT static"
        lines[-1] += (f"; unbalanced force ratio {'inf' if ufr is None else format(ufr, '.3g')}; "
                      f"{state} after {s['n_steps']} steps of {s['time_step']:.3g} s")
    fc = s.get("frozen_contacts")
    if fc is not None:
        lines.append(f"frozen: {fc['n_contacts']} contacts from {fc['contacts']}, {fc['n_wall_contacts']} wall "
                     f"contacts; forces from {fc['forces']}"
                     + (f"; gap tolerance {fc['gap_tolerance']:g} m" if fc.get("gap_tolerance") else ""))
    reg = s.get("region")
    if reg is not None:
        lo, hi = reg["region_lo"], reg["region_hi"]
        lines.append(f"RVE region ({reg['region_source']}): [{', '.join(f'{v:.6g}' for v in lo)}] - "
                     f"[{', '.join(f'{v:.6g}' for v in hi)}] m, {reg['n_particles']} of {reg['n_file_particles']} "
                     "spheres")
    if s["max_overlap_ratio"] > stages.OVERLAP_WARNING:
        lines.append(f"WARNING: the largest overlap is {100 * s['max_overlap_ratio']:.2g} % of the radius (above "
                     f"{100 * stages.OVERLAP_WARNING:g} %): Hertz's small-strain contact law is stretched at this stress")
    return lines


def status(mech_summary: dict[str, Any]) -> str:
    """"ok", or "not static" when a run to static gave up (a run of a given number of steps is ok)."""
    return "ok" if mech_summary["converged"] or mech_summary.get("steps_requested") is not None else "not static"


def run(scene, out: Path | None, progress: bool) -> dict[str, Any]:
    mech = stages.mechanics(scene, progress)
    res: dict[str, Any] = {"mechanics": mech["summary"], "timings": mech["timings"],
                           "report": mechanics_report(mech["summary"]), "status": status(mech["summary"])}
    if out is not None:
        fn = _sum_normal_force(mech["packing"].n, mech["contacts"])
        res["files"] = stages.write_packing_files(scene, out, mech["packing"], mech["contacts"], mech["materials"],
                                                  {"sum_normal_force": fn})
    res["_state"] = mech
    return res


def _sum_normal_force(n: int, contacts) -> np.ndarray:
    fn = np.bincount(contacts.i, weights=contacts.normal_force, minlength=n)
    return fn + np.bincount(contacts.j, weights=contacts.normal_force, minlength=n)


def plan(scene) -> dict[str, Any]:
    return {}


def template() -> str:
    return f"""kind = "pack"
# effects (granetc scene check lists them): gravity, friction, rolling-resistance
effects = ["friction"]

{MATERIAL}
[packing]
lattice = "random"      # chain | sc | bcc | fcc | random | file
n = 500                 # number of spheres
diameter = 4.0e-3       # mean diameter (m); default 6e-3
diameter_std = 0.25     # std of the diameter as a fraction of it (normal, truncated)
seed = 1

[loading]
# mode = "compress"     # compress | relax (walls fixed) | frozen (a file as it is); steps = N runs N steps
stress = 1.0e5          # target compressive wall stress (Pa), default 1e5; or [sx, sy, sz]

[compression]
{commented_fields("compression")}
{OUTPUT}"""


# ------------------------------------------------------------------------------------------- CLI
DESCRIPTION = ("Build a packing (a lattice, random polydisperse spheres, or a file: granetc .npz or a LAMMPS/LIGGGHTS "
               "dump), compress it with servo walls to a target stress until static (or relax it with fixed walls, "
               "run N steps, or take a file as it is with --frozen), and report solid fraction, "
               "coordination number and the Love-Weber stress. The options build the same scene a kind = \"pack\" "
               "TOML file holds (granetc run). SI units.")
EPILOG = ("examples: granetc pack --lattice sc --cells 4 4 4 --diameter 2e-3 --stress 1e6 --json\n"
          "          granetc pack --random 2000 --stress 1e5 --out bed.npz\n"
          "          granetc pack bed.dump --frozen --contacts contacts.dump --json   (a LIGGGHTS bed as it is)\n"
          "          granetc pack bed.npz --steps 10000 --gravity --out bed.data       (continue in LIGGGHTS)")


def add_arguments(p) -> None:
    p.add_argument("file", nargs="?", default=None,
                   help="packing to start from: a granetc .npz file or a LAMMPS/LIGGGHTS text dump")
    add_packing_arguments(p)
    p.add_argument("--out", metavar="FILE",
                   help="write the final packing: .npz (with contacts), .vtu (ParaView), .data (LAMMPS/LIGGGHTS data "
                        "file, atom_style sphere/granular) or .dump (LAMMPS text dump); SI units")
    add_common_arguments(p)


#: file types of ``granetc pack --out``
OUT_SUFFIXES = (".npz", ".vtu", ".data", ".dump")


def scene_from_args(args):
    if args.out is not None and Path(args.out).suffix.lower() not in OUT_SUFFIXES:
        raise ValueError(f"--out must end in {', '.join(OUT_SUFFIXES)}, got {args.out!r}")
    if args.out is not None:
        from ..scene.files import check_writable

        check_writable(args.out)
    return overrides(packing_scene(args, NAME), args), NAME, Path.cwd()


def finish_cli(scene, result: dict[str, Any], state: dict[str, Any], args) -> int:
    state = state["_state"]
    if args.out is not None:
        out = Path(args.out)
        import dem.io

        suffix = out.suffix.lower()
        if suffix == ".npz":
            dem.io.save_packing(out, state["packing"], state["contacts"], tuple(state["materials"]))
        elif suffix == ".data":
            dem.io.write_lammps_data(out, state["packing"], tuple(state["materials"]))
        elif suffix == ".dump":
            dem.io.write_lammps_dump(out, state["packing"])
        else:
            dem.io.write_vtu(out, state["packing"], {"sum_normal_force": _sum_normal_force(state["packing"].n,
                                                                                           state["contacts"])})
        result["files"].append(str(out))
    return 0 if result["status"] == "ok" else 1


def warn_not_static(result) -> None:
    if result.get("status") not in (None, "ok"):
        print(f"WARNING: {result['status']}: the packing did not reach a static state; see the convergence "
              "figures above", file=sys.stderr)
