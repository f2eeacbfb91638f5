import sys, math, numpy as np, importlib
sys.path.insert(0, __import__('os').path.join(__import__('os').path.dirname(__file__), '../../..'))
import dem
C = importlib.import_module("dem.compress")
MAT = dem.get_material("zhang2011")
rec = []
orig = C._TimeStepControl.__call__
def call(self):
    orig(self)
    e = self.eng
    if self.log.phase == 2 and len(rec) < 400:
        act = (e.pov > 0) & (e.pfn > 0)
        k = np.zeros(e.pos.shape[0])
        kc = 1.5 * e.pfn[act] / e.pov[act]
        np.add.at(k, e.pi[act], kc); np.add.at(k, e.pj[act], kc)
        wa = (e.wov > 0) & (e.wfn > 0)
        np.add.at(k, e.wp[wa], 1.5 * e.wfn[wa] / e.wov[wa])
        lim = np.sqrt(e.mass / np.where(k > 0, k, np.nan)) / self.dt_rayleigh
        rec.append(np.sort(lim[np.isfinite(lim)]))
C._TimeStepControl.__call__ = call
ms = None if sys.argv[1] == 'none' else float(sys.argv[1])
n = int(sys.argv[2]) if len(sys.argv) > 2 else 500
pk = dem.random_loose(n, 6e-3, diameter_std=0.25, solid_fraction=0.35, seed=1 if n > 1000 else 0)
r = dem.compress(pk, (MAT,), 1e5, settings=dem.CompressionSettings(mass_scaling_radius_factor=ms, max_steps=16000 if n>1000 else 2000000))
for idx in (len(rec)//4, len(rec)//2, len(rec)-1):
    l = rec[idx]
    print(f"ms {ms} n {n} check {idx}: min {l[0]:.2f} 5th..: {[round(float(l[m]),2) for m in (1,2,5,10,20,50)]} pct 1/5/10/50 {np.percentile(l,[1,5,10,50]).round(2)}")
