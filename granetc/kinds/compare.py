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
The continuum step needs dolfinx.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
import time
from pathlib import Path
from typing import Any

import numpy as np

from dem.effects import effects_of_layers

from ..scene import stages
from ..scene.files import save_figure
from ..scene.options import add_common_arguments, overrides
from ..scene.schema import finite_positive, build_dataclass
from ..scene.templates import MATERIAL, OUTPUT

__all__ = ["CompareSpec", "slab_average"]

NAME = "compare"
SUMMARY = "a DEM-only bed vs the multiscale answer (RVE law + continuum) of the same box"
SECTIONS = ("material", "packing", "loading", "compression", "thermal", "compare", "output") + stages.path_sections()
#: a steady comparison: the explicit (transient) RVE solver is not part of it
#: the layers this kind runs (dem.effects.LAYERS)
LAYERS = ("mechanics", "thermal")
EFFECTS = effects_of_layers(*LAYERS) - {"transient"}
#: the ``granetc compare`` command writes the scene's output directory (else only what its options ask for)
CLI_OUT_DIR = True
NEEDS = ("contact-conduction", "wall-conduction")


@dataclass(frozen=True, slots=True)
class CompareSpec:
    """The multiscale vs DEM-only comparison: a DEM bed between a hot and a cold wall, and RVEs.

    The DEM bed is the ``[packing]`` (random) compressed to ``[loading].stress``; the RVEs are smaller
    random packings of the same material at the same stress, with border-region averages.

    Attributes:
        axis: heat-flow axis (0 = x) between the hot and the cold wall.
        hot_temperature: hot wall temperature (K).
        cold_temperature: cold wall temperature (K).
        slabs: number of slabs along ``axis`` in which particle temperatures are averaged.
        rve_n: spheres per RVE.
        rve_replicates: number of RVEs (different seeds) averaged into the law.
        mesh_cells: continuum cells along ``axis`` (the box is meshed with hexahedra/tetrahedra).
    """

    axis: int = 0
    hot_temperature: float = 283.0
    cold_temperature: float = 273.0
    slabs: int = 10
    rve_n: int = 500
    rve_replicates: int = 2
    mesh_cells: int = 20

    def __post_init__(self) -> None:
        if self.axis not in (0, 1, 2):
            raise ValueError(f"axis must be 0, 1 or 2, got {self.axis}")
        finite_positive("hot_temperature", self.hot_temperature, "K")
        finite_positive("cold_temperature", self.cold_temperature, "K")
        if self.hot_temperature <= self.cold_temperature:
            raise ValueError(f"hot_temperature ({self.hot_temperature} K) must exceed cold_temperature "
                             f"({self.cold_temperature} K)")
        for k in ("slabs", "rve_n", "rve_replicates", "mesh_cells"):
            if getattr(self, k) < 1:
                raise ValueError(f"{k} must be >= 1, got {getattr(self, k)}")


def build(data, effects, *, name, base_dir) -> dict:
    from ..scene.core import check_effect_parameters

    check_effect_parameters(NAME, data, effects, NEEDS)
    out = stages.mechanics_sections(data, effects, base_dir, NAME)
    if out["packing"].lattice != "random":
        raise ValueError("kind = 'compare' needs [packing].lattice = \"random\" (the DEM bed)")
    if out["packing"].rough_pairs is not None:
        raise ValueError("[packing].rough_pairs is only used by kind = 'rve'")
    thermal = dict(data.get("thermal") or {})
    for key in ("bc", "directions", "delta_t", "t0"):
        if key in thermal:
            raise ValueError(f"[thermal].{key} is set by the comparison itself (walls along [compare].axis for the "
                             "bed, border regions in three directions for the RVEs); remove it")
    cmp = out["compare"] = build_dataclass(CompareSpec, data.get("compare", {}), "[compare]")
    # the two set-ups the comparison runs, validated before anything does: the bed between its hot and cold
    # walls, and the RVEs with border regions in three directions
    bed_table = {k: v for k, v in thermal.items() if k != "border_thickness"}  # the RVEs' key
    out["bed_thermal"], _ = stages.thermal_section(
        {"thermal": {**bed_table, "bc": "walls", "directions": "xyz"[cmp.axis],
                     "delta_t": cmp.hot_temperature - cmp.cold_temperature,
                     "t0": 0.5 * (cmp.hot_temperature + cmp.cold_temperature)}}, effects)
    out["rve_thermal"], out["border_diameters"] = stages.thermal_section(
        {"thermal": {**thermal, "bc": "border", "directions": "xyz"}}, effects - {"wall-conduction"})
    out["path_settings"] = stages.path_settings_section(data, effects)
    return out


