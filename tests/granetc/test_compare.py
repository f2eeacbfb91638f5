"""kind = "compare" on a small reference bed: summary keys, acceptance, determinism, caching, bad input.

One small column (TEST_COLUMN) is settled once per module into a cache directory; the runs below reuse it,
and one run without the cache (a fresh bed and law in a temporary directory) checks that the cache changes
nothing.
"""
from __future__ import annotations

import copy
import dataclasses
import json

import numpy as np
import pytest

pytest.importorskip("dolfinx")

import dem.column  # noqa: E402
import upscale.sweep  # noqa: E402
from granetc.cli import main  # noqa: E402
from granetc.kinds import compare  # noqa: E402
from granetc.scene import run_scene, scene_from_mapping  # noqa: E402

pytestmark = pytest.mark.dolfinx

D = 6e-3
#: a small column: 7 mean diameters wide, ~14 high
TEST_COLUMN = {"n": 800, "diameter": D, "width": 7 * D, "seed": 2}
#: a soft test material (E = 5 MPa, the settle modulus: no restore stage), so the bed settles and the RVEs
#: compress in seconds; the comparison does not care which material it is, as long as both sides use it
TEST_MATERIAL = {"preset": "zhang2011", "youngs_modulus": 5.0e6}
#: the side walls' layers off: a 7-diameter column has no interior to measure them against (its bands within
#: wall_margin = 1.5 d of each side wall leave 4 d, whose k across y scatters 2.7-7.5 W/(m K) slab to slab; there
#: the law at the interior's porosity is 7 % below the interior's k and the heat flow with alpha_w -5.4 %, against
#: +1.0 % without the layers; the reference bed, 15 d wide: law / interior 0.99-1.01, docs/scenes.md);
#: test_side_walls_on_the_test_bed runs them
TEST_COMPARE = {"bins": 10, "height_bins": 6, "groups": 4, "wall_margin": 1.5, "windows": 2, "window_size": 4.5,
                "mesh_cells": 40, "mesh_cells_height": 8, "workers": 1, "side_wall_layer": 0.0,
                "sweep": {"n_particles": 200, "replicates": 2}}


def _scene(cache_dir, **compare_changes):
    data = {"kind": "compare", "effects": ["friction", "contact-conduction", "wall-conduction"],
            "material": dict(TEST_MATERIAL), "column": dict(TEST_COLUMN),
            "compare": {**copy.deepcopy(TEST_COMPARE), "cache_dir": str(cache_dir), **compare_changes},
            "output": {"png": True, "vtu": False}}
    return data


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """The same scene three times: fresh (fills the cache), again (all from the cache), and without the cache."""
    cache = tmp_path_factory.mktemp("cache")
    out = tmp_path_factory.mktemp("out")
    first = run_scene(scene_from_mapping(_scene(cache), name="first"), out / "first", progress=False)
    calls = {"settle": 0, "rve": 0}
    settle, point = dem.column.settle_column, upscale.sweep.POINT_FUNCTIONS["dem"]
    mp = pytest.MonkeyPatch()

    def counting_settle(*a, **k):
        calls["settle"] += 1
        return settle(*a, **k)

    def counting_point(task, on_record, skip):
        calls["rve"] += 1
        return point(task, on_record, skip)
    mp.setattr(dem.column, "settle_column", counting_settle)
    mp.setitem(upscale.sweep.POINT_FUNCTIONS, "dem", counting_point)
    try:
        second = run_scene(scene_from_mapping(_scene(cache), name="second"), out / "second", progress=False)
        again_calls = dict(calls)
        fresh = run_scene(scene_from_mapping(_scene(cache, cache=False), name="fresh"), None, progress=False)
    finally:
        mp.undo()
    return {"first": first, "second": second, "fresh": fresh, "calls_second": again_calls, "calls": calls,
            "out": out, "cache": cache}


def test_summary_keys_and_files(runs):
    s = runs["first"]
    for key in ("heat_flow_relative_error", "profile_max_error_K", "profile_fraction_within_spread",
                "profile_fraction_within_spread_bulk", "profile_max_error_bulk_K"):
        assert set(s[key]) == {"with_alpha_w", "without_alpha_w"}, key
        assert all(np.isfinite(v) for v in s[key].values()), key
    for key in ("dem_only", "law", "multiscale_per_bed", "dem_heat", "dem_profiles", "windows",
                "continuum_with_alpha_w", "continuum_without_alpha_w"):
        assert s["time_s"][key] > 0, key
    assert s["dem"]["n_particles"] == TEST_COLUMN["n"] and s["dem"]["converged"]
    assert s["dem"]["alpha_w"]["hot"]["alpha_w"] > 0 and s["dem"]["alpha_w"]["cold"]["alpha_w"] > 0
    assert len(s["windows"]) == 2 and all(w["k"] > 0 and w["law_k"] > 0 for w in s["windows"])
    # the continuum sampled at the bins' particle centres, and (reported beside) at their mean coordinate
    assert set(s["profile_at_mean_x"]) == {"with_alpha_w", "without_alpha_w"}
    for c in s["continuum"].values():
        assert np.max(np.abs(np.subtract(c["T_at_bins_K"], c["T_at_bin_x_K"]))) < 0.05
    assert s["window_estimator"] == "in-situ" and all(w["estimator"] == "in-situ" for w in s["windows"])
    # "within": |k - k_law| <= 2 sqrt(s_law^2 + s_window^2), s_window at least s_law sqrt(n_rve / n_window) (and
    # the scatter of the tiling windows where three or more fit: not in this 7-diameter column)
    for w in s["windows"]:
        assert w["window_k_std_rve_scaled"] == pytest.approx(w["law_k_std"] * (200 / w["n_spheres"]) ** 0.5,
                                                             rel=1e-12)
        assert len(w["tiles"]) == 1 and w["window_k_std_tiles"] is None
        assert w["window_k_std"] == w["window_k_std_rve_scaled"]
        bound = 2.0 * np.hypot(w["law_k_std"], w["window_k_std"])
        assert w["within_spread"] == bool(abs(w["k"] - w["law_k"]) <= bound)
        assert 0 <= w["asymmetry"] < 0.5
    assert s["windows_fraction_within_spread"] == np.mean([w["within_spread"] for w in s["windows"]])
    assert s["windows_fraction_within_spread_rve_scaled"] == np.mean([w["within_spread_rve_scaled"]
                                                                      for w in s["windows"]])
    assert {"profiles.png", "windows.png", "summary.json"} <= set(s["files"])
    for f in ("profiles.png", "windows.png"):
        assert (runs["out"] / "first" / f).stat().st_size > 1000
    # the law covers the bed's measured stress range
    lo, hi = s["law"]["stress_range_Pa"]
    sv = np.array(s["dem"]["profiles_height"]["sigma_v"]["mean"])
    assert lo < hi and hi == pytest.approx(float(np.max(sv)), rel=0.5)


