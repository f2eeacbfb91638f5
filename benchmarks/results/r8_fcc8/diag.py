"""Diagnose the jittered 2x2x2 FCC packing that never comes to rest: per-sphere net force, contacts, spin.

python diag.py EPS STEPS [key=value settings ...] [effects=friction,gravity]
Same material / settings as `granetc pack --lattice fcc --cells 2 2 2 --diameter 3e-3 --stress 1e5`.
"""
import sys, math
import numpy as np
import dem.packing as P
import dem.compress; C = sys.modules["dem.compress"]
from dem.materials import Material

eps = float(sys.argv[1]); steps = int(sys.argv[2])
kw = dict(a.split("=", 1) for a in sys.argv[3:])
effects = frozenset(kw.pop("effects", "friction").split(",")) - {""}
sett = {k: (None if v == "None" else float(v)) for k, v in kw.items()}
if "max_steps" in sett: sett["max_steps"] = int(sett["max_steps"])
r = 1.5e-3
p = P.fcc((2, 2, 2), r)
rng = np.random.default_rng(1)
p = P.Packing(p.positions + eps * r * rng.uniform(-1, 1, p.positions.shape), p.radii, p.box_lo, p.box_hi, p.periodic)
captured = []
orig = C._Engine.__init__
def init(self, *a, **k):
    orig(self, *a, **k); captured.append(self)
C._Engine.__init__ = init
mat = Material()
settings = C.CompressionSettings(**sett)
res = C.compress(p, (mat,), 1e5, effects=effects, settings=settings)
e = captured[-1]
st = e.state()
print("eps", eps, "effects", sorted(effects), sett, "converged", res.converged, "steps", res.n_steps,
      "ufr %.3g ker %.3g serr %.3g" % (st["unbalanced_force_ratio"], st["kinetic_energy_ratio"], st["stress_error"]))
n = e.pos.shape[0]
touch = np.zeros(n, int)
for i in range(n):
    for k in range(e.ptr[i], e.ptr[i + 1]):
        if e.pfn[k] > 0: touch[i] += 1; touch[e.pj[k]] += 1
wt = np.zeros(n, int)
for i in range(n):
    for q in range(e.wptr[i], e.wptr[i + 1]):
        if e.wfn[q] > 0: wt[i] += 1
F = np.linalg.norm(e.frc, axis=1)
act = e.pfn > 0
mean_c = (np.linalg.norm(e.pf[act], axis=1).sum() + e.wfn[e.wfn > 0].sum()) / (act.sum() + (e.wfn > 0).sum())
mg = e.mass * np.linalg.norm(e.grav)
o = np.argsort(-F)
print("mean contact force %.3g N, sum|F|/n %.3g N, m g %.3g N" % (mean_c, F.mean(), mg.mean()))
print(" idx  |F|/<f_c>  ss  sw  |v| m/s    |w| rad/s   F dir")
for q in o[:12]:
    print("%4d %9.3g %3d %3d %10.3g %10.3g  %s" % (q, F[q] / mean_c, touch[q], wt[q], np.linalg.norm(e.vel[q]),
          np.linalg.norm(e.omg[q]), np.round(e.frc[q] / max(F[q], 1e-300), 3)))
print("contacts per sphere (ss+sw):", np.bincount(touch + wt))
print("wall force / (target area):", [round(e.wall_force[w] / (1e5 * np.prod(np.delete(e.length, w // 2))), 6) for w in range(6)])
print("wall vel", e.wall_vel)
dt_r = C.critical_time_step(e.rad, (mat,), e.mat) * settings.time_step_factor
print("dt / dt_R = %.3f" % (e.dt / dt_r))
ii = np.repeat(np.arange(n), np.diff(e.ptr)); jj = e.pj
br = e.pos[jj] - e.pos[ii]; nrm = br / np.linalg.norm(br, axis=1)[:, None]
fnp = np.einsum("ij,ij->i", e.pf, nrm); ftv = e.pf - fnp[:, None] * nrm; ft = np.linalg.norm(ftv, axis=1)
slide = ft[act] / (mat.friction * e.pfn[act])
print("sphere contacts: %d touching, |f_t|/(mu f_n): median %.3f max %.3f, at the limit (>0.999) %d" % (
      act.sum(), np.median(slide), slide.max(), (slide > 0.999).sum()))
print("phases", {k: v for k, v in res.phases.items() if k != "last_failed"})
