import os
from pathlib import Path
HERE = str(Path(__file__).resolve().parent)
import sys, time, json, os
sys.path.insert(0, os.environ.get('ROOT', str(Path(__file__).resolve().parents[3])))
import dem
MAT = dem.get_material("zhang2011")
extra = json.loads(sys.argv[1]); label = sys.argv[2]
rows = []
for seed in range(10):
    pk = dem.random_loose(500, 6e-3, diameter_std=0.25, solid_fraction=0.35, seed=seed)
    t = time.perf_counter()
    r = dem.compress(pk, [MAT], float(os.environ.get("STRESS", "1e5")), settings=dem.CompressionSettings(threads=1, **extra))
    w = time.perf_counter() - t
    rows.append(dict(seed=seed, steps=r.n_steps, phi=r.solid_fraction, Z=r.coordination_number, wall_s=w))
    print(label, seed, r.n_steps, f"{r.solid_fraction:.4f} {r.coordination_number:.3f} {w:.2f} s", flush=True)
import numpy as np
s = np.array([x["steps"] for x in rows]); p = np.array([x["phi"] for x in rows]); z = np.array([x["Z"] for x in rows])
print(label, "mean steps", s.mean(), "seeds0-3", s[:4].mean(), "phi", p.mean(), "Z", z.mean())
json.dump(rows, open(f"{HERE}/ten_{label}.json", "w"))