def test_acceptance_on_the_test_bed(runs, monkeypatch):
    """Issue 13's acceptance, with alpha_w: the heat flow within 5 % and the bulk profile consistent with the DEM
    bins; and both criteria fail for a wrong law or a wrong wall model (mutations).

    The heat flow is judged over three realisations of the law (RVE seeds 2, 3, 4; the bed is the same, from
    the cache): one law from 2 x 200-sphere replicates is a random draw (its k scatters by several %), and
    single draws fall on both sides of 5 % (measured, heat-flow error with alpha_w for seeds 2 / 3 / 4: fixed
    time step +4.2 / +5.8 / +6.3 %, the adaptive default +5.6 / +3.0 / +5.5 %; round 9, fecf7ca's kernel
    -4.4 / +1.0 / -2.3 %, the FMA kernel +0.0 / +2.8 / +1.0 %).

    The bulk profile (issue 12, round 9): it was "each of the 6 bulk bins within the DEM spread (the std of the
    bin over 4 sub-columns), for every law seed". For an exact model a bin is within with probability
    P(|t_3| <= 2) = 0.861 (``dem.profiles.exact_model_fraction_within_spread``: the bin mean's error is the
    spread / 2, the spread itself has 3 degrees of freedom), so all 6 are within with 0.861^6 = 0.41 (bins
    taken independent): a false-failure rate near 60 % per bed realisation, and any round-off change re-draws
    the bed. Measured over law seeds 2-9 (benchmarks/results/r9_fma9/compare_seeds_*.json): fecf7ca's bed,
    0 of 48 bin tests outside; the same bed settled by the FMA kernel, 3 of 48 (seeds 3, 7, 9: one bin
    each), so the old test failed there on seed 3 for no physical reason. The criterion now is the
    chi-square of the bulk bins against the standard errors of the bin means from the 16-sub-column spread
    (``profile_chi2_bulk``: each term F(1, 15) for an exact model), p >= 0.01 for every law seed: a
    false-failure rate of about 1 % per bed (somewhat more: neighbouring bins are correlated, which the
    independent-bin null ignores). Measured p, seeds 2-9: 0.70-0.79 on fecf7ca's bed, 0.51-0.75 on the FMA
    kernel's. Mutations that must fail, run below on the same bed (measured on both beds, seeds 2-4): the law's
    K times 0.9 or 1.1 fails on the heat flow (mean -10.5 / +6.5 % on fecf7ca's bed, -7.7 / +10.0 % on the FMA
    kernel's); the DEM side's alpha_w of both heated walls halved fails on the profile (chi2 77-127 for 6 bins,
    p < 1e-4 on every seed and bed; doubled: p <= 0.003). A uniformly scaled law hardly moves the bulk profile
    (p 0.29-0.75 at 0.9 and 1.1): the heat flow is what sees it; a 5 % law error is within the 5 % heat-flow
    tolerance (the continuum's own error here is -2 to +3 %); alpha_w times 0.7 fails on both beds (smallest p
    of the three seeds 0.005 / 0.0009), times 1.5 on neither (0.041 / 0.011; the old criterion caught that one
    too, at its ~60 % false-failure rate). Never loosened: the 5 % and the spread are the physics tolerances;
    only the statistic that judges "within the spread" changed."""
    seeds = (2, 3, 4)

    class ScaledLaw:  # a law whose K is off by a constant factor (mutation)
        def __init__(self, law, factor):
            self.law, self.factor = law, factor

        def K(self, *a, **k):
            return self.factor * np.asarray(self.law.K(*a, **k), float)

        def k(self, *a, **k):
            return self.factor * np.asarray(self.law.k(*a, **k), float)

        def to_dict(self):
            return {**self.law.to_dict(), "mutation_factor": self.factor}

        def __getattr__(self, name):
            if name == "law":
                raise AttributeError(name)
            return getattr(self.law, name)

    def summaries(law_factor=1.0, alpha_factor=1.0, seeds=seeds):
        out = [runs["first"]] if (law_factor, alpha_factor) == (1.0, 1.0) else []
        with monkeypatch.context() as mp:
            law, side = compare._law, compare._dem_side
            if law_factor != 1.0:
                mp.setattr(compare, "_law", lambda *a, **k: {**(d := law(*a, **k)),
                                                              "law": ScaledLaw(d["law"], law_factor)})
            if alpha_factor != 1.0:
                mp.setattr(compare, "_dem_side", lambda *a, **k: {**(d := side(*a, **k)), "walls": {
                    w: dataclasses.replace(c, alpha_w=c.alpha_w * alpha_factor) for w, c in d["walls"].items()}})
            for seed in seeds[len(out):]:
                sweep = {**TEST_COMPARE["sweep"], "seed": seed}
                o = run_scene(scene_from_mapping(_scene(runs["cache"], sweep=sweep), name=f"seed{seed}"), None,
                              progress=False)
                assert o["dem"]["bed_cache"]["cached"]  # the same bed, another law
                out.append(o)
        return out

    def heat_flow_ok(ss):
        errors = [s["heat_flow_relative_error"]["with_alpha_w"] for s in ss]
        return abs(float(np.mean(errors))) < 0.05, errors

    def profile_ok(ss):
        p = [s["profile_chi2_bulk"]["with_alpha_w"]["p_value"] for s in ss]
        return min(p) >= 0.01, p

    ss = summaries()
    assert ss[0]["profile_chi2_bulk"]["with_alpha_w"]["bins"] == 6 and ss[0]["profile_chi2_bulk"]["with_alpha_w"][
        "spread_dof"] == 15
    ok, errors = heat_flow_ok(ss)
    assert ok, errors
    ok, p = profile_ok(ss)
    assert ok, p
    # the mutations: a law 10 % off fails on the heat flow, a wall model with half the alpha_w on the profile
    for factor in (0.9, 1.1):
        ok, errors = heat_flow_ok(summaries(law_factor=factor))
        assert not ok, (factor, errors)
    ok, p = profile_ok(summaries(alpha_factor=0.5, seeds=(2,)))
    assert not ok, p
    s = runs["first"]
    # the near-wall layers, which the two-parameter model lumps into alpha_w, may miss the spread (measured: 1 of
    # 10 bins on Debian 12, 3 of 10 with Debian 13's Numba and NumPy round-off: the first at the hot wall and the
    # last two at the cold wall, as on the reference bed; docs/scenes.md)
    assert s["profile_fraction_within_spread"]["with_alpha_w"] >= 0.7
    # alpha_w matters: without it the wall jump is missing and the heat flow is too large
    assert s["heat_flow_relative_error"]["without_alpha_w"] > s["heat_flow_relative_error"]["with_alpha_w"]
    assert s["profile_max_error_K"]["without_alpha_w"] > s["profile_max_error_K"]["with_alpha_w"]


