"""The reference bed's acceptance across realisations (issue 13, docs/scenes.md "Across realisations").

For each column seed: ``granetc compare examples/compare.toml --set column.seed=N`` (each seed settles its own
bed and, the sweep's seed following the column's, makes its own law; both cached in ``--cache``), then from the
cached bed and law: the wall-zone model with the film and layer (and the side walls' ratios) of the *other* seeds
(leave one out, next to the two-parameter model with their mean alpha_w), the wall-zone model at several layer
thicknesses, and the side walls as measured against the law at the interior's porosity. Writes one
JSON (``--out``) and prints the docs' 3-seed table (markdown, :func:`table`): heat flow, bins within the spread
(the 2x2 sub-columns' std with its 3 degrees of freedom, and the same spread estimated from the 4x4 split),
what an exact model would score, the profile's chi-square (``dem.profiles.profile_chi2``), windows, the
leave-one-out.

Usage:
    PYTHONPATH=$PWD python benchmarks/bench_compare_seeds.py --cache /tmp/bed_cache --out /tmp/seeds.json
    PYTHONPATH=$PWD python benchmarks/bench_compare_seeds.py --seeds 1 2 3 --layers 0.75 1 1.5 2
    PYTHONPATH=$PWD python benchmarks/bench_compare_seeds.py --set \
        'compare.sweep.packing=[{kind = "random"}, {kind = "random", friction = 2.0}]'   # the round-5 law
    PYTHONPATH=$PWD python benchmarks/bench_compare_seeds.py --set 'compare.law_blend="none"'  # before round 9
"""
from __future__ import annotations

import argparse
import copy
import dataclasses
import json
import logging
import os
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
SCENE = ROOT / "examples" / "compare.toml"


def run_seed(seed: int, cache: Path, out: Path, sets=()) -> dict:
    """One comparison through the CLI (the figures the docs' table reports); ``sets``: more ``--set`` overrides."""
    env = {**os.environ, "GRANETC_CACHE_DIR": str(cache), "PYTHONPATH": str(ROOT)}
    extra = [a for kv in sets for a in ("--set", kv)]
    res = subprocess.run([sys.executable, "-m", "granetc", "compare", str(SCENE), "--out", str(out / f"seed{seed}"),
                          "--set", f"column.seed={seed}", *extra, "--json", "-q"], env=env, capture_output=True,
                         text=True)
    if res.returncode:
        raise SystemExit(f"seed {seed}: granetc compare failed ({res.returncode}): {res.stderr.strip()}")
    return json.loads(res.stdout)


def _stages(seed: int, cache: Path, sets=()):
    from granetc.kinds import compare as C
    from granetc.scene.core import apply_overrides, read_toml, scene_from_mapping

    d = apply_overrides(copy.deepcopy(read_toml(SCENE)), list(sets))
    d["column"]["seed"] = seed
    sc = scene_from_mapping(d, name=f"seed{seed}", base_dir=SCENE.parent)
    bed, info = C._bed(sc, cache, False)
    if not info["cached"]:
        raise SystemExit(f"seed {seed}: its bed is not in {cache}; run the comparison first")
    dem = C._dem_side(sc, bed)
    law = C._law(sc, dem["height"], cache, False)["law"]
    return sc, bed, dem, law


def _near_within(dem, bulk, cont) -> int:
    T = dem["along"]["T"]
    d = np.abs(np.asarray(cont["T_at_bins"]) - T.mean)
    return int(np.sum(d[~bulk] <= T.std[~bulk]))


