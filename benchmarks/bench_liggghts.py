"""Step throughput side by side with LIGGGHTS (Debian's ``liggghts``): the same bed, physics, time step and steps.

The bed: the FCC bed of ``bench_step.py`` (r = 3 mm, radii jittered by -0.5 %, squeezed 1 % between six
fixed walls), zhang2011 (E = 68.9 GPa, nu = 0.23, e = 0.5, mu = 0.5 on spheres and walls), Hertz-Mindlin
with tangential history and Coulomb friction, gravity, no rolling resistance, no local damping; the
time step is granetc's automatic one (0.7 r_min / lambda_R) and the skin 0.1 d. granetc runs in a
subprocess with NUMBA threads = T, LIGGGHTS with ``mpirun -np T`` (its Debian build is MPI-parallel);
both are timed over the same ``--steps`` steps after a warm-up (granetc: JIT loaded from cache and 5
steps; LIGGGHTS: its ``Loop time``). Prints granetc / LIGGGHTS throughput (> 1: granetc is faster) per
size and thread count, by wall clock and per CPU-second (the latter with LIGGGHTS' set-up included), alternating the two codes ``--repeats`` times (median ratio), and granetc's force-carrying contacts per particle (5.7 at 5k to
5.9 at 80k: per contact the step costs the same at every size, see docs/dem.md, round 10). Skipped with a
message where ``liggghts`` is not on PATH.

    PYTHONPATH=$PWD python benchmarks/bench_liggghts.py [--sizes 5000 20000 80000 200000] [--threads 1 2]
        [--steps 2000] [--max-particle-steps 1e8] [--repeats 3]

Each size runs ``min(steps, max-particle-steps / N)`` steps (at least 100), so that a 200k bed takes 500
steps, about 1-2 min per code and repeat on one core; the ratio compares rates, so the step count may differ
from size to size.
"""
from __future__ import annotations

import argparse
import json
import os
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))


def bed(n: int):
    """The packing of bench_step.py (its ``fcc_bed``)."""
    from bench_step import fcc_bed  # benchmarks/ is on sys.path when a benchmark runs as a script

    return fcc_bed(n)


def settings():
    import dem

    return dem.CompressionSettings(contact_model="hertz", wall_friction=0.5, local_damping=0.0, wall_damping=0.0)


def liggghts_input(data: str, packing, mat, dt: float, skin: float, steps: int) -> str:
    lo, hi = packing.box_lo, packing.box_hi
    walls = "\n".join(
        f"fix w{a}{side} all wall/gran model hertz tangential history primitive type 1 {'xyz'[a]}plane "
        f"{(lo if side == 0 else hi)[a]:.12g}" for a in range(3) for side in (0, 1))
    return f"""atom_style granular
atom_modify map array
boundary f f f
newton off
communicate single vel yes
units si
hard_particles yes
read_data {data}
neighbor {skin:.12g} bin
neigh_modify delay 0
pair_style gran model hertz tangential history
pair_coeff * *
fix m1 all property/global youngsModulus peratomtype {mat.youngs_modulus:.12g}
fix m2 all property/global poissonsRatio peratomtype {mat.poisson_ratio:.12g}
fix m3 all property/global coefficientRestitution peratomtypepair 1 {mat.restitution:.12g}
fix m4 all property/global coefficientFriction peratomtypepair 1 {mat.friction:.12g}
{walls}
fix grav all gravity 9.81 vector 0.0 0.0 -1.0
fix integr all nve/sphere
timestep {dt:.12g}
thermo 1000
run 5
run {steps}
"""


def run_granetc(n: int, threads: int, steps: int) -> dict:
    import time

    import numba
    import numpy as np

    import dem
    from dem.compress import _Engine, _mechanics_flags

    numba.set_num_threads(threads)
    p = bed(n)
    mech, *_ = _mechanics_flags(("friction", "gravity"))
    eng = _Engine(p, (dem.get_material("zhang2011"),), np.full(3, 1e5), mech, settings())
    eng.wall_mode[:] = 2
    eng.run(5)
    t0, c0 = time.perf_counter(), time.process_time()
    eng.run_steps(steps)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    # force-carrying contacts per particle (pairs and walls) after the last step: the beds' per-particle work grows
    # with N (fewer surface spheres), so a per-contact rate compares sizes better than a per-particle one
    contacts = (np.count_nonzero(eng.pfn > 0.0) + np.count_nonzero(eng.wfn > 0.0)) / p.n
    return {"n": p.n, "wall_s": wall, "cpu_s": cpu, "cores_used": cpu / wall, "dt": eng.dt, "skin": eng.skin,
            "particle_steps_per_s": p.n * steps / wall, "particle_steps_per_cpu_s": p.n * steps / cpu,
            "contacts_per_particle": contacts}


