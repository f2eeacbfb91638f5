import os
from pathlib import Path
HERE = str(Path(__file__).resolve().parent)
import sys, time, importlib, pickle, os
import numpy as np
sys.path.insert(0, os.environ.get('ROOT', str(Path(__file__).resolve().parents[3])))
import dem, numba
C = importlib.import_module("dem.compress")
MAT = dem.get_material("zhang2011")
n = int(sys.argv[1]); order = sys.argv[2]
pk = pickle.load(open(f"{HERE}/static_{n}.pkl", "rb"))
def timed(par, steps=3000):
    s = dem.CompressionSettings(threads=2 if par else 1, parallel_min_particles=1 if par else 10**9)
    with C._numba_threads(n, s):
        eng = C._Engine(pk, (MAT,), np.full(3, 1e5), frozenset({"friction"}), s)
        eng.run_steps(200)
        t = time.perf_counter(); c = time.process_time()
        eng.run_steps(steps)
        w = time.perf_counter() - t; cp = time.process_time() - c
    return f"{'par' if par else 'ser'} {w/steps*1e6:.1f} us/step cores {cp/w:.2f} (threads now {numba.get_num_threads()})"
for ch in order:
    print(n, timed(ch == "p"), flush=True)
