"""Multiscale vs DEM-only: what accuracy costs in time (``kind = "compare"`` scenes).

The same box of spheres is solved twice:

1. **DEM-only**: a random packing of ``[packing].n`` spheres is compressed to ``[loading].stress``
   between walls; the walls normal to ``[compare].axis`` are held at ``hot_temperature`` (lower)
   and ``cold_temperature`` (upper) and the steady contact-network temperatures are solved
   (``dem.thermal``, bc = walls). Particle temperatures are averaged in ``slabs`` slabs along the
   axis (volume weighted, floating particles excluded).
2. **Multiscale**: ``rve_replicates`` RVEs of ``rve_n`` spheres of the same material at the same
   stress give the ETC tensor (border regions, three directions); their mean is the law (a
   constant tensor at this one stress, ``upscale.laws.ConstantLaw``); the continuum solver
   (``continuum.solve_steady``) solves the box of the compressed bed with the same wall
   temperatures (other faces insulated) and is sampled at the slab centres.

Reported: slab temperatures of both, their max/RMS difference (K), the heat flow through the
hot wall of both (W) and its relative difference, and the wall-clock time of each path (s).
Without dolfinx the continuum step uses the exact 1-D solution of the same problem (a linear
profile with K_aa, ``continuum: "analytic-1d"`` in the summary).
"""
from __future__ import annotations

import dataclasses
import math
import time
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["run_compare", "slab_average", "fit_law_from_sweep", "save_law"]