def test_wall_zone_model_on_the_test_bed(runs):
    """The wall-zone model (film + a one-diameter layer measured from the bed, the law's bulk): its own summary
    block, the two-parameter keys unchanged beside it; its measured parameters obey the identity with alpha_w;
    it represents the near-wall bins at least as well as the two-parameter model, and keeps the bulk."""
    s = runs["first"]
    wz = s["wall_zone"]
    assert wz["status"] == "ok" and wz["layer_thickness_diameters"] == 1.0
    assert s["time_s"]["continuum_wall_zone"] > 0
    d = 2.0 * np.mean(dem.column.ColumnBed.load(s["dem"]["bed_cache"]["file"]).packing.radii)
    for side in ("hot", "cold"):
        w = wz["walls"][side]
        assert w["layer_thickness"] == pytest.approx(d, rel=1e-12)
        assert 0.3 * d < w["first_distance"] < d and w["alpha_film"] > 0 and 0.2 < w["layer_ratio"] < 2.0
        assert w["alpha_w"] == s["dem"]["alpha_w"][side]["alpha_w"]
        jump = s["dem"]["alpha_w"][side]["wall_jump"] * (1.0 if side == "hot" else -1.0)
        r_excess = np.sign(jump) / w["alpha_w"]
        assert r_excess == pytest.approx(1 / w["alpha_film"] + w["layer_thickness"] / w["layer_k"]
                                         - w["layer_thickness"] / w["bulk_k"], rel=1e-9)
    for key in ("heat_flow_relative_error", "profile_max_error_K", "profile_rms_error_K",
                "profile_fraction_within_spread", "profile_fraction_within_spread_bulk",
                "profile_fraction_within_particle_scatter", "profile_fraction_within_spread_near_wall"):
        assert np.isfinite(wz[key]), key
    assert abs(wz["heat_flow_relative_error"]) < 0.1
    # the bulk by the acceptance's chi-square (all 6 bins within the 4-sub-column spread fails ~60 % of the bed
    # realisations for an exact model: test_acceptance_on_the_test_bed; it failed on the FMA kernel's bed, 5 of 6)
    assert wz["profile_chi2_bulk"]["p_value"] >= 0.01, wz["profile_chi2_bulk"]
    near, near_two = (wz[f"profile_fraction_within_spread_near_wall{k}"] for k in ("", "_two_parameter"))
    assert near >= near_two
    # over the whole profile, weighted by the bins' spreads (the max error, one bin, was a coin toss: it held on 1
    # of 3 law seeds; chi2 and rms held on law seeds 2-6 under round 6's and round 7's compression defaults,
    # chi2 at 0.34-0.56 of the two-parameter model's: benchmarks/results/r7/compare_wall_zone_seeds.log)
    assert wz["profile_chi2"]["chi2"] < s["profile_chi2"]["with_alpha_w"]["chi2"]
    assert wz["profile_rms_error_K"] < s["profile_rms_error_K"]["with_alpha_w"]
    off = run_scene(scene_from_mapping(_scene(runs["cache"], wall_layer=0.0), name="off"), None, progress=False)
    assert off["wall_zone"]["status"].startswith("off") and "continuum_wall_zone" not in off["time_s"]
    assert _errors(off) == _errors(s)


def test_wall_zone_with_the_bulk_as_its_layer_is_the_two_parameter_model(runs):
    """The wall-zone continuum with layer_ratio = 1 and alpha_film = alpha_w is the two-parameter continuum: the
    same heat flow and bin temperatures to round-off."""
    scene = scene_from_mapping(_scene(runs["cache"]), name="same")
    bed, info = compare._bed(scene, runs["cache"], False)
    assert info["cached"]
    side = compare._dem_side(scene, bed)
    law = compare._law(scene, side["height"], runs["cache"], False)["law"]
    two = compare._continuum(scene, bed, side, law, None, "robin", None)
    zones = {k: dataclasses.replace(z, alpha_film=side["walls"][k].alpha_w, layer_ratio=1.0)
             for k, z in side["zones"].items()}
    zone = compare._continuum(scene, bed, {**side, "zones": zones}, law, None, "wall_zone", None)
    for k in ("hot", "cold"):
        assert zone["heat_flow_W"][k] == pytest.approx(two["heat_flow_W"][k], rel=1e-10)
    np.testing.assert_allclose(zone["T_at_bins"], two["T_at_bins"], rtol=0, atol=1e-9)
    # and the measured layer is not the bulk: the model differs from the two-parameter one
    measured = compare._continuum(scene, bed, side, law, None, "wall_zone", None)
    assert np.max(np.abs(np.subtract(measured["T_at_bins"], two["T_at_bins"]))) > 1e-3


