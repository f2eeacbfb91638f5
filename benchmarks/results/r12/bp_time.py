import os
from pathlib import Path
HERE = str(Path(__file__).resolve().parent)
import sys, time, pickle
import numpy as np
sys.path.insert(0, sys.argv[1])
import numba
numba.set_num_threads(int(sys.argv[2]))
from dem.neighbours import build_pairs
out = []
for name in ("static_500", "static_2000", "tiled_16000"):
    pk = pickle.load(open(f"{HERE}/{name}.pkl", "rb"))
    args = (pk.positions, pk.radii, pk.box_lo, pk.lengths, pk.periodic, 6e-4)
    build_pairs(*args)
    k = max(5, int(2e5 / pk.n))
    t = time.perf_counter()
    for _ in range(k):
        build_pairs(*args)
    out.append(f"{pk.n}: {(time.perf_counter() - t) / k * 1e6 / pk.n:.3f} us/particle")
print(sys.argv[1].split('/')[-1], "threads", sys.argv[2], " ".join(out), flush=True)
