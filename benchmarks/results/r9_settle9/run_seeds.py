"""run_vs_stored.py (benchmarks/results/r8_protocol8) that writes its JSON after every seed (a run killed part way
keeps the seeds done): the protocols on the seeds of a stored bench_fire.py JSON, paired with its fixed-step rows.

    PYTHONPATH=$PWD python benchmarks/results/r9_settle9/run_seeds.py STORED.json OUT.json '{"name": {...}}'
"""
import json
import os
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))
import dem  # noqa: E402
import bench_fire as bf  # noqa: E402

stored = json.load(open(sys.argv[1]))
out_path = Path(sys.argv[2])
prot = json.loads(sys.argv[3])
stress, first, n = stored["stress"], stored["first_seed"], stored["seeds"]
rows = {"today": [], **{k: [] for k in prot}}
load0 = os.getloadavg()
warm = dem.random_loose(200, 6e-3, diameter_std=0.25, solid_fraction=0.35, seed=999)
for kw in prot.values():
    try:
        bf.one(warm, stress, bf.split_custom(kw))
    except ValueError as e:
        print(f"warm-up: {e}", flush=True)
for k, seed in enumerate(range(first, first + n)):
    p = dem.random_loose(500, 6e-3, diameter_std=0.25, solid_fraction=0.35, seed=seed)
    for name, kw in prot.items():
        r = bf.one(p, stress, bf.split_custom(kw))
        rows[name].append(r)
        print(f"seed {seed} {name:11s} {r['cpu_s']:7.2f} s cpu {r['steps']:7d} steps phi {r['solid_fraction']:.4f} "
              f"Z {r['coordination']:.3f} K {r['etc_mean']:.4f} converged {r['converged']}", flush=True)
    rows["today"].append(stored["rows"]["today"][k])
    out = {"stress": stress, "first_seed": first, "seeds": k + 1, "stored": sys.argv[1], "protocols": list(prot),
           "custom": prot, "load_average": load0, "load_average_end": os.getloadavg(), "rows": rows}
    out_path.write_text(json.dumps(out, indent=1, default=float) + "\n")
print(f"wrote {out_path}")
