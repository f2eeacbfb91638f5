"""Bin-wise misses of test_compare's acceptance over law seeds (and mutated laws), one kernel per process.

usage: PYTHONPATH=<tree> python compare_seeds.py CACHE_DIR OUT.json SEEDS [FACTORS]
The bed is settled once per cache dir (by that tree's kernel); each seed is another law (RVE seed); FACTORS
(e.g. 0.95,1.05) scale the law's K (a mutation: a biased law) on the seeds; "a0.7" scales the DEM side's
alpha_w of both heated walls instead (a wrong wall model), "g0.1" tilts the law's K by (sigma/100 Pa)^0.1 (a wrong
stress exponent)."""
import dataclasses
import json
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(sys.argv[0]).resolve().parents[3] / "tests" / "granetc"))
from granetc.kinds import compare  # noqa: E402
from granetc.scene import run_scene, scene_from_mapping  # noqa: E402
import test_compare as tc  # noqa: E402

cache, out = Path(sys.argv[1]), Path(sys.argv[2])
seeds = [int(s) for s in sys.argv[3].split(",")]
factors = sys.argv[4].split(",") if len(sys.argv) > 4 else []


class Scaled:
    def __init__(self, law, f, tilt=0.0):
        self.law, self.f, self.tilt = law, f, tilt

    def _g(self, stress):
        return self.f * (np.asarray(stress, float) / 100.0) ** self.tilt

    def K(self, stress, *a, **k):
        K = np.asarray(self.law.K(stress, *a, **k), float)
        return self._g(stress).reshape(np.shape(stress) + (1,) * (K.ndim - np.ndim(stress))) * K

    def k(self, stress, *a, **k):
        return self._g(stress) * np.asarray(self.law.k(stress, *a, **k), float)

    def to_dict(self):
        return {**self.law.to_dict(), "scaled": self.f}

    def __getattr__(self, name):
        if name == "law":
            raise AttributeError(name)
        return getattr(self.law, name)


orig, orig_side = compare._law, compare._dem_side
res = []
for m in ["1.0"] + factors:
    f = float(m) if m[0].isdigit() else 1.0
    tilt = float(m[1:]) if m[0] == "g" else 0.0
    aw = float(m[1:]) if m[0] == "a" else 1.0

    def scaled_law(*a, f=f, tilt=tilt, **k):
        d = orig(*a, **k)
        return {**d, "law": Scaled(d["law"], f, tilt)} if (f, tilt) != (1.0, 0.0) else d

    def scaled_side(*a, aw=aw, **k):
        d = orig_side(*a, **k)
        if aw != 1.0:
            d = {**d, "walls": {s: dataclasses.replace(w, alpha_w=w.alpha_w * aw) for s, w in d["walls"].items()}}
        return d
    compare._law, compare._dem_side = scaled_law, scaled_side
    for seed in seeds:
        t0 = time.time()
        sweep = {**tc.TEST_COMPARE["sweep"], "seed": seed}
        s = run_scene(scene_from_mapping(tc._scene(cache, sweep=sweep), name=f"s{seed}"), None, progress=False)
        w = s["with_alpha_w"] if "with_alpha_w" in s else None
        r = {"seed": seed, "mutation": m, "seconds": time.time() - t0,
             "bulk_fraction": s["profile_fraction_within_spread_bulk"]["with_alpha_w"],
             "fraction": s["profile_fraction_within_spread"]["with_alpha_w"],
             "fine_fraction": s["profile_fraction_within_spread_fine"]["with_alpha_w"],
             "heat_flow_error": s["heat_flow_relative_error"]["with_alpha_w"],
             "chi2_bulk": s["profile_chi2_bulk"]["with_alpha_w"], "chi2": s["profile_chi2"]["with_alpha_w"],
             "rms_K": s["profile_rms_error_K"]["with_alpha_w"],
             "max_bulk_K": s["profile_max_error_bulk_K"]["with_alpha_w"],
             "T_cont": s["continuum"]["with_alpha_w"]["T_at_bins_K"],
             "keys": sorted(s)}
        res.append(r)
        print(json.dumps({k: v for k, v in r.items() if k not in ("keys", "T_cont")}), flush=True)
        out.write_text(json.dumps(res, indent=1, default=float))
compare._law, compare._dem_side = orig, orig_side
