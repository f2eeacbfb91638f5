import os
from pathlib import Path
HERE = str(Path(__file__).resolve().parent)
import sys, time, json
sys.path.insert(0, os.environ.get('ROOT', str(Path(__file__).resolve().parents[3])))
import dem
MAT = dem.get_material("zhang2011")
extra = json.loads(sys.argv[1]); seeds = [int(s) for s in sys.argv[2:]]
for seed in seeds:
    pk = dem.random_loose(500, 6e-3, diameter_std=0.25, solid_fraction=0.35, seed=seed)
    t = time.perf_counter(); c0 = time.process_time()
    import os; r = dem.compress(pk, [MAT], float(os.environ.get("STRESS", "1e5")), settings=dem.CompressionSettings(**extra))
    w = time.perf_counter() - t; c = time.process_time() - c0
    print(seed, f"{w:.3f} s wall {c:.3f} cpu", r.n_steps, f"{1e6*w/r.n_steps:.1f} us/step phi {r.solid_fraction:.4f} Z {r.coordination_number:.3f}")
