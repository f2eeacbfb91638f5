import os
from pathlib import Path
HERE = str(Path(__file__).resolve().parent)
import sys, time, json, os
sys.path.insert(0, os.environ.get('ROOT', str(Path(__file__).resolve().parents[3])))
import dem
MAT = dem.get_material("zhang2011")
seeds = [0, 1, 2, 3]
for rep in range(2):
    for sk in (0.1, 0.15, 0.2, 0.3):
        tot = [0, 0, 0.0, 0, 0.0]
        for seed in seeds:
            pk = dem.random_loose(500, 6e-3, diameter_std=0.25, solid_fraction=0.35, seed=seed)
            t = time.perf_counter()
            r = dem.compress(pk, [MAT], 1e5, settings=dem.CompressionSettings(threads=1, skin_factor=sk))
            w = time.perf_counter() - t
            tot[0] += r.n_steps; tot[1] += r.n_neighbour_builds; tot[2] += w; tot[4] += r.timings['neighbour_lists']
        print(rep, sk, "steps", tot[0], "builds", tot[1], f"steps/build {tot[0]/tot[1]:.0f} us/step {1e6*tot[2]/tot[0]:.1f} nb {1e6*tot[4]/tot[0]:.1f} us/step", flush=True)