@pytest.mark.parametrize("cells", [40, 48, 45])
def test_layer_steps_keep_the_series_resistance_on_any_mesh(cells):
    """The cells a layer cuts get their series equivalent: a bar with Robin films at both ends, layers of m_1, m_2
    at the walls and the bulk k carries the flux of the series circuit, and T at every node is exact, on meshes
    whose nodes miss the layers' edges (40, 48 cells) or meet them (45)."""
    from continuum import BedConfig, solve_steady

    L, k, h1, h2 = 0.09, 8.0, 3300.0, 3100.0
    layers = [(0.0, 0.006, 0.77), (0.084, L, 0.8)]
    steps = compare._layer_steps(0.0, L, cells, layers)
    dx = np.diff(steps["edges"])
    r_layers = 0.006 / 0.77 + 0.006 / 0.8 + (L - 0.012)
    assert float(np.sum(dx / np.asarray(steps["values"]))) == pytest.approx(r_layers, rel=1e-12)
    cfg = BedConfig.from_mapping({
        "geometry": {"kind": "interval", "lower": [0.0], "upper": [L], "cells": [cells]},
        "material": {"law": {"form": "constant", "k": k}}, "stress": {"kind": "uniform", "value": 0.0},
        "porosity": {"kind": "uniform", "value": 0.4}, "k_multiplier": {"coordinate": "x", **steps},
        "bc": [{"tag": "xmin", "kind": "robin", "h": h1, "ambient": 283.0},
               {"tag": "xmax", "kind": "robin", "h": h2, "ambient": 273.0}],
        "output": {"xdmf": False, "plots": False, "summary": False}})
    res = solve_steady(cfg, write=False)
    q = 10.0 / (1 / h1 + r_layers / k + 1 / h2)
    assert res.summary["heat_flow_W"]["xmax"] == pytest.approx(q, rel=1e-9)
    x = res.temperature.function_space.tabulate_dof_coordinates()[:, 0]

    def resistance_to(xx):  # int_0^x dx / (m k)
        r = np.minimum(xx, 0.006) / 0.77 + np.clip(xx - 0.006, 0.0, L - 0.012) + np.clip(xx - 0.084, 0.0, None) / 0.8
        return r / k
    exact = 283.0 - q / h1 - q * resistance_to(x)
    np.testing.assert_allclose(np.asarray(res.temperature.x.array)[: x.size], exact, rtol=0, atol=1e-9)


def test_second_run_remakes_neither_bed_nor_law(runs):
    assert runs["calls_second"] == {"settle": 0, "rve": 0}
    assert runs["second"]["dem"]["bed_cache"]["cached"] and runs["second"]["law"]["cached"]
    assert not runs["first"]["dem"]["bed_cache"]["cached"] and not runs["first"]["law"]["cached"]
    # the law's cost is the one recorded when it was made, not the load time
    assert runs["second"]["time_s"]["law"] == runs["first"]["time_s"]["law"]


def _errors(s):
    return {k: s[k] for k in ("heat_flow_relative_error", "profile_max_error_K", "profile_fraction_within_spread")}


def test_same_seeds_same_errors_with_and_without_the_cache(runs):
    assert runs["calls"]["settle"] == 1 and runs["calls"]["rve"] > 0  # the uncached run made both afresh
    assert _errors(runs["first"]) == _errors(runs["second"]) == _errors(runs["fresh"])
    assert runs["first"]["law"]["key"] == runs["fresh"]["law"]["key"]


def test_janssen_stress_field(runs, tmp_path):
    s = run_scene(scene_from_mapping(_scene(runs["cache"], stress="janssen", window_estimator="border"), name="j"),
                  None, progress=False)
    assert s["stress_field"] == "janssen" and 0.2 < s["janssen"]["K"] < 2.0
    # the windows cut out and solved on their own (border regions): the same windows, another estimator
    assert s["window_estimator"] == "border" and [w["estimator"] for w in s["windows"]] == ["border"] * 2
    assert [w["n_spheres"] for w in s["windows"]] == [w["n_spheres"] for w in runs["first"]["windows"]]
    assert 0 <= s["janssen"]["wall_friction"] <= TEST_COLUMN.get("wall_friction", 0.3) * 1.5
    assert abs(s["heat_flow_relative_error"]["with_alpha_w"]) < 0.1
    assert s["law"]["cached"] and s["dem"]["bed_cache"]["cached"]


def _toml_value(v):
    if isinstance(v, dict):
        return "{" + ", ".join(f"{k} = {_toml_value(x)}" for k, x in v.items()) + "}"
    if isinstance(v, list):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    return json.dumps(v)


def _toml(data, prefix=""):
    """A small TOML writer for the scenes here: scalars and lists first, then sub-tables."""
    lines = [f"{k} = {_toml_value(v)}" for k, v in data.items() if not isinstance(v, dict)]
    for k, v in data.items():
        if isinstance(v, dict) and v:
            lines += ["", f"[{prefix}{k}]", _toml(v, f"{prefix}{k}.")]
    return "\n".join(lines)


