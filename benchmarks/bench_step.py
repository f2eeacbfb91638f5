"""Step time of the DEM kernel, A/B between two source trees, alternating runs in one session.

One run: a dense bed (FCC, squeezed 1 % between fixed walls: 12 contacts per sphere, wall contacts on all six
faces), Hertz-Mindlin with friction, ``--steps`` steps after a warm-up; prints wall time, CPU time, cores used
(CPU / wall) and particle-steps per second as one JSON line.

    python benchmarks/bench_step.py --run N THREADS STEPS            # the tree on PYTHONPATH
    python benchmarks/bench_step.py --compare OLD_TREE NEW_TREE [--sizes 5000 20000] [--threads 1 2]
                                    [--steps 2000] [--repeats 3] [--cache-root DIR]
    python benchmarks/bench_step.py --order-ab [--sizes ...] [--threads ...] [--steps ...] [--repeats ...]

``--order-ab`` measures what memory order costs, in the tree on PYTHONPATH: the same bed stepped with the
particles in the engine's cell order and in a random order (what a long run that never re-sorts tends
to), alternating; it reports random/cell time (the most a re-sort at a rebuild can save). With
``--other-order morton`` the second order is the Z-order of the same cells (``morton_cell_keys``)
instead of a random one (the ratio reported is then morton/cell).

``--compare`` starts one subprocess per measurement with PYTHONPATH=<tree>, alternating old/new, and reports
the median ratio new/old of the wall time (and of the CPU time, steadier on a loaded machine) per size and
thread count (only ratios measured side by side
count: timings on a shared machine vary by +-25 % run to run). The runs use the public ``dem.simulate`` (walls
fixed, one convergence check at the end), so both trees must have it (issue 11 on).
"""
from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time


def fcc_bed(n: int):
    """~n spheres of r = 3 mm on an FCC lattice, radii jittered by -0.5 %, squeezed 1 % between six walls (the
    bed of this benchmark and of bench_liggghts.py)."""
    import numpy as np

    import dem

    c = max(2, round((n / 4) ** (1 / 3)))
    p = dem.fcc((c, c, c), 3e-3)
    rng = np.random.default_rng(0)
    rad = p.radii * (1 - 0.005 * rng.random(p.n))
    pos = p.positions * (1 - 0.01)
    return dem.Packing(pos, rad, pos.min(0) - 3e-3 * 0.99, pos.max(0) + 3e-3 * 0.99)


def _spread_bits(v):
    """The low 21 bits of each int64 of ``v`` spread to every third bit (bit b -> bit 3 b)."""
    v = v & 0x1FFFFF
    v = (v | (v << 32)) & 0x1F00000000FFFF
    v = (v | (v << 16)) & 0x1F0000FF0000FF
    v = (v | (v << 8)) & 0x100F00F00F00F00F
    v = (v | (v << 4)) & 0x10C30C30C30C30C3
    v = (v | (v << 2)) & 0x1249249249249249
    return v


def morton_cell_keys(pos, lo, cell_size: float) -> np.ndarray:
    """Morton (Z-order) index of each position's cell of edge ``cell_size`` (m), the grid anchored at ``lo`` (m):
    the bits of the cell's (x, y, z) interleaved (x highest), so cells near in space are near in the order
    along every axis (up to 2^21 cells per axis)."""
    import numpy as np

    cells = np.floor((np.asarray(pos, float) - lo) / cell_size).astype(np.int64)
    cells -= cells.min(0)
    if cells.size and cells.max() >= 1 << 21:
        raise ValueError(f"more than 2^21 cells of {cell_size:g} m along an axis: use larger cells")
    return (_spread_bits(cells[:, 0]) << 2) | (_spread_bits(cells[:, 1]) << 1) | _spread_bits(cells[:, 2])


def run(n: int, threads: int, steps: int) -> dict:
    import numba

    import dem
    from dem.compress import CompressionSettings

    numba.set_num_threads(threads)
    bed = fcc_bed(n)
    settings = CompressionSettings(contact_model="hertz", wall_friction=0.3, threads=threads, check_interval=steps)
    mat = (dem.get_material("zhang2011"),)
    dem.simulate(bed, mat, steps=5, effects=("friction",), settings=settings)  # compile / load from cache
    c0 = time.process_time()
    r = dem.simulate(bed, mat, steps=steps, walls="fixed", effects=("friction",), settings=settings)
    t = r.averages.timings
    wall = t["time_integration"] + t["neighbour_lists"]
    cpu = (time.process_time() - c0) * wall / t["total"]  # the stepping part (setup and averages left out)
    return {"n": bed.n, "threads": threads, "steps": steps, "wall_s": wall, "cpu_s": cpu, "cores_used": cpu / wall,
            "particle_steps_per_s": bed.n * steps / wall, "contacts": r.contacts.n_contacts,
            "wall_contacts": r.contacts.n_wall_contacts, "rebuilds": r.averages.n_neighbour_builds - 1,
            "dem": os.path.dirname(dem.__file__)}


