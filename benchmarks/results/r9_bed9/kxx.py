# the continuum-side reading of the blend per height bin (docs/scenes.md, round 9): PYTHONPATH=$PWD python benchmarks/results/r9_bed9/kxx.py
# (the laws are read from the cache directories named in the final runs' summaries, /tmp/bed9_cache)
import json, numpy as np, warnings
warnings.simplefilter("ignore")
from upscale.laws import load_law, BlendLaw
import glob
R = "benchmarks/results/r9_bed9/final_blend"
for seed in (1, 2, 3):
    s = json.load(open(f"{R}/seed{seed}/summary.json"))
    main = load_law(glob.glob(s["law"]["dir"] + "/law-power-*.json")[0])
    dep = load_law(glob.glob(s["law"]["blend"]["dir"] + "/law-power-*.json")[0])
    b = BlendLaw(dep, main, 450.0, 2000.0)
    h = s["dem"]["profiles_height"]
    sv, sh = np.array(h["sigma_v"]["mean"]), np.array(h["sigma_h"]["mean"])
    phi = 0.41
    sm = (sv + 2 * sh) / 3
    Km = main.K(sh, np.full(sh.shape, phi), clamp="porosity")[:, 0, 0]
    Kb = b.K(sh, np.full(sh.shape, phi), clamp="porosity")[:, 0, 0]
    Kd_mean = dep.K(sm, np.full(sh.shape, phi), clamp="porosity")
    print(seed, "sigma_h", np.round(sh).astype(int))
    print("  w      ", np.round(b.weight(sh), 2))
    print("  blend/main K_xx at sigma_h", np.round(Kb / Km, 3))
    print("  deposit K_xx at sigma_h / main", np.round(dep.K(sh, np.full(sh.shape, phi), clamp="porosity")[:, 0, 0] / Km, 3))
    print("  deposit tr/3 at mean / main K_xx at sigma_h", np.round(np.trace(Kd_mean, axis1=1, axis2=2) / 3 / Km, 3))
    print("  deposit K_xx/(tr/3)", np.round(Kd_mean[:, 0, 0] / (np.trace(Kd_mean, axis1=1, axis2=2) / 3), 3))
