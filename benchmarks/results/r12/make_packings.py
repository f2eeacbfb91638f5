"""The static packings of round 12's timing scripts (not committed): 500 / 2000 spheres compressed to 100 kPa (seed 0,
1 thread), held in the engine's cell order, and the 2000 tiled 2 x 2 x 2 (16,000). python make_packings.py"""
import importlib
import os
import pickle
import sys
from pathlib import Path

import numpy as np

HERE = str(Path(__file__).resolve().parent)
sys.path.insert(0, os.environ.get('ROOT', str(Path(__file__).resolve().parents[3])))
import dem  # noqa: E402

C = importlib.import_module("dem.compress")
MAT = dem.get_material("zhang2011")


def cell_sorted(p):
    o = np.argsort(C._cell_keys(p.positions, p.box_lo, 2 * p.radii.max() + 6e-4), kind="stable")
    return dem.Packing(positions=p.positions[o], radii=p.radii[o], box_lo=p.box_lo, box_hi=p.box_hi)


for n in (500, 2000):
    pk = dem.compress(dem.random_loose(n, 6e-3, diameter_std=0.25, solid_fraction=0.35, seed=0), [MAT], 1e5,
                      settings=dem.CompressionSettings(threads=1)).packing
    pickle.dump(cell_sorted(pk), open(f"{HERE}/static_{n}.pkl", "wb"))
L = pk.lengths
pos = np.concatenate([pk.positions + L * np.array([i, j, k]) for i in range(2) for j in range(2) for k in range(2)])
big = dem.Packing(positions=pos, radii=np.tile(pk.radii, 8), box_lo=pk.box_lo, box_hi=pk.box_lo + 2 * L)
pickle.dump(cell_sorted(big), open(f"{HERE}/tiled_16000.pkl", "wb"))