def run_order(n: int, threads: int, steps: int, order: str) -> dict:
    """The bed of ``run`` stepped by the engine with the particles in cell order or in a random order."""
    import numba
    import numpy as np

    import dem
    from dem.compress import CompressionSettings, _Engine, _mechanics_flags

    numba.set_num_threads(threads)
    bed = fcc_bed(n)
    mech, *_ = _mechanics_flags(("friction",))
    eng = _Engine(bed, (dem.get_material("zhang2011"),), np.full(3, 1e5),
                  mech, CompressionSettings(contact_model="hertz", wall_friction=0.3))
    eng.wall_mode[:] = 2
    eng.resort_disorder = np.inf
    if order in ("random", "morton"):  # permute every per-particle array (nothing moved yet: no springs to carry)
        if order == "random":
            perm = np.random.default_rng(1).permutation(bed.n)
        else:  # Z-order of the engine's cells (the cell order is x-major)
            perm = np.argsort(morton_cell_keys(eng.pos, eng.lo, eng.dmax + eng.skin), kind="stable")
        for name in ("pos", "vel", "omg", "frc", "trq", "rad", "mat", "mass", "inv_inertia"):
            arr = getattr(eng, name)
            arr[...] = arr[perm]
        eng.order = eng.order[perm]
        eng.shear = np.zeros((0, 3))
        eng.wkey = np.zeros(0, np.int64)
        eng.rebuild()
    elif order != "cell":
        raise ValueError(f"order must be 'cell', 'random' or 'morton', not {order!r}")
    eng.run(5)
    t0, c0 = time.perf_counter(), time.process_time()
    eng.run_steps(steps)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    return {"n": bed.n, "threads": threads, "steps": steps, "order": order, "wall_s": wall, "cpu_s": cpu,
            "cores_used": cpu / wall, "particle_steps_per_s": bed.n * steps / wall}


def order_ab(sizes, threads, steps: int, repeats: int, other: str = "random") -> list[dict]:
    rows = []
    for n in sizes:
        for t in threads:
            res = {"cell": [], "random": []}
            for _ in range(repeats):
                for order in ("cell", other):
                    out = subprocess.run([sys.executable, os.path.abspath(__file__), "--run-order", str(n), str(t),
                                          str(steps), order], capture_output=True, text=True, check=True).stdout
                    res["cell" if order == "cell" else "random"].append(json.loads(out.strip().splitlines()[-1]))
            ratios = [b["wall_s"] / a["wall_s"] for a, b in zip(res["cell"], res["random"])]
            cpu_ratios = [b["cpu_s"] / a["cpu_s"] for a, b in zip(res["cell"], res["random"])]
            row = {"n": res["cell"][0]["n"], "threads": t, "steps": steps, "other_order": other,
                   "median_ratio_random_over_cell": statistics.median(ratios), "ratios": ratios,
                   "median_cpu_ratio_random_over_cell": statistics.median(cpu_ratios), "cpu_ratios": cpu_ratios,
                   "cores_used_cell": statistics.median(r["cores_used"] for r in res["cell"]),
                   "cores_used_random": statistics.median(r["cores_used"] for r in res["random"])}
            rows.append(row)
            print(f"N={row['n']} threads={t}: median {other}/cell wall time {row['median_ratio_random_over_cell']:.3f} "
                  f"(runs {', '.join(f'{x:.3f}' for x in ratios)}; CPU time "
                  f"{row['median_cpu_ratio_random_over_cell']:.3f}); cores used cell {row['cores_used_cell']:.2f} "
                  f"random {row['cores_used_random']:.2f}", flush=True)
    return rows


def _sub(tree: str, n: int, threads: int, steps: int, cache_root: str | None = None, tag: str = "") -> dict:
    env = dict(os.environ, PYTHONPATH=tree)
    if cache_root:  # one Numba cache per tree and thread count: old trees share one entry for serial and parallel
        env["NUMBA_CACHE_DIR"] = os.path.join(cache_root, f"{tag}-t{threads}")
    out = subprocess.run([sys.executable, os.path.abspath(__file__), "--run", str(n), str(threads), str(steps)],
                         env=env, capture_output=True, text=True, check=True).stdout
    r = json.loads(out.strip().splitlines()[-1])
    assert r["dem"].startswith(os.path.abspath(tree)), r["dem"]
    return r