def test_deposit_law_is_fitted_on_the_slabs(runs):
    """packing = [{kind = "deposit"}]: the law is fitted on the slabs' measured stress, the windows' spread is
    scaled by the spheres the deposits' K is measured on (the slab's, not n_particles), and the continuum
    extrapolates the power law below the deposits' lowest slab stress (their overburden) instead of clipping."""
    sweep = {**TEST_COMPARE["sweep"], "packing": [{"kind": "deposit", "width": 5.0, "slab": 2.0}]}
    s = run_scene(scene_from_mapping(_scene(runs["cache"], sweep=sweep), name="dep"), None, progress=False)
    law = s["law"]
    assert law["packing"] == ["deposit"] and law["stress_variable"] == "measured"
    assert 20 < law["n_measured_spheres"] < 200  # the slabs' spheres, fewer than the deposits'
    for w in s["windows"]:
        assert w["window_k_std_rve_scaled"] == pytest.approx(
            w["law_k_std"] * (law["n_measured_spheres"] / w["n_spheres"]) ** 0.5, rel=1e-12)
    lo = law["validity"]["stress"][0]
    sv = np.array(s["dem"]["profiles_height"]["sigma_v"]["mean"])
    assert sv.min() < lo  # the bed's top is shallower than any slab
    # extrapolated k = C sigma^m below the validity, not held at the lowest slab's value
    k_lo = float(min(b["k_mean"][0] for b in law["branches"]))
    assert min(s["continuum"]["with_alpha_w"]["k_range"]) < 0.9 * k_lo
    assert s["heat_flow_relative_error"]["with_alpha_w"] < s["heat_flow_relative_error"]["without_alpha_w"]
    # the same law projected onto transverse isotropy about z (no new RVEs: the sweep is the same): K_xx = K_yy
    # = their mean, K_zz kept, no off-diagonal terms; the windows' k = trace/3 is unchanged
    t = run_scene(scene_from_mapping(_scene(runs["cache"], sweep=sweep, law_symmetry="transverse"), name="depT"),
                  None, progress=False)
    assert t["law"]["cached"] and t["law"]["symmetry"] == "transverse" and t["law"]["key"] == law["key"]
    for w, wt in zip(s["windows"], t["windows"]):
        K, KT = np.asarray(w["law_K"]), np.asarray(wt["law_K"])
        assert KT[0, 0] == KT[1, 1] == pytest.approx(0.5 * (K[0, 0] + K[1, 1]), rel=1e-12)
        assert KT[2, 2] == K[2, 2] and np.all(KT[~np.eye(3, dtype=bool)] == 0.0)
        assert wt["law_k"] == pytest.approx(w["law_k"], rel=1e-12)


def test_deposit_blend_on_the_test_bed(runs):
    """law_blend = "deposit": the sweep's law (the default run's, from the cache: the same key) and the deposit
    law (the deposit-only run's sweep, the same key) blended in log sigma: each window's law k and spread are
    the two runs' blended with the law's weight at the window's stress; time_s.law is both laws' cost."""
    sweep = {**TEST_COMPARE["sweep"], "packing": [{"kind": "deposit", "width": 5.0, "slab": 2.0}]}
    dep = run_scene(scene_from_mapping(_scene(runs["cache"], sweep=sweep), name="dep"), None, progress=False)
    first = runs["first"]
    sig = sorted(w["law_sigma_Pa"] for w in first["windows"])
    band = [0.9 * sig[0], 1.1 * sig[-1]]  # every window inside the band: 0 < w < 1
    s = run_scene(scene_from_mapping(_scene(runs["cache"], law_blend="deposit", law_blend_stress=band,
                                            blend_sweep={"packing": sweep["packing"]}), name="blend"),
                  None, progress=False)
    law, blend = s["law"], s["law"]["blend"]
    assert law["key"] == first["law"]["key"] and law["cached"]
    assert blend["key"] == dep["law"]["key"] and blend["cached"] and blend["stress_Pa"] == band
    assert blend["packing"] == ["deposit"] and blend["stress_variable"] == "measured"
    assert s["time_s"]["law"] == pytest.approx(first["time_s"]["law"] + dep["time_s"]["law"], rel=1e-12)
    lo, hi = np.log(band)
    for w, wm, wd in zip(s["windows"], first["windows"], dep["windows"]):
        t = (np.log(w["law_sigma_Pa"]) - lo) / (hi - lo)
        wt = t * t * (3 - 2 * t)
        assert 0 < wt < 1 and w["law_blend_weight"] == pytest.approx(wt, rel=1e-12)
        assert w["law_k"] == pytest.approx((1 - wt) * wd["law_k"] + wt * wm["law_k"], rel=1e-12)
        assert w["law_k_std"] == pytest.approx((1 - wt) * wd["law_k_std"] + wt * wm["law_k_std"], rel=1e-12)
        assert w["window_k_std_rve_scaled"] == pytest.approx(
            (1 - wt) * wd["window_k_std_rve_scaled"] + wt * wm["window_k_std_rve_scaled"], rel=1e-12)
    # the continuum's k lies between the two laws' wherever it is read
    kr, km, kd = (np.asarray(x["continuum"]["with_alpha_w"]["k_range"]) for x in (s, first, dep))
    assert min(km[0], kd[0]) - 1e-9 <= kr[0] and kr[1] <= max(km[1], kd[1]) + 1e-9


def test_transverse_law_is_the_rotation_average_about_z():
    """TransverseLaw: the mean of R K R^T over rotations R about z (here 360 of them) for any tensor."""
    from upscale.laws import ConstantLaw

    K = np.array([[2.0, 0.3, -0.4], [0.3, 3.0, 0.5], [-0.4, 0.5, 5.0]])
    law = compare.TransverseLaw(ConstantLaw(K))
    got = law.K(np.array([100.0, 1e3]), np.array([0.4, 0.4]))
    a = np.linspace(0.0, 2 * np.pi, 360, endpoint=False)
    c, s_ = np.cos(a), np.sin(a)
    R = np.zeros((a.size, 3, 3))
    R[:, 0, 0], R[:, 0, 1], R[:, 1, 0], R[:, 1, 1], R[:, 2, 2] = c, -s_, s_, c, 1.0
    mean = np.einsum("rij,jk,rlk->il", R, K, R) / a.size
    np.testing.assert_allclose(got, np.broadcast_to(mean, (2, 3, 3)), rtol=0, atol=1e-12)
    np.testing.assert_allclose(law.k(np.array([1.0]), np.array([0.4])), np.trace(K) / 3, rtol=1e-12)
    assert law.validity == ConstantLaw(K).validity and law.to_dict()["form"] == "constant"