def default_out_dir(scene):
    return scene.output.dir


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


def _dem_bed(scene, progress: bool) -> dict[str, Any]:
    cmp = scene.compare
    t0 = time.perf_counter()
    mech = stages.mechanics(scene, progress)
    t_mech = time.perf_counter() - t0
    etc, t_th = stages.thermal(scene, mech, scene.bed_thermal)
    temps = np.asarray(etc.directions["xyz"[cmp.axis]].temperatures, dtype=float)
    p = mech["packing"]
    lo, hi = float(p.box_lo[cmp.axis]), float(p.box_hi[cmp.axis])
    centres, xs, tslab = slab_average(p.positions[:, cmp.axis], temps, lo, hi, cmp.slabs, p.radii ** 3)
    return {"packing": p, "etc": etc, "centres": centres, "x": xs, "T": tslab, "temps": temps,
            "heat_in": float(etc.directions["xyz"[cmp.axis]].heat_in), "k_e": float(dict(etc.k_e)["xyz"[cmp.axis]]),
            "mechanics": mech["summary"], "timings": {"dem_mechanics": t_mech, "dem_thermal": t_th}}


def _rve_law(scene, progress: bool) -> dict[str, Any]:
    from upscale.laws import ConstantLaw

    cmp = scene.compare
    tensors, porosities, t_rves = [], [], 0.0
    for rep in range(cmp.rve_replicates):
        pk = dataclasses.replace(scene.packing, n=cmp.rve_n, aspect=None,
                                 seed=(scene.packing.seed or 0) + 1000 + rep)
        rve = scene.with_sections(packing=pk, thermal=scene.rve_thermal)
        t0 = time.perf_counter()
        mech = stages.mechanics(rve, progress)
        etc, _ = stages.thermal(rve, mech)
        t_rves += time.perf_counter() - t0
        tensors.append(np.asarray(etc.tensor, dtype=float))
        porosities.append(float(mech["packing"].porosity))
    K = np.mean(tensors, axis=0)
    K = 0.5 * (K + K.T)
    ev = np.linalg.eigvalsh(K)
    if not np.all(ev > 0):
        raise ValueError(f"the mean RVE ETC tensor is not positive definite (eigenvalues "
                         f"{', '.join(f'{v:.3g}' for v in ev)} W/(m K)): the RVEs are too small; raise compare.rve_n")
    return {"law": ConstantLaw(K), "K": K, "K_spread": np.std(tensors, axis=0, ddof=1) if len(tensors) > 1
            else np.zeros((3, 3)), "rve_porosity": float(np.mean(porosities)), "timings": {"rves": t_rves}}


