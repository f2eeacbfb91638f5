"""The DEM reference bed of issue 13: settle a column, time its stages, profile it, fit Janssen.

Settles ``ColumnSpec(n=N)`` (default 20,000 glass spheres of zhang2011, d = 6 mm, width 15 d, wall friction
0.3, settled at 5 MPa then restored to 68.9 GPa), saves it (``--out``, a ColumnBed .npz), prints and writes
JSON (benchmarks/results/bench_column_n<N>.json) with the per-stage seconds, the load (``uptime``) and the
profiles, and draws docs/img/column_profiles.png: sigma_v, sigma_h, solid fraction and coordination against
height with their spread (std over 4 sub-columns), and the Janssen curve fitted to sigma_v:

    sigma_v(z') = s_inf + (q - s_inf) exp(-z'/l),  s_inf = rho_b g w / (4 mu_w K),  l = w / (4 mu_w K)

(z' the depth below the surface, w the side of the square cross-section, q the surcharge, rho_b the measured
bulk density rho_s phi). The fit gives mu_w K; with the spec's wall friction that is K_J, printed next to the
measured sigma_h / sigma_v, and the wall friction the measured ratio implies (mu_w K / K_measured).

Usage: python benchmarks/bench_column.py [--n N] [--settle-modulus E|none] [--reload-gravity F] [--threads T]
       [--load BED.npz (profile a saved bed, no settling)]
"""
from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import dem  # noqa: E402
from dem.column import ColumnBed, ColumnSpec, settle_column  # noqa: E402
from dem.profiles import bed_profiles  # noqa: E402

MAT = dem.get_material("zhang2011")


def janssen(depth, lam, rho_b, g, w, q):
    s_inf = rho_b * g * w / (4.0 * lam)
    return s_inf + (q - s_inf) * np.exp(-4.0 * lam * depth / w)


def fit_janssen(prof, bed: ColumnBed, g: float = 9.81) -> dict:
    """Fit mu_w K to the sigma_v bins (all but the top bin, which is cut by the surface)."""
    from scipy.optimize import curve_fit

    h = bed.surface_height
    w = float(bed.packing.lengths[0])
    phi = prof["solid_fraction"].mean
    inner = slice(0, len(phi) - 1)
    rho_b = MAT.density * float(np.mean(phi[inner]))
    depth = h - prof["sigma_v"].centres
    sv = prof["sigma_v"].mean
    q = float(bed.spec.surcharge)
    sel = np.zeros(len(sv), bool)
    sel[inner] = True
    sel &= np.isfinite(sv) & (prof["sigma_v"].count > 0)
    popt, pcov = curve_fit(lambda d, lam: janssen(d, lam, rho_b, g, w, q), depth[sel], sv[sel], p0=[0.1],
                           bounds=(1e-6, 10.0))
    lam = float(popt[0])
    ratio = prof["sigma_h"].mean[sel] / sv[sel]
    k_meas = float(np.nanmean(ratio))
    mu = float(bed.spec.wall_friction)
    return {"mu_w_K": lam, "mu_w_K_std": float(np.sqrt(pcov[0, 0])), "K_J": lam / mu if mu > 0 else None,
            "K_measured_mean": k_meas, "K_measured_bins": ratio.tolist(), "wall_friction_spec": mu,
            "wall_friction_implied": lam / k_meas, "rho_bulk": rho_b, "width": w, "surface_height": h,
            "hydrostatic_bottom_Pa": rho_b * g * h + q, "janssen_bottom_Pa": float(janssen(h, lam, rho_b, g, w, q)),
            "rms_residual_Pa": float(np.sqrt(np.mean((janssen(depth[sel], lam, rho_b, g, w, q) - sv[sel]) ** 2)))}