def test_cli_door(runs, tmp_path, capsys):
    """granetc compare FILE --cache-dir DIR gives what granetc run gives (from the same cache)."""
    d = _scene(runs["cache"])
    d["compare"].pop("cache_dir")
    p = tmp_path / "c.toml"
    p.write_text(_toml(d) + "\n")
    argv = ["compare", str(p), "--cache-dir", str(runs["cache"]), "--out", str(tmp_path / "o"), "--json", "-q"]
    assert main(argv) == 0, capsys.readouterr().err
    s = json.loads(capsys.readouterr().out)
    assert s["law"]["cached"] and s["dem"]["bed_cache"]["cached"]
    assert _errors(s) == _errors(runs["first"])
    assert main(["compare", str(p), "--set", "compare.heating=\"up\""]) == 2
    assert "[compare].heating must be one of" in capsys.readouterr().err


@pytest.mark.parametrize("change, msg", [
    ({"compare": {"heating": "sideways"}}, r"\[compare\].heating must be one of"),
    ({"compare": {"heating": "vertical"}}, r"needs a lid: set \[column\].surcharge > 0"),
    ({"compare": {"stress": "measured"}}, r"\[compare\].stress must be one of"),
    ({"compare": {"bins": 2}}, r"\[compare\].bins must be an integer >= 4"),
    ({"compare": {"hot_temperature": 270.0}}, "must exceed cold_temperature"),
    ({"compare": {"law_form": "spline"}}, r"\[compare\].law_form must be one of"),
    ({"compare": {"window_estimator": "cubes"}}, r"\[compare\].window_estimator must be one of"),
    ({"compare": {"sweep": {"n_particle": 100}}}, "did you mean 'n_particles'"),
    ({"compare": {"sweep": 3}}, r"\[compare\].sweep must be a table"),
    ({"compare": {"slabs": 8}}, r"unknown key"),
    ({"compare": {"workers": 0}}, r"\[compare\].workers must be an integer >= 1"),
    ({"compare": {"wall_layer": 2.0}}, r"\[compare\].wall_layer must be a number of mean diameters in \[0, "),
    ({"compare": {"wall_layer": -1.0}}, r"\[compare\].wall_layer must be"),
    ({"compare": {"law_symmetry": "cubic"}}, r"\[compare\].law_symmetry must be one of"),
    ({"compare": {"side_wall_layer": 2.0}}, r"\[compare\].side_wall_layer must be a number of mean diameters in \[0, "),
    ({"compare": {"side_wall_layer": True}}, r"\[compare\].side_wall_layer must be"),
    # the 7 d test column: 4 d of interior after wall_margin = 1.5 d at each side wall (the least: 6 d)
    ({"compare": {"side_wall_layer": 1.0}}, r"side_wall_layer = 1 needs an interior .* 7 mean diameters wide, 4 d "
                                            r"after wall_margin = 1.5 d .* less than 6 d; set \[compare\]"
                                            r".side_wall_layer = 0 or widen \[column\].width"),
    ({"compare": {"law_porosity": "median"}}, r"\[compare\].law_porosity must be one of"),
    ({"compare": {"law_stress_ratio": "measured"}}, r"\[compare\].law_stress_ratio must be \"bed\" .* or a number"),
    ({"compare": {"law_stress_ratio": 0.0}}, r"\[compare\].law_stress_ratio must be a finite number > 0"),
    ({"compare": {"law_stress_ratio": [0.7]}}, r"\[compare\].law_stress_ratio must be a number or a string"),
    ({"compare": {"law_stress_ratio": 0.7, "sweep": {"stress_ratio": 0.7}}},
     r"law_stress_ratio sets the sweep's stress_ratio: remove \[compare.sweep\].stress_ratio"),
    ({"compare": {"sweep": {"stress_ratio": -1.0}}}, r"stress_ratio must be a finite number > 0"),
    ({"compare": {"porosity_field": "x"}}, r"\[compare\].porosity_field must be one of"),
    ({"compare": {"stress_measure": "axis"}}, r"\[compare\].stress_measure must be one of"),
    ({"compare": {"spread_groups": 4}}, r"\[compare\].spread_groups must be an integer above groups \(4\)"),
    ({"column": {"n": 1}}, "column n must be"),
    ({"column": {"widht": 0.05}}, "widht"),
    ({"thermal": {"bc": "walls"}}, r"\[thermal\].bc is set by the comparison"),
    ({"packing": {"n": 10}}, r"\[packing\] is not read by kind = .compare.: the DEM bed is the settled column"),
    ({"effects": ["friction", "contact-conduction"]}, "needs effect 'wall-conduction'"),
])
def test_bad_compare_input_is_a_one_line_error(tmp_path, change, msg):
    data = _scene(tmp_path)
    for k, v in change.items():
        if isinstance(v, dict) and isinstance(data.get(k), dict):
            data[k] = {**data[k], **v}
        else:
            data[k] = v
    with pytest.raises(ValueError, match=msg) as exc:
        scene_from_mapping(data)
    assert "\n" not in str(exc.value)


