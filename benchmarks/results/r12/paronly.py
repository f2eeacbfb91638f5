import os
from pathlib import Path
HERE = str(Path(__file__).resolve().parent)
import sys, time, importlib, pickle, os
import numpy as np
sys.path.insert(0, os.environ.get('ROOT', str(Path(__file__).resolve().parents[3])))
import dem, numba
C = importlib.import_module("dem.compress")
MAT = dem.get_material("zhang2011")
n = int(sys.argv[1]); par = sys.argv[2] == "p"
pk = pickle.load(open(f"{HERE}/static_{n}.pkl", "rb"))
s = dem.CompressionSettings(threads=2 if par else 1, parallel_min_particles=1 if par else 10**9)
print(numba.threading_layer() if False else "", numba.config.THREADING_LAYER)
for rep in range(4):
    with C._numba_threads(n, s):
        eng = C._Engine(pk, (MAT,), np.full(3, 1e5), frozenset({"friction"}), s)
        eng.run_steps(200)
        t = time.perf_counter(); c = time.process_time()
        eng.run_steps(5000)
        w = time.perf_counter() - t; cp = time.process_time() - c
    print(n, "par" if par else "ser", f"{w/5000*1e6:.1f} us/step cpu/wall {cp/w:.2f} rebuilds {eng.n_rebuilds}", flush=True)
print(numba.threading_layer())
