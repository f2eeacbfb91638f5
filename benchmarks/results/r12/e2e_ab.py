"""python e2e_ab.py TREE: 500 spheres, seeds 0-3, 100 kPa, 1 thread, with TREE's dem (alternate trees: A/B)."""
import sys, time, os
sys.path.insert(0, sys.argv[1])
import dem
MAT = dem.get_material("zhang2011")
s = dem.CompressionSettings(threads=1)
dem.compress(dem.random_loose(200, 6e-3, diameter_std=0.25, solid_fraction=0.35, seed=999), [MAT], 1e5, settings=s)
tot = lists = 0.0; steps = builds = 0
for seed in range(4):
    pk = dem.random_loose(500, 6e-3, diameter_std=0.25, solid_fraction=0.35, seed=seed)
    t = time.perf_counter()
    r = dem.compress(pk, [MAT], 1e5, settings=s)
    tot += time.perf_counter() - t; lists += r.timings["neighbour_lists"]; steps += r.n_steps; builds += r.n_neighbour_builds
print(sys.argv[1].rstrip("/").split("/")[-1], f"{tot / 4:.3f} s per RVE, lists {lists / 4:.3f} s ({1e3 * lists / builds:.2f} ms per build, "
      f"{builds} builds), {steps} steps, load {os.getloadavg()[0]:.2f}", flush=True)
