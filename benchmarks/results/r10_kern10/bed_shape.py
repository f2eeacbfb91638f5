"""Shape of the bench beds against N (no stepping beyond 5 steps): candidates and contacts per particle, the wall
share, the cell grid, the memory the step touches and the index span of the pairs (cache reach).

    PYTHONPATH=$PWD python benchmarks/results/r10_kern10/bed_shape.py 5000 10000 20000 40000 80000
"""
import json
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", ".."))
import dem  # noqa: E402
from bench_liggghts import settings  # noqa: E402
from bench_step import fcc_bed  # noqa: E402
from dem.compress import _Engine, _mechanics_flags  # noqa: E402

for n in map(int, sys.argv[1:]):
    p = fcc_bed(n)
    mech, *_ = _mechanics_flags(("friction", "gravity"))
    e = _Engine(p, (dem.get_material("zhang2011"),), np.full(3, 1e5), mech, settings())
    e.wall_mode[:] = 2
    e.run_steps(5)
    m = e.pj.shape[0]
    span = e.pj - e.pi
    nc = np.floor(e.length / (e.dmax + e.skin)).astype(int)
    per_particle = sum(getattr(e, a).nbytes for a in ("pos", "vel", "omg", "frc", "trq", "rad", "mass", "inv_inertia",
                                                      "mat", "ref_pos", "ptr", "wptr"))
    per_pair = sum(getattr(e, a).nbytes for a in ("pj", "shear", "pov"))  # touched every step (serial variant)
    print(json.dumps({"n": p.n, "pairs_per_particle": m / p.n, "touching_per_particle": float(np.mean(e.pov > 0)) * m / p.n,
                      "wall_candidates_per_particle": e.ww.shape[0] / p.n,
                      "wall_contacts_per_particle": float(np.count_nonzero(e.wov > 0)) / p.n,
                      "cells": nc.tolist(), "particles_per_cell": p.n / nc.prod(),
                      "pair_index_span_median": float(np.median(span)), "pair_index_span_max": int(span.max()),
                      "bytes_per_step_serial_MB": (per_particle + per_pair) / 1e6,
                      "rebuilds": e.n_rebuilds - 1}), flush=True)
