"""The pack test's 2x2x2 FCC compression with the lattice positions jittered by EPS * radius (main's kernel)."""
import json, sys, io, contextlib, time
import numpy as np
import dem.packing as P
eps = float(sys.argv[2])
orig = P.fcc
def jittered(cells, radius, periodic=None):
    p = orig(cells, radius, periodic)
    rng = np.random.default_rng(1)
    return P.Packing(p.positions + eps * radius * rng.uniform(-1, 1, p.positions.shape), p.radii, p.box_lo, p.box_hi, p.periodic)
P.fcc = jittered
P.LATTICES["fcc"] = jittered
from granetc.cli import main
buf = io.StringIO()
t = time.time()
with contextlib.redirect_stdout(buf):
    rc = main(["pack", "--lattice", "fcc", "--cells", "2", "2", "2", "--diameter", "3e-3", "--stress", "1e5", "--out", sys.argv[1], "--json"])
m = json.loads(buf.getvalue())["mechanics"]
print("eps", eps, rc, m["converged"], m["n_steps"], m["unbalanced_force_ratio"], round(time.time() - t, 1))
