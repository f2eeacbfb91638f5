"""Highest linear vibration frequency of the static 2x2x2 FCC packing (translations AND rotations, Hertz-Mindlin
tangent stiffnesses, walls held), against the adaptive step's estimate that counts the normal stiffness only.

python eigen.py        (the exact lattice, compressed to static at 1e5 Pa with main's settings)
"""
import sys
import numpy as np
import dem.compress; C = sys.modules["dem.compress"]
import dem.packing as P
from dem.materials import Material

r = 1.5e-3
p = P.fcc((2, 2, 2), r)
cap = []
orig = C._Engine.__init__
def init(self, *a, **k):
    orig(self, *a, **k); cap.append(self)
C._Engine.__init__ = init
mat = Material()
res = C.compress(p, (mat,), 1e5)
e = cap[-1]
n = e.pos.shape[0]
E, nu = mat.youngs_modulus, mat.poisson_ratio
kt_over_kn = 2 * (1 - nu) / (2 - nu)  # 8 G* / (2 E*), same material
ii = np.repeat(np.arange(n), np.diff(e.ptr)); jj = e.pj
act = e.pov > 0
ii, jj, fn, ov = ii[act], jj[act], e.pfn[act], e.pov[act]
br = e.pos[jj] - e.pos[ii]; nv = br / np.linalg.norm(br, axis=1)[:, None]
kn = 1.5 * fn / ov; kt = kt_over_kn * kn
K = np.zeros((6 * n, 6 * n)); Cd = np.zeros((6 * n, 6 * n))
from dem.contact import damping_ratio
zeta = damping_ratio(mat.restitution); meff = e.mass[ii] * e.mass[jj] / (e.mass[ii] + e.mass[jj])
cn = 2 * np.sqrt(5 / 6) * zeta * np.sqrt(kn * 1.5 * meff) if False else None
def cross_mat(a):
    return np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
for c in range(ii.size):
    i, j, u = ii[c], jj[c], nv[c]
    B = np.zeros((4, 6 * n))  # rows: normal gap, 3 tangential slip components
    B[0, 3 * i:3 * i + 3] = u; B[0, 3 * j:3 * j + 3] = -u
    Pm = np.eye(3) - np.outer(u, u); X = -cross_mat(u)  # theta x n = -[n]x theta
    B[1:, 3 * i:3 * i + 3] = Pm; B[1:, 3 * j:3 * j + 3] = -Pm
    B[1:, 3 * n + 3 * i:3 * n + 3 * i + 3] = e.rad[i] * X; B[1:, 3 * n + 3 * j:3 * n + 3 * j + 3] = e.rad[j] * X
    K += B.T @ np.diag([kn[c], kt[c], kt[c], kt[c]]) @ B
    sn = kn[c]  # S_n = 2 E* sqrt(R delta) = 1.5 F / delta, the tangent stiffness (dem/contact/hertz.py)
    Cd += B.T @ np.diag(2 * np.sqrt(5 / 6) * zeta * np.sqrt(np.array([sn, kt[c], kt[c], kt[c]]) * meff[c])) @ B
kw = np.zeros(n)
for q in range(n):
    for w in range(e.wptr[q], e.wptr[q + 1]):
        if e.wov[w] > 0:
            a = e.ww[w] // 2
            K[3 * q + a, 3 * q + a] += 1.5 * e.wfn[w] / e.wov[w]; kw[q] += 1.5 * e.wfn[w] / e.wov[w]
m = np.concatenate([np.repeat(e.mass, 3), np.repeat(1 / e.inv_inertia, 3)])
A = K / np.sqrt(np.outer(m, m))
w2, vec = np.linalg.eigh(A)
wmax = np.sqrt(w2[-1])
ksum = np.bincount(ii, kn, n) + np.bincount(jj, kn, n) + kw
ktsum = np.bincount(ii, kt, n) + np.bincount(jj, kt, n)
ratio_n = (e.mass / ksum).min()
ratio_r = (1 / e.inv_inertia / (e.rad ** 2 * ktsum)).min()
dt_r = C.critical_time_step(e.rad, (mat,), e.mat) * 0.7
top = vec[:, -1] ** 2
print("omega_max %.4g rad/s; share of the top mode in rotations %.2f" % (wmax, top[3 * n:].sum()))
print("translation-only estimate sqrt(max sum k_n / m) = %.4g rad/s -> omega_max is %.2f x it" % (
    1 / np.sqrt(ratio_n), wmax * np.sqrt(ratio_n)))
print("rotation estimate sqrt(max r^2 sum k_t / I) = %.4g rad/s" % (1 / np.sqrt(ratio_r)))
for f in (0.4, 0.6):
    dt = f * np.sqrt(ratio_n)
    print("contact factor %.1f: dt = %.3f dt_R, omega_max dt = %.3f (leapfrog stable below 2)" % (f, dt / dt_r, wmax * dt))
for cap_ in (1.0, 2.0, 2.5, 3.0):
    print("dt = %.1f dt_R: omega_max dt = %.3f" % (cap_, wmax * cap_ * dt_r))

# the kernel's semi-implicit Euler, linearised (dashpots on the step's velocity, no Coulomb cap, no local damping):
# v' = v - dt M^-1 (K x + C v), x' = x + dt v'
Mi = 1 / m
def radius(dt, damped=True):
    N = 6 * n
    Cx = Cd if damped else 0 * Cd
    Av = np.eye(N) - dt * Mi[:, None] * Cx; Ax = -dt * Mi[:, None] * K
    T = np.block([[np.eye(N) + dt * Ax, dt * Av], [Ax, Av]])
    return np.abs(np.linalg.eigvals(T)).max()
print("linearised step map, spectral radius (> 1 = unstable), dashpots in / out:")
for f in (1.0, 1.5, 2.0, 2.2, 2.4, 2.5, 3.0):
    print("  dt = %.1f dt_R: %.6f / %.6f" % (f, radius(f * dt_r), radius(f * dt_r, False)))
dt6 = 0.6 * np.sqrt(ratio_n)
print("  dt = 0.6 sqrt(min m / sum k_n) (= %.3f dt_R, the settling step): %.6f" % (dt6 / dt_r, radius(dt6)))
