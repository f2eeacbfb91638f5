import os
from pathlib import Path
HERE = str(Path(__file__).resolve().parent)
import sys, time, pickle
import numpy as np
sys.path.insert(0, sys.argv[1])
import dem
from dem import neighbours as nb
from dem.neighbours import build_pairs, brute_force_pairs
# the lists equal the brute force on the static packings (first run against the two-pass build, which round 12's
# review removed; now against the brute force)
for name in ("static_500", "static_2000"):
    pk = pickle.load(open(f"{HERE}/{name}.pkl", "rb"))
    for skin in (0.0, 6e-4, 3e-3):
        a = build_pairs(pk.positions, pk.radii, pk.box_lo, pk.lengths, pk.periodic, skin)
        bi, bj = brute_force_pairs(pk.positions, pk.radii, pk.box_lo, pk.box_hi, pk.periodic, skin)
        assert np.array_equal(np.repeat(np.arange(pk.n), np.diff(a[0])), bi) and np.array_equal(a[1], bj), (name, skin)
print("equal")
