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
        n = e.pos.shape[0]
        k = np.zeros(n); nc = np.zeros(n, int); kw = np.zeros(n); maxov = np.zeros(n)
        kc = 1.5 * e.pfn[act] / e.pov[act]
        np.add.at(k, e.pi[act], kc); np.add.at(k, e.pj[act], kc)
        np.add.at(nc, e.pi[act], 1); np.add.at(nc, e.pj[act], 1)
        np.maximum.at(maxov, e.pi[act], e.pov[act]); np.maximum.at(maxov, e.pj[act], e.pov[act])
        wa = (e.wov > 0) & (e.wfn > 0)
        np.add.at(kw, e.wp[wa], 1.5 * e.wfn[wa] / e.wov[wa])
        np.maximum.at(maxov, e.wp[wa], e.wov[wa])
        lim = np.sqrt(e.mass / np.where(k + kw > 0, k + kw, np.nan)) / self.dt_rayleigh
        o = np.argsort(np.where(np.isfinite(lim), lim, np.inf))[:6]
        med_ov = np.median(e.pov[act])
        rec.append([(round(float(lim[p]),2), round(float(e.rad[p]/e.rad.mean()),2), int(nc[p]), round(float(kw[p]/(k[p]+kw[p])),2),
                     round(float(maxov[p]/med_ov),1), round(float(np.linalg.norm(e.vel[p])),4)) for p in o])
C._TimeStepControl.__call__ = call
pk = dem.random_loose(18112, 6e-3, diameter_std=0.25, solid_fraction=0.35, seed=1)
r = dem.compress(pk, (MAT,), 1e5, settings=dem.CompressionSettings(mass_scaling_radius_factor=1.0, max_steps=12000))
print("lim/dtR, r/rmean, n pair contacts, wall share of k, max overlap/median, |v|")
for idx in (10, 30, 50, len(rec)-1):
    print(idx, rec[idx])
