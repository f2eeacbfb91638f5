import os
from pathlib import Path
HERE = str(Path(__file__).resolve().parent)
import sys, time, importlib, pickle, os
import numpy as np
sys.path.insert(0, os.environ.get('ROOT', str(Path(__file__).resolve().parents[3])))
import dem, numba
C = importlib.import_module("dem.compress")
MAT = dem.get_material("zhang2011")
sizes = [int(x) for x in sys.argv[1:]] or [500]
for n in sizes:
    f = f"{HERE}/static_{n}.pkl"
    if os.path.exists(f):
        pk = pickle.load(open(f, "rb"))
    else:
        pk = dem.compress(dem.random_loose(n, 6e-3, diameter_std=0.25, solid_fraction=0.35, seed=0), [MAT], 1e5,
                          settings=dem.CompressionSettings(threads=1)).packing
        pickle.dump(pk, open(f, "wb"))
    res = {}
    steps = max(2000, int(4e6 / n))
    for rep in range(3):
        for par in (False, True):
            s = dem.CompressionSettings(threads=2 if par else 1, parallel_min_particles=1 if par else 10**9)
            with C._numba_threads(n, s):
                eng = C._Engine(pk, (MAT,), np.full(3, 1e5), frozenset({"friction"}), s)
                eng.run_steps(200)
                t = time.perf_counter(); c = time.process_time()
                eng.run_steps(steps)
                w = time.perf_counter() - t; cp = time.process_time() - c
            res.setdefault(par, []).append(w / steps * 1e6)
    print(n, "serial us/step", [round(x, 1) for x in res[False]], "parallel(2)", [round(x, 1) for x in res[True]],
          "ratio", round(np.median(res[False]) / np.median(res[True]), 2), "load", os.getloadavg()[0], flush=True)
