"""What accuracy costs in time (issue 13 item 5): one command, one JSON, figures and a docs table.

Sections (``--only`` runs some of them; their records are merged into the JSON):

* ``size``: RVE size N and boundary mode (walls, border, periodic) -> error of k = tr(K)/3 against a
  large periodic reference RVE, and seconds per RVE (compression + ETC tensor). The packings and the ETC
  are those of benchmarks/bench_size.py (``bench_size._packing``, ``bench_size._etc``: zhang2011, 6 mm,
  100 kPa, friction), cached in ``--cache``.
* ``replicates``: the standard deviation of the mean of n replicate periodic RVEs (over all subsets of n
  seeds) against n, next to the 1/sqrt(n) line of the single-RVE spread.
* ``laws``: one ``upscale.run_sweep`` (periodic RVEs, stresses log-spaced, two diameters so that the series
  form can be fitted); each law form (``upscale.fit_law``: power, interp, series) is fitted on k of the
  stresses and evaluated at the RVEs of the stresses not used (held-out), error against their mean k.
* ``mesh``: the continuum solver (``continuum.solve_steady``) on a column box whose stress grows with depth
  (sigma = s_top + rho g (H - z)) and a power law k = C sigma^m (``upscale.PowerLaw``): the exact 1-D
  solution is T(z) = T_hot - q int_0^z dz/k; error of the heat flow and of T against it, seconds per solve.
* ``effects``: one bed frozen (``bench_effects.settle``) and its ETC tensor with the thermal effects added one
  by one (``bench_effects.bench_thermal``): contact-conduction, + rough-contact, + gas-conduction, + radiation.
* ``crossover``: DEM-only cost (``dem.column.settle_column`` + ``dem.profiles.bed_heat``) against bed size,
  measured up to the largest bed of the grid, then the fitted power of N extrapolated (marked so), against
  the multiscale cost (the law's sweep once, then one continuum solve per bed).

Errors and K values depend only on the seeds: two runs give the same numbers (timings aside; the keys
holding seconds, loads and what is derived from them are listed in :data:`TIMING_KEYS`).

Usage:
    PYTHONPATH=$PWD python benchmarks/bench_accuracy.py            # full study (see docs/accuracy.md)
    PYTHONPATH=$PWD python benchmarks/bench_accuracy.py --quick --out /tmp/a.json --no-png
    PYTHONPATH=$PWD python benchmarks/bench_accuracy.py --docs     # only re-render docs/accuracy.md from the JSON
"""
from __future__ import annotations

import argparse
import dataclasses
import itertools
import json
import logging
import math
import os
import platform
import sys
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(HERE))

import bench_effects  # noqa: E402
import bench_size  # noqa: E402

SECTIONS = ("size", "replicates", "laws", "mesh", "effects", "crossover")
DOC = ROOT / "docs" / "accuracy.md"
OUT = HERE / "results" / "accuracy.json"
IMG = ROOT / "docs" / "img"
MARK = "<!-- generated: accuracy -->"

#: the grids: "full" is the default, "quick" a reduced one for the test (under a minute)
GRIDS = {
    "full": {
        "size": {"sizes": [250, 500, 1000], "seeds": [0, 1, 2], "reference_n": 2000, "reference_seeds": [0, 1, 2]},
        "replicates": {"n": 250, "seeds": list(range(10))},
        "laws": {"n_particles": 400, "stress": [1e4, 2.15e4, 4.64e4, 1e5, 2.15e5, 4.64e5, 1e6],
                 "diameter": [4e-3, 6e-3], "replicates": 2, "fit_points": [2, 3, 4, 7]},
        "mesh": {"nz": [6, 12, 24, 48, 96]},
        "effects": {"n": 1000},
        "crossover": {"n": [500, 1000, 2000], "extrapolate_to": [4000, 20_000, 100_000, 1_000_000],
                      "fe_measure_max": 20_000},
    },
    "quick": {
        "size": {"sizes": [200, 300], "seeds": [0, 1], "reference_n": 500, "reference_seeds": [0]},
        "replicates": {"n": 200, "seeds": [0, 1, 2, 3]},
        "laws": {"n_particles": 100, "stress": [3e4, 1e5, 3e5, 1e6], "diameter": [4e-3, 6e-3], "replicates": 1,
                 "fit_points": [2, 3, 4]},
        "mesh": {"nz": [4, 8]},
        "effects": {"n": 150},
        "crossover": {"n": [300], "extrapolate_to": [20_000], "fe_measure_max": 0},  # one bed: b = 1
    },
}

#: JSON keys whose values are timings, loads or derived from timings (excluded from the reproducibility check)
TIMING_KEYS = ("seconds", "_s", "load", "date", "machine", "started", "finished", "wall", "crossover_n",
               "speedup", "exponent", "prefactor", "cached", "timings", "runs")


def is_timing_key(key: str) -> bool:
    k = str(key).lower()
    return any(k.endswith(t) if t == "_s" else t in k for t in TIMING_KEYS)


def strip_timings(tree):
    """The JSON tree without the keys of :func:`is_timing_key` (what two runs must agree on)."""
    if isinstance(tree, dict):
        return {k: strip_timings(v) for k, v in tree.items() if not is_timing_key(k)}
    if isinstance(tree, list):
        return [strip_timings(v) for v in tree]
    return tree


def _load() -> float:
    return float(os.getloadavg()[0])


def _material():
    import dem

    return dem.get_material("zhang2011")


# ---------------------------------------------------------------------------------------------- size
_RVES: dict = {}


