"""Settle a bed of spheres under gravity with LIGGGHTS (Debian's ``liggghts`` package) and dump it.

Writes ``in.settle`` (below), runs ``liggghts -in in.settle`` in the output directory and leaves
``bed.dump`` (``dump custom ... id type x y z radius``), ``contacts.dump`` (``compute pair/gran/local
id force contactArea`` + ``dump local``) and ``material.toml`` (the same elastic constants for granetc).
The spheres have radii 1.25, 1.5 and 1.75 mm (30/40/30 %), density 2500 kg/m^3, E = 5 MPa, nu = 0.3,
friction 0.5 between spheres and 0 with the walls (material type 2, as granetc's default
wall_friction = 0, so the wall forces are normal); the box has walls on all sides and an open top (its header box stays the insertion box,
much taller than the bed: the case of issue 11).

Usage: python tests/liggghts/settle.py N OUTDIR [--width W] [--height H] [--steps S]
(the shipped tests/data/liggghts_bed_400 was made with ``settle.py 400 tests/data/liggghts_bed_400 --width 0.02
--height 0.06 --steps 60000``).
"""
from __future__ import annotations

import argparse
import shutil
import subprocess
import time
from pathlib import Path

TEMPLATE = """# granetc tests/liggghts/settle.py: {n} spheres settled under gravity (LIGGGHTS 3.8, SI units)
atom_style granular
atom_modify map array
boundary f f f
newton off
communicate single vel yes
units si

region domain block 0 {w} 0 {w} 0 {h} units box
create_box 2 domain

neighbor 0.0005 bin
neigh_modify delay 0

fix m1 all property/global youngsModulus peratomtype {E} {E}
fix m2 all property/global poissonsRatio peratomtype {nu} {nu}
fix m3 all property/global coefficientRestitution peratomtypepair 2 0.3 0.3 0.3 0.3
fix m4 all property/global coefficientFriction peratomtypepair 2 0.5 0.0 0.0 0.0

pair_style gran model hertz tangential history
pair_coeff * *

timestep {dt}
fix gravi all gravity 9.81 vector 0.0 0.0 -1.0

fix wx1 all wall/gran model hertz tangential history primitive type 2 xplane 0.0
fix wx2 all wall/gran model hertz tangential history primitive type 2 xplane {w}
fix wy1 all wall/gran model hertz tangential history primitive type 2 yplane 0.0
fix wy2 all wall/gran model hertz tangential history primitive type 2 yplane {w}
fix wz1 all wall/gran model hertz tangential history primitive type 2 zplane 0.0

fix pts1 all particletemplate/sphere 15485863 atom_type 1 density constant {rho} radius constant 0.00125
fix pts2 all particletemplate/sphere 15485867 atom_type 1 density constant {rho} radius constant 0.0015
fix pts3 all particletemplate/sphere 32452867 atom_type 1 density constant {rho} radius constant 0.00175
fix pdd1 all particledistribution/discrete 49979687 3 pts1 0.3 pts2 0.4 pts3 0.3
region insreg block 0.0 {w} 0.0 {w} 0.0 {h} units box
fix ins all insert/pack seed {seed} distributiontemplate pdd1 maxattempt 200 insert_every once overlapcheck yes all_in yes region insreg particles_in_region {n}

fix integr all nve/sphere
compute pgl all pair/gran/local id force contactArea
thermo 5000
thermo_style custom step atoms ke
run {steps}
dump da all custom 1 bed.dump id type x y z radius
dump dc all local 1 contacts.dump c_pgl[1] c_pgl[2] c_pgl[3] c_pgl[4] c_pgl[5] c_pgl[6] c_pgl[7]
run 0
"""

MATERIAL = {"youngs_modulus": 5e6, "poisson_ratio": 0.3, "density": 2500.0}


def liggghts() -> str | None:
    """Path of the ``liggghts`` executable, or None."""
    return shutil.which("liggghts")


def settle(n: int, out, *, width: float = 0.05, height: float = 0.125, steps: int = 60000, dt: float = 5e-6,
           seed: int = 67867967, timeout: float = 900.0) -> dict:
    """Run LIGGGHTS; returns the paths and the run time (s). Raises RuntimeError if LIGGGHTS fails."""
    exe = liggghts()
    if exe is None:
        raise RuntimeError("liggghts is not installed (Debian: apt-get install liggghts)")
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "in.settle").write_text(TEMPLATE.format(n=n, w=width, h=height, steps=steps, dt=dt, seed=seed,
                                                   E=MATERIAL["youngs_modulus"], nu=MATERIAL["poisson_ratio"],
                                                   rho=MATERIAL["density"]))
    (out / "material.toml").write_text('preset = "zhang2011"\n' + "".join(f"{k} = {v!r}\n" for k, v in MATERIAL.items()))
    t0 = time.perf_counter()
    r = subprocess.run([exe, "-in", "in.settle", "-log", "log.liggghts", "-echo", "none"], cwd=out,
                       capture_output=True, text=True, timeout=timeout)
    seconds = time.perf_counter() - t0
    if r.returncode != 0 or "ERROR" in r.stdout or not (out / "bed.dump").is_file():
        raise RuntimeError(f"liggghts failed (exit {r.returncode}): {(r.stdout + r.stderr)[-2000:]}")
    return {"dump": out / "bed.dump", "contacts": out / "contacts.dump", "material": out / "material.toml",
            "input": out / "in.settle", "seconds": seconds}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("n", type=int)
    ap.add_argument("out")
    ap.add_argument("--width", type=float, default=0.05)
    ap.add_argument("--height", type=float, default=0.125)
    ap.add_argument("--steps", type=int, default=60000)
    ap.add_argument("--dt", type=float, default=5e-6)
    a = ap.parse_args()
    r = settle(a.n, a.out, width=a.width, height=a.height, steps=a.steps, dt=a.dt)
    print(f"settled {a.n} spheres in {r['seconds']:.1f} s: {r['dump']}, {r['contacts']}")


if __name__ == "__main__":
    main()
