"""The anisotropic law (law_stress_ratio = "bed") at the mean stress against the isotropic one at sigma_h, along each
branch at its own porosity (docs/scenes.md, round 8). Usage: PYTHONPATH=$PWD python benchmarks/results/r8_bed8/law_branches.py"""
import sys, warnings
sys.path.insert(0, "/work/wt-bed8/benchmarks")
warnings.simplefilter("ignore")
import numpy as np
from pathlib import Path
import bench_compare_seeds as B
from granetc.kinds import compare as C
cache = Path("/tmp/bed8_cache")
for seed in (1, 2, 3):
    laws = {}
    for lab, sets in (("iso", []), ("bed", ['compare.law_stress_ratio="bed"'])):
        sc, bed, dem, law = B._stages(seed, cache, sets)
        laws[lab] = law
    h = dem["height"]
    sv, sh = np.asarray(h["sigma_v"].mean), np.asarray(h["sigma_h"].mean)
    sm = np.maximum((sv + 2 * sh) / 3, 1.0); sh = np.maximum(sh, 1.0)
    for ib in range(2):
        r = []
        for s_m, s_h in zip(sm, sh):
            pi = laws["iso"]._branch_porosity(np.log(np.array([s_h])))[..., ib] if laws["iso"].porosity_at_stress else laws["iso"]._phi[ib]
            pa = laws["bed"]._branch_porosity(np.log(np.array([s_m])))[..., ib]
            ki = C._law_k(laws["iso"], s_h, float(np.ravel(pi)[0]))[0]
            ka = C._law_k(laws["bed"], s_m, float(np.ravel(pa)[0]))[0]
            r.append(((ka[0,0]+ka[1,1])/(ki[0,0]+ki[1,1]), ka[0,0]/ki[0,0], float(np.ravel(pa)[0]) - float(np.ravel(pi)[0])))
        r = np.array(r)
        print(seed, "branch", ib, "aniso@mean / iso@sigma_h at each branch's own porosity: K_h %.3f K_xx %.3f; porosity aniso-iso %.4f" % tuple(r.mean(0)))
