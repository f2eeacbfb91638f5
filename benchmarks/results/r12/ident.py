import sys, time
sys.path.insert(0, sys.argv[1])
import dem, numpy as np
MAT = dem.get_material("zhang2011")
for seed, stress, per in ((0, 1e5, (False,) * 3), (1, 1e6, (True, True, True))):
    pk = dem.random_loose(500, 6e-3, diameter_std=0.25, solid_fraction=0.35, seed=seed, periodic=per)
    r = dem.compress(pk, [MAT], stress, settings=dem.CompressionSettings(threads=1))
    print(sys.argv[1].split("/")[-1], seed, r.n_steps, repr(r.solid_fraction), r.n_neighbour_builds, f"lists {r.timings['neighbour_lists']:.3f} s of {r.timings['total']:.3f}", flush=True)
