"""benchmarks/bench_compare_seeds.py and bench_rve_stress_ratio.py: their table, record and summary code on
hand-made results with known figures (the comparisons themselves are tests/granetc/test_compare.py's)."""
import importlib.util
import math
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]


def _module(name):
    spec = importlib.util.spec_from_file_location(name, ROOT / "benchmarks" / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


B = _module("bench_compare_seeds")
R = _module("bench_rve_stress_ratio")


def _chi(c, p=0.5):
    return {"chi2": c, "expected": 23.0769, "p_value": p, "bins": 20, "spread_dof": 15}


def _model(hf, within, chi=20.0):
    return {"heat_flow_relative_error": hf, "profile_fraction_within_spread": within,
            "profile_fraction_within_spread_fine": within, "profile_chi2": _chi(chi), "profile_chi2_bulk": _chi(chi / 2),
            "profile_max_error_K": 0.03}


def _summary(hf):
    two = {"with_alpha_w": hf + 0.001, "without_alpha_w": hf + 0.1}
    K = [[0.9, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.1]]
    return {"heat_flow_relative_error": two, "profile_max_error_K": {"with_alpha_w": 0.1, "without_alpha_w": 0.3},
            "profile_fraction_within_spread": {"with_alpha_w": 0.85, "without_alpha_w": 0.05},
            "profile_fraction_within_spread_bulk": {"with_alpha_w": 1.0, "without_alpha_w": 0.0},
            "profile_fraction_within_particle_scatter": {"with_alpha_w": 1.0, "without_alpha_w": 0.2},
            "profile_fraction_within_spread_fine": {"with_alpha_w": 0.8, "without_alpha_w": 0.05},
            "profile_chi2": {"with_alpha_w": _chi(400.0, 0.0), "without_alpha_w": _chi(900.0, 0.0)},
            "profile_chi2_bulk": {"with_alpha_w": _chi(14.0), "without_alpha_w": _chi(90.0, 0.0)},
            "profile_statistics": {"bins": 20, "exact_model_fraction_within_spread": 0.861,
                                   "exact_model_fraction_within_spread_fine": 0.936,
                                   "spread_ratio_coarse_to_fine": 1.1},
            "windows_fraction_within_spread": 2 / 3,
            "wall_zone": _model(hf, 0.95),
            "side_walls": {"status": "ok", "with": {"with_alpha_w": _model(hf + 0.001, 0.85),
                                                    "wall_zone": _model(hf, 0.95)},
                           "without": {"with_alpha_w": _model(hf - 0.02, 0.8), "wall_zone": _model(hf - 0.019, 0.9)}},
            "dem": {"alpha_w": {"hot": {"alpha_w": 1900.0}, "cold": {"alpha_w": 1800.0}}, "n_particles": 20000},
            "law": {"validity": {"stress": [300.0, 2800.0], "porosity": [0.39, 0.43]}, "n_rves": 24,
                    "stress_ratio": 0.74, "bed_stress_ratio": 0.74},
            "stress_measure_continuum": "mean",
            "windows": [{"depth_m": 0.5, "k": 9.5, "law_k": 9.2, "law_k_std": 0.1, "window_k_std": 0.2,
                         "within_spread": True, "K": K, "law_K": np.eye(3).tolist(), "porosity": 0.4,
                         "law_sigma_Pa": 2500.0, "extra": 1}]}


def test_seed_record_keeps_the_table_figures_and_drops_the_rest():
    rec = B.seed_record(_summary(0.01))
    assert set(rec) == set(B.SUMMARY_KEYS) | {"alpha_w", "law_validity", "law_n_rves", "windows", "law_stress_ratio",
                                              "bed_stress_ratio", "stress_measure_continuum", "law_blend",
                                              "time_s_law"}
    assert rec["law_n_rves"] == 24 and rec["alpha_w"]["hot"]["alpha_w"] == 1900.0
    assert set(rec["windows"][0]) == set(B.WINDOW_KEYS)  # "extra" left out


def test_table_renders_the_recorded_figures():
    seeds = {1: B.seed_record(_summary(0.0123)), 2: B.seed_record(_summary(-0.034))}
    result = {"commit": "abc", "seeds": seeds,
              "leave_one_out": {1: {"wall_zone": _model(0.02, 0.8, 60.0), "two_parameter": _model(0.01, 0.7, 400.0)},
                                2: {"wall_zone": _model(-0.03, 0.75), "two_parameter": _model(-0.04, 0.5)}},
              "side_walls": {n: {"interior_k": 8.4, "section_k": 8.4 * 0.96, "section_over_interior": 0.96,
                                 "ratio_lo": 0.7, "ratio_hi": 0.68, "deficit_lo": 0.3 * 6e-3,
                                 "deficit_hi": 0.32 * 6e-3, "layer_thickness": 6e-3,
                                 "porosity_bulk_bins": {"interior": 0.4, "section": 0.412},
                                 "law_k_xx_height_mean": {"interior": 8.4 * 1.02, "section": 8.1},
                                 "law_over_interior": 1.02, "law_over_section": 8.1 / (8.4 * 0.96),
                                 "law_k_xx_height_mean_continuum": {"interior": 8.4 * 0.99, "section": 7.8},
                                 "law_over_interior_continuum": 0.99,
                                 "law_over_section_continuum": 7.8 / (8.4 * 0.96)} for n in (1, 2)}}
    text = B.table(result)
    lines = text.splitlines()
    assert lines[0] == "commit abc" and lines[1] == "| | seed 1 | seed 2 |"
    rows = {ln.split(" | ")[0].lstrip("| "): ln for ln in lines[3:]}
    assert rows["heat flow error: wall-zone / two-parameter / without α_w"].endswith(
        "| +1.23 % / +1.33 % / +11.23 % | -3.40 % / -3.30 % / +6.60 % |")
    assert rows["bins within the 2x2 spread (3 dof): wall-zone / two-parameter"].endswith("| 19 / 17 | 19 / 17 |")
    assert rows["an exact model's expected count (2x2 / 4x4 estimate)"].endswith("| 17.2 / 18.7 | 17.2 / 18.7 |")
    assert rows["heat flow error without the side walls' layers: wall-zone / two-parameter"].endswith(
        "| -0.67 % / -0.77 % | -5.30 % / -5.40 % |")
    assert rows["windows within the spread (of 3)"].endswith("| 2 | 2 |")
    assert rows["law: RVEs' σ_h/σ_v (the bed's), the continuum's stress"].endswith("| 0.74 (0.74), mean | 0.74 (0.74), mean |")
    assert rows["windows' K_xx / (trace/3): bed / law"].endswith("| 0.90 / 1.00 | 0.90 / 1.00 |")
    assert rows["windows: k / law − 1 (depth, within)"].endswith("| +3.3 % (500 mm, in) | +3.3 % (500 mm, in) |")
    assert rows["law blend (compare.law_blend): deposit RVEs, band"].endswith("| none | none |")
    blended = B.seed_record({**_summary(0.0), "law": {**_summary(0.0)["law"], "blend": {
        "n_rves": 24, "stress_Pa": [450.0, 2000.0], "branches": [{"k_std": [0.1]}]}}})
    assert "branches" not in blended["law_blend"] and blended["windows"][0]["law_blend_weight"] is None
    assert B.table({"commit": "abc", "seeds": {1: blended}}).count("| 24 deposits, 450-2000 Pa |") == 1
    assert rows["leave one out: heat flow wall-zone / two-parameter"].endswith("| +2.00 % / +1.00 % | -3.00 % / -4.00 % |")
    assert rows["leave one out: bins within (2x2 / 4x4 estimate), wall-zone"].endswith("| 16 / 16 | 15 / 15 |")
    assert rows["side layers (1 d): ratio lo / hi (deficit D / d)"].endswith(
        "| 0.700 / 0.680 (0.300 / 0.320) | 0.700 / 0.680 (0.300 / 0.320) |")
    assert rows["k_x: interior (> 2 d from the side walls) / section (W/(m K))"].endswith(
        "| 8.40 / 8.06 (-4.0 %) | 8.40 / 8.06 (-4.0 %) |")
    assert rows["law k_xx at the continuum's stress (σ_h): the same"].endswith(
        "| 8.32: -1.0 %; 7.80: -3.3 % | 8.32: -1.0 %; 7.80: -3.3 % |")
    # a seed without a figure shows "-" in that column, the others are still rendered
    del result["seeds"][2]["side_walls"]["without"]
    assert B.table(result).splitlines()[3:][[r.split(" | ")[0].lstrip("| ") for r in lines[3:]].index(
        "heat flow error without the side walls' layers: wall-zone / two-parameter")].endswith("| - |")


def test_rve_stress_ratio_summary_pairs_the_seeds():
    rows = []
    for seed, (iso, an) in {1: (10.0, 9.5), 2: (9.0, 8.64), 3: (8.0, 8.0)}.items():
        for r, kh in ((1.0, iso), (0.75, an)):
            rows.append({"mean_stress": 2500.0, "friction": None, "seed": seed, "ratio": r, "porosity": 0.4 - 0.001 * r,
                         "K_h": kh, "K_zz": kh * (1.2 if r < 1 else 1.0), "k": kh})
    rows.append({"mean_stress": 2500.0, "friction": None, "seed": 4, "ratio": 1.0, "porosity": 0.4, "K_h": 1.0,
                 "K_zz": 1.0, "k": 1.0})  # unpaired: left out
    (s,) = R.summary(rows, 0.75)
    q = np.array([0.95, 0.96, 1.0])
    assert s["n"] == 3 and math.isclose(s["K_h_ratio"], q.mean(), rel_tol=1e-12)
    assert math.isclose(s["K_h_ratio_se"], q.std(ddof=1) / math.sqrt(3), rel_tol=1e-12)
    assert math.isclose(s["K_zz_over_K_h"], 1.2, rel_tol=1e-12)
    assert s["porosity_iso"] == pytest.approx(0.399) and s["porosity_aniso"] == pytest.approx(0.39925)