def run_liggghts(exe: str, n: int, threads: int, steps: int, dt: float, skin: float, work: Path) -> dict:
    import dem
    from dem.io import write_lammps_data

    mat = dem.get_material("zhang2011")
    p = bed(n)
    data = work / f"bed_{n}.data"
    if not data.exists():
        write_lammps_data(data, p, mat)
    inp = work / f"in_{n}.liggghts"
    inp.write_text(liggghts_input(str(data), p, mat, dt, skin, steps))
    cmd = [exe, "-in", str(inp), "-log", str(work / "log.liggghts"), "-echo", "none"]
    if threads > 1:
        cmd = ["mpirun", "-np", str(threads), *cmd]
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1", OMP_NUM_THREADS="1")
    import resource

    c0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    out = subprocess.run(cmd, cwd=work, env=env, capture_output=True, text=True)
    c1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (c1.ru_utime + c1.ru_stime) - (c0.ru_utime + c0.ru_stime)  # whole run, set-up included
    loops = re.findall(r"Loop time of ([0-9.eE+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms", out.stdout)
    if out.returncode or len(loops) < 2:
        raise RuntimeError(f"LIGGGHTS failed (exit {out.returncode}): {(out.stdout + out.stderr)[-2000:]}")
    t, procs, st, atoms = loops[-1]
    return {"n": int(atoms), "wall_s": float(t), "procs": int(procs), "steps": int(st),
            "particle_steps_per_s": int(atoms) * int(st) / float(t), "cpu_s_whole_run": cpu,
            "particle_steps_per_cpu_s": int(atoms) * int(st) / cpu}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", nargs="+", type=int, default=[5000, 20000])
    ap.add_argument("--threads", nargs="+", type=int, default=[1, 2])
    ap.add_argument("--steps", type=int, default=2000)
    ap.add_argument("--max-particle-steps", type=float, default=1e8,
                    help="cap on N x steps per run (default 1e8: 500 steps at N = 200k)")
    ap.add_argument("--repeats", type=int, default=2)
    ap.add_argument("--run", nargs=3, type=int, help=argparse.SUPPRESS)
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "results" / "bench_liggghts.json"))
    args = ap.parse_args(argv)
    if args.run:
        print(json.dumps(run_granetc(*args.run)))
        return 0
    exe = shutil.which("liggghts")
    if exe is None:
        print("bench_liggghts: skipped, 'liggghts' is not on PATH (Debian: apt-get install -y liggghts)")
        return 0
    rows = []
    load0 = os.getloadavg()
    with tempfile.TemporaryDirectory(prefix="bench_liggghts_") as tmp:
        work = Path(tmp)
        for n in args.sizes:
            steps = max(100, min(args.steps, int(args.max_particle_steps // n)))
            for t in args.threads:
                g, lg = [], []
                for _ in range(args.repeats):
                    o = subprocess.run([sys.executable, __file__, "--run", str(n), str(t), str(steps)],
                                       env=dict(os.environ, PYTHONPATH=str(ROOT)), capture_output=True, text=True,
                                       check=True)
                    g.append(json.loads(o.stdout.strip().splitlines()[-1]))
                    lg.append(run_liggghts(exe, n, t, steps, g[-1]["dt"], g[-1]["skin"], work))
                ratios = [a["particle_steps_per_s"] / b["particle_steps_per_s"] for a, b in zip(g, lg)]
                row = {"n": g[0]["n"], "threads": t, "steps": steps, "dt": g[0]["dt"],
                       "granetc_particle_steps_per_s": statistics.median(r["particle_steps_per_s"] for r in g),
                       "liggghts_particle_steps_per_s": statistics.median(r["particle_steps_per_s"] for r in lg),
                       "granetc_cores_used": statistics.median(r["cores_used"] for r in g),
                       "contacts_per_particle": g[0]["contacts_per_particle"],
                       "ratio_granetc_over_liggghts": statistics.median(ratios), "ratios": ratios,
                       # per CPU-second (LIGGGHTS' CPU includes its set-up, so this favours granetc slightly):
                       # less sensitive to the load of a shared machine than the wall-clock ratio
                       "ratio_per_cpu_s": statistics.median(a["particle_steps_per_cpu_s"] / b["particle_steps_per_cpu_s"]
                                                            for a, b in zip(g, lg))}
                rows.append(row)
                print(f"N={row['n']:7d} threads={t}: granetc {row['granetc_particle_steps_per_s']:.3g}, LIGGGHTS "
                      f"{row['liggghts_particle_steps_per_s']:.3g} particle-steps/s; granetc/LIGGGHTS "
                      f"{row['ratio_granetc_over_liggghts']:.2f} (runs {', '.join(f'{x:.2f}' for x in ratios)}; "
                      f"granetc cores used {row['granetc_cores_used']:.2f}; per CPU-s {row['ratio_per_cpu_s']:.2f}; "
                      f"{row['contacts_per_particle']:.2f} contacts per particle)", flush=True)
    res = {"load_average": load0, "load_average_end": os.getloadavg(), "rows": rows}
    path = Path(args.out)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(res, indent=1) + "\n")
    print(f"load {load0} -> {res['load_average_end']}; wrote {path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