def _rve(n: int, seed: int, periodic: bool, cache: Path) -> tuple:
    """bench_size's compressed RVE; kept in memory too, so the replicates reuse the size section's RVEs
    without reading them back from the cache."""
    key = (n, seed, periodic, str(cache))
    if key not in _RVES:
        _RVES[key] = bench_size._packing(n, seed, periodic, _material(), cache, 2_000_000)
    pk, net, info = _RVES[key]
    return pk, net, dict(info)


def _rve_records(n: int, seeds, cache: Path, modes=bench_size.MODES) -> list[dict]:
    """One record per (seed, mode): k, eigenvalues, seconds (compress, thermal, per RVE)."""
    mat = _material()
    out = []
    for seed in seeds:
        for per, pmodes in ((False, ("walls", "border")), (True, ("periodic",))):
            pmodes = [m for m in pmodes if m in modes]
            if not pmodes:
                continue
            pk, net, info = _rve(n, seed, per, cache)
            for m in pmodes:
                e = bench_size._etc(pk, net, mat, m)
                rec = {"n": n, "seed": seed, "mode": m, "k": e["k"], "eigenvalues": e["eigenvalues"],
                       "porosity": info["porosity"], "converged": info["converged"],
                       "compress_seconds": info["compress_seconds"], "thermal_seconds": e["thermal_seconds"],
                       "rve_seconds": info["compress_seconds"] + e["thermal_seconds"], "cached": info["cached"],
                       "load": _load()}
                out.append(rec)
                print(f"  size N={n:5d} seed={seed} {m:8s} k={rec['k']:.4f} {rec['rve_seconds']:.1f} s/RVE"
                      f"{' (cached packing)' if info['cached'] else ''} load {rec['load']:.1f}", flush=True)
    return out


def run_size(g: dict, cache: Path) -> dict:
    ref = _rve_records(g["reference_n"], g["reference_seeds"], cache, modes=("periodic",))
    k_ref = float(np.mean([r["k"] for r in ref]))
    recs = [r for n in g["sizes"] for r in _rve_records(n, g["seeds"], cache)]
    table = []
    for m in bench_size.MODES:
        for n in g["sizes"]:
            rs = [r for r in recs if r["mode"] == m and r["n"] == n]
            err = np.array([r["k"] / k_ref - 1.0 for r in rs])
            table.append({"mode": m, "n": n, "seeds": len(rs), "k_mean": float(np.mean([r["k"] for r in rs])),
                          "error_of_mean": float(err.mean()), "rms_error": float(np.sqrt(np.mean(err ** 2))),
                          "seed_std": float(np.std(err, ddof=1)) if len(err) > 1 else float("nan"),
                          "all_converged": all(r["converged"] for r in rs),
                          "rve_seconds": float(np.mean([r["rve_seconds"] for r in rs])),
                          "thermal_seconds": float(np.mean([r["thermal_seconds"] for r in rs]))})
    return {"grid": g, "reference": {"n": g["reference_n"], "mode": "periodic", "seeds": g["reference_seeds"],
                                     "k": k_ref, "records": ref},
            "records": recs, "table": table}