def leave_one_out(stages: dict) -> dict:
    """Each seed with the mean alpha_film and layer_ratio (and alpha_w), and the side walls' mean ratios, of the
    other seeds."""
    from granetc.kinds import compare as C

    out = {}
    for n, (sc, bed, dem, law) in stages.items():
        others = [m for m in stages if m != n]
        zones, walls = {}, {}
        for side in ("hot", "cold"):
            zs = [stages[m][2]["zones"][side] for m in others]
            zones[side] = dataclasses.replace(dem["zones"][side],
                                              alpha_film=float(np.mean([z.alpha_film for z in zs])),
                                              layer_ratio=float(np.mean([z.layer_ratio for z in zs])))
            walls[side] = dataclasses.replace(dem["walls"][side], alpha_w=float(np.mean(
                [stages[m][2]["walls"][side].alpha_w for m in others])))
        side = dem.get("side")
        if side is not None and all(stages[m][2].get("side") is not None for m in others):
            side = dataclasses.replace(side, **{f"ratio_{e}": float(np.mean([getattr(stages[m][2]["side"], f"ratio_{e}")
                                                                            for m in others])) for e in ("lo", "hi")})
        bulk = C._bulk_bins(sc, bed, dem)
        zc = C._continuum(sc, bed, {**dem, "zones": zones, "side": side}, law, None, "wall_zone", None)
        tc = C._continuum(sc, bed, {**dem, "walls": walls, "side": side}, law, None, "robin", None)
        out[n] = {"wall_zone": {**C._errors(dem, zc, bulk), "near_wall_within": _near_within(dem, bulk, zc)},
                  "two_parameter": {**C._errors(dem, tc, bulk), "near_wall_within": _near_within(dem, bulk, tc)}}
    return out


def side_walls(stages: dict) -> dict:
    """The adiabatic side walls (lateral heating) as the comparison measures them (``dem.profiles.side_wall_zone``,
    each seed's own DEM solve): the interior's and the section's k_x, the layers' ratios, the porosities (up to the
    surface), and the law's k_xx (averaged over the height bins) at the section's and at the interior's bulk
    porosity, at the mean stress (sigma_v + 2 sigma_h)/3 and at the continuum's stress measure (default sigma_h):
    the law against the bed it stands for."""
    from continuum.fields import stress_measure
    from granetc.kinds import compare as C

    out = {}
    for n, (sc, bed, dem, law) in stages.items():
        z = dem.get("side")
        if z is None:
            continue
        h = dem["height"]
        sv, sh = np.maximum(h["sigma_v"].mean, 0.0), np.maximum(h["sigma_h"].mean, 0.0)
        sm = np.maximum(stress_measure(sv, sh, "mean"), 1.0)
        sc_m = np.maximum(stress_measure(sv, sh, sc.compare.continuum_stress_measure), 1.0)
        bulk = C._bulk_bins(sc, bed, dem)
        phi = {"section": float(np.mean(1.0 - np.asarray(dem["along"]["solid_fraction"].mean)[bulk])),
               "interior": float(np.mean(1.0 - np.asarray(dem["along_interior"]["solid_fraction"].mean)[bulk]))}
        law_k = {k: float(np.mean(C._law_k(law, sm, np.full(sm.shape, v))[:, 0, 0])) for k, v in phi.items()}
        law_kc = {k: float(np.mean(C._law_k(law, sc_m, np.full(sm.shape, v))[:, 0, 0])) for k, v in phi.items()}
        out[n] = {**{k: v for k, v in z.to_dict().items() if k not in ("edges",)},
                  "porosity_bulk_bins": phi, "law_k_xx_height_mean": law_k,
                  "law_over_section": law_k["section"] / z.section_k,
                  "law_over_interior": law_k["interior"] / z.interior_k,
                  "continuum_stress_measure": sc.compare.continuum_stress_measure,
                  "law_k_xx_height_mean_continuum": law_kc,
                  "law_over_interior_continuum": law_kc["interior"] / z.interior_k,
                  "law_over_section_continuum": law_kc["section"] / z.section_k}
    return out


def layers(stages: dict, thicknesses) -> dict:
    """The wall-zone model (the seed's own film and layer) at several layer thicknesses (mean diameters)."""
    from dem.profiles import wall_zone
    from granetc.kinds import compare as C

    out = {}
    for n, (sc, bed, dem, law) in stages.items():
        bulk = C._bulk_bins(sc, bed, dem)
        rows = {}
        for t in thicknesses:
            try:
                zones = {s: wall_zone(bed.packing, dem["heat"], side=s, bins=sc.compare.bins,
                                      margin=sc.compare.wall_margin, layer=t) for s in ("hot", "cold")}
            except ValueError as exc:
                rows[str(t)] = {"status": str(exc)}
                continue
            c = C._continuum(sc, bed, {**dem, "zones": zones}, law, None, "wall_zone", None)
            rows[str(t)] = {"status": "ok", **C._errors(dem, c, bulk),
                            "walls": {s: z.to_dict() for s, z in zones.items()}}
        out[n] = rows
    return out


