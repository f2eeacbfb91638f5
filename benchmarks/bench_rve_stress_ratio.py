"""Periodic RVEs under the reference bed's stress ratio against isotropic ones (docs/scenes.md, round 7).

The default compare sweep's RVEs (300 spheres of 6 mm, diameter std 0.25, zhang2011 at E = 5 MPa; the material's
friction and friction 2 while compressing) compressed through a rung at 1330/mean of the target to the mean
stress ``--mean`` either isotropically or to (sigma_h, sigma_h, sigma_v) with sigma_h / sigma_v = ``--ratio``
(the bed's measured 0.75): K_h = (K_xx + K_yy)/2, trace(K)/3 and porosity per seed, and the paired ratio
K_h(anisotropic) / K_h(isotropic) over the seeds. Prints one line per RVE and a summary; writes ``--out``.

Usage:
    PYTHONPATH=$PWD python benchmarks/bench_rve_stress_ratio.py --out /tmp/rve_ratio.json
"""
from __future__ import annotations

import argparse
import json
import time

import numpy as np


def run(means, seeds, ratio: float, frictions=(None, 2.0)) -> list[dict]:
    import dem
    import dem.thermal as thermal
    from upscale.point import target_stress

    mat = dem.get_material("zhang2011").replace(youngs_modulus=5.0e6)
    cs = dem.CompressionSettings()
    ts = thermal.ThermalSettings.from_mapping({"bc": "periodic", "directions": "xyz"})
    rows = []
    for mean in means:
        for fr in frictions:
            mech = mat if fr is None else mat.replace(friction=fr)
            for seed in seeds:
                for r in (1.0, ratio):
                    target = np.broadcast_to(target_stress(mean, r), (3,))
                    pk = dem.random_loose(300, 6e-3, diameter_std=0.25, periodic=(True, True, True), seed=seed)
                    t0 = time.process_time()
                    res = dem.compress(pk, (mech,), target * 1330.0 / mean, effects=frozenset({"friction"}),
                                       settings=cs)
                    res = dem.compress(res.packing, (mech,), target, effects=frozenset({"friction"}), settings=cs)
                    etc = thermal.compute_etc(res.packing, res.contacts, (mat,), ts,
                                              effects=frozenset({"contact-conduction"}))
                    K = np.asarray(etc.tensor, float)
                    rows.append({"mean_stress": mean, "friction": fr, "seed": seed, "ratio": r,
                                 "porosity": float(res.porosity), "K_h": float(0.5 * (K[0, 0] + K[1, 1])),
                                 "K_zz": float(K[2, 2]), "k": float(np.trace(K) / 3.0),
                                 "stress": np.diag(res.stress_tensor).tolist(), "cpu_s": time.process_time() - t0})
                    print(json.dumps(rows[-1]), flush=True)
    return rows


def summary(rows: list[dict], ratio: float) -> list[dict]:
    """Per (mean stress, friction): the paired K_h ratio (mean +- its standard error), the trace ratio, K_zz/K_h."""
    out = []
    for mean in dict.fromkeys(r["mean_stress"] for r in rows):
        for fr in dict.fromkeys(r["friction"] for r in rows):
            sel = [r for r in rows if r["mean_stress"] == mean and r["friction"] == fr]
            iso = {r["seed"]: r for r in sel if r["ratio"] == 1.0}
            an = {r["seed"]: r for r in sel if r["ratio"] == ratio}
            seeds = sorted(set(iso) & set(an))
            q = np.array([an[s]["K_h"] / iso[s]["K_h"] for s in seeds])
            out.append({"mean_stress": mean, "friction": fr, "n": len(seeds), "K_h_ratio": float(q.mean()),
                        "K_h_ratio_se": float(q.std(ddof=1) / np.sqrt(q.size)) if q.size > 1 else float("nan"),
                        "trace_ratio": float(np.mean([an[s]["k"] / iso[s]["k"] for s in seeds])),
                        "K_zz_over_K_h": float(np.mean([an[s]["K_zz"] / an[s]["K_h"] for s in seeds])),
                        "porosity_iso": float(np.mean([iso[s]["porosity"] for s in seeds])),
                        "porosity_aniso": float(np.mean([an[s]["porosity"] for s in seeds]))})
    return out


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--mean", type=float, nargs="+", default=[2500.0, 800.0], help="mean stresses (Pa)")
    p.add_argument("--seeds", type=int, nargs="+", default=[11, 12, 13, 14, 15, 16])
    p.add_argument("--ratio", type=float, default=0.75, help="sigma_h / sigma_v (-)")
    p.add_argument("--out", default="rve_stress_ratio.json")
    a = p.parse_args(argv)
    rows = run(a.mean, a.seeds, a.ratio)
    s = summary(rows, a.ratio)
    for r in s:
        print(f"mean {r['mean_stress']:g} Pa, friction {r['friction']}: K_h ratio {r['K_h_ratio']:.3f} +- "
              f"{r['K_h_ratio_se']:.3f} ({r['n']} seeds), trace ratio {r['trace_ratio']:.3f}, K_zz/K_h "
              f"{r['K_zz_over_K_h']:.3f}, porosity {r['porosity_iso']:.4f} / {r['porosity_aniso']:.4f}")
    with open(a.out, "w") as f:
        json.dump({"rows": rows, "summary": s, "ratio": a.ratio}, f, indent=1)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
