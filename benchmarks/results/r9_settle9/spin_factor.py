"""Experiment: the spin term of the settling step at SPIN times the contact factor (the default's is 1: C sqrt(min
I/(r^2 sum k_t)) with C = settle_contact_time_step_factor), by scaling dem._timestep.rotation_limit_ratio by SPIN^2.
Then either the FCC lattice (exact, 1e-12, 1e-6; 200,000 steps at most) or run_seeds.py's replicate runs.

    PYTHONPATH=$PWD python benchmarks/results/r9_settle9/spin_factor.py SPIN lattice
    PYTHONPATH=$PWD python benchmarks/results/r9_settle9/spin_factor.py SPIN seeds STORED.json OUT.json '{"name": {}}'
"""
import runpy
import sys
from pathlib import Path

import dem._timestep as ts

spin = float(sys.argv[1])
_ratio = ts.rotation_limit_ratio


def scaled(*a):
    return _ratio(*a) * spin * spin


ts.rotation_limit_ratio = scaled
here = Path(__file__).resolve().parent
if sys.argv[2] == "lattice":
    sys.argv = [str(here / "lattice.py"), '{"spin x%g": {}}' % spin]
    runpy.run_path(str(here / "lattice.py"), run_name="__main__")
else:
    sys.argv = [str(here / "run_seeds.py"), *sys.argv[3:]]
    runpy.run_path(str(here / "run_seeds.py"), run_name="__main__")
