# PYTHONPATH=TREE NUMBA_CACHE_DIR=/tmp/a python native_vs_generic.py native.npz; PYTHONPATH=TREE NUMBA_CPU_NAME=generic NUMBA_CACHE_DIR=/tmp/b python native_vs_generic.py generic.npz; then compare the arrays (log: native_vs_generic.log)
import re, sys, collections
sys.path.insert(0, "/work/wt-fma9/tests/dem")
import numpy as np
from dem import get_material
from dem_test_helpers import engine
from dem.kernels import fma_is_native
rng = np.random.default_rng(5)
n = 60
pos, rad = rng.random((n, 3)) * 5e-3 - 2.5e-3, rng.uniform(0.8e-3, 1.2e-3, n)
eng = engine(pos, rad, (get_material("zhang2011"),), effects=("friction", "gravity"), box=3.2e-3, local_damping=0.3, wall_friction=0.3)
eng.vel[:] = rng.normal(0, 0.05, (n, 3))
eng.run_steps(300)
adv = eng.advance
sig = adv.signatures[0]
asm = adv.inspect_asm(sig)
print("native", fma_is_native(), "libm fma refs", len(re.findall(r"\bfma\b", asm)), "vfm", len(re.findall(r"\bv?fn?m(?:add|sub)\d*[sp]d\b", asm)))
np.savez(sys.argv[1], pos=eng.pos, vel=eng.vel, omg=eng.omg, shear=eng.shear, pf=eng.pf)
