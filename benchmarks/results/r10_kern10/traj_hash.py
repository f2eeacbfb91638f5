"""Bit-for-bit trajectory check between trees: a loose random bed of N spheres pressed by servo walls with
friction and gravity for STEPS steps by the engine (serial variant with THREADS=1, parallel with 2), then the
sha256 of the positions, velocities and forces in the packing's order.

    PYTHONPATH=TREE python benchmarks/results/r10_kern10/traj_hash.py N STEPS THREADS
"""
import hashlib
import json
import sys

import numba
import numpy as np

import dem
from dem.compress import CompressionSettings, _Engine, _mechanics_flags

n, steps, threads = (int(a) for a in sys.argv[1:4])
numba.set_num_threads(threads)
p = dem.random_loose(n, 1e-3, solid_fraction=0.35, seed=3)
mech, *_ = _mechanics_flags(("friction", "gravity"))
eng = _Engine(p, (dem.get_material("zhang2011"),), np.full(3, 1e5), mech,
              CompressionSettings(contact_model="hertz", wall_friction=0.3, threads=threads, parallel_min_particles=1))
eng.run_steps(steps)
inv = np.argsort(eng.order)
h = hashlib.sha256()
for a in (eng.pos, eng.vel, eng.omg, eng.frc, eng.trq):
    h.update(np.ascontiguousarray(a[inv]).tobytes())
hp = hashlib.sha256()  # per-pair results (engine order: the same in both trees for the same trajectory)
for a in (eng.pfn, eng.pf, eng.pc, eng.pov, eng.shear):
    hp.update(np.ascontiguousarray(a).tobytes())
st = eng.state()
print(json.dumps({"n": n, "steps": steps, "threads": threads, "parallel": eng.parallel, "rebuilds": eng.n_rebuilds,
                  "hash": h.hexdigest()[:16], "pair_hash": hp.hexdigest()[:16], "pfn_sum": float(eng.pfn.sum()), "dem": dem.__file__}))
