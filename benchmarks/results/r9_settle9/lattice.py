"""The 2x2x2 FCC lattice between servo walls at 100 kPa (docs/dem.md "Round 8: a lattice that would not come to
rest"), exact and jittered by EPS r, under the candidate protocols: steps to static (max 200,000).

    PYTHONPATH=$PWD python benchmarks/results/r9_settle9/lattice.py '{"name": {CompressionSettings changes}, ...}'
"""
import json
import sys

import numpy as np

import dem
from dem.packing import Packing, fcc

R = 1.5e-3


def jittered(eps):
    p = fcc((2, 2, 2), R)
    rng = np.random.default_rng(1)
    return Packing(p.positions + eps * R * rng.uniform(-1, 1, p.positions.shape), p.radii, p.box_lo, p.box_hi,
                   p.periodic)


prot = json.loads(sys.argv[1])
for name, kw in prot.items():
    for eps in (0.0, 1e-12, 1e-6):
        s = dem.CompressionSettings(max_steps=200_000).replace(**kw)
        r = dem.compress(jittered(eps), (dem.get_material("zhang2011"),), 1e5, settings=s)
        print(f"{name:14s} eps {eps:7.0e} converged {r.converged!s:5s} steps {r.n_steps:7d} "
              f"ub {r.unbalanced_force_ratio:.3g}", flush=True)
