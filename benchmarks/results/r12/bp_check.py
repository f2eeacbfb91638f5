import os
from pathlib import Path
HERE = str(Path(__file__).resolve().parent)
import sys, time, pickle
import numpy as np
sys.path.insert(0, sys.argv[1])
import dem
from dem import neighbours as nb
from dem.neighbours import build_pairs, brute_force_pairs
# identical to the two-pass build on real packings and on extreme ones
for name in ("static_500", "static_2000"):
    pk = pickle.load(open(f"{HERE}/{name}.pkl", "rb"))
    for skin in (0.0, 6e-4, 3e-3):
        a = build_pairs(pk.positions, pk.radii, pk.box_lo, pk.lengths, pk.periodic, skin)
        b = nb._build_pairs_two_pass(pk.positions, pk.radii, pk.box_lo, pk.lengths, pk.periodic, skin)
        assert np.array_equal(a[0], b[0]) and np.array_equal(a[1], b[1]), (name, skin)
print("equal")