def _continuum(scene, law, packing, x_samples: np.ndarray, out: Path | None) -> dict[str, Any]:
    """Continuum solve of the bed's box; T sampled at ``x_samples`` along the axis; heat in (W)."""
    cmp = scene.compare
    a = cmp.axis
    lo, hi = packing.box_lo.astype(float), packing.box_hi.astype(float)
    area = float(np.prod(np.delete(hi - lo, a)))
    length = float(hi[a] - lo[a])
    dT = cmp.hot_temperature - cmp.cold_temperature
    t0 = time.perf_counter()
    from continuum import BedConfig, solve_steady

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
        "output": {"directory": str((out or Path(".")) / "continuum"), "xdmf": out is not None and scene.output.vtu,
                   "plots": False, "summary": out is not None},
    })
    sol = solve_steady(cfg)
    V = sol.temperature.function_space
    xyz = V.tabulate_dof_coordinates()
    vals = np.asarray(sol.temperature.x.array, dtype=float)[: xyz.shape[0]]
    xs = np.round(xyz[:, a], 12)
    ux, inv = np.unique(xs, return_inverse=True)
    prof = np.bincount(inv, weights=vals) / np.bincount(inv)
    q_hot = sol.summary["heat_flow_W"][tags[0]]
    return {"T": np.interp(x_samples, ux, prof), "heat_in": -float(q_hot),
            "method": "dolfinx", "summary": sol.summary, "timings": {"continuum": time.perf_counter() - t0}}


def _plot(path: Path, name: str, dem: dict, cont: dict, t_dem: float, t_ms: float) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(5.5, 3.8))
    ax.plot(dem["x"] * 1e3, dem["T"], "o", label=f"DEM-only slabs ({t_dem:.1f} s)")
    ax.plot(dem["x"] * 1e3, cont["T"], "-", label=f"multiscale: RVE law + continuum ({t_ms:.1f} s)")
    ax.set_xlabel("position along the heat flow (mm)")
    ax.set_ylabel("T (K)")
    ax.set_title(name)
    ax.legend(fontsize=8)
    fig.tight_layout()
    save_figure(fig, path)


def run(scene, out: Path | None, progress: bool) -> dict[str, Any]:
    """Run a ``kind = "compare"`` scene (see the module docstring); returns its summary."""
    t0 = time.perf_counter()
    dem = _dem_bed(scene, progress)
    t_dem = time.perf_counter() - t0
    t1 = time.perf_counter()
    law = _rve_law(scene, progress)
    x = np.where(np.isfinite(dem["x"]), dem["x"], dem["centres"])
    cont = _continuum(scene, law["law"], dem["packing"], x, out)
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
    if out is not None and scene.output.png:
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


def plan(scene) -> dict[str, Any]:
    return {"continuum": {"transient": False, "heat_source": False}}


def template() -> str:
    return f"""kind = "compare"
# A DEM bed between a hot and a cold wall vs the continuum solution with a law fitted from RVEs
effects = ["friction", "contact-conduction", "wall-conduction"]

{MATERIAL}
[packing]
lattice = "random"      # the DEM bed
n = 2000
diameter = 4.0e-3       # m
diameter_std = 0.25
aspect = [2.0, 1.0, 1.0]
seed = 1

[loading]
stress = 1.0e5          # Pa, the same for the bed and the RVEs

[compare]
axis = 0                # heat flows along x, hot wall at x-lo
hot_temperature = 283.0 # K
cold_temperature = 273.0
slabs = 8               # DEM particle temperatures averaged in slabs along axis
rve_n = 400             # spheres per RVE
rve_replicates = 2      # RVEs averaged into the law
mesh_cells = 16         # continuum cells along axis

{OUTPUT}"""


# ------------------------------------------------------------------------------------------- CLI
DESCRIPTION = ("Run a multiscale vs DEM-only comparison scene (kind = \"compare\"): the same bed by the DEM network and "
               "by an RVE law in the continuum solver, with the difference and the time each took. Same as granetc run.")
EPILOG = "example: granetc compare examples/compare.toml --out out_compare --json"


def add_arguments(p) -> None:
    p.add_argument("scene", help="compare scene TOML file (kind = \"compare\")")
    p.add_argument("--out", metavar="DIR", help="output directory [default: [output].dir, else out_<scene name>]")
    add_common_arguments(p)


def scene_from_args(args):
    from ..scene.core import read_toml

    path = Path(args.scene)
    data = read_toml(path)
    if args.out:
        data["output"] = {**dict(data.get("output") or {}), "dir": args.out}
    return overrides(data, args), path.stem, path.resolve().parent


def finish_cli(scene, result: dict[str, Any], state: dict[str, Any], args) -> int:
    return 0
