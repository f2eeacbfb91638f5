import sys
import numpy as np
sys.path.insert(0, sys.argv[1] + "/tests/dem")
from dem import get_material
from dem_test_helpers import engine
MAT = get_material("zhang2011")
effects = tuple(a for a in sys.argv[3].split(",") if a)
for nsteps in [int(x) for x in sys.argv[2].split(",")]:
    rng = np.random.default_rng(5)
    n = 60
    rad = rng.uniform(0.8e-3, 1.2e-3, n)
    pos = rng.random((n, 3)) * 5e-3 - 2.5e-3
    out = []
    for parallel in (False, True):
        eng = engine(pos, rad, (MAT,), effects=effects, box=3.2e-3, local_damping=0.3, wall_friction=0.3,
                     parallel_min_particles=1 if parallel else 10**9)
        eng.vel[:] = rng.normal(0, 0.05, (n, 3)) if not out else out[0]["v0"]
        v0 = eng.vel.copy()
        eng.run_steps(nsteps)
        out.append({"v0": v0, "pos": eng.pos.copy(), "vel": eng.vel.copy(), "omg": eng.omg.copy(), "frc": eng.frc.copy(),
                    "pfn": eng.pfn.copy(), "pf": eng.pf.copy(), "wf": eng.wf.copy(), "wfn": eng.wfn.copy()})
    a, b = out
    print(nsteps, {k: int((a[k] != b[k]).sum()) for k in a if k != "v0"}, flush=True)
    if nsteps == 1:
        for k in ("pf", "frc", "wf"):
            idx = np.argwhere(a[k] != b[k])[:3]
            for ix in idx:
                print(k, ix, repr(a[k][tuple(ix)]), repr(b[k][tuple(ix)]))