def table(result: dict) -> str:
    """The docs' 3-seed table (markdown): wall-zone / two-parameter model per seed, and the leave-one-out."""
    seeds = list(result["seeds"])
    rows = []

    def row(label, fn):
        vals = []
        for n in seeds:
            try:
                vals.append(fn(result["seeds"][n], n))
            except (KeyError, TypeError):
                vals.append("-")
        rows.append(f"| {label} | " + " | ".join(vals) + " |")

    def pct(x):
        return f"{100 * x:+.2f} %"

    def cnt(f, st):
        return f"{round(f * st['profile_statistics']['bins'])}"

    def chi(c):
        return f"{c['chi2']:.0f} / {c['expected']:.0f} (p {c['p_value']:.2g})"

    row("heat flow error: wall-zone / two-parameter / without α_w", lambda s, n: (
        f"{pct(s['wall_zone']['heat_flow_relative_error'])} / {pct(s['heat_flow_relative_error']['with_alpha_w'])}"
        f" / {pct(s['heat_flow_relative_error']['without_alpha_w'])}"))
    row("bins within the 2x2 spread (3 dof): wall-zone / two-parameter", lambda s, n: (
        f"{cnt(s['wall_zone']['profile_fraction_within_spread'], s)} / "
        f"{cnt(s['profile_fraction_within_spread']['with_alpha_w'], s)}"))
    row("bins within the same spread from the 4x4 split (15 dof): wall-zone / two-parameter", lambda s, n: (
        f"{cnt(s['wall_zone']['profile_fraction_within_spread_fine'], s)} / "
        f"{cnt(s['profile_fraction_within_spread_fine']['with_alpha_w'], s)}"))
    row("an exact model's expected count (2x2 / 4x4 estimate)", lambda s, n: (
        f"{s['profile_statistics']['bins'] * s['profile_statistics']['exact_model_fraction_within_spread']:.1f} / "
        f"{s['profile_statistics']['bins'] * s['profile_statistics']['exact_model_fraction_within_spread_fine']:.1f}"))
    row("chi² / expected (p), all bins: wall-zone", lambda s, n: chi(s["wall_zone"]["profile_chi2"]))
    row("chi² / expected (p), all bins: two-parameter", lambda s, n: chi(s["profile_chi2"]["with_alpha_w"]))
    row("chi² / expected (p), bulk bins: wall-zone", lambda s, n: chi(s["wall_zone"]["profile_chi2_bulk"]))
    row("chi² / expected (p), bulk bins: two-parameter", lambda s, n: chi(s["profile_chi2_bulk"]["with_alpha_w"]))
    row("rms 2x2 spread / the 4x4 estimate", lambda s, n: f"{s['profile_statistics']['spread_ratio_coarse_to_fine']:.2f}")
    row("profile max error (K): wall-zone / two-parameter", lambda s, n: (
        f"{s['wall_zone']['profile_max_error_K']:.3f} / {s['profile_max_error_K']['with_alpha_w']:.3f}"))
    def side(s, model, key):
        sw = s["side_walls"]
        return sw["with"][model][key], sw["without"][model][key]

    row("heat flow error without the side walls' layers: wall-zone / two-parameter", lambda s, n: (
        f"{pct(side(s, 'wall_zone', 'heat_flow_relative_error')[1])} / "
        f"{pct(side(s, 'with_alpha_w', 'heat_flow_relative_error')[1])}"))
    row("bins within the 2x2 spread without the side walls: wall-zone / two-parameter", lambda s, n: (
        f"{cnt(side(s, 'wall_zone', 'profile_fraction_within_spread')[1], s)} / "
        f"{cnt(side(s, 'with_alpha_w', 'profile_fraction_within_spread')[1], s)}"))
    row("chi² (p) without the side walls, wall-zone: all / bulk bins", lambda s, n: (
        f"{chi(side(s, 'wall_zone', 'profile_chi2')[1])}; {chi(side(s, 'wall_zone', 'profile_chi2_bulk')[1])}"))
    row("windows within the spread (of 3)", lambda s, n: f"{round(3 * s['windows_fraction_within_spread'])}")
    row("windows: k / law − 1 (depth, within)", lambda s, n: ", ".join(
        f"{100 * (w['k'] / w['law_k'] - 1):+.1f} % ({1e3 * w['depth_m']:.0f} mm, {'in' if w['within_spread'] else 'out'})"
        for w in s["windows"]))
    row("windows' K_xx / (trace/3): bed / law", lambda s, n: ", ".join(
        f"{3 * w['K'][0][0] / np.trace(w['K']):.2f} / {3 * w['law_K'][0][0] / np.trace(w['law_K']):.2f}"
        for w in s["windows"]))
    row("law: RVEs, porosity band", lambda s, n: (
        f"{s['law_n_rves']}, {s['law_validity']['porosity'][0]:.3f}-{s['law_validity']['porosity'][1]:.3f}"))
    row("law blend (compare.law_blend): deposit RVEs, band", lambda s, n: (
        "none" if not s.get("law_blend") else
        f"{s['law_blend']['n_rves']} deposits, {s['law_blend']['stress_Pa'][0]:g}-{s['law_blend']['stress_Pa'][1]:g} Pa"))
    row("law: RVEs' σ_h/σ_v (the bed's), the continuum's stress", lambda s, n: (
        f"{s['law_stress_ratio']:.2f} ({s['bed_stress_ratio']:.2f}), {s['stress_measure_continuum']}"))
    loo = result.get("leave_one_out") or {}
    if loo:
        def lrow(label, fn):
            rows.append(f"| {label} | " + " | ".join(
                fn(loo[n], result["seeds"][n]["profile_statistics"]["bins"]) if n in loo else "-" for n in seeds)
                + " |")
        lrow("leave one out: heat flow wall-zone / two-parameter", lambda d, nb: (
            f"{pct(d['wall_zone']['heat_flow_relative_error'])} / {pct(d['two_parameter']['heat_flow_relative_error'])}"))
        lrow("leave one out: bins within (2x2 / 4x4 estimate), wall-zone", lambda d, nb: (
            f"{round(nb * d['wall_zone']['profile_fraction_within_spread'])} / "
            f"{round(nb * d['wall_zone']['profile_fraction_within_spread_fine'])}"))
        lrow("leave one out: bins within (2x2 / 4x4 estimate), two-parameter", lambda d, nb: (
            f"{round(nb * d['two_parameter']['profile_fraction_within_spread'])} / "
            f"{round(nb * d['two_parameter']['profile_fraction_within_spread_fine'])}"))
        lrow("leave one out: chi² (p), wall-zone / two-parameter", lambda d, nb: (
            f"{d['wall_zone']['profile_chi2']['chi2']:.0f} ({d['wall_zone']['profile_chi2']['p_value']:.2g}) / "
            f"{d['two_parameter']['profile_chi2']['chi2']:.0f} ({d['two_parameter']['profile_chi2']['p_value']:.2g})"))
    sw = result.get("side_walls") or {}
    if sw:
        def srow(label, fn):
            rows.append(f"| {label} | " + " | ".join(fn(sw[n]) if n in sw else "-" for n in seeds) + " |")
        srow("k_x: interior (> 2 d from the side walls) / section (W/(m K))", lambda d: (
            f"{d['interior_k']:.2f} / {d['section_k']:.2f} ({100 * (d['section_over_interior'] - 1):+.1f} %)"))
        srow("side layers (1 d): ratio lo / hi (deficit D / d)", lambda d: (
            f"{d['ratio_lo']:.3f} / {d['ratio_hi']:.3f} ({d['deficit_lo'] / d['layer_thickness']:.3f} / "
            f"{d['deficit_hi'] / d['layer_thickness']:.3f})"))
        srow("porosity of the bulk bins (to the surface): interior / section", lambda d: (
            f"{d['porosity_bulk_bins']['interior']:.4f} / {d['porosity_bulk_bins']['section']:.4f}"))
        srow("law k_xx at the mean stress: at the interior's porosity / the interior's k_x; at the section's / "
             "the section's", lambda d: (
                 f"{d['law_k_xx_height_mean']['interior']:.2f}: {100 * (d['law_over_interior'] - 1):+.1f} %; "
                 f"{d['law_k_xx_height_mean']['section']:.2f}: {100 * (d['law_over_section'] - 1):+.1f} %"))
        srow("law k_xx at the continuum's stress (σ_h): the same", lambda d: (
            f"{d['law_k_xx_height_mean_continuum']['interior']:.2f}: "
            f"{100 * (d['law_over_interior_continuum'] - 1):+.1f} %; "
            f"{d['law_k_xx_height_mean_continuum']['section']:.2f}: "
            f"{100 * (d['law_over_section_continuum'] - 1):+.1f} %"))
    head = "| | " + " | ".join(f"seed {n}" for n in seeds) + " |\n|---|" + "---|" * len(seeds)
    return f"commit {result['commit']}\n" + head + "\n" + "\n".join(rows)


