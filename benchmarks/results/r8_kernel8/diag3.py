import sys
import numpy as np
sys.path.insert(0, sys.argv[1] + "/tests/dem")
from dem import get_material
from dem_test_helpers import engine
from dem.kernels import incidence
MAT = get_material("zhang2011")
effects = ()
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
    eng.run_steps(1); eng.run(1)
    out.append({"v0": v0, "frc": eng.frc.copy(), "pf": eng.pf.copy(), "wf": eng.wf.copy(), "eng": eng})
a, b = out
eng = a["eng"]
print([x for x in dir(eng) if not x.startswith("__")])
def ref(p, eng, pf, wf):
    f = np.zeros(3)
    for e in range(eng.inc_ptr[p], eng.inc_ptr[p + 1]):
        k = eng.inc_idx[e]
        if k >= 0:
            f = f + pf[k]
        else:
            f = f - pf[-k - 1]
    for e in range(eng.wptr[p], eng.wptr[p + 1]):
        f = f + wf[e]
    return f
bad = np.argwhere(a["frc"] != b["frc"])
print(len(bad))
for p, c in bad[:6]:
    r = ref(p, b["eng"], b["pf"], b["wf"])
    print(p, c, repr(a["frc"][p, c]), repr(b["frc"][p, c]), repr(r[c]), "walls", eng.wptr[p + 1] - eng.wptr[p], [ (eng.ww[e], b["wf"][e]) for e in range(eng.wptr[p], eng.wptr[p+1]) if b["wf"][e].any()])
print(eng.inc_ptr is not None, b["eng"].inc_ptr[:5])
for tag, o in (("serial", a), ("parallel", b)):
    r = np.array([ref(p, o["eng"], o["pf"], o["wf"]) for p in range(n)])
    print(tag, "frc != ref:", int((o["frc"] != r).sum()), np.argwhere(o["frc"] != r)[:5].tolist())
print("pf equal", np.array_equal(a["pf"], b["pf"]), "inc equal", np.array_equal(a["eng"].inc_idx, b["eng"].inc_idx), np.array_equal(a["eng"].pj, b["eng"].pj))
d = np.argwhere(a["pf"] != b["pf"])
print(len(d), "pfn diff", int((a["eng"].pfn != b["eng"].pfn).sum()), "pov diff", int((a["eng"].pov != b["eng"].pov).sum()))
for k, c in d[:8]:
    print(k, c, repr(a["pf"][k, c]), repr(b["pf"][k, c]), repr(a["eng"].pfn[k]), repr(b["eng"].pfn[k]))
