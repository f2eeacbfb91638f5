import os
from pathlib import Path
HERE = str(Path(__file__).resolve().parent)
import sys, time, importlib, pickle
import numpy as np
sys.path.insert(0, os.environ.get('ROOT', str(Path(__file__).resolve().parents[3])))
import dem
C = importlib.import_module("dem.compress")
from dem.neighbours import build_pairs
from dem.kernels import incidence, transfer_history, diagnostics
MAT = dem.get_material("zhang2011")
pk = pickle.load(open(HERE + "/static_500.pkl", "rb"))
s = dem.CompressionSettings(threads=1)
with C._numba_threads(500, s):
    eng = C._Engine(pk, (MAT,), np.full(3, 1e5), frozenset({"friction"}), s)
    eng.run_steps(300)
    def t(f, k=300):
        f(); t0 = time.perf_counter()
        for _ in range(k): f()
        return (time.perf_counter() - t0) / k * 1e6
    print("rebuild", t(eng.rebuild))
    print("resort check", t(lambda: C._cell_keys(eng.pos, eng.lo, eng.dmax + eng.skin)))
    print("build_pairs", t(lambda: build_pairs(eng.pos, eng.rad, eng.lo, eng.length, eng.periodic, eng.skin)))
    ptr, pj = eng.ptr, eng.pj
    sh = np.zeros_like(eng.shear)
    print("transfer", t(lambda: transfer_history(ptr, pj, eng.shear, ptr, pj, sh)))
    print("incidence", t(lambda: incidence(500, eng.pi, pj)))
    print("state", t(eng.state))
    tc = C._TimeStepControl(eng, s)
    print("contact_limit", t(tc.contact_limit))
    print("elastic", t(eng.elastic_normal_forces))
    print("diagnostics", t(lambda: diagnostics(eng.frc, eng.vel, eng.omg, eng.mass, eng.inv_inertia, eng.pf, eng.pfn, eng.pov, eng.wfn, eng.wov, eng.ptr, eng.pj, eng.wptr)))
    print("run 100 steps", t(lambda: eng.run(100), 30))
