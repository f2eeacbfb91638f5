"""The reference bed's acceptance across realisations (issue 13, docs/scenes.md "Across realisations").

For each column seed: ``granetc compare examples/compare.toml --set column.seed=N`` (each seed settles its own
bed and, the sweep's seed following the column's, makes its own law; both cached in ``--cache``), then from the
cached bed and law: the wall-zone model with the film and layer of the *other* seeds (leave one out, next to the
two-parameter model with their mean alpha_w), and the wall-zone model at several layer thicknesses. Writes one
JSON (``--out``) and prints the tables' figures.

Usage:
    PYTHONPATH=$PWD python benchmarks/bench_compare_seeds.py --cache /tmp/bed_cache --out /tmp/seeds.json
    PYTHONPATH=$PWD python benchmarks/bench_compare_seeds.py --seeds 1 2 3 --layers 0.75 1 1.5 2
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


def run_seed(seed: int, cache: Path, out: Path) -> dict:
    """One comparison through the CLI (the figures the docs' table reports)."""
    env = {**os.environ, "GRANETC_CACHE_DIR": str(cache), "PYTHONPATH": str(ROOT)}
    res = subprocess.run([sys.executable, "-m", "granetc", "compare", str(SCENE), "--out", str(out / f"seed{seed}"),
                          "--set", f"column.seed={seed}", "--json", "-q"], env=env, capture_output=True, text=True,
                         check=True)
    return json.loads(res.stdout)


def _stages(seed: int, cache: Path):
    from granetc.kinds import compare as C
    from granetc.scene.core import read_toml, scene_from_mapping

    d = read_toml(SCENE)
    d = copy.deepcopy(d)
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


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3])
    p.add_argument("--layers", type=float, nargs="+", default=[0.75, 1.0, 1.25, 1.5, 2.0])
    p.add_argument("--cache", type=Path, default=Path(os.environ.get("GRANETC_CACHE_DIR", "/tmp/bed_cache")))
    p.add_argument("--out", type=Path, default=Path("compare_seeds.json"))
    p.add_argument("--runs", type=Path, default=None, help="directory of the comparisons' outputs [next to --out]")
    a = p.parse_args(argv)
    warnings.simplefilter("ignore")
    logging.disable(logging.WARNING)
    runs_dir = a.runs or a.out.with_suffix("")
    summaries = {n: run_seed(n, a.cache, runs_dir) for n in a.seeds}
    stages = {n: _stages(n, a.cache) for n in a.seeds}
    result = {"commit": subprocess.run(["git", "rev-parse", "HEAD"], cwd=ROOT, capture_output=True,
                                       text=True).stdout.strip(),
              "seeds": {n: {k: summaries[n][k] for k in (
                  "heat_flow_relative_error", "profile_max_error_K", "profile_fraction_within_spread",
                  "profile_fraction_within_spread_bulk", "profile_fraction_within_particle_scatter",
                  "windows_fraction_within_spread", "wall_zone")} | {"alpha_w": summaries[n]["dem"]["alpha_w"]}
                  for n in a.seeds},
              "leave_one_out": leave_one_out(stages) if len(a.seeds) > 1 else None,
              "layers": layers(stages, a.layers)}
    a.out.write_text(json.dumps(result, indent=1, default=float))
    for n in a.seeds:
        s = summaries[n]
        wz = s["wall_zone"]
        print(f"seed {n}: heat flow with alpha_w {100 * s['heat_flow_relative_error']['with_alpha_w']:+.2f} %, "
              f"without {100 * s['heat_flow_relative_error']['without_alpha_w']:+.2f} %, bins within "
              f"{s['profile_fraction_within_spread']['with_alpha_w']:.2f} (bulk "
              f"{s['profile_fraction_within_spread_bulk']['with_alpha_w']:.2f}), windows "
              f"{s['windows_fraction_within_spread']:.2f}; wall-zone {wz.get('status')}: "
              f"{100 * wz.get('heat_flow_relative_error', float('nan')):+.2f} %, within "
              f"{wz.get('profile_fraction_within_spread', float('nan')):.2f}")
    print(f"wrote {a.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
