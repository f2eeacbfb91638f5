"""Benchmark: the cost and accuracy of the upscaling step.

1. Throughput: RVEs per minute on ``--workers`` cores (default 2) for a default sweep point
   (random polydisperse packing, d = 6 mm, std 0.25 d, ``--n`` particles, the stress ladder
   ``--stress``, zhang2011, smooth contacts, full tensor), through ``upscale.run_sweep`` with the
   local process pool. Numba compilation is excluded by a warm-up run (its time is reported).
2. Accuracy vs cost: the spread of k over replicates (coefficient of variation, std/mean, and the
   standard error of the mean) against the RVE size N, and the wall time per RVE, for
   ``--sizes`` (default 500, 1000, 2000, 5000, 10000, 20000) as far as ``--budget`` seconds allow
   (a size is skipped when its predicted time, from the previous size's cost per particle,
   would exceed the remaining budget).

Usage:
    PYTHONPATH=$PWD /usr/bin/python3 benchmarks/bench_upscale.py [--quick] [--out FILE.json]
    PYTHONPATH=$PWD /usr/bin/python3 benchmarks/bench_upscale.py --synthetic   # harness check, no DEM

Figures are printed and written as JSON; they are measurements, never asserted. The machine
may be shared: say so when quoting them.
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import shutil
import sys
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from upscale.spec import SweepSpec  # noqa: E402
from upscale.sweep import run_sweep, versions  # noqa: E402
from upscale.table import load_table  # noqa: E402


def _spec(args, n: int, stress, replicates: int, name: str) -> SweepSpec:
    d = {"name": name, "stress": list(stress), "n_particles": n, "replicates": replicates,
         "packing": [{"kind": "random", "friction": args.friction}], "seed": args.seed,
         "thermal": {"directions": args.directions}, "compression": {"max_steps": args.max_steps, **(args.compression or {})}}
    if args.synthetic:
        d.update(point="synthetic", synthetic={"noise": 0.05 / np.sqrt(n / 500.0), "sleep": 0.01})
    return SweepSpec.from_mapping(d)


def throughput(args, work: Path) -> dict:
    t0 = time.perf_counter()
    run_sweep(_spec(args, 100, args.stress[:1], 1, "warmup"), work / "warmup", executor="serial", progress=False)
    warm = time.perf_counter() - t0
    spec = _spec(args, args.n, args.stress, args.replicates, "throughput")
    rep = run_sweep(spec, work / "throughput", workers=args.workers, progress=not args.quiet)
    t = load_table(rep.table)
    per_min = rep.n_done / rep.elapsed * 60.0
    warnings.simplefilter("ignore", RuntimeWarning)  # nanmean of synthetic (timing-free) runs
    out = {"n_particles": args.n, "stress_Pa": list(args.stress), "replicates": args.replicates,
           "workers": args.workers, "n_rves": rep.n_done, "n_failed": rep.n_failed, "elapsed_s": rep.elapsed,
           "rves_per_minute": per_min, "warmup_s": warm,
           "time_compress_s_mean": float(np.nanmean(t.rves["time_compress"])),
           "time_thermal_s_mean": float(np.nanmean(t.rves["time_thermal"])),
           "n_unconverged": int(t.points["n_unconverged"].sum()), "k_mean": t.points["k_mean"].tolist(), "k_std": t.points["k_std"].tolist(),
           "porosity_mean": t.points["porosity_mean"].tolist(),
           "coordination_mean": t.points["coordination_mean"].tolist()}
    print(f"throughput: {rep.n_done} RVEs (N={args.n}, {len(args.stress)} stresses x {args.replicates} replicates) "
          f"in {rep.elapsed:.1f} s on {args.workers} workers -> {per_min:.2f} RVEs/min "
          f"(compress {out['time_compress_s_mean']:.2f} s, thermal {out['time_thermal_s_mean']:.3f} s per RVE; "
          f"warm-up incl. compilation {warm:.1f} s)")
    return out


def spread_vs_size(args, work: Path) -> list[dict]:
    rows: list[dict] = []
    t_start = time.perf_counter()
    cost_per_particle = None
    for n in args.sizes:
        left = args.budget - (time.perf_counter() - t_start)
        if cost_per_particle is not None:
            predicted = cost_per_particle * n * args.size_replicates / args.workers
            if predicted > left:
                print(f"spread: N={n} skipped (predicted {predicted:.0f} s > {left:.0f} s left of the budget)")
                rows.append({"n_particles": n, "skipped": True, "predicted_s": predicted})
                continue
        spec = _spec(args, n, [args.size_stress], args.size_replicates, f"size{n}")
        rep = run_sweep(spec, work / f"size{n}", workers=args.workers, progress=not args.quiet)
        t = load_table(rep.table)
        k = t.rves["k"]
        mean, std = float(np.mean(k)), float(np.std(k, ddof=1)) if len(k) > 1 else float("nan")
        per_rve = rep.elapsed * args.workers / max(rep.n_done, 1)
        cost_per_particle = per_rve / n
        row = {"n_particles": n, "replicates": int(len(k)), "k_mean": mean, "k_std": std, "cv": std / mean,
               "sem": std / np.sqrt(len(k)), "porosity_mean": float(np.mean(t.rves["porosity"])),
               "coordination_mean": float(np.mean(t.rves["coordination"])),
               "wall_s": rep.elapsed, "core_s_per_rve": per_rve, "n_failed": rep.n_failed,
               "n_unconverged": int(t.points["n_unconverged"].sum())}
        rows.append(row)
        print(f"spread: N={n:6d}  k = {mean:.4g} ± {std:.2g} W/(m K)  CV {row['cv']:.3%}  "
              f"({len(k)} replicates, {per_rve:.1f} core-s per RVE)")
    return rows


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--n", type=int, default=500, help="particles of the throughput point")
    ap.add_argument("--stress", type=lambda s: [float(x) for x in s.split(",")], default=[1e5, 1e6],
                    help="stress ladder of the throughput point (Pa, comma separated)")
    ap.add_argument("--replicates", type=int, default=4)
    ap.add_argument("--friction", type=float, default=0.3, help="friction during compression")
    ap.add_argument("--directions", default="xyz")
    ap.add_argument("--sizes", type=lambda s: [int(x) for x in s.split(",")],
                    default=[500, 1000, 2000, 5000, 10000, 20000])
    ap.add_argument("--size-stress", type=float, default=1e6, help="stress of the size study (Pa)")
    ap.add_argument("--size-replicates", type=int, default=4)
    ap.add_argument("--budget", type=float, default=1800.0, help="seconds for the size study")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--max-steps", type=int, default=500_000,
                    help="compression step limit per stress (an unconverged RVE is kept and flagged)")
    ap.add_argument("--compression", type=json.loads, default=None,
                    help='CompressionSettings changes as JSON, e.g. \'{"max_time_step_factor": 2.0}\'')
    ap.add_argument("--synthetic", action="store_true", help="synthetic RVEs: checks the harness, no DEM")
    ap.add_argument("--quick", action="store_true", help="small: N=200, sizes 200,500, 2 replicates")
    ap.add_argument("--skip-throughput", action="store_true")
    ap.add_argument("--skip-sizes", action="store_true")
    ap.add_argument("--quiet", action="store_true", help="no progress bars")
    ap.add_argument("--keep", default=None, help="keep the sweep directories here")
    ap.add_argument("--out", default=None, help="write the figures as JSON here")
    args = ap.parse_args(argv)
    if args.quick:
        args.n, args.replicates, args.sizes, args.size_replicates = 200, 2, [200, 500], 2
    work = Path(args.keep) if args.keep else Path(tempfile.mkdtemp(prefix="bench_upscale_"))
    work.mkdir(parents=True, exist_ok=True)
    res = {"benchmark": "bench_upscale", "date": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
           "host": platform.node(), "cpus": os.cpu_count(), "versions": versions(),
           "load_average": os.getloadavg(), "synthetic": args.synthetic}
    try:
        if not args.skip_throughput:
            res["throughput"] = throughput(args, work)
        if not args.skip_sizes:
            res["spread_vs_size"] = spread_vs_size(args, work)
    finally:
        if not args.keep:
            shutil.rmtree(work, ignore_errors=True)
    res["load_average_end"] = os.getloadavg()
    if args.out:
        Path(args.out).write_text(json.dumps(res, indent=1) + "\n")
        print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