#: the summary.json keys a seed's record keeps (the table's and the docs' figures)
SUMMARY_KEYS = ("heat_flow_relative_error", "profile_max_error_K", "profile_fraction_within_spread",
                "profile_fraction_within_spread_bulk", "profile_fraction_within_particle_scatter",
                "profile_fraction_within_spread_fine", "profile_chi2", "profile_chi2_bulk", "profile_statistics",
                "windows_fraction_within_spread", "wall_zone", "side_walls")
#: the keys of each window a seed's record keeps
WINDOW_KEYS = ("depth_m", "k", "law_k", "law_k_std", "window_k_std", "within_spread", "K", "law_K", "porosity",
               "law_sigma_Pa", "law_blend_weight")


def seed_record(summary: dict) -> dict:
    """One seed's record in the JSON: the summary's figures, alpha_w, the law's validity and size, the windows."""
    return {**{k: summary[k] for k in SUMMARY_KEYS}, "alpha_w": summary["dem"]["alpha_w"],
            "law_validity": summary["law"]["validity"], "law_n_rves": summary["law"]["n_rves"],
            "law_stress_ratio": summary["law"].get("stress_ratio", 1.0),
            "bed_stress_ratio": summary["law"].get("bed_stress_ratio"),
            "stress_measure_continuum": summary.get("stress_measure_continuum"),
            "law_blend": {k: v for k, v in (summary["law"].get("blend") or {}).items() if k != "branches"} or None,
            "time_s_law": (summary.get("time_s") or {}).get("law"),
            "windows": [{k: w.get(k) for k in WINDOW_KEYS} for w in summary["windows"]]}


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3])
    p.add_argument("--layers", type=float, nargs="+", default=[0.75, 1.0, 1.25, 1.5, 2.0])
    p.add_argument("--cache", type=Path, default=Path(os.environ.get("GRANETC_CACHE_DIR", "/tmp/bed_cache")))
    p.add_argument("--out", type=Path, default=Path("compare_seeds.json"))
    p.add_argument("--runs", type=Path, default=None, help="directory of the comparisons' outputs [next to --out]")
    p.add_argument("--set", dest="sets", action="append", default=[], metavar="KEY=VALUE",
                   help="a scene override for every seed (granetc compare --set), e.g. compare.sweep.packing=[...]")
    a = p.parse_args(argv)
    warnings.simplefilter("ignore")
    logging.disable(logging.WARNING)
    runs_dir = a.runs or a.out.with_suffix("")
    summaries = {n: run_seed(n, a.cache, runs_dir, a.sets) for n in a.seeds}
    stages = {n: _stages(n, a.cache, a.sets) for n in a.seeds}
    result = {"commit": subprocess.run(["git", "rev-parse", "HEAD"], cwd=ROOT, capture_output=True,
                                       text=True).stdout.strip(), "sets": a.sets,
              "seeds": {n: seed_record(summaries[n]) for n in a.seeds},
              "leave_one_out": leave_one_out(stages) if len(a.seeds) > 1 else None,
              "layers": layers(stages, a.layers), "side_walls": side_walls(stages)}
    a.out.write_text(json.dumps(result, indent=1, default=float))
    print(table(result))
    print(f"wrote {a.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