# ---------------------------------------------------------------------------------------- replicates
def run_replicates(g: dict, cache: Path) -> dict:
    recs = _rve_records(g["n"], g["seeds"], cache, modes=("periodic",))
    k = np.array([r["k"] for r in recs])
    s1 = float(np.std(k, ddof=1))
    rows = []
    for n in range(1, len(k) // 2 + 1):
        means = np.array([k[list(c)].mean() for c in itertools.combinations(range(len(k)), n)])
        rows.append({"replicates": n, "subsets": len(means), "std_of_mean": float(np.std(means)),
                     "std_of_mean_relative": float(np.std(means) / k.mean()),
                     "one_over_sqrt_n": s1 / math.sqrt(n),
                     "rve_seconds": float(n * np.mean([r["rve_seconds"] for r in recs]))})
    return {"grid": g, "k": k.tolist(), "k_mean": float(k.mean()), "single_std": s1, "records": recs, "table": rows}


# ---------------------------------------------------------------------------------------------- laws
def _holdout(table, keep_stress_index):
    """A copy of ``table`` whose grid points at other stress indices count as unfinished (n_replicates 0),
    so that ``fit_law`` sees only the kept stresses."""
    keep = np.isin(np.asarray(table.points["index"])[:, 0], list(keep_stress_index))
    nrep = np.where(keep, np.asarray(table.points["n_replicates"]), 0)
    return dataclasses.replace(table, points={**table.points, "n_replicates": nrep})


def _fit_indices(n_stress: int, k: int) -> list[int]:
    return sorted({int(round(x)) for x in np.linspace(0, n_stress - 1, k)})


def run_laws(g: dict, work: Path) -> dict:
    import upscale
    from upscale.laws import LawRangeWarning

    spec = upscale.SweepSpec(name="accuracy-laws", stress=tuple(g["stress"]), diameter=tuple(g["diameter"]),
                             n_particles=g["n_particles"], replicates=g["replicates"], seed=0,
                             periodic=(True, True, True), thermal={"bc": "periodic", "directions": "xyz"})
    t = time.perf_counter()
    rep = upscale.run_sweep(spec, work / "laws_sweep", workers=1, executor="serial", progress=False)
    sweep_s = time.perf_counter() - t
    if rep.n_failed:
        raise RuntimeError(f"law sweep: {rep.n_failed} RVE(s) failed: {rep.failures}")
    table = upscale.load_table(rep.table)
    d_eval = max(g["diameter"])
    at_d = table.mask(diameter=d_eval)
    idx = np.asarray(table.points["index"])[:, 0]
    sig = np.asarray(table.points["target_stress"], float)
    phi = np.asarray(table.points["porosity_mean"], float)
    kk = np.asarray(table.points["k_mean"], float)
    kstd = np.asarray(table.points["k_std"], float)
    ns = len(g["stress"])
    rows = []
    for form in ("power", "interp", "series"):
        for k in g["fit_points"]:
            fit_idx = _fit_indices(ns, k)
            held = [i for i in range(ns) if i not in fit_idx]
            t = time.perf_counter()
            sub = _holdout(table, fit_idx)
            select = None if form == "series" else {"diameter": d_eval}
            try:
                law = upscale.fit_law(sub, form, select)
            except ValueError as exc:  # e.g. interp needs enough points: record why, no number
                rows.append({"form": form, "fit_points": len(fit_idx), "error": str(exc)})
                continue
            fit_s = time.perf_counter() - t
            at = at_d & np.isin(idx, held if held else fit_idx)
            with warnings.catch_warnings():  # porosity clamped into the law's band at that stress
                warnings.simplefilter("ignore", LawRangeWarning)
                pred = np.asarray(law.k(sig[at], phi[at], clamp=True), float)
            err = pred / kk[at] - 1.0
            rows.append({"form": form, "fit_points": len(fit_idx), "fit_stresses": [g["stress"][i] for i in fit_idx],
                         "held_out": len(held), "evaluated_at": "held-out" if held else "fit points (none held out)",
                         "rms_error": float(np.sqrt(np.mean(err ** 2))), "max_abs_error": float(np.max(np.abs(err))),
                         "errors": err.tolist(), "fit_seconds": fit_s})
            print(f"  laws {form:6s} fit on {len(fit_idx)} stresses: rms {100 * rows[-1]['rms_error']:.2f} % "
                  f"at {int(at.sum())} points", flush=True)
    noise = kstd[at_d] / np.sqrt(g["replicates"]) / kk[at_d] if g["replicates"] > 1 else np.full(at_d.sum(), np.nan)
    return {"grid": g, "n_rves": rep.n_rves, "sweep_seconds": sweep_s,
            "rve_seconds": sweep_s / rep.n_rves, "points": {"stress": sig[at_d].tolist(), "porosity": phi[at_d].tolist(),
                                                            "k_mean": kk[at_d].tolist()},
            "replicate_standard_error": float(np.nanmean(noise)) if np.any(np.isfinite(noise)) else None,
            "table": rows}


# ---------------------------------------------------------------------------------------------- mesh
MESH_CASE = {"width_m": 0.09, "height_m": 0.3, "s_top_pa": 100.0, "rho_g_pa_per_m": 1600 * 9.81,
             "k_at_1e5": 1.1, "m": 1.0 / 3.0, "t_hot_k": 400.0, "t_cold_k": 300.0}


def mesh_law(case: dict = MESH_CASE):
    """k = C sigma^m (isotropic) as an ``upscale.PowerLaw`` with one branch."""
    from upscale import PowerLaw

    c = case["k_at_1e5"] / 1e5 ** case["m"]
    return PowerLaw([{"label": "exact", "porosity": 0.4, "porosity_range": [0.3, 0.5], "C": c, "m": case["m"],
                      "A": [1.0, 1.0, 1.0, 0.0, 0.0, 0.0], "stress_range": [1.0, 1e7]}])


def mesh_exact(z: np.ndarray, case: dict = MESH_CASE) -> tuple[np.ndarray, float]:
    """Exact T(z) (K) and flux q (W/m^2) of -d/dz(k dT/dz) = 0, T(0) = T_hot, T(H) = T_cold,
    k = C sigma^m, sigma = s_top + rho g (H - z)."""
    m, H, b, a = case["m"], case["height_m"], case["rho_g_pa_per_m"], case["s_top_pa"]
    c = case["k_at_1e5"] / 1e5 ** m
    sigma = lambda zz: a + b * (H - zz)  # noqa: E731

    def resist(z1):  # int_0^z1 dz / k
        return (sigma(0.0) ** (1 - m) - sigma(z1) ** (1 - m)) / (b * (1 - m) * c)

    q = (case["t_hot_k"] - case["t_cold_k"]) / resist(H)
    return case["t_hot_k"] - q * resist(np.asarray(z, float)), q


def _mesh_config(nz: int, case: dict = MESH_CASE, *, upper=None, h: float | None = None,
                 tags=("bottom", "top")):
    """The column box (``upper``, default the case's) with nz cells along z (or cells of side ~h), the
    stress sigma = s_top + rho g (z_top - z), the power law, T_hot on ``tags[0]`` and T_cold on ``tags[1]``."""
    from continuum import (BedConfig, BoundaryCondition, Geometry, Material, Output, PorosityField,
                           StressField)

    upper = (case["width_m"], case["width_m"], case["height_m"]) if upper is None else tuple(upper)
    hz = upper[2] / nz if h is None else h
    cells = tuple(max(1, round(u / hz)) for u in upper)
    expr = f"{case['s_top_pa']!r} + {case['rho_g_pa_per_m']!r}*({upper[2]!r} - z)"
    return BedConfig(geometry=Geometry(kind="box", lower=(0.0, 0.0, 0.0), upper=upper, cells=cells),
                     material=Material(law=mesh_law(case)),
                     stress=StressField(kind="expression", vertical=expr),
                     porosity=PorosityField(kind="uniform", value=0.4),
                     bcs=(BoundaryCondition(tag=tags[0], kind="dirichlet", temperature=case["t_hot_k"]),
                          BoundaryCondition(tag=tags[1], kind="dirichlet", temperature=case["t_cold_k"])),
                     output=Output(xdmf=False, plots=False, summary=False)), cells


def fe_solve(nz: int, case: dict = MESH_CASE, **geom) -> dict:
    """One steady solve (:func:`_mesh_config`); its heat flow, T at the dofs and seconds."""
    from continuum import solve_steady

    cfg, cells = _mesh_config(nz, case, **geom)
    t = time.perf_counter()
    res = solve_steady(cfg, write=False)
    secs = time.perf_counter() - t
    T = res.temperature
    z = T.function_space.tabulate_dof_coordinates()[:, 2]
    return {"cells": list(cells), "dofs": int(T.x.array.size), "z": z, "T": np.array(T.x.array),
            "heat_flow_W": res.summary["heat_flow_W"], "seconds": secs}


def run_mesh(g: dict) -> dict:
    case = MESH_CASE
    fe_solve(2, case)  # warm-up: form compilation (cached by FFCx) is not a cost per solve
    rows = []
    area = case["width_m"] ** 2
    for nz in g["nz"]:
        r = fe_solve(nz, case)
        T_ex, q = mesh_exact(r["z"], case)
        dT = case["t_hot_k"] - case["t_cold_k"]
        row = {"nz": nz, "cells": r["cells"], "dofs": r["dofs"], "h_m": case["height_m"] / nz,
               "max_T_error_K": float(np.max(np.abs(r["T"] - T_ex))),
               "max_T_error_relative": float(np.max(np.abs(r["T"] - T_ex)) / dT),
               "heat_flow_error": float(-r["heat_flow_W"]["bottom"] / (q * area) - 1.0),  # W out of the bed > 0
               "seconds": r["seconds"], "load": _load()}
        rows.append(row)
        print(f"  mesh nz={nz:4d} cells {r['cells']} dofs {r['dofs']:7d}: |T - T_exact| {row['max_T_error_K']:.3g} K, "
              f"heat flow {100 * row['heat_flow_error']:+.3f} %, {r['seconds']:.2f} s", flush=True)
    e = np.array([abs(r["max_T_error_K"]) for r in rows])
    h = np.array([r["h_m"] for r in rows])
    order = np.log(e[1:] / e[:-1]) / np.log(h[1:] / h[:-1]) if len(e) > 1 else np.array([])
    return {"grid": g, "case": case, "table": rows, "observed_order_T": order.tolist()}


# ------------------------------------------------------------------------------------------- effects
EFFECT_SETS = (("contact-conduction", "wall-conduction"),
               ("contact-conduction", "wall-conduction", "rough-contact"),
               ("contact-conduction", "wall-conduction", "rough-contact", "gas-conduction"),
               ("contact-conduction", "wall-conduction", "rough-contact", "gas-conduction", "radiation"))


def run_effects(g: dict, work: Path) -> dict:
    _, frozen, settle_s = bench_effects.settle(g["n"], work)
    rows = bench_effects.bench_thermal(frozen, work, effect_sets=EFFECT_SETS)
    base = rows[0]
    for r in rows:
        r["k"] = float(np.mean(list(r["k_e"].values())))  # k_e: direction -> K_dd (W/(m K))
    for r in rows:
        r["k_relative_to_contact"] = r["k"] / base["k"]
        r["cost_relative_to_contact_s"] = r["thermal_total_s"] / base["thermal_total_s"]
    return {"grid": g, "settle_seconds": settle_s, "table": rows,
            "settings": "the default [gas] (air, 1e5 Pa, 300 K) and [radiation] (emissivity 0.9, 300 K) settings"}


# ----------------------------------------------------------------------------------------- crossover
def run_crossover(g: dict, laws: dict | None, mesh: dict | None) -> dict:
    """DEM-only (settle_column + bed_heat) against multiscale (law once + FE per bed)."""
    from dem.column import ColumnSpec, settle_column
    from dem.profiles import bed_heat

    mat = _material()
    rows, boxes = [], []
    d = ColumnSpec().diameter
    for n in g["n"]:
        # beds similar to the default one (20,000 spheres in a 15 d square column): width 15 d (n / 20,000)^(1/3)
        # (at least 4 d, so that the smallest beds of --quick can be filled)
        spec = ColumnSpec(n=n, seed=1, width=max(15 * (n / ColumnSpec().n) ** (1 / 3), 4.0) * d)
        t = time.perf_counter()
        bed = settle_column(spec, mat)
        t_settle = time.perf_counter() - t
        t = time.perf_counter()
        heat = bed_heat(bed, mat, axis=0, hot_temperature=400.0, cold_temperature=300.0)
        t_heat = time.perf_counter() - t
        row = {"n": n, "converged": bool(bed.result.converged), "surface_height_m": float(bed.surface_height),
               "heat_flow_hot_W": float(heat.heat_flow_W["hot"]), "settle_seconds": t_settle, "heat_seconds": t_heat,
               "dem_only_seconds": t_settle + t_heat, "bed_timings_s": dict(bed.timings), "load": _load()}
        rows.append(row)
        lo, hi = np.asarray(bed.packing.box_lo, float), np.asarray(bed.packing.box_hi, float)
        boxes.append((float(hi[0] - lo[0]), float(hi[1] - lo[1]), float(bed.surface_height)))
        print(f"  crossover DEM-only N={n:6d}: settle {t_settle:.1f} s + heat {t_heat:.2f} s (load {row['load']:.1f})",
              flush=True)
    def power_fit(n, t):
        """(b, a) of t = a n^b by least squares in log-log (b = 1 through one point)."""
        n, t = np.asarray(n, float), np.asarray(t, float)
        if len(n) < 2:
            return 1.0, float(t[0] / n[0])
        b, la = np.polyfit(np.log(n), np.log(t), 1)
        return float(b), float(math.exp(la))

    ns = [r["n"] for r in rows]
    expo, pref = power_fit(ns, [r["dem_only_seconds"] for r in rows])
    law_s = laws["sweep_seconds"] if laws else float("nan")
    # FE per bed: the coarsest mesh of the mesh study whose heat-flow error is below 0.1 % (else the finest)
    fe_nz = None
    if mesh:
        ok = [r["nz"] for r in mesh["table"] if abs(r["heat_flow_error"]) < 1e-3]
        fe_nz = min(ok) if ok else mesh["table"][-1]["nz"]
    h = MESH_CASE["height_m"] / fe_nz if fe_nz else None
    # each bed's box (the packing's x-y section, height = its surface), cells of side ~h, hot and cold side walls
    # on x like bed_heat(axis=0): the FE cost grows with the bed's volume. Beds larger than the measured ones get
    # the largest bed's box scaled by (N / N_largest)^(1/3) (similar beds); FE is measured up to fe_measure_max
    fe_boxes = {n: box for n, box in zip(ns, boxes)}
    for n in g["extrapolate_to"]:
        if n <= g["fe_measure_max"]:
            fe_boxes[n] = tuple(x * (n / ns[-1]) ** (1 / 3) for x in boxes[-1])
    fe = {}
    if h is not None and fe_boxes:
        # untimed: the first solve in a process also loads the compiled forms, which is no cost per bed (it made
        # the smallest bed's FE 14x slower than the next one's and bent the fitted FE exponent to 0.19)
        fe_solve(fe_nz, MESH_CASE, upper=min(fe_boxes.values()), h=h, tags=("xmin", "xmax"))
    for n, box in sorted(fe_boxes.items()):
        if h is None:
            break
        f = fe_solve(fe_nz, MESH_CASE, upper=box, h=h, tags=("xmin", "xmax"))
        fe[n] = {"n": n, "box_m": list(box), "cells": f["cells"], "dofs": f["dofs"], "fe_seconds": f["seconds"],
                 "box_is": "measured bed" if n in ns else "the largest bed's box scaled by (N / N_largest)^(1/3)"}
        print(f"  crossover FE N={n:7d}: cells {f['cells']} {f['seconds']:.2f} s", flush=True)
    fe_expo, fe_pref = power_fit(list(fe), [v["fe_seconds"] for v in fe.values()]) if fe else (float("nan"),) * 2

    def dem_s(n):
        return pref * n ** expo

    def fe_s(n):
        return fe[n]["fe_seconds"] if n in fe else fe_pref * n ** fe_expo

    curve = []
    for n in sorted(set(ns) | set(g["extrapolate_to"])):
        d = rows[ns.index(n)]["dem_only_seconds"] if n in ns else dem_s(n)
        f = fe_s(n)
        curve.append({"n": n, "dem_only_s": d, "dem_only_is": "measured" if n in ns else "extrapolated",
                      "fe_is": "measured" if n in fe else "extrapolated",
                      "multiscale_first_bed_s": law_s + f, "multiscale_next_bed_s": f,
                      "speedup_first_bed": d / (law_s + f), "speedup_next_bed": d / f})
    # the bed size from which multiscale (law + one FE) is cheaper than DEM-only, on the fitted curves
    n_star = float("nan")
    if expo > 0 and math.isfinite(law_s) and fe:
        gap = lambda x: math.log(dem_s(x)) - math.log(law_s + fe_pref * x ** fe_expo)  # noqa: E731
        lo, hi = 10.0, 1e9
        if gap(lo) < 0 < gap(hi):
            for _ in range(200):
                mid = math.sqrt(lo * hi)
                lo, hi = (mid, hi) if gap(mid) < 0 else (lo, mid)
            n_star = math.sqrt(lo * hi)
    return {"grid": g, "records": rows, "fe": list(fe.values()), "dem_only_exponent": expo,
            "dem_only_prefactor_s": pref, "fe_exponent": fe_expo, "fe_prefactor_s": fe_pref,
            "law_seconds": law_s, "fe_nz": fe_nz, "fe_h_m": h, "curve": curve, "crossover_n_first_bed": n_star,
            "note": "beyond the largest measured N, DEM-only (and FE beyond fe_measure_max) is the fitted power a N^b "
                    "(extrapolated)"}


# ------------------------------------------------------------------------------------------- figures
def plot(data: dict, img: Path) -> list[str]:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    img.mkdir(parents=True, exist_ok=True)
    written = []

    def save(fig, name):
        p = img / f"accuracy_{name}.png"
        fig.tight_layout()
        fig.savefig(p, dpi=110)
        plt.close(fig)
        written.append(str(p))

    s = data.get("size")
    if s:
        fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 4))
        for i, m in enumerate(bench_size.MODES):
            rows = [r for r in s["table"] if r["mode"] == m]
            ns = np.array([r["n"] for r in rows])
            a1.errorbar(ns * (1 + 0.03 * (i - 1)), [100 * r["error_of_mean"] for r in rows],
                        yerr=[100 * np.nan_to_num(r["seed_std"]) for r in rows], marker="o", capsize=3, label=m)
            a2.plot([r["rve_seconds"] for r in rows], [100 * r["rms_error"] for r in rows], marker="o", label=m)
        a1.axhline(0, color="k", lw=0.5)
        a1.set_xscale("log")
        a1.set_xlabel("N (spheres per RVE)")
        a1.set_ylabel(f"k / k_ref - 1 (%), ref = periodic N={s['reference']['n']}")
        a1.legend()
        a2.set_xscale("log")
        a2.set_xlabel("seconds per RVE (compress + ETC)")
        a2.set_ylabel("rms error over seeds (%)")
        a2.legend()
        save(fig, "size")
    r = data.get("replicates")
    if r:
        fig, ax = plt.subplots(figsize=(5, 4))
        n = [x["replicates"] for x in r["table"]]
        ax.plot(n, [x["std_of_mean"] for x in r["table"]], "o-", label="std of the mean (all subsets)")
        ax.plot(n, [x["one_over_sqrt_n"] for x in r["table"]], "k--", label="s_1 / sqrt(n)")
        ax.set_xlabel("replicates n")
        ax.set_ylabel("W/(m K)")
        ax.set_title(f"periodic RVE, N={r['grid']['n']}")
        ax.legend()
        save(fig, "replicates")
    lw = data.get("laws")
    if lw:
        fig, ax = plt.subplots(figsize=(5, 4))
        for form in ("power", "interp", "series"):
            rows = [x for x in lw["table"] if x["form"] == form and "rms_error" in x and x["held_out"]]
            ax.plot([x["fit_points"] for x in rows], [100 * x["rms_error"] for x in rows], "o-", label=form)
        if lw.get("replicate_standard_error"):
            ax.axhline(100 * lw["replicate_standard_error"], color="k", ls=":", label="replicate std. error")
        ax.set_xlabel("stresses used for the fit")
        ax.set_ylabel("rms error at held-out RVEs (%)")
        ax.legend()
        save(fig, "laws")
    me = data.get("mesh")
    if me:
        fig, (a1, a2) = plt.subplots(1, 2, figsize=(9, 4))
        h = [x["h_m"] for x in me["table"]]
        a1.loglog(h, [x["max_T_error_K"] for x in me["table"]], "o-", label="max |T - T_exact| (K)")
        a1.loglog(h, [100 * abs(x["heat_flow_error"]) for x in me["table"]], "s-", label="|heat flow error| (%)")
        a1.set_xlabel("h = H / nz (m)")
        a1.legend()
        a2.loglog([x["dofs"] for x in me["table"]], [x["seconds"] for x in me["table"]], "o-")
        a2.set_xlabel("dofs")
        a2.set_ylabel("seconds per steady solve")
        save(fig, "mesh")
    ef = data.get("effects")
    if ef:
        fig, ax = plt.subplots(figsize=(6, 4))
        lab = ["+".join(e.replace("-conduction", "").replace("-contact", "") for e in x["effects"]
                        if e != "wall-conduction") for x in ef["table"]]
        ax.bar(range(len(lab)), [x["k"] for x in ef["table"]])
        ax.set_xticks(range(len(lab)), lab, rotation=15, fontsize=8)
        ax.set_ylabel("k = mean eigenvalue (W/(m K))")
        ax2 = ax.twinx()
        ax2.plot(range(len(lab)), [x["thermal_total_s"] for x in ef["table"]], "ro-")
        ax2.set_ylabel("seconds per ETC tensor", color="r")
        save(fig, "effects")
    c = data.get("crossover")
    if c:
        fig, ax = plt.subplots(figsize=(6, 4.5))
        meas = [x for x in c["curve"] if x["dem_only_is"] == "measured"]
        ext = [x for x in c["curve"] if x["dem_only_is"] != "measured"]
        ax.loglog([x["n"] for x in meas], [x["dem_only_s"] for x in meas], "o-", label="DEM-only, measured")
        nn = np.geomspace(min(x["n"] for x in c["curve"]), max(x["n"] for x in c["curve"]), 50)
        ax.loglog(nn, c["dem_only_prefactor_s"] * nn ** c["dem_only_exponent"], "C0--",
                  label=f"DEM-only, fitted N^{c['dem_only_exponent']:.2f} (extrapolated beyond the dots)")
        ax.loglog([x["n"] for x in ext], [x["dem_only_s"] for x in ext], "C0x")
        ax.loglog(nn, c["law_seconds"] + c["fe_prefactor_s"] * nn ** c["fe_exponent"], "C1-",
                  label="multiscale: law once + 1 FE solve")
        ax.loglog(nn, c["fe_prefactor_s"] * nn ** c["fe_exponent"], "C2-",
                  label=f"multiscale, each further bed: FE ~ N^{c['fe_exponent']:.2f} (law cached)")
        fe_m = [x for x in c["curve"] if x["fe_is"] == "measured"]
        ax.loglog([x["n"] for x in fe_m], [x["multiscale_next_bed_s"] for x in fe_m], "C2o")
        if math.isfinite(c["crossover_n_first_bed"]):
            ax.axvline(c["crossover_n_first_bed"], color="k", ls=":", lw=0.8)
        ax.set_xlabel("spheres in the bed")
        ax.set_ylabel("seconds")
        ax.legend(fontsize=7)
        save(fig, "crossover")
    return written


