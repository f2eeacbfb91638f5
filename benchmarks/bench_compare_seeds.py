"""The reference bed's acceptance across realisations (issue 13, docs/scenes.md "Across realisations").

For each column seed: ``granetc compare examples/compare.toml --set column.seed=N`` (each seed settles its own
bed and, the sweep's seed following the column's, makes its own law; both cached in ``--cache``), then from the
cached bed and law: the wall-zone model with the film and layer of the *other* seeds (leave one out, next to the
two-parameter model with their mean alpha_w), and the wall-zone model at several layer thicknesses. Writes one
JSON (``--out``) and prints the docs' 3-seed table (markdown, :func:`table`): heat flow, bins within the spread
(the 2x2 sub-columns' std with its 3 degrees of freedom, and the same spread estimated from the 4x4 split),
what an exact model would score, the profile's chi-square (``dem.profiles.profile_chi2``), windows, the
leave-one-out.

Usage:
    PYTHONPATH=$PWD python benchmarks/bench_compare_seeds.py --cache /tmp/bed_cache --out /tmp/seeds.json
    PYTHONPATH=$PWD python benchmarks/bench_compare_seeds.py --seeds 1 2 3 --layers 0.75 1 1.5 2
    PYTHONPATH=$PWD python benchmarks/bench_compare_seeds.py --set \
        'compare.sweep.packing=[{kind = "random"}, {kind = "random", friction = 2.0}]'   # the round-5 law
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
    """Each seed with the mean alpha_film and layer_ratio (and alpha_w) of the other seeds."""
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
        bulk = C._bulk_bins(sc, bed, dem)
        zc = C._continuum(sc, bed, {**dem, "zones": zones}, law, None, "wall_zone", None)
        tc = C._continuum(sc, bed, {**dem, "walls": walls}, law, None, "robin", None)
        out[n] = {"wall_zone": {**C._errors(dem, zc, bulk), "near_wall_within": _near_within(dem, bulk, zc)},
                  "two_parameter": {**C._errors(dem, tc, bulk), "near_wall_within": _near_within(dem, bulk, tc)}}
    return out


def side_walls(stages: dict, margin: float = 2.0, slabs: int = 30) -> dict:
    """The adiabatic side walls' share of the bed's conductance along the heat axis (lateral heating).

    From each seed's own DEM solve: the flux along x of ``slabs`` slabs across y (the heat along the branch
    segments cut by each slab, ``dem.profiles.window_average``, over x within 2.5 d of neither heated wall and z
    up to the surface) over the bulk gradient of ``wall_coefficient``: k_x(y). Returns the section's mean k_x,
    the interior's (slabs farther than ``margin`` diameters from both side walls), their ratio, the porosity of
    the section and of the interior, and the law's k_xx at the bins' porosity averaged over the height bins
    (the stress profile the continuum takes): the continuum carries neither the side walls nor the interior."""
    from dem.effects import validate_effects
    from dem.profiles import _thermal_settings, sphere_slab_volumes, window_average
    from dem.thermal.assembly import assemble_network
    from dem.thermal.boundary import BOUNDARY_MODES
    from dem.thermal.conductance import as_materials
    from dem.thermal.etc import _path_settings
    from dem.thermal.paths import PathContext
    from granetc.kinds import compare as C

    out = {}
    for n, (sc, bed, dem, law) in stages.items():
        cmp = sc.compare
        if cmp.axis != 0:
            continue
        p, c = bed.packing, bed.contacts
        d = 2.0 * float(np.mean(p.radii))
        H = float(bed.surface_height)
        eff = sc.effects & C.THERMAL_EFFECTS
        st = _thermal_settings(sc.thermal, "walls", directions="x", delta_t=cmp.delta_t,
                               t0=0.5 * (cmp.hot_temperature + cmp.cold_temperature))
        full = set(validate_effects(eff)) | BOUNDARY_MODES["walls"].implied_effects
        tn = assemble_network(PathContext(p, c, as_materials(sc.material), frozenset(full), st,
                                          path_settings=_path_settings(sc.path_settings, full)))
        T = dem["heat"].temperatures
        ok = (tn.i < p.n) & (tn.j < p.n)
        ii, jj = tn.i[ok], tn.j[ok]
        tq = np.where(np.isfinite(T), T, 0.0)
        qe = np.where(np.isfinite(T[ii]) & np.isfinite(T[jj]), tn.h[ok] * (tq[ii] - tq[jj]), 0.0)
        g = float(dem["walls"]["hot"].bulk_gradient)
        x0, x1 = float(p.box_lo[0]) + 2.5 * d, float(p.box_hi[0]) - 2.5 * d
        y_lo, Ly = float(p.box_lo[1]), float(p.box_hi[1] - p.box_lo[1])
        ye = y_lo + np.linspace(0.0, Ly, slabs + 1)
        k = np.array([-window_average(p.positions, T, ii, tn.branch[ok], qe, [x0, a, p.box_lo[2]],
                                      [x1, b, p.box_lo[2] + H])[0][0] / g for a, b in zip(ye[:-1], ye[1:])])
        X = p.positions
        m = (X[:, 0] > x0) & (X[:, 0] < x1) & (X[:, 2] < p.box_lo[2] + H)
        phi = 1.0 - sphere_slab_volumes(X[m, 1], p.radii[m], ye).sum(0) / ((x1 - x0) * H * np.diff(ye))
        inner = (ye[:-1] - y_lo >= margin * d) & (y_lo + Ly - ye[1:] >= margin * d)
        h = dem["height"]
        sm = np.maximum((h["sigma_v"].mean + 2.0 * h["sigma_h"].mean) / 3.0, 1.0)
        bulk = C._bulk_bins(sc, bed, dem)
        phi_bins = 1.0 - np.asarray(dem["along"]["solid_fraction"].mean, float)
        law_k = float(np.mean(C._law_k(law, sm, np.full(sm.shape, float(np.mean(phi_bins[bulk]))))[:, 0, 0]))
        out[n] = {"k_section": float(k.mean()), "k_interior": float(k[inner].mean()),
                  "section_over_interior": float(k.mean() / k[inner].mean()),
                  "dem_bulk_k": float(dem["walls"]["hot"].bulk_k),
                  "porosity_section": float(phi.mean()), "porosity_interior": float(phi[inner].mean()),
                  "porosity_bulk_bins": float(np.mean(phi_bins[bulk])),
                  "law_k_xx_height_mean": law_k, "law_over_section": law_k / float(k.mean()),
                  "law_over_interior": law_k / float(k[inner].mean()), "k_x_of_y": k.tolist()}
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
    row("windows within the spread (of 3)", lambda s, n: f"{round(3 * s['windows_fraction_within_spread'])}")
    row("law: RVEs, porosity band", lambda s, n: (
        f"{s['law_n_rves']}, {s['law_validity']['porosity'][0]:.3f}-{s['law_validity']['porosity'][1]:.3f}"))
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
            f"{d['k_interior']:.2f} / {d['k_section']:.2f} ({100 * (d['section_over_interior'] - 1):+.1f} %)"))
        srow("porosity: interior / section / bulk bins (to the box top)", lambda d: (
            f"{d['porosity_interior']:.3f} / {d['porosity_section']:.3f} / {d['porosity_bulk_bins']:.3f}"))
        srow("law k_xx (height mean at the bulk bins' porosity) / section, / interior", lambda d: (
            f"{d['law_k_xx_height_mean']:.2f}: {100 * (d['law_over_section'] - 1):+.1f} %, "
            f"{100 * (d['law_over_interior'] - 1):+.1f} %"))
    head = "| | " + " | ".join(f"seed {n}" for n in seeds) + " |\n|---|" + "---|" * len(seeds)
    return f"commit {result['commit']}\n" + head + "\n" + "\n".join(rows)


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
              "seeds": {n: {k: summaries[n][k] for k in (
                  "heat_flow_relative_error", "profile_max_error_K", "profile_fraction_within_spread",
                  "profile_fraction_within_spread_bulk", "profile_fraction_within_particle_scatter",
                  "profile_fraction_within_spread_fine", "profile_chi2", "profile_chi2_bulk", "profile_statistics",
                  "windows_fraction_within_spread", "wall_zone")} | {"alpha_w": summaries[n]["dem"]["alpha_w"],
                                                                     "law_validity": summaries[n]["law"]["validity"],
                                                                     "law_n_rves": summaries[n]["law"]["n_rves"],
                                                                     "windows": [{k: w[k] for k in (
                                                                         "depth_m", "k", "law_k", "law_k_std",
                                                                         "window_k_std", "within_spread")}
                                                                         for w in summaries[n]["windows"]]}
                  for n in a.seeds},
              "leave_one_out": leave_one_out(stages) if len(a.seeds) > 1 else None,
              "layers": layers(stages, a.layers), "side_walls": side_walls(stages)}
    a.out.write_text(json.dumps(result, indent=1, default=float))
    print(table(result))
    print(f"wrote {a.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
