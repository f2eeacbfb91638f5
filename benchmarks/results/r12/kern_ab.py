import os
from pathlib import Path
HERE = str(Path(__file__).resolve().parent)
import sys, time, importlib, pickle
import numpy as np
sys.path.insert(0, sys.argv[1])
import dem
C = importlib.import_module("dem.compress")
MAT = dem.get_material("zhang2011")
out = []
for name, steps in (("static_500", 4000), ("tiled_16000", 150)):
    pk = pickle.load(open(f"{HERE}/{name}.pkl", "rb"))
    s = dem.CompressionSettings(threads=1)
    with C._numba_threads(pk.n, s):
        eng = C._Engine(pk, (MAT,), np.full(3, 1e5), frozenset({"friction"}), s)
        eng.run_steps(100)
        best = []
        for rep in range(3):
            t = time.perf_counter(); eng.run_steps(steps); best.append((time.perf_counter() - t) / steps)
    out.append(f"{pk.n}: {min(best) * 1e6:.1f} us/step ({1e9 * min(best) / pk.n:.0f} ns/particle)")
print(sys.argv[1].split('/')[-1], " ".join(out), flush=True)