# ---------------------------------------------------------------------------------------------- docs
def _pct(x) -> str:
    return "–" if x is None or not np.isfinite(x) else f"{100 * x:+.2f} %"


def _abs_pct(x) -> str:
    return "–" if x is None or not np.isfinite(x) else f"{100 * x:.2f} %"


def _sec(x) -> str:
    return "–" if x is None or not np.isfinite(x) else (f"{x:.3g}")


def render(data: dict) -> str:
    """The generated block of docs/accuracy.md (tables only; prose stays outside the markers)."""
    out = []
    for run in data.get("runs", []):
        out.append(f"Measured {run['started']} – {run['finished']} by `{run['command']}` "
                   f"({run['wall_seconds'] / 60:.1f} min; load average {run['load_start']:.1f} at the start, "
                   f"{run['load_end']:.1f} at the end, {run['cpus']} cores).")
    out.append("")
    s = data.get("size")
    if s:
        out.append(f"**RVE size and boundary mode** (error of k = tr(K)/3 against one periodic RVE of "
                   f"N = {s['reference']['n']}, k_ref = {s['reference']['k']:.4f} W/(m K)); seconds per RVE = "
                   "compression + ETC tensor:\n")
        out.append("| mode | N | seeds | k mean (W/(m K)) | error of the mean | rms error | seed std | s per RVE |")
        out.append("|---|---|---|---|---|---|---|---|")
        for r in s["table"]:
            out.append(f"| {r['mode']} | {r['n']} | {r['seeds']} | {r['k_mean']:.4f} | {_pct(r['error_of_mean'])} | "
                       f"{_abs_pct(r['rms_error'])} | {_abs_pct(r['seed_std'])} | {_sec(r['rve_seconds'])} |"
                       + ("" if r["all_converged"] else " (not all converged)"))
        out.append("")
    r = data.get("replicates")
    if r:
        out.append(f"**Replicates** (periodic N = {r['grid']['n']}, {len(r['k'])} seeds, mean k = {r['k_mean']:.4f}; "
                   f"single-RVE std s_1 = {r['single_std']:.4f} W/(m K)):\n")
        out.append("| replicates n | subsets | std of the mean (W/(m K)) | relative | s_1/sqrt(n) | s per mean |")
        out.append("|---|---|---|---|---|---|")
        for x in r["table"]:
            out.append(f"| {x['replicates']} | {x['subsets']} | {x['std_of_mean']:.4f} | "
                       f"{100 * x['std_of_mean_relative']:.2f} % | {x['one_over_sqrt_n']:.4f} | {_sec(x['rve_seconds'])} |")
        out.append("")
    lw = data.get("laws")
    if lw:
        g = lw["grid"]
        se = lw.get("replicate_standard_error")
        out.append(f"**Law form and stress points** (sweep: {lw['n_rves']} periodic RVEs of N = {g['n_particles']}, "
                   f"{len(g['stress'])} stresses {g['stress'][0]:.3g}–{g['stress'][-1]:.3g} Pa, diameters "
                   f"{', '.join(f'{1e3 * d:g}' for d in g['diameter'])} mm, {g['replicates']} replicate(s); "
                   f"{_sec(lw['sweep_seconds'])} s). Error of the law's k at the held-out stresses (d = "
                   f"{1e3 * max(g['diameter']):g} mm) against the RVEs' mean k"
                   + (f"; the replicate standard error there is {100 * se:.2f} %" if se else "") + ":\n")
        out.append("| form | stresses in the fit | held-out stresses | rms error | max error |")
        out.append("|---|---|---|---|---|")
        for x in lw["table"]:
            if "rms_error" not in x:
                out.append(f"| {x['form']} | {x['fit_points']} | – | not fitted: {x['error']} | |")
                continue
            held = x["held_out"] if x["held_out"] else "0 (error at the fit points)"
            out.append(f"| {x['form']} | {x['fit_points']} | {held} | {100 * x['rms_error']:.2f} % | "
                       f"{100 * x['max_abs_error']:.2f} % |")
        out.append("")
    me = data.get("mesh")
    if me:
        c = me["case"]
        out.append(f"**Mesh** (box {c['width_m']} × {c['width_m']} × {c['height_m']} m, "
                   f"σ = {c['s_top_pa']:g} Pa + ρg (H − z), ρg = {c['rho_g_pa_per_m']:.0f} Pa/m, k = C σ^{c['m']:.3g} "
                   f"with k(10^5 Pa) = {c['k_at_1e5']} W/(m K); T = {c['t_hot_k']:g} K at the bottom, "
                   f"{c['t_cold_k']:g} K at the top; P1; exact T(z) from the 1-D closed form):\n")
        out.append("| cells (x, y, z) | dofs | max abs(T − T_exact) (K) | heat-flow error | s per solve |")
        out.append("|---|---|---|---|---|")
        for x in me["table"]:
            out.append(f"| {' × '.join(map(str, x['cells']))} | {x['dofs']} | {x['max_T_error_K']:.3g} | "
                       f"{_pct(x['heat_flow_error'])} | {_sec(x['seconds'])} |")
        if me["observed_order_T"]:
            out.append(f"\nObserved order of the T error: {', '.join(f'{o:.2f}' for o in me['observed_order_T'])}.")
        out.append("")
    ef = data.get("effects")
    if ef:
        out.append(f"**Effects** (one frozen bed of N = {ef['grid']['n']} between walls, bc = walls, xyz; "
                   f"{ef['settings']}):\n")
        out.append("| thermal effects | k (W/(m K)) | k / contact only | s per ETC tensor | cost / contact only |")
        out.append("|---|---|---|---|---|")
        for x in ef["table"]:
            out.append(f"| {' + '.join(x['effects'])} | {x['k']:.4f} | {x['k_relative_to_contact']:.3f} | "
                       f"{_sec(x['thermal_total_s'])} | {x['cost_relative_to_contact_s']:.2f} |")
        out.append("")
    c = data.get("crossover")
    if c:
        if np.isfinite(c["crossover_n_first_bed"]):
            where = f"from N ≈ {c['crossover_n_first_bed']:.0f} spheres on"
        else:  # no crossing of the fits in 10-1e9: say what the table shows instead of "from no N"
            cheaper = [x["speedup_first_bed"] > 1 for x in c["curve"]]
            span = f"{c['curve'][0]['n']}–{c['curve'][-1]['n']} spheres"
            where = (f"at every N of the table ({span})" if all(cheaper) else
                     f"at no N of the table ({span})" if not any(cheaper) else "at some N of the table only")
        out.append(f"**Crossover** (DEM-only = `settle_column` + `bed_heat`, fitted cost ∝ N^{c['dem_only_exponent']:.2f} "
                   f"over the measured beds; multiscale = the law's sweep once ({_sec(c['law_seconds'])} s) + one FE "
                   f"solve per bed (P1, cells of {1e3 * c['fe_h_m']:.2f} mm, fitted cost ∝ N^{c['fe_exponent']:.2f}). "
                   f"On these fits multiscale, law included, is cheaper {where}; with the law "
                   "cached, every bed costs only its FE solve):\n")
        out.append("| spheres | DEM-only s | | FE s | | multiscale s, law + FE | DEM-only / multiscale | "
                   "DEM-only / FE (law cached) |")
        out.append("|---|---|---|---|---|---|---|---|")
        for x in c["curve"]:
            out.append(f"| {x['n']} | {_sec(x['dem_only_s'])} | {x['dem_only_is']} | "
                       f"{_sec(x['multiscale_next_bed_s'])} | {x['fe_is']} | {_sec(x['multiscale_first_bed_s'])} | "
                       f"{x['speedup_first_bed']:.3g} | {x['speedup_next_bed']:.3g} |")
        out.append("")
    return "\n".join(out).rstrip() + "\n"