def test_spread_statistics_are_the_documented_figures(runs):
    """profile_fraction_within_spread_fine and profile_chi2 recomputed from the summary's own arrays; the
    existing keys keep their meaning (the 2x2 spread, dem.profiles_heat_axis.T.std)."""
    from dem.profiles import exact_model_fraction_within_spread

    s = runs["first"]
    st = s["profile_statistics"]
    assert (st["groups"], st["spread_groups"]) == (4, 16)
    assert st["exact_model_fraction_within_spread"] == pytest.approx(exact_model_fraction_within_spread(4))
    T = s["dem"]["profiles_heat_axis"]["T"]
    mean, std = np.asarray(T["mean"], float), np.asarray(T["std"], float)
    fine = np.asarray(st["spread_fine_K"], float)  # the 2x2-scale spread from the 4x4 split
    assert np.all(np.isfinite(fine)) and np.all(fine > 0)
    for label in ("with_alpha_w", "without_alpha_w"):
        diff = np.asarray(s["continuum"][label]["T_at_bins_K"], float) - mean
        assert s["profile_fraction_within_spread"][label] == pytest.approx(np.mean(np.abs(diff) <= std))
        assert s["profile_fraction_within_spread_fine"][label] == pytest.approx(np.mean(np.abs(diff) <= fine))
        c = s["profile_chi2"][label]
        # se of a bin's mean = the 4x4 std / 4 = the 2x2-scale spread / 2
        assert c["chi2"] == pytest.approx(np.sum((diff / (fine / 2.0)) ** 2), rel=1e-9)
        assert c["bins"] == len(mean) and c["spread_dof"] == 15 and 0.0 <= c["p_value"] <= 1.0
        assert s["profile_chi2_bulk"][label]["bins"] < c["bins"]
    wz = s["wall_zone"]
    assert wz["profile_chi2"]["chi2"] < s["profile_chi2"]["with_alpha_w"]["chi2"]  # the first layers fitted


def test_side_walls_need_an_interior(tmp_path):
    """The narrow-column check: the least interior across y is accepted, a hair less is not; vertical heating and
    side_wall_layer = 0 take none."""
    least = compare.MIN_SIDE_INTERIOR_DIAMETERS
    margin = 0.5 * (7.0 - least)  # the 7 d column
    s = scene_from_mapping(_scene(tmp_path, side_wall_layer=margin, wall_margin=margin, wall_layer=margin))
    assert s.compare.side_wall_layer == margin
    with pytest.raises(ValueError, match="needs an interior"):
        scene_from_mapping(_scene(tmp_path, side_wall_layer=margin, wall_margin=margin * 1.001, wall_layer=margin))
    data = _scene(tmp_path, side_wall_layer=1.0, heating="vertical")
    data["column"]["surcharge"] = 500.0
    assert scene_from_mapping(data).compare.side_wall_layer == 1.0


def test_side_walls_on_the_test_bed(runs, monkeypatch):
    """The side walls' layers (side_wall_layer = 1 d): the summary's block with the measured ratios, the models with
    and without them; the layers' multiplier across y conducts what the measured bands do: at the same porosity the
    continuum's heat flow with them is the section's mean multiplier, 1 - (2 delta - delta r_lo - delta r_hi) / W,
    times the one without (exact: T is 1-D along x, the layers conduct in parallel). The 7 d column is narrower
    than the least interior of the scene check (MIN_SIDE_INTERIOR_DIAMETERS): lowered here to test the mechanism."""
    monkeypatch.setattr(compare, "MIN_SIDE_INTERIOR_DIAMETERS", 3.0)
    scene = scene_from_mapping(_scene(runs["cache"], side_wall_layer=1.0), name="side")
    bed, info = compare._bed(scene, runs["cache"], False)
    assert info["cached"]
    side = compare._dem_side(scene, bed)
    z = side["side"]
    assert z is not None and z.axis == 1
    d = 2.0 * float(np.mean(bed.packing.radii))
    assert z.layer_thickness == pytest.approx(d, rel=1e-12)
    assert 0.0 < z.ratio_lo < 1.0 and 0.0 < z.ratio_hi < 1.0 and z.section_k < z.interior_k
    assert z.porosity_interior < z.porosity_section  # the side walls' loose layers
    law = compare._law(scene, side["height"], runs["cache"], False)["law"]
    same_phi = {**side, "along_interior": side["along"]}
    on = compare._continuum(scene, bed, same_phi, law, None, "dirichlet", None)
    off = compare._continuum(scene, bed, same_phi, law, None, "dirichlet", None, side_walls=False)
    W = float(bed.packing.lengths[1])
    factor = 1.0 - z.layer_thickness * (2.0 - z.ratio_lo - z.ratio_hi) / W
    assert on["heat_flow_W"]["hot"] == pytest.approx(factor * off["heat_flow_W"]["hot"], rel=1e-9)
    np.testing.assert_allclose(on["T_at_bins"], off["T_at_bins"], rtol=0, atol=1e-9)
    s = run_scene(scene, None, progress=False)
    sw = s["side_walls"]
    assert sw["status"] == "ok" and sw["measured"]["ratio_lo"] == pytest.approx(z.ratio_lo, rel=1e-12)
    assert set(sw["with"]) == set(sw["without"]) == {"with_alpha_w", "wall_zone"}
    assert sw["with"]["wall_zone"]["heat_flow_relative_error"] == s["wall_zone"]["heat_flow_relative_error"]
    assert sw["without"]["wall_zone"]["heat_flow_relative_error"] == pytest.approx(
        runs["first"]["wall_zone"]["heat_flow_relative_error"], rel=1e-9)  # = the scene with side_wall_layer = 0
    assert sw["porosity_interior_bulk_bins"] < sw["porosity_section_bulk_bins"]
    assert runs["first"]["side_walls"]["status"].startswith("off")


def test_bed_stress_ratio_is_the_sum_ratio_of_the_height_bins():
    from types import SimpleNamespace as P

    h = {"sigma_v": P(mean=np.array([np.nan, 100.0, 1000.0, 3000.0, 0.0])),
         "sigma_h": P(mean=np.array([50.0, 90.0, 700.0, 2200.0, 10.0]))}
    assert compare.bed_stress_ratio(h) == round(2990.0 / 4100.0, 2) == 0.73
    c = compare.CompareSpec(law_stress_ratio="bed")
    assert compare.law_stress_ratio(c, h) == 0.73 and c.continuum_stress_measure == "mean"
    assert compare.law_stress_ratio(compare.CompareSpec(law_stress_ratio=2), h) == 2.0
    iso = compare.CompareSpec()
    assert iso.law_stress_ratio == 1.0 and iso.continuum_stress_measure == "horizontal"
    assert compare.CompareSpec(law_stress_ratio=0.7, stress_measure="vertical").continuum_stress_measure == "vertical"


