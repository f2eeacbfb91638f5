"""The surface window: the law averaged over the window's own sub-slabs (1 d each) against the law at its mean state
(docs/scenes.md, round 8). Usage: PYTHONPATH=$PWD python benchmarks/results/r8_bed8/surface_window.py [KEY=VALUE ...] (scene overrides)"""
import sys, warnings, json
sys.path.insert(0, "/work/wt-bed8/benchmarks")
warnings.simplefilter("ignore")
import numpy as np
from pathlib import Path
import bench_compare_seeds as B
from granetc.kinds import compare as C
from dem.profiles import bed_profiles
cache = Path("/tmp/bed8_cache")
sets = sys.argv[1:]
out = {}
for seed in (1, 2, 3):
    sc, bed, dem, law = B._stages(seed, cache, sets)
    wins = C._windows(sc, bed, dem["height"])
    p, c = bed.packing, bed.contacts
    d = 2 * float(np.mean(p.radii))
    rows = []
    for w in wins:
        lo, hi = np.asarray(w["lo_m"]), np.asarray(w["hi_m"])
        n = 6
        pr = bed_profiles(p, c, axis=2, bins=n, lo=lo[2], hi=hi[2], groups=4, region_lo=lo, region_hi=hi)
        sv, sh, sf = pr["sigma_v"].mean, pr["sigma_h"].mean, pr["solid_fraction"].mean
        sm = np.maximum((sv + 2 * sh) / 3, 1.0)
        st = C._window_state(p, c, lo, hi)
        Kl = C._law_k(law, sm, 1 - sf)  # (n,3,3)
        K_par = Kl.mean(0)               # parallel (x, y across the layers z)
        K_ser_zz = 1.0 / np.mean(1.0 / Kl[:, 2, 2])
        Kw = np.asarray(w["K"])
        Km = C._law_k(law, float((st["sigma_v_Pa"] + 2 * st["sigma_h_Pa"]) / 3), st["porosity"])[0]
        row = {"depth": float(w["depth_m"]), "sigma_mean_window": float((st["sigma_v_Pa"] + 2 * st["sigma_h_Pa"]) / 3),
               "phi_window": float(st["porosity"]), "sub_sigma_mean": sm.round(0).tolist(), "sub_phi": (1 - sf).round(4).tolist(),
               "sub_ratio_h_v": (sh / sv).round(2).tolist(), "coord": np.round(pr["coordination"].mean, 2).tolist(),
               "bed_K_diag": np.diag(Kw).round(2).tolist(), "law_at_mean_state_diag": np.diag(Km).round(2).tolist(),
               "law_sub_slabs_diag": [round(K_par[0, 0], 2), round(K_par[1, 1], 2), round(K_ser_zz, 2)]}
        rows.append(row)
        print(seed, json.dumps(row))
    out[seed] = rows
json.dump(out, open(f"/work/wt-bed8/benchmarks/results/r8_bed8/surface_window{'_ratio_bed' if sets else ''}.json", "w"), indent=1)