def slab_average(coord: np.ndarray, values: np.ndarray, lo: float, hi: float, n: int,
                 weights: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Weighted mean of ``values`` in ``n`` equal slabs of [lo, hi] along one coordinate.

    Args:
        coord ((N,) ndarray): coordinate of each particle along the slab axis (m).
        values ((N,) ndarray): value per particle; NaN entries are skipped.
        lo, hi: slab range (m).
        n: number of slabs.
        weights ((N,) ndarray): weights (e.g. r^3); default 1.

    Returns:
        (centres (n,) m, weighted mean coordinate per slab (n,) m, mean value per slab (n,)); empty slabs NaN.
    """
    coord = np.asarray(coord, dtype=float)
    values = np.asarray(values, dtype=float)
    w = np.ones_like(values) if weights is None else np.asarray(weights, dtype=float)
    edges = np.linspace(lo, hi, n + 1)
    idx = np.clip(np.searchsorted(edges, coord, side="right") - 1, 0, n - 1)
    ok = np.isfinite(values)
    wsum = np.bincount(idx[ok], weights=w[ok], minlength=n)
    vsum = np.bincount(idx[ok], weights=(w * values)[ok], minlength=n)
    xsum = np.bincount(idx[ok], weights=(w * coord)[ok], minlength=n)
    with np.errstate(invalid="ignore", divide="ignore"):
        return 0.5 * (edges[1:] + edges[:-1]), xsum / wsum, vsum / wsum


def _thermal_settings(**kw):
    from dem.thermal import ThermalSettings

    return ThermalSettings.from_mapping(kw)


def _hot_wall_heat_flow(etc, axis: int) -> float | None:
    """Heat entering through the hot (lower) wall of the ``axis`` run, from an EtcResult (W)."""
    for name in ("heat_in", "heat_flow_in", "q_in"):
        v = getattr(etc, name, None)
        if v is None:
            continue
        if isinstance(v, dict):
            v = v.get("xyz"[axis], next(iter(v.values())))
        v = np.asarray(v, dtype=float)
        return float(v.reshape(-1)[axis] if v.size == 3 else v.reshape(-1)[0])
    s = etc.summary() if callable(getattr(etc, "summary", None)) else {}
    for name in ("heat_in", "heat_flow_in", "q_in"):
        if name in s:
            v = s[name]
            if isinstance(v, dict):
                v = v.get("xyz"[axis], next(iter(v.values())))
            return float(np.asarray(v).reshape(-1)[axis] if np.size(v) == 3 else np.asarray(v).reshape(-1)[0])
    return None


def _dem_bed(scene, progress: bool) -> dict[str, Any]:
    from .scene import runner

    cmp = scene.compare
    t0 = time.perf_counter()
    mech = runner.mechanics(scene, progress)
    t_mech = time.perf_counter() - t0
    dt = cmp.hot_temperature - cmp.cold_temperature
    th = dataclasses.replace(scene, thermal=_thermal_settings(
        **{**(scene.data.get("thermal") or {}), "bc": "walls", "directions": "xyz"[cmp.axis], "delta_t": dt,
           "t0": 0.5 * (cmp.hot_temperature + cmp.cold_temperature)}))
    etc, t_th = runner.thermal(th, mech["packing"], mech["contacts"])
    temps = runner._temperatures(etc, cmp.axis)
    if temps is None:
        raise ValueError("dem.thermal's result has no particle temperatures; cannot average slabs")
    p = mech["packing"]
    lo, hi = float(p.box_lo[cmp.axis]), float(p.box_hi[cmp.axis])
    centres, xs, tslab = slab_average(p.positions[:, cmp.axis], temps, lo, hi, cmp.slabs, p.radii ** 3)
    return {"packing": p, "etc": etc, "centres": centres, "x": xs, "T": tslab, "temps": temps,
            "heat_in": _hot_wall_heat_flow(etc, cmp.axis), "k_e": float(dict(etc.k_e)["xyz"[cmp.axis]]),
            "mechanics": mech["summary"], "timings": {"dem_mechanics": t_mech, "dem_thermal": t_th}}


def _rve_law(scene, progress: bool) -> dict[str, Any]:
    from upscale.laws import ConstantLaw

    from .scene import runner

    cmp = scene.compare
    tensors, porosities, t_rves = [], [], 0.0
    th_table = {k: v for k, v in (scene.data.get("thermal") or {}).items() if k not in ("bc", "directions")}
    for rep in range(cmp.rve_replicates):
        pk = dataclasses.replace(scene.packing, n=cmp.rve_n, aspect=None,
                                 seed=(scene.packing.seed or 0) + 1000 + rep)
        rve = dataclasses.replace(scene, packing=pk, thermal=_thermal_settings(
            **{**th_table, "bc": "border", "directions": "xyz"}))
        t0 = time.perf_counter()
        mech = runner.mechanics(rve, progress)
        etc, _ = runner.thermal(rve, mech["packing"], mech["contacts"])
        t_rves += time.perf_counter() - t0
        tensors.append(np.asarray(etc.tensor, dtype=float))
        porosities.append(float(mech["packing"].porosity))
    K = np.mean(tensors, axis=0)
    K = 0.5 * (K + K.T)
    return {"law": ConstantLaw(K), "K": K, "K_spread": np.std(tensors, axis=0, ddof=1) if len(tensors) > 1
            else np.zeros((3, 3)), "rve_porosity": float(np.mean(porosities)), "timings": {"rves": t_rves}}


def _continuum(scene, law, packing, x_samples: np.ndarray) -> dict[str, Any]:
    """Continuum solve of the bed's box; T sampled at ``x_samples`` along the axis; heat in (W)."""
    cmp = scene.compare
    a = cmp.axis
    lo, hi = packing.box_lo.astype(float), packing.box_hi.astype(float)
    area = float(np.prod(np.delete(hi - lo, a)))
    length = float(hi[a] - lo[a])
    dT = cmp.hot_temperature - cmp.cold_temperature
    t0 = time.perf_counter()
    try:
        import dolfinx  # noqa: F401
        from continuum import BedConfig, solve_steady
    except ImportError:
        kaa = float(law.K(1.0, 0.5)[a, a])
        T = cmp.hot_temperature - dT * (np.asarray(x_samples) - lo[a]) / length
        return {"T": T, "heat_in": kaa * area * dT / length, "method": "analytic-1d",
                "timings": {"continuum": time.perf_counter() - t0}}
    tags = (("xmin", "xmax"), ("ymin", "ymax"), ("bottom", "top"))[a]
    cells = [2, 2, 2]
    cells[a] = cmp.mesh_cells
    cfg = BedConfig.from_mapping({
        "kind": "bed", "name": f"{scene.name}-continuum",
        "geometry": {"kind": "box", "lower": lo.tolist(), "upper": hi.tolist(), "cells": cells},
        "material": {"law": law},
        "stress": {"kind": "uniform", "value": float(np.mean(scene.loading.stress_xyz))},
        "porosity": {"kind": "uniform", "value": float(packing.porosity)},
        "bc": [{"tag": tags[0], "kind": "dirichlet", "temperature": cmp.hot_temperature},
               {"tag": tags[1], "kind": "dirichlet", "temperature": cmp.cold_temperature}],
        "output": {"directory": str(scene.out_dir / "continuum"), "xdmf": scene.output.vtu,
                   "plots": False, "summary": True},
    })
    sol = solve_steady(cfg)
    V = sol.temperature.function_space
    xyz = V.tabulate_dof_coordinates()
    vals = np.asarray(sol.temperature.x.array, dtype=float)[: xyz.shape[0]]
    xs = np.round(xyz[:, a], 12)
    ux, inv = np.unique(xs, return_inverse=True)
    prof = np.bincount(inv, weights=vals) / np.bincount(inv)
    flows = sol.summary.get("heat_flow_W", sol.summary.get("heat_flows", {}))
    q_hot = flows.get(tags[0]) if isinstance(flows, dict) else None
    return {"T": np.interp(x_samples, ux, prof), "heat_in": None if q_hot is None else -float(q_hot),
            "method": "dolfinx", "summary": sol.summary, "timings": {"continuum": time.perf_counter() - t0}}


def _plot(path: Path, name: str, dem: dict, cont: dict, t_dem: float, t_ms: float) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from .scene.runner import _atomic

    fig, ax = plt.subplots(figsize=(5.5, 3.8))
    ax.plot(dem["x"] * 1e3, dem["T"], "o", label=f"DEM-only slabs ({t_dem:.1f} s)")
    ax.plot(dem["x"] * 1e3, cont["T"], "-", label=f"multiscale: RVE law + continuum ({t_ms:.1f} s)")
    ax.set_xlabel("position along the heat flow (mm)")
    ax.set_ylabel("T (K)")
    ax.set_title(name)
    ax.legend(fontsize=8)
    fig.tight_layout()
    _atomic(path, lambda p: fig.savefig(p, dpi=120))
    plt.close(fig)


def run_compare(scene, out: Path, progress: bool = False) -> dict[str, Any]:
    """Run a ``kind = "compare"`` scene (see the module docstring); returns its summary."""
    t0 = time.perf_counter()
    dem = _dem_bed(scene, progress)
    t_dem = time.perf_counter() - t0
    t1 = time.perf_counter()
    law = _rve_law(scene, progress)
    x = np.where(np.isfinite(dem["x"]), dem["x"], dem["centres"])
    cont = _continuum(scene, law["law"], dem["packing"], x)
    t_ms = time.perf_counter() - t1
    diff = np.asarray(cont["T"]) - np.asarray(dem["T"])
    ok = np.isfinite(diff)
    dT = scene.compare.hot_temperature - scene.compare.cold_temperature
    q_rel = None
    if dem["heat_in"] and cont["heat_in"]:
        q_rel = (cont["heat_in"] - dem["heat_in"]) / abs(dem["heat_in"])
    summary = {
        "dem": {"n_particles": dem["packing"].n, "porosity": float(dem["packing"].porosity),
                "k_e": dem["k_e"], "heat_in_W": dem["heat_in"], "slab_x_m": dem["x"], "slab_T_K": dem["T"],
                "mechanics": dem["mechanics"]},
        "multiscale": {"rve_n": scene.compare.rve_n, "rve_replicates": scene.compare.rve_replicates,
                       "rve_porosity": law["rve_porosity"], "K": law["K"], "K_std": law["K_spread"],
                       "continuum": cont["method"], "heat_in_W": cont["heat_in"], "slab_T_K": cont["T"]},
        "difference": {"max_abs_K": float(np.max(np.abs(diff[ok]))) if ok.any() else math.nan,
                       "rms_K": float(np.sqrt(np.mean(diff[ok] ** 2))) if ok.any() else math.nan,
                       "max_abs_relative_to_dT": float(np.max(np.abs(diff[ok]))) / dT if ok.any() else math.nan,
                       "heat_flow_relative": q_rel},
        "timings": {**dem["timings"], **law["timings"], **cont["timings"], "dem_only": t_dem, "multiscale": t_ms},
    }
    files = []
    if scene.output.png:
        _plot(out / "compare.png", scene.name, dem, cont, t_dem, t_ms)
        files.append("compare.png")
    report = [
        f"DEM-only: {dem['packing'].n} spheres, k_e = {dem['k_e']:.4g} W/(m K), {t_dem:.2f} s",
        f"multiscale: {scene.compare.rve_replicates} RVEs x {scene.compare.rve_n} spheres, "
        f"K_aa = {law['K'][scene.compare.axis, scene.compare.axis]:.4g} W/(m K), continuum {cont['method']}, "
        f"{t_ms:.2f} s",
        f"slab temperature difference: max {summary['difference']['max_abs_K']:.3g} K, "
        f"rms {summary['difference']['rms_K']:.3g} K (of dT = {dT:g} K)"
        + ("" if q_rel is None else f"; heat flow differs by {100 * q_rel:+.1f} %"),
    ]
    return {**summary, "files": files, "report": report}


def fit_law_from_sweep(sweep_dir: Path, form: str):
    """Fit a law of ``form`` to the table a sweep wrote; returns (law, fit report dict)."""
    import upscale

    fit = getattr(upscale, "fit_law", None)
    if fit is None:
        raise ValueError("law fitting (upscale.fit_law) is not available yet in this build")
    out = fit(Path(sweep_dir), form=form)
    if isinstance(out, tuple):
        return out[0], out[1]
    report = out.fit_report() if callable(getattr(out, "fit_report", None)) else getattr(out, "fit", {})
    return out, report


def save_law(law, path: Path) -> None:
    save = getattr(law, "save", None)
    if callable(save):
        save(path)
        return
    import upscale.laws as laws

    getattr(laws, "save_law")(law, path)