def compare(old: str, new: str, sizes, threads, steps: int, repeats: int, cache_root: str | None = None) -> list[dict]:
    for tag, tree in (("old", old), ("new", new)):  # compile every variant into each tree's cache first
        for t in threads:
            for n in sorted(sizes, reverse=True):
                _sub(tree, n, t, 10, cache_root, tag)
    rows = []
    for n in sizes:
        for t in threads:
            res = {"old": [], "new": []}
            for _ in range(repeats):
                for tag, tree in (("old", old), ("new", new)):
                    r = _sub(tree, n, t, steps, cache_root, tag)
                    res[tag].append(r)
                    print(f"  {tag} N={r['n']} threads={t}: {r['wall_s']:.2f} s wall, {r['cores_used']:.2f} cores used, "
                          f"{r['particle_steps_per_s']:.3g} particle-steps/s", flush=True)
            ratios = [b["wall_s"] / a["wall_s"] for a, b in zip(res["old"], res["new"])]
            cpu_ratios = [b["cpu_s"] / a["cpu_s"] for a, b in zip(res["old"], res["new"])]
            row = {"n": res["new"][0]["n"], "threads": t, "steps": steps,
                   "median_ratio_new_over_old": statistics.median(ratios), "ratios": ratios,
                   "median_cpu_ratio_new_over_old": statistics.median(cpu_ratios), "cpu_ratios": cpu_ratios,
                   # best of the repeats of each: the least disturbed by other processes on a shared machine
                   "min_cpu_ratio_new_over_old": min(r["cpu_s"] for r in res["new"]) / min(r["cpu_s"] for r in res["old"]),
                   "old_particle_steps_per_s": statistics.median(r["particle_steps_per_s"] for r in res["old"]),
                   "new_particle_steps_per_s": statistics.median(r["particle_steps_per_s"] for r in res["new"]),
                   "old_cores_used": statistics.median(r["cores_used"] for r in res["old"]),
                   "new_cores_used": statistics.median(r["cores_used"] for r in res["new"])}
            rows.append(row)
            print(f"N={row['n']} threads={t}: median new/old wall time {row['median_ratio_new_over_old']:.3f} "
                  f"(runs {', '.join(f'{x:.3f}' for x in ratios)}; CPU time {row['median_cpu_ratio_new_over_old']:.3f}, "
                  f"best CPU time {row['min_cpu_ratio_new_over_old']:.3f}); "
                  f"particle-steps/s old "
                  f"{row['old_particle_steps_per_s']:.3g} new {row['new_particle_steps_per_s']:.3g}; cores used "
                  f"old {row['old_cores_used']:.2f} new {row['new_cores_used']:.2f}", flush=True)
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--run", nargs=3, type=int, metavar=("N", "THREADS", "STEPS"))
    ap.add_argument("--compare", nargs=2, metavar=("OLD_TREE", "NEW_TREE"))
    ap.add_argument("--order-ab", action="store_true", help="cell order against a random order, this tree")
    ap.add_argument("--other-order", choices=("random", "morton"), default="random",
                    help="--order-ab: the order compared with the engine's cell order (random, or the Z-order of the cells)")
    ap.add_argument("--run-order", nargs=4, metavar=("N", "THREADS", "STEPS", "ORDER"), help=argparse.SUPPRESS)
    ap.add_argument("--sizes", nargs="+", type=int, default=[5000, 20000])
    ap.add_argument("--threads", nargs="+", type=int, default=[1, 2])
    ap.add_argument("--steps", type=int, default=2000)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--cache-root", default=None,
                    help="NUMBA_CACHE_DIR=<root>/<old|new>-t<threads> per run (needed for trees before issue 12, whose "
                         "serial and parallel kernels share one cache entry)")
    args = ap.parse_args()
    if args.run:
        print(json.dumps(run(*args.run)))
    elif args.run_order:
        n, t, st, order = args.run_order
        print(json.dumps(run_order(int(n), int(t), int(st), order)))
    elif args.order_ab:
        load0 = os.getloadavg()
        rows = order_ab(args.sizes, args.threads, args.steps, args.repeats, args.other_order)
        print(json.dumps({"load_average_start": load0, "load_average": os.getloadavg(), "rows": rows}))
    elif args.compare:
        load0 = os.getloadavg()
        rows = compare(*args.compare, args.sizes, args.threads, args.steps, args.repeats, args.cache_root)
        print(json.dumps({"load_average_start": load0, "load_average": os.getloadavg(), "rows": rows}))
    else:
        ap.error("give --run, --compare or --order-ab")


if __name__ == "__main__":
    main()