def rewrite_docs(data: dict, doc: Path = DOC) -> bool:
    """Replace the block between the two markers in ``doc`` by :func:`render`; True if it changed."""
    text = doc.read_text()
    parts = text.split(MARK)
    if len(parts) != 3:
        raise ValueError(f"{doc} must hold exactly two {MARK!r} lines around the generated block")
    new = parts[0] + MARK + "\n" + render(data) + MARK + parts[2]
    if new != text:
        doc.write_text(new)
    return new != text


# ---------------------------------------------------------------------------------------------- main
def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="the reduced grid (a test; under a minute)")
    ap.add_argument("--only", nargs="+", choices=SECTIONS, help="run these sections; others keep their records")
    ap.add_argument("--out", default=str(OUT), help=f"JSON (default {OUT.relative_to(ROOT)})")
    ap.add_argument("--img", default=None,
                    help="directory of the accuracy_*.png figures (default docs/img with the default --out, "
                         "else the directory of --out)")
    ap.add_argument("--no-png", action="store_true")
    ap.add_argument("--docs", action="store_true", help="only re-render docs/accuracy.md's table from --out")
    ap.add_argument("--cache", default=None,
                    help="directory of cached compressed RVEs (default: a fresh temporary one)")
    args = ap.parse_args(argv)
    out = Path(args.out)
    if args.docs:
        changed = rewrite_docs(json.loads(out.read_text()))
        print(f"{DOC}: {'rewritten' if changed else 'up to date'}")
        return 0
    logging.basicConfig(level=logging.ERROR)
    grid_name = "quick" if args.quick else "full"
    grid = GRIDS[grid_name]
    sections = args.only or list(SECTIONS)
    data = json.loads(out.read_text()) if args.only and out.exists() else {}
    if any(r["grid"] != grid_name for r in data.get("runs", [])):
        raise SystemExit(f"{out} holds a run of another grid; --only merges into a run of the same grid")
    t0 = time.perf_counter()
    run = {"command": "python benchmarks/bench_accuracy.py" + (" --quick" if args.quick else "")
           + (f" --only {' '.join(sections)}" if args.only else ""),
           "grid": grid_name, "started": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
           "load_start": _load(), "cpus": os.cpu_count(), "machine": platform.platform()}
    with tempfile.TemporaryDirectory(prefix="granetc-accuracy-") as d:
        work = Path(d)
        cache = Path(args.cache) if args.cache else work / "rves"
        cache.mkdir(parents=True, exist_ok=True)
        for sec in SECTIONS:
            if sec not in sections:
                continue
            print(f"[{sec}]", flush=True)
            ts, load0 = time.perf_counter(), _load()
            if sec == "size":
                data[sec] = run_size(grid[sec], cache)
            elif sec == "replicates":
                data[sec] = run_replicates(grid[sec], cache)
            elif sec == "laws":
                data[sec] = run_laws(grid[sec], work)
            elif sec == "mesh":
                data[sec] = run_mesh(grid[sec])
            elif sec == "effects":
                data[sec] = run_effects(grid[sec], work)
            else:
                data[sec] = run_crossover(grid[sec], data.get("laws"), data.get("mesh"))
            data[sec]["section_seconds"] = time.perf_counter() - ts
            data[sec]["section_load_start"], data[sec]["section_load_end"] = load0, _load()
    run.update(finished=time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()), load_end=_load(),
               wall_seconds=time.perf_counter() - t0, sections=sections)
    # one entry per invocation: a full run replaces the history, a partial one (--only) is appended to it
    data["runs"] = (data.get("runs", []) if args.only else []) + [run]
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(out.name + ".tmp")
    tmp.write_text(json.dumps(data, indent=1, default=float) + "\n")
    os.replace(tmp, out)
    print(f"wrote {out} ({run['wall_seconds']:.0f} s, load {run['load_start']:.1f} -> {run['load_end']:.1f})")
    if not args.no_png:
        img = Path(args.img) if args.img else (IMG if out.resolve() == OUT.resolve() else out.parent)
        for p in plot(data, img):
            print(f"wrote {p}")
    if out.resolve() == OUT.resolve() and DOC.exists():
        rewrite_docs(data)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