def heat_figures(bed: ColumnBed, bins: int) -> dict:
    """A heated side wall (x-lo 310 K, x-hi 290 K): heat flow, effective k_x, alpha_w of both walls, and the ETC
    tensor of windows (the cross-section less 1 d at the walls, 5 d tall) at 1/4, 1/2 and 3/4 of the height, by the
    in-situ estimator (one solve of the whole bed; "seconds" of a window is that solve's share)."""
    from dem.profiles import bed_heat, in_situ_windows, wall_coefficient

    t0 = time.perf_counter()
    heat = bed_heat(bed, MAT, axis=0, hot_temperature=310.0, cold_temperature=290.0)
    t_heat = time.perf_counter() - t0
    L = bed.packing.lengths
    area = float(L[1] * L[2])
    out = {"seconds_heat": t_heat, "heat_flow_W": heat.heat_flow_W,
           "k_eff_x": heat.heat_flow_W["hot"] * float(L[0]) / (area * 20.0),
           "wall": {s: wall_coefficient(bed.packing, heat, side=s, bins=bins).to_dict() for s in ("hot", "cold")},
           "windows": []}
    d = bed.spec.diameter
    h = bed.surface_height
    boxes = []
    for frac in (0.25, 0.5, 0.75):
        zc = frac * h
        boxes.append((np.array([bed.packing.box_lo[0] + d, bed.packing.box_lo[1] + d, zc - 2.5 * d]),
                      np.array([bed.packing.box_hi[0] - d, bed.packing.box_hi[1] - d, zc + 2.5 * d])))
    # the in-situ estimator (compare's default): the whole bed up to its highest sphere top solved once
    top = np.array(bed.packing.box_hi, float)
    top[2] = float(np.max(bed.packing.positions[:, 2] + bed.packing.radii))
    t0 = time.perf_counter()
    wins, _ = in_situ_windows(bed.packing, bed.contacts, MAT, boxes, region_hi=top)
    t_win = time.perf_counter() - t0
    for (lo, hi), w in zip(boxes, wins):
        out["windows"].append({"z_centre": float(0.5 * (lo[2] + hi[2])), "lo": lo.tolist(), "hi": hi.tolist(),
                               "n_particles": w.n_particles,
                               "eigenvalues": np.linalg.eigvalsh(w.symmetric)[::-1].tolist(),
                               "K_diag": np.diag(w.tensor).tolist(), "asymmetry": w.asymmetry,
                               "seconds": t_win / len(boxes)})
    return out


