import os
from pathlib import Path
HERE = str(Path(__file__).resolve().parent)
import sys, time, json, math, importlib
import numpy as np
sys.path.insert(0, os.environ.get('ROOT', str(Path(__file__).resolve().parents[3])))
import dem
C = importlib.import_module("dem.compress")
MAT = dem.get_material("zhang2011")
orig = C._Engine.state
cnt = [0]
def state(self):
    st = orig(self)
    cnt[0] += 1
    if cnt[0] % 10 == 0 and cnt[0] > 30:
        n = self.pos.shape[0]
        a = self.pfn > 0
        t = np.bincount(self.pi[a], minlength=n) + np.bincount(self.pj[a], minlength=n) + np.bincount(self.wp[self.wfn > 0], minlength=n)
        e = 0.5 * self.mass * (self.vel ** 2).sum(1) + 0.5 * (self.omg ** 2).sum(1) / self.inv_inertia
        et = 0.5 * self.mass * (self.vel ** 2).sum(1)
        e[t < 2] = 0
        tot = e.sum()
        idx = np.argsort(-e)
        top = idx[:10]
        share = np.cumsum(e[idx]) / tot
        byz = {z: float(e[t == z].sum() / tot) for z in range(2, 8)}
        print(cnt[0]*100, f"ker={st['kinetic_energy_ratio']:.3g} top1 {share[0]:.2f} top10 {share[9]:.2f} top50 {share[49]:.2f} trans {et[t>=2].sum()/tot:.2f}",
              "Z of top10", t[top].tolist(), "share by Z", {k: round(v, 2) for k, v in byz.items()})
    return st
C._Engine.state = state
seed = int(sys.argv[1])
pk = dem.random_loose(500, 6e-3, diameter_std=0.25, solid_fraction=0.35, seed=seed)
r = dem.compress(pk, [MAT], 1e5, settings=dem.CompressionSettings(threads=1))
print(r.n_steps)
