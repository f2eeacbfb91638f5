"""python ab500.py s|p [STRESS]: seeds 0-3 to STRESS (100 kPa), 500 spheres, serial kernel on 1 thread (s) or the
parallel one on 2 threads (p: parallel_min_particles 100); bit-identical trajectories, so only the time differs."""
import os
from pathlib import Path
HERE = str(Path(__file__).resolve().parent)
import sys, time, os
from pathlib import Path
sys.path.insert(0, os.environ.get('ROOT', str(Path(__file__).resolve().parents[3])))
import dem
MAT = dem.get_material("zhang2011")
par = sys.argv[1] == "p"; stress = float(sys.argv[2]) if len(sys.argv) > 2 else 1e5
s = dem.CompressionSettings(threads=2 if par else 1, parallel_min_particles=100 if par else 4000)
dem.compress(dem.random_loose(200, 6e-3, diameter_std=0.25, solid_fraction=0.35, seed=999), [MAT], stress, settings=s)
tot, steps, cpu = 0.0, 0, 0.0
for seed in range(4):
    pk = dem.random_loose(500, 6e-3, diameter_std=0.25, solid_fraction=0.35, seed=seed)
    t = time.perf_counter(); c = time.process_time()
    r = dem.compress(pk, [MAT], stress, settings=s)
    tot += time.perf_counter() - t; cpu += time.process_time() - c; steps += r.n_steps
print("parallel, 2 threads" if par else "serial, 1 thread ", f"seeds 0-3: {tot / 4:.3f} s per RVE, {steps} steps, "
      f"{1e6 * tot / steps:.1f} us/step, cores {cpu / tot:.2f}, load {os.getloadavg()[0]:.2f}", flush=True)
