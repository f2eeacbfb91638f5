"""Where the continuation's solid fraction comes from: phi at the end of each stage of the stress-following
continuation (before the moduli are swapped, and right after the affine unload of ``_Engine.set_materials``),
against the same seed without the continuation; 500 spheres as bench_fire.py, walls, zhang2011.

    PYTHONPATH=$PWD python benchmarks/results/r7/stage_phi.py STRESS SEEDS 'JSON changes' ['JSON base']
"""
import json
import math
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[3]))
import dem  # noqa: E402
import importlib  # noqa: E402
dc = importlib.import_module("dem.compress")

MAT = dem.get_material("zhang2011")
records = []
real_set = dc._Engine.set_materials


def phi(eng):
    v = np.prod([eng.wall_pos[2 * a + 1] - eng.wall_pos[2 * a] for a in range(3)])
    return float(np.sum(4 / 3 * math.pi * eng.rad ** 3) / v)


def recording(self, materials):
    records.append(("end", phi(self)))
    real_set(self, materials)
    records.append(("unloaded", phi(self)))


dc._Engine.set_materials = recording
stress, seeds = float(sys.argv[1]), int(sys.argv[2])
changes = json.loads(sys.argv[3])
base = json.loads(sys.argv[4]) if len(sys.argv) > 4 else {}
rows = []
for seed in range(seeds):
    p = dem.random_loose(500, 6e-3, diameter_std=0.25, solid_fraction=0.35, seed=seed)
    a = dem.compress(p, (MAT,), stress, settings=dem.CompressionSettings(**base))
    records.clear()
    b = dem.compress(p, (MAT,), stress, settings=dem.CompressionSettings(**{**base, **changes}))
    st = [r[1] for r in records]
    rows.append([a.solid_fraction, *st, b.solid_fraction])
    print(f"seed {seed} base {a.solid_fraction:.4f} ({a.n_steps} steps) | stages " +
          " ".join(f"{k} {v:.4f}" for k, v in records) + f" | final {b.solid_fraction:.4f} ({b.n_steps} steps) "
          f"{[s['steps'] for s in b.phases.get('stages', [])]}", flush=True)
r = np.array(rows)
d = r[:, 1:] - r[:, :1]
print("paired (- base), mean +- 2 s.e. over the seeds, per column (stage ends, unloads, final):")
print(" ".join(f"{m:+.4f}+-{2 * s / math.sqrt(len(d)):.4f}" for m, s in zip(d.mean(0), d.std(0, ddof=1))))
