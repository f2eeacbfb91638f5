"""Where a 500-sphere RVE's compression time goes (100 kPa, bench_fire.py's packings): CompressionResult.timings
(setup, time integration, neighbour lists, checks), steps and steps per stage, for the default and the
continuation, alternating per seed.

    PYTHONPATH=$PWD python benchmarks/results/r8_protocol8/rve_timings.py [SEEDS] [STRESS]
"""
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[3]))
import dem  # noqa: E402

MAT = dem.get_material("zhang2011")
n = int(sys.argv[1]) if len(sys.argv) > 1 else 4
stress = float(sys.argv[2]) if len(sys.argv) > 2 else 1e5
prot = {"default": dem.CompressionSettings(), "cont": dem.CompressionSettings(continuation_stress_ratio=1.4e-4)}
warm = dem.random_loose(200, 6e-3, diameter_std=0.25, solid_fraction=0.35, seed=999)
for s in prot.values():
    dem.compress(warm, (MAT,), stress, settings=s)
acc = {k: [] for k in prot}
for seed in range(n):
    p = dem.random_loose(500, 6e-3, diameter_std=0.25, solid_fraction=0.35, seed=seed)
    for name, s in prot.items():
        c0 = time.process_time()
        r = dem.compress(p, (MAT,), stress, settings=s)
        cpu = time.process_time() - c0
        t = r.timings
        st = [x["steps"] for x in r.phases.get("stages", [])]
        acc[name].append((cpu, r.n_steps, t["setup"], t["time_integration"], t["neighbour_lists"], t["checks"],
                          t["averages"], r.n_neighbour_builds))
        print(f"seed {seed} {name:8s} cpu {cpu:.3f} s steps {r.n_steps} stages {st} setup {t['setup']:.3f} "
              f"integration {t['time_integration']:.3f} (checks {t['checks']:.3f}, {t['n_checks']:.0f}) lists "
              f"{t['neighbour_lists']:.3f} ({r.n_neighbour_builds}) averages {t['averages']:.3f} "
              f"us/step {1e6 * t['time_integration'] / r.n_steps:.1f}", flush=True)
for name, rows in acc.items():
    a = np.array(rows)
    m = a.mean(0)
    print(f"{name:8s} mean cpu {m[0]:.3f} s, {m[1]:.0f} steps, setup {m[2]:.3f}, integration {m[3]:.3f} "
          f"({1e6 * m[3] / m[1]:.1f} us/step), lists {m[4]:.3f} ({m[7]:.0f}), checks {m[5]:.3f}, averages {m[6]:.3f}")