def test_law_at_the_beds_stress_ratio_on_the_test_bed(runs):
    """law_stress_ratio = "bed": the sweep's RVEs under the bed's measured sigma_h / sigma_v (a sweep of its own,
    cached apart), their law's tensor anisotropic (K_xx = K_yy below K_zz, as the bed's windows), read at the mean
    stress; the isotropic default (1) is the scene of before, to the bit."""
    s = run_scene(scene_from_mapping(_scene(runs["cache"], law_stress_ratio="bed"), name="ratio"), None,
                  progress=False)
    law = s["law"]
    assert law["stress_ratio"] == law["bed_stress_ratio"] == round(law["bed_stress_ratio"], 2)
    assert 0.3 < law["stress_ratio"] < 1.0 and law["stress_ratio_setting"] == "bed"
    assert s["stress_measure_continuum"] == "mean" and law["key"] != runs["first"]["law"]["key"]
    assert runs["first"]["law"]["stress_ratio"] == 1.0 and runs["first"]["stress_measure_continuum"] == "horizontal"
    scene = scene_from_mapping(_scene(runs["cache"], law_stress_ratio="bed"), name="ratio")
    bed, _ = compare._bed(scene, runs["cache"], False)
    side = compare._dem_side(scene, bed)
    info = compare._law(scene, side["height"], runs["cache"], False)
    assert info["info"]["cached"] and info["spec"].stress_ratio == law["stress_ratio"]
    K = compare._law_k(info["law"], 1000.0, 0.40)[0]
    assert K[0, 0] < K[2, 2] and K[1, 1] < K[2, 2]
    iso = compare._law(scene_from_mapping(_scene(runs["cache"]), name="iso"), side["height"], runs["cache"], False)
    Ki = compare._law_k(iso["law"], 1000.0, 0.40)[0]
    # the RVEs under sigma_h < sigma_v conduct less across than along z, relative to the isotropic ones
    assert K[0, 0] / K[2, 2] < Ki[0, 0] / Ki[2, 2]
    one = run_scene(scene_from_mapping(_scene(runs["cache"], law_stress_ratio=1.0), name="one"), None, progress=False)
    assert _errors(one) == _errors(runs["first"])


def test_default_is_the_reference_bed_and_the_cache_dir(monkeypatch, tmp_path):
    s = scene_from_mapping({"kind": "compare", "effects": ["friction", "contact-conduction", "wall-conduction"]})
    assert s.column == dem.column.ColumnSpec() and s.column.n == 20_000
    assert s.compare.heating == "lateral" and s.compare.axis == 0
    monkeypatch.setenv("GRANETC_CACHE_DIR", str(tmp_path))
    assert compare.default_cache_dir() == tmp_path
    monkeypatch.delenv("GRANETC_CACHE_DIR")
    assert str(compare.default_cache_dir()).endswith(".cache/granetc")


def test_janssen_fit_recovers_the_ratio():
    from continuum.fields import janssen_stress

    depth = np.linspace(0.0, 0.3, 12)
    kw = {"bulk_density": 1600.0, "gravity": 9.81, "hydraulic_radius": 0.0225, "surcharge": 500.0}
    sv, sh = janssen_stress(depth, lateral_ratio=0.55, wall_friction=0.3, **kw)
    K, mu = compare.fit_janssen(depth, sv, sh, **kw)
    assert K == pytest.approx(0.55, rel=1e-12) and mu == pytest.approx(0.3, rel=1e-4)


def test_particle_scatter_is_the_scatter_about_the_profile():
    """A linear field gives no scatter (the gradient across a bin is not scatter); +-e about it gives e."""
    rng = np.random.default_rng(3)
    x = rng.uniform(0.0, 0.09, 20000)
    t = 283.0 - 100.0 * x
    c, xm, mean = compare.slab_average(x, t, 0.0, 0.09, 20)
    assert np.nanmax(compare.particle_scatter(x, t, 0.0, 0.09, mean, xm)) < 1e-10
    e = 0.05 * np.where(np.arange(x.size) % 2 == 0, 1.0, -1.0)
    c, xm, mean = compare.slab_average(x, t + e, 0.0, 0.09, 20)
    s = compare.particle_scatter(x, t + e, 0.0, 0.09, mean, xm)
    np.testing.assert_allclose(s, 0.05, rtol=0.01)


@pytest.mark.parametrize("cells", [1, 5, 12, 15])
def test_parallel_steps_keep_the_section_conductance_on_any_mesh(cells):
    """The side layers' steps across y: each cell the mean of the multiplier over it, so the section's conductance
    (the cells' widths times their values) is the layers' exactly, whether the cells meet the layers' edges or not."""
    lo, hi, d = 0.0, 0.09, 0.006
    st = compare._parallel_steps(lo, hi, cells, [(lo, lo + d, 0.7), (hi - d, hi, 0.6)])
    e, v = np.asarray(st["edges"]), np.asarray(st["values"])
    assert st["kind"] == "steps" and e.size == cells + 1 and e[0] == lo and e[-1] == hi
    exact = (hi - lo) - d * (1 - 0.7) - d * (1 - 0.6)
    assert float(np.sum(np.diff(e) * v)) == pytest.approx(exact, rel=1e-12)
    if cells == 15:  # edges on the layers' edges: the layers' own values
        assert v[0] == pytest.approx(0.7) and v[-1] == pytest.approx(0.6)
        np.testing.assert_allclose(v[1:-1], 1.0, rtol=0, atol=1e-12)
