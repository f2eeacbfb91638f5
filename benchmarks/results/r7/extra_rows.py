"""Add protocols to a bench_fire.py JSON without re-running the others (the runs are deterministic on one thread:
the same seeds give the same 'today' rows): runs the named protocols of bench_fire.PROTOCOLS on the file's seeds and
writes FILE with them added.
    PYTHONPATH=$PWD python benchmarks/results/r7/extra_rows.py IN.json OUT.json dt2 [...]"""
import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))
import bench_fire as bf  # noqa: E402

import dem  # noqa: E402

d = json.load(open(sys.argv[1]))
for name in sys.argv[3:]:
    s = (dem.CompressionSettings(**bf.PROTOCOLS[name], fire_dt_max_factor=d["fire_dt_max_factor"]), {})
    rows = []
    for seed in range(d["first_seed"], d["first_seed"] + d["seeds"]):
        p = dem.random_loose(d["n"], 6e-3, diameter_std=0.25, solid_fraction=0.35, seed=seed)
        r = bf.one(p, d["stress"], s)
        rows.append(r)
        print(f"seed {seed} {name} {r['steps']} steps phi {r['solid_fraction']:.4f} Z {r['coordination']:.3f} "
              f"K {r['etc_mean']:.4f} {r['converged']}", flush=True)
    d["rows"][name] = rows
Path(sys.argv[2]).write_text(json.dumps(d, indent=1, default=float) + "\n")
