import os
from pathlib import Path
HERE = str(Path(__file__).resolve().parent)
import sys, time, importlib, os
sys.path.insert(0, os.environ.get('ROOT', str(Path(__file__).resolve().parents[3])))
import dem
C = importlib.import_module("dem.compress")
MAT = dem.get_material("zhang2011")
stress = float(os.environ.get("STRESS", "1e5"))
tot = [0, 0]
for seed in [int(s) for s in sys.argv[1:]]:
    C.FIRST.clear()
    pk = dem.random_loose(500, 6e-3, diameter_std=0.25, solid_fraction=0.35, seed=seed)
    r = dem.compress(pk, [MAT], stress, settings=dem.CompressionSettings(threads=1))
    first = min(C.FIRST.values()) if C.FIRST else None
    tot[0] += r.n_steps; tot[1] += first or r.n_steps
    print(seed, r.n_steps, "first static at sub-check", first, f"phi {r.solid_fraction:.4f}", flush=True)
print("total", tot, tot[1] / tot[0])
