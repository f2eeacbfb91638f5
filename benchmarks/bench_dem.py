"""DEM mechanics benchmarks (prints figures, writes benchmarks/results/bench_dem.json).

1. The paper's section 4.2.1 assembly: 18,112 spheres, d = 6 mm, std 0.25 d, zhang2011, compressed
   to 100 kPa: seconds to static and particle-steps per second.
2. Contact detection (cell list + pair list) scaling, N = 5k ... 200k: time per particle.
3. Time per step per effect set (friction / gravity on and off) on a settled bed.

Reference figure (issue 2): LIGGGHTS 3.8 ~3.6e6 particle-steps/s on one core, 7e6 on two, for a settled
Hertz bed of 20,000 spheres. Usage: python benchmarks/bench_dem.py [--quick] [--skip-compress]
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import dem  # noqa: E402
from dem.compress import PHASES, CompressionSettings  # noqa: E402
from dem.neighbours import build_pairs  # noqa: E402
from bench_fire import split_compress_options  # noqa: E402  (benchmarks/ is on sys.path when run as a script)

MAT = dem.get_material("zhang2011")
LIGGGHTS = {"one_core": 3.6e6, "two_cores": 7e6}


def bench_compress(n: int, seed: int = 1, max_steps: int = 2_000_000, settings: dict | None = None) -> dict:
    """One compression of ``n`` spheres (seed ``seed``) to 100 kPa: times, steps and the steps / simulated time
    per phase (``CompressionResult.phases``)."""
    p = dem.random_loose(n, 6e-3, diameter_std=0.25, solid_fraction=0.35, seed=seed)
    t0 = time.perf_counter()
    last = [t0]

    def progress(step, info):
        if time.perf_counter() - last[0] > 10:
            last[0] = time.perf_counter()
            print(f"  step {step}: unbalanced {info['unbalanced_force_ratio']:.3g} kinetic "
                  f"{info['kinetic_energy_ratio']:.3g} stress error {info['stress_error']:.3g}", flush=True)

    c0 = time.process_time()
    changes, extra = split_compress_options(settings)
    st = CompressionSettings(max_steps=max_steps).replace(**changes)
    r = dem.compress(p, (MAT,), 1e5, settings=st, progress=progress, **extra)
    wall = time.perf_counter() - t0
    cpu = time.process_time() - c0
    ps = n * r.n_steps / r.timings["time_integration"]
    out = {"n_particles": n, "seconds_to_static": wall, "cpu_seconds": cpu, "cores_used": cpu / wall,
           "converged": r.converged, "n_steps": r.n_steps, "time_step": r.time_step, "particle_steps_per_s": ps,
           "settings": settings or {}, "summary": r.summary(), "phases": r.phases}
    nck = max(int(r.timings.get("n_checks", 0)), 1)
    out["checks_seconds"] = r.timings.get("checks", 0.0)
    out["seconds_per_check"] = out["checks_seconds"] / nck
    print(f"compress {n} spheres to 100 kPa {json.dumps(settings or {})}: {wall:.1f} s, {cpu:.1f} CPU-s, "
          f"{r.n_steps} steps, {ps:.3g} particle-steps/s ({cpu / wall:.2f} cores used), last dt "
          f"{r.time_step:.3g} s, checks {out['checks_seconds']:.2f} s ({out['seconds_per_check'] * 1e3:.2f} ms each), "
          f"lists {r.timings['neighbour_lists']:.1f} s, "
          f"phi {r.solid_fraction:.4f}, Z {r.coordination_number:.3f}, converged {r.converged}", flush=True)
    print("  phases: " + ", ".join(f"{k} {r.phases[k]['steps']} steps / {r.phases[k]['time'] * 1e3:.2f} ms"
                                   for k in PHASES) + f"; last failed at {r.phases['last_failed']}"
          + (f"; stages {[st['steps'] for st in r.phases['stages']]}" if "stages" in r.phases else ""), flush=True)
    return out


def warm_up(settings_list) -> None:
    """Compile (or load from the cache) the kernels the 18k runs use before timing them: a 5000-sphere
    compression of 200 steps with each settings (the parallel kernel; 18k would include a cold compile of
    ~1 CPU-min in the first timed run otherwise)."""
    p = dem.random_loose(5000, 6e-3, diameter_std=0.25, solid_fraction=0.35, seed=1)
    for s in settings_list:
        changes, extra = split_compress_options(s)
        dem.compress(p, (MAT,), 1e5, settings=CompressionSettings(max_steps=200).replace(**changes), **extra)


def bench_neighbours(sizes) -> list[dict]:
    rows = []
    for n in sizes:
        p = dem.random_loose(n, 6e-3, solid_fraction=0.35, seed=2)
        per = np.zeros(3, bool)
        args = (p.positions, p.radii, p.box_lo, p.lengths, per, 6e-4)
        build_pairs(*args)
        reps = max(1, int(2e5 // n))
        t0 = time.perf_counter()
        for _ in range(reps):
            ptr, nbr = build_pairs(*args)
        dt = (time.perf_counter() - t0) / reps
        rows.append({"n_particles": n, "seconds_per_build": dt, "ns_per_particle": 1e9 * dt / n,
                     "n_pairs": int(nbr.shape[0])})
        print(f"neighbour list N={n:7d}: {dt * 1e3:8.2f} ms/build, {1e9 * dt / n:7.1f} ns/particle", flush=True)
    return rows


def _dense_bed(n_target: int):
    """An FCC bed of ~n_target spheres (r = 3 mm, radii jittered -0.5 %) squeezed uniformly by 1 % between
    walls, so every sphere touches its 12 neighbours: a conservative stand-in for a settled bed (a random
    bed has ~6 contacts per sphere, and fewer candidate pairs)."""
    c = max(2, round((n_target / 4) ** (1 / 3)))
    p = dem.fcc((c, c, c), 3e-3)
    rng = np.random.default_rng(0)
    rad = p.radii * (1 - 0.005 * rng.random(p.n))
    pos = p.positions * (1 - 0.01)
    return dem.Packing(pos, rad, pos.min(0) - 3e-3 * 0.99, pos.max(0) + 3e-3 * 0.99)


def bench_effects(n: int, steps: int) -> list[dict]:
    """Wall-clock and CPU time per step for each effect set on a dense bed (walls fixed, no list rebuilds);
    cores used = CPU time / wall time (the load actually obtained, not the thread count asked for)."""
    bed = _dense_bed(n)
    rows = []
    for eff, model in (((), "hertz"), (("friction",), "hertz"), (("gravity",), "hertz"),
                       (("friction", "gravity"), "hertz"), (("friction",), "linear")):
        settings = CompressionSettings(contact_model=model, check_interval=steps)
        dem.simulate(bed, (MAT,), steps=2, effects=eff, settings=settings)  # compile / load from cache
        c0 = time.process_time()
        r = dem.simulate(bed, (MAT,), steps=steps, walls="fixed", effects=eff, settings=settings)
        dc = time.process_time() - c0
        dt = r.averages.timings["time_integration"] + r.averages.timings["neighbour_lists"]
        dc *= dt / r.averages.timings["total"]  # CPU time of the stepping part (setup and averages left out)
        nc = r.contacts.n_contacts
        rows.append({"effects": list(eff), "contact_model": model, "n_particles": bed.n, "contacts": nc,
                     "seconds_per_step": dt / steps, "particle_steps_per_s": bed.n * steps / dt,
                     "particle_steps_per_cpu_s": bed.n * steps / dc, "cores_used": dc / dt})
        print(f"effects {'+'.join(eff) or 'none':18s} {model:6s} N={bed.n} ({nc / bed.n * 2:.1f} contacts/sphere): "
              f"{dt / steps * 1e3:7.3f} ms/step, {bed.n * steps / dt:9.3g} particle-steps/s "
              f"({dc / dt:4.2f} cores used), {bed.n * steps / dc:9.3g} per CPU-s", flush=True)
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--quick", action="store_true", help="smaller sizes (for a smoke run)")
    ap.add_argument("--skip-compress", action="store_true")
    ap.add_argument("--only", choices=("compress", "neighbours", "effects"), default=None)
    ap.add_argument("--threads", type=int, default=None, help="Numba threads")
    ap.add_argument("--max-steps", type=int, default=2_000_000, help="cap of the 18k compression")
    ap.add_argument("--settings", default=None, type=json.loads, nargs="+",
                    help='CompressionSettings changes of the 18k compression as JSON, e.g. \'{"settle_local_damping": 0.1}\' '
                         '(the key soft_modulus_factor goes to dem.compress as its argument); '
                         'several: each in turn (alternating, --repeats times), side by side in one run')
    ap.add_argument("--repeats", type=int, default=1, help="rounds of the --settings list (alternating)")
    ap.add_argument("--seeds", type=int, nargs="+", default=[1], help="packing seeds of the compression (each in turn)")
    ap.add_argument("--n", type=int, default=None, help="spheres of the compression (default 18,112; 2000 with --quick)")
    ap.add_argument("--out", default=None, help="JSON file (default benchmarks/results/bench_dem[_ONLY][_tN].json)")
    args = ap.parse_args()
    import numba

    if args.threads:
        numba.set_num_threads(args.threads)
    res = {"machine": platform.processor() or platform.machine(), "threads": numba.get_num_threads(),
           "load_average": os.getloadavg(), "liggghts_reference_particle_steps_per_s": LIGGGHTS}
    sizes = [5000, 20000] if args.quick else [5000, 20000, 50000, 100000, 200000]
    if args.only in (None, "effects"):
        res["effects"] = bench_effects(5000 if args.quick else 20000, 100 if args.quick else 500)
    if args.only in (None, "neighbours"):
        res["neighbours"] = bench_neighbours(sizes)
    if args.only in (None, "compress") and not args.skip_compress:
        n = args.n or (2000 if args.quick else 18112)
        todo = args.settings or [None]
        warm_up(todo)
        runs = [bench_compress(n, seed=seed, max_steps=args.max_steps, settings=s)
                | {"load_average": os.getloadavg(), "seed": seed}
                for seed in args.seeds for _ in range(args.repeats) for s in todo]
        res["compress"] = runs[0] if len(runs) == 1 else runs
    name = "bench_dem" + (f"_{args.only}" if args.only else "") + (f"_t{args.threads}" if args.threads else "")
    out = Path(args.out) if args.out else Path(__file__).resolve().parent / "results" / f"{name}.json"
    out.parent.mkdir(exist_ok=True)
    tmp = out.with_suffix(".tmp")
    tmp.write_text(json.dumps(res, indent=2))
    os.replace(tmp, out)
    print(f"LIGGGHTS 3.8 reference: {LIGGGHTS['one_core']:.2g} particle-steps/s (1 core), "
          f"{LIGGGHTS['two_cores']:.2g} (2 cores); wrote {out}")


if __name__ == "__main__":
    main()
