"""How the real modulus is restored: the continuation (continuation_stress_ratio 1.4e-4, the settling cap on) with
dem.compress.RESTORE_STAGE_FACTOR = F (10: E/100 -> E/10 -> E; 100: one jump; 3: five stages), added as protocol
"restoreF" to a bench_fire.py JSON (its other rows are kept: the runs are deterministic on one thread).
    PYTHONPATH=$PWD python benchmarks/results/r7/restore_rows.py IN.json OUT.json 100 3"""
import importlib
import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))
import bench_fire as bf  # noqa: E402

import dem  # noqa: E402

dc = importlib.import_module("dem.compress")
d = json.load(open(sys.argv[1]))
for factor in map(float, sys.argv[3:]):
    dc.RESTORE_STAGE_FACTOR = factor
    s = (dem.CompressionSettings(continuation_stress_ratio=1.4e-4), {})
    rows = []
    for seed in range(d["first_seed"], d["first_seed"] + d["seeds"]):
        p = dem.random_loose(d["n"], 6e-3, diameter_std=0.25, solid_fraction=0.35, seed=seed)
        r = bf.one(p, d["stress"], s)
        rows.append(r)
        print(f"seed {seed} restore{factor:g} {r['steps']} steps phi {r['solid_fraction']:.4f} "
              f"Z {r['coordination']:.3f} K {r['etc_mean']:.4f} {r['converged']} "
              f"{[st['steps'] for st in r['phases'].get('stages', [])]}", flush=True)
    d["rows"][f"restore{factor:g}"] = rows
Path(sys.argv[2]).write_text(json.dumps(d, indent=1, default=float) + "\n")