def plot(prof, fit, bed: ColumnBed, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(1, 3, figsize=(12, 4.6), sharey=True)
    z = prof["sigma_v"].centres
    for name, lab, col in (("sigma_v", r"$\sigma_v$", "C0"), ("sigma_h", r"$\sigma_h$", "C1")):
        p = prof[name]
        ax[0].errorbar(p.mean, z, xerr=p.std, fmt="o", color=col, ms=4, capsize=2, label=f"DEM {lab}")
    zz = np.linspace(0, bed.surface_height, 200)
    depth = bed.surface_height - zz
    sj = janssen(depth, fit["mu_w_K"], fit["rho_bulk"], 9.81, fit["width"], float(bed.spec.surcharge))
    ax[0].plot(sj, zz, "C0-", label=rf"Janssen fit, $\mu_w K$ = {fit['mu_w_K']:.3f}")
    ax[0].plot(fit["rho_bulk"] * 9.81 * depth + bed.spec.surcharge, zz, "k:", label="hydrostatic")
    lam_m = fit["wall_friction_spec"] * fit["K_measured_mean"]
    if lam_m > 0:
        sm = janssen(depth, lam_m, fit["rho_bulk"], 9.81, fit["width"], float(bed.spec.surcharge))
        ax[0].plot(sm, zz, "C1--", label=rf"Janssen, $\mu_w$ {fit['wall_friction_spec']:g} x measured K")
    ax[0].set_xlabel("stress (Pa)")
    ax[0].set_ylabel("height above the bottom (m)")
    ax[0].legend(fontsize=8)
    kj = fit["K_J"]
    ax[0].set_title(f"K_J = {kj:.3f} (mu_w {fit['wall_friction_spec']:g}); measured "
                    f"sigma_h/sigma_v = {fit['K_measured_mean']:.3f}" if kj else "", fontsize=8)
    p = prof["solid_fraction"]
    ax[1].errorbar(p.mean, z, xerr=p.std, fmt="o-", ms=4, capsize=2)
    ax[1].set_xlabel("solid fraction (-)")
    p = prof["coordination"]
    ax[2].errorbar(p.mean, z, xerr=p.std, fmt="o-", ms=4, capsize=2)
    ax[2].set_xlabel("contacts per sphere (-)")
    for a in ax:
        a.axhline(bed.surface_height, color="0.6", lw=0.8)
        a.grid(alpha=0.3)
    s = bed.spec
    e_final = bed.info.get("stages", [{}])[-1].get("youngs_modulus", float("nan"))
    fig.suptitle(f"Settled column: {bed.packing.n} spheres, d = {s.diameter * 1e3:g} mm, width {fit['width']:.3f} m, "
                 f"wall friction {s.wall_friction:g}, final E = {e_final:.3g} Pa; bars: std over 4 sub-columns",
                 fontsize=9)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=20_000)
    ap.add_argument("--settle-modulus", default="5e6", help="Pa, or 'none' (settle at the real modulus)")
    ap.add_argument("--reload-gravity", type=float, default=None,
                    help="restore at this fraction of gravity, then reload to full gravity")
    ap.add_argument("--wall-friction", type=float, default=0.3)
    ap.add_argument("--threads", type=int, default=None)
    ap.add_argument("--material-modulus", type=float, default=None,
                    help="Pa: use zhang2011 with this Young's modulus as the material (a soft bed, no restore)")
    ap.add_argument("--bins", type=int, default=20)
    ap.add_argument("--load", type=Path, default=None, help="profile a saved ColumnBed instead of settling")
    ap.add_argument("--out", type=Path, default=None, help="bed file (default benchmarks/results/column_n<N>.npz)")
    ap.add_argument("--json", type=Path, default=None)
    ap.add_argument("--no-heat", action="store_true", help="skip the heat solve, alpha_w and the windows")
    ap.add_argument("--png", type=Path, default=ROOT / "docs" / "img" / "column_profiles.png")
    a = ap.parse_args(argv)
    load_before = os.getloadavg()
    t0 = time.perf_counter()
    if a.load is not None:
        bed = ColumnBed.load(a.load)
    else:
        sm = None if a.settle_modulus.lower() == "none" else float(a.settle_modulus)
        spec = ColumnSpec(n=a.n, settle_modulus=sm, wall_friction=a.wall_friction)
        last = [time.perf_counter()]

        def progress(step, info):
            if time.perf_counter() - last[0] > 30:
                last[0] = time.perf_counter()
                print(f"  {info['stage']} step {step}: unbalanced {info['unbalanced_force_ratio']:.3g} kinetic "
                      f"{info['kinetic_energy_ratio']:.3g} contacts {info['n_contacts']}", flush=True)

        settings = dem.CompressionSettings(threads=a.threads)
        mat = MAT if a.material_modulus is None else MAT.replace(youngs_modulus=a.material_modulus)
        bed = settle_column(spec, mat, settings=settings, progress=progress, reload_gravity=a.reload_gravity)
        out = a.out or ROOT / "benchmarks" / "results" / f"column_n{a.n}.npz"
        bed.save(out)
        print(f"saved {out}")
    wall = time.perf_counter() - t0 if a.load is None else None  # seconds of the settling run (None: loaded)
    r = bed.result
    prof = bed_profiles(bed.packing, bed.contacts, bins=a.bins, lo=0.0, hi=bed.surface_height,
                        forces=r.contact_forces, wall_forces=r.wall_contact_forces)
    fit = fit_janssen(prof, bed)
    c = bed.contacts
    weight = bed.weight_of(MAT)
    bottom = float(c.wall_normal_force[c.wall_id == 4].sum())
    side_t = float(-r.wall_contact_forces[c.wall_id < 4, 2].sum())
    try:
        uptime = subprocess.run(["uptime"], capture_output=True, text=True, timeout=5).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        uptime = None
    res = {"spec": bed.spec.to_dict(), "fingerprint": bed.spec.fingerprint(), "wall_seconds": wall,
           "timings": bed.timings, "stages": bed.info.get("stages"), "n_steps": bed.info.get("n_steps"),
           "load_before": load_before, "load_after": os.getloadavg(), "uptime": uptime,
           "surface_height": bed.surface_height, "converged": bool(r.converged),
           "weight_N": weight, "bottom_force_N": bottom, "side_wall_tangential_N": side_t,
           "bottom_over_weight": bottom / weight, "balance_over_weight": (bottom + side_t) / weight,
           "coordination_mechanical": r.coordination_number, "n_rattlers": r.n_rattlers,
           "janssen": fit, "profiles": {k: p.to_dict() for k, p in prof.items()}}
    if not a.no_heat:
        res["heat"] = heat_figures(bed, a.bins)
        print(json.dumps(res["heat"], indent=1))
    js = a.json or ROOT / "benchmarks" / "results" / f"bench_column_n{bed.packing.n}.json"
    js.parent.mkdir(parents=True, exist_ok=True)
    js.write_text(json.dumps(res, indent=1))
    plot(prof, fit, bed, a.png)
    print(json.dumps({k: v for k, v in res.items() if k not in ("profiles",)}, indent=1))
    print(f"wrote {js} and {a.png}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
