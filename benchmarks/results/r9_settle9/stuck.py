"""Seed SEED of the 500-sphere RVE at STRESS with CompressionSettings changes JSON, at most MAX steps: where it is
stuck (the static criteria's ratios at the end, the spin of the spheres).

    PYTHONPATH=$PWD python benchmarks/results/r9_settle9/stuck.py SEED STRESS MAX 'JSON'
"""
import json
import sys

import numpy as np

import dem

seed, stress, mx, kw = int(sys.argv[1]), float(sys.argv[2]), int(sys.argv[3]), json.loads(sys.argv[4])
p = dem.random_loose(500, 6e-3, diameter_std=0.25, solid_fraction=0.35, seed=seed)
s = dem.CompressionSettings(max_steps=mx, threads=1).replace(**kw)
r = dem.compress(p, (dem.get_material("zhang2011"),), stress, settings=s)
print(f"seed {seed} {kw}: converged {r.converged} steps {r.n_steps} unbalanced {r.unbalanced_force_ratio:.3g} "
      f"kinetic {r.kinetic_energy_ratio:.3g} stress error {r.stress_error:.3g} phases "
      f"{ {k: v['steps'] for k, v in r.phases.items() if isinstance(v, dict) and 'steps' in v} } "
      f"last failed {r.phases['last_failed']}")
