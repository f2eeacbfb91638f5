import os
from pathlib import Path
HERE = str(Path(__file__).resolve().parent)
import sys, time, json, math
import numpy as np
sys.path.insert(0, os.environ.get('ROOT', str(Path(__file__).resolve().parents[3])))
import dem
import importlib; C = importlib.import_module("dem.compress")
MAT = dem.get_material("zhang2011")
rows = []
orig = C._Engine.state
def state(self):
    st = orig(self)
    vol = float(np.prod(self.length))
    phi = float(np.sum(4/3*math.pi*self.rad**3)) / vol
    # coordination over non-rattlers (>=2 contacts)
    n = self.pos.shape[0]
    t = np.bincount(self.pi[self.pfn > 0], minlength=n) + np.bincount(self.pj[self.pfn > 0], minlength=n) + \
        np.bincount(self.wp[self.wfn > 0], minlength=n)
    nr = t >= 2
    Z = float(t[nr].sum()) / max(nr.sum(), 1)
    rows.append(dict(dt=self.dt, phi=phi, Z=Z, nr=int(nr.sum()), **{k: st[k] for k in ("unbalanced_force_ratio", "kinetic_energy_ratio", "stress_error", "n_contacts")}))
    return st
C._Engine.state = state
seed = int(sys.argv[1]); stress = float(sys.argv[2]) if len(sys.argv) > 2 else 1e5
extra = json.loads(sys.argv[3]) if len(sys.argv) > 3 else {}
pk = dem.random_loose(500, 6e-3, diameter_std=0.25, solid_fraction=0.35, seed=seed)
r = dem.compress(pk, [MAT], stress, settings=dem.CompressionSettings(threads=1, **extra))
print("steps", r.n_steps, "phi", r.solid_fraction, "Z", r.coordination_number if hasattr(r, 'coordination_number') else None, r.phases)
for i, row in enumerate(rows):
    if i % 10 == 0 or i == len(rows) - 1:
        print(i * 100, " ".join(f"{k}={v:.4g}" if isinstance(v, float) else f"{k}={v}" for k, v in row.items()))
json.dump(rows, open(f"{HERE}/trace_{seed}_{stress:g}.json", "w"))
