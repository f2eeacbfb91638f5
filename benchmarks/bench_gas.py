"""Gas and radiation paths against Zehner–Bauer–Schlünder: k_e vs k_s/k_f, vs gas pressure, radiation at T.

The RVE is the shipped compressed packing (tests/dem/thermal/data/compressed_500.npz: 500 spheres,
d = 4 mm +- 25 %, compressed to 1e5 Pa), border mode, three directions, mean eigenvalue-free k_e (the
mean of k_xx, k_yy, k_zz). ZBS (VDI Heat Atlas D6.3, ``dem.thermal.zbs_conductivity``) at the inner box's
porosity (Monte Carlo), spheres C_f = 1.25, with its flattening phi = 0.0077 and without (point contacts).
The DEM runs are shown with Hertzian contacts plus the gas lens, and with the gas lens alone (the
contacts made negligible: Young's modulus x 1e9 shrinks the contact radius 1000-fold).

Usage:
    PYTHONPATH=$PWD python benchmarks/bench_gas.py [--png docs/img/gas_zbs.png] [--out results.json]
    PYTHONPATH=$PWD python benchmarks/bench_gas.py --timing    # cost of the paths (compute_etc, border, xyz)

Writes the PNG and a JSON of the numbers (benchmarks/results/bench_gas.json by default); the numbers are
measurements, the tests (tests/dem/thermal/test_gas.py, test_radiation.py) assert the tolerances.
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import sys
import time
from pathlib import Path

import numpy as np
from scipy.spatial import cKDTree

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import dem  # noqa: E402
import dem.io  # noqa: E402
from dem.thermal import GasSettings, RadiationSettings, ThermalSettings, compute_etc, zbs_conductivity  # noqa: E402

GAS = {"contact-conduction", "gas-conduction"}


def inner_porosity(pk, t, n=400_000, seed=0):
    lo, hi = pk.box_lo + t, pk.box_hi - t
    p = np.random.default_rng(seed).uniform(lo, hi, (n, 3))
    d, idx = cKDTree(pk.positions).query(p, k=8)
    return 1.0 - float(np.mean(np.any(d < pk.radii[idx], axis=1)))


def k_mean(pk, c, m, st, effects=frozenset({"contact-conduction"}), **ps):
    r = compute_etc(pk, c, m, st, effects=effects, path_settings=ps or None)
    return float(np.mean(list(r.k_e.values())))


def timing() -> int:
    """compute_etc (border, xyz) with contacts, + gas, + gas + radiation: best of 3, ratios in one run."""
    from dem.thermal.testing import random_network

    cases = {"compressed_500": dem.io.load_packing(ROOT / "tests/dem/thermal/data/compressed_500.npz")[:2],
             "stand-in 4000": random_network(4000, jitter=0.15, seed=1)}
    mat = dem.get_material("zhang2011")
    st = ThermalSettings(bc="border", directions="xyz")
    runs = {"contacts": (frozenset({"contact-conduction"}), None),
            "+gas": (frozenset(GAS), {"gas-conduction": GasSettings()}),
            "+gas+radiation": (frozenset(GAS | {"radiation"}),
                               {"gas-conduction": GasSettings(), "radiation": RadiationSettings(temperature=1000.0)})}
    compute_etc(*cases["compressed_500"], mat, st, effects=runs["+gas+radiation"][0],
                path_settings=runs["+gas+radiation"][1])  # JIT cache
    for name, (pk, c) in cases.items():
        base = None
        for label, (eff, ps) in runs.items():
            best = min(((r.timings["total"], r.timings["conductances"], r) for r in
                        (compute_etc(pk, c, mat, st, effects=eff, path_settings=ps) for _ in range(3))),
                       key=lambda t: t[0])
            base = base or best[0]
            print(f"{name:16s} {label:16s} total {best[0]:.3f} s (paths {best[1]:.3f} s) x{best[0] / base:.1f}, "
                  f"{best[2].n_contacts} contacts")
    return 0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--png", default=str(ROOT / "docs" / "img" / "gas_zbs.png"))
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "results" / "bench_gas.json"))
    ap.add_argument("--timing", action="store_true", help="time the paths instead")
    args = ap.parse_args(argv)
    if args.timing:
        return timing()
    pk, c, mats = dem.io.load_packing(ROOT / "tests" / "dem" / "thermal" / "data" / "compressed_500.npz")
    st = ThermalSettings(bc="border", directions="xyz")
    d = 2 * float(pk.radii.mean())
    psi = inner_porosity(pk, 4 * pk.radii.mean())
    gs = GasSettings()
    kf = gs.k_f
    out: dict = {"porosity_inner": psi, "k_f": kf, "jump_length_1bar": gs.jump_length,
                 "mean_free_path_1bar": gs.mean_free_path}
    t0 = time.perf_counter()
    kps = [3, 10, 30, 100, 300, 1000, 3000]
    rows = []
    for kp in kps:
        m = dataclasses.replace(mats[0], conductivity=kp * kf)
        m_hard = dataclasses.replace(m, youngs_modulus=m.youngs_modulus * 1e9)
        rows.append({"k_p": kp,
                     "dem": k_mean(pk, c, m, st, GAS, **{"gas-conduction": gs}) / kf,
                     "dem_gas_only": k_mean(pk, c, m_hard, st, GAS, **{"gas-conduction": gs}) / kf,
                     "dem_vacuum": k_mean(pk, c, m, st) / kf,
                     "zbs": zbs_conductivity(m.conductivity, kf, psi, d, jump_length=gs.jump_length,
                                             flattening=0.0077) / kf,
                     "zbs_point": zbs_conductivity(m.conductivity, kf, psi, d, jump_length=gs.jump_length) / kf})
    out["k_p"] = rows
    m = dataclasses.replace(mats[0], conductivity=1000 * kf)
    ps = 10.0 ** np.arange(0.0, 5.01, 0.25)
    k_vac = k_mean(pk, c, m, st)
    prow = []
    for p in ps:
        g = GasSettings(pressure=float(p))
        prow.append({"pressure": float(p), "jump_length": g.jump_length,
                     "dem": k_mean(pk, c, m, st, GAS, **{"gas-conduction": g}),
                     "zbs": zbs_conductivity(m.conductivity, kf, psi, d, jump_length=g.jump_length, flattening=0.0077)})
    out["pressure"] = {"k_p": 1000, "k_vacuum": k_vac, "rows": prow}
    trow = []
    for T in (300.0, 600.0, 1000.0, 1300.0):
        g = GasSettings(temperature=T)
        mt = dataclasses.replace(mats[0], conductivity=100 * g.k_f)
        rs = RadiationSettings(emissivity=0.9, temperature=T)
        k0 = k_mean(pk, c, mt, st, GAS, **{"gas-conduction": g})
        k1 = k_mean(pk, c, mt, st, GAS | {"radiation"}, **{"gas-conduction": g, "radiation": rs})
        z0 = zbs_conductivity(mt.conductivity, g.k_f, psi, d, jump_length=g.jump_length, flattening=0.0077)
        z1 = zbs_conductivity(mt.conductivity, g.k_f, psi, d, jump_length=g.jump_length, flattening=0.0077,
                              emissivity=0.9, temperature=T)
        trow.append({"temperature": T, "dem_increment": k1 - k0, "zbs_increment": z1 - z0,
                     "ratio": (k1 - k0) / (z1 - z0)})
    out["radiation"] = {"k_p": 100, "emissivity": 0.9, "rows": trow}
    out["seconds"] = time.perf_counter() - t0
    for r in rows:
        print(f"k_p {r['k_p']:>5}: DEM {r['dem']:.3f} (gas only {r['dem_gas_only']:.3f}, vacuum {r['dem_vacuum']:.3f})"
              f"  ZBS {r['zbs']:.3f} (point contacts {r['zbs_point']:.3f})  ratio {r['dem'] / r['zbs']:.3f}")
    for r in prow[::4]:
        print(f"p {r['pressure']:9.3g} Pa: DEM {r['dem']:.4f}  ZBS {r['zbs']:.4f} W/(m K)")
    for r in trow:
        print(f"T {r['temperature']:6.0f} K: radiative increment DEM {r['dem_increment']:.4f}  "
              f"ZBS {r['zbs_increment']:.4f}  ratio {r['ratio']:.3f}")
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    Path(args.out).write_text(json.dumps(out, indent=1))

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 4))
    kp = np.array(kps, float)
    a1.loglog(kp, [r["dem"] for r in rows], "o-", label="DEM: gas lens + Hertz contacts")
    a1.loglog(kp, [r["dem_gas_only"] for r in rows], "s--", label="DEM: gas lens only")
    a1.loglog(kp, [r["dem_vacuum"] for r in rows], "^:", label="DEM: vacuum (contacts)")
    a1.loglog(kp, [r["zbs"] for r in rows], "k-", label="ZBS, phi = 0.0077")
    a1.loglog(kp, [r["zbs_point"] for r in rows], "k--", label="ZBS, point contacts")
    a1.set_xlabel("k_s / k_f")
    a1.set_ylabel("k_e / k_f")
    a1.set_title(f"air, 1 bar, 300 K; porosity {psi:.3f}")
    a1.legend(fontsize=7)
    a2.semilogx(ps, [r["dem"] for r in prow], "o-", label="DEM: gas lens + contacts")
    a2.semilogx(ps, [r["zbs"] for r in prow], "k-", label="ZBS, phi = 0.0077")
    a2.axhline(k_vac, color="0.5", ls=":", label="DEM vacuum")
    a2.set_xlabel("air pressure (Pa)")
    a2.set_ylabel("k_e (W/(m K))")
    a2.set_title("k_s/k_f = 1000: Smoluchowski S-curve")
    a2.legend(fontsize=7)
    fig.tight_layout()
    Path(args.png).parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(args.png, dpi=110)
    print(f"wrote {args.png} and {args.out} ({out['seconds']:.1f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
