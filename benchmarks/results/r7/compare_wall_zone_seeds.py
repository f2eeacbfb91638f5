"""wall-zone vs two-parameter max profile error of the compare test scene for law seeds 2, 3, 4 (and the settling cap
off on this tree, if it has the setting)."""
import sys, tempfile, copy
from pathlib import Path
sys.path.insert(0, str(Path.cwd()))
import tests.granetc.test_compare as tc
from granetc.scene import run_scene, scene_from_mapping
import dem
cache = Path(tempfile.mkdtemp())
variants = [("default", {})]
if "--off" in sys.argv:
    variants.append(("cap off", {"settle_max_time_step_factor": None, "settle_contact_time_step_factor": None}))
for label, comp in variants[1:] if "--only-off" in sys.argv else variants:
    for seed in (2, 3, 4, 5, 6):
        sw = {**tc.TEST_COMPARE["sweep"], "seed": seed}
        if comp:
            sw["compression"] = comp
        d = tc._scene(cache, sweep=sw)
        s = run_scene(scene_from_mapping(d, name=f"s{seed}"), None, progress=False)
        wz = s["wall_zone"]
        print(f"{label} seed {seed}: chi2 wz {wz['profile_chi2']['chi2']:.1f} two {s['profile_chi2']['with_alpha_w']['chi2']:.1f} rms {wz['profile_rms_error_K']:.4f} {s['profile_rms_error_K']['with_alpha_w']:.4f} max {wz['profile_max_error_K']:.4f} K, two-parameter (alpha_w) "
              f"{s['profile_max_error_K']['with_alpha_w']:.4f} K, heat flow alpha_w {s['heat_flow_relative_error']['with_alpha_w']:+.4f}, "
              f"wall-zone {wz['heat_flow_relative_error']:+.4f}, near-wall within {wz['profile_fraction_within_spread_near_wall']:.2f} vs "
              f"{wz['profile_fraction_within_spread_near_wall_two_parameter']:.2f}", flush=True)
