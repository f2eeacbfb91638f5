"""Plots of an ETC table (matplotlib, Agg, PNG): the paper's Figs. 9 and 13-14 with error bars, and
with gas-pressure / temperature axes k vs gas pressure (the Smoluchowski S-curve) and k vs temperature."""
from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from .store import atomic_write
from .table import EtcTable

__all__ = ["plot_table"]

_COMP = {"xx": 0, "yy": 1, "zz": 2}


def _series(table: EtcTable, component: str) -> tuple[np.ndarray, np.ndarray, str]:
    p = table.points
    if component == "k":
        return p["k_mean"], p["k_std"], "k = tr(K)/3"
    a = _COMP[component]
    return p["K_mean"][:, a, a], p["K_std"][:, a, a], f"K_{component}"


def _group_label(table: EtcTable, i: int, axes: list[str]) -> str:
    parts = []
    for a in axes:
        v = table.points[a][i]
        parts.append(f"{v}" if isinstance(v, str) else f"{a[0]}={v:.3g}")
    return ", ".join(parts) or "all"


_STATE_LABEL = {"gas_pressure": ("gas pressure p (Pa)", "p", "Pa"), "temperature": ("temperature T (K)", "T", "K")}


def _state_panel(ax, table: EtcTable, y: np.ndarray, ye: np.ndarray, ok: np.ndarray, along: str,
                 ylabel: str) -> None:
    """k vs one state axis (gas pressure: log x) at the highest stress, one curve per value of the other
    state axis and packing branch; the first value of every other axis."""
    from .table import AXES

    p = table.points
    idx = p["index"]
    col = {a: i for i, a in enumerate(AXES)}
    s = int(idx[ok, 0].max())
    m = ok & (idx[:, 0] == s)
    fixed = [a for a in AXES[2:] if a not in ("gas_pressure", "temperature")]
    for a in fixed:
        m &= idx[:, col[a]] == 0
    other = "temperature" if along == "gas_pressure" else "gas_pressure"
    keys = dict.fromkeys(zip(idx[m, col["packing"]], idx[m, col[other]]))
    for ip, io in keys:
        mm = m & (idx[:, col["packing"]] == ip) & (idx[:, col[other]] == io)
        x = np.asarray(p[along][mm], dtype=float)
        fin = np.isfinite(x)
        o = np.argsort(x[fin])
        ov = table.axes[other][io]
        lab = f"{table.axes['packing'][ip]}" + (f", {_STATE_LABEL[other][1]} = {ov:.4g} {_STATE_LABEL[other][2]}"
                                                 if np.isfinite(ov) else "")
        line = ax.errorbar(x[fin][o], y[mm][fin][o], yerr=ye[mm][fin][o], marker="o", ms=4, capsize=3, label=lab)
        if along == "gas_pressure" and np.any(~fin):  # the vacuum column: a dashed level
            ax.axhline(float(np.mean(y[mm][~fin])), ls="--", lw=0.8, color=line[0].get_color())
    if along == "gas_pressure":
        ax.set_xscale("log")
        ax.set_title(f"ETC vs gas pressure at σ = {table.axes['stress'][s]:.3g} Pa (dashed: vacuum)")
    else:
        ax.set_title(f"ETC vs temperature at σ = {table.axes['stress'][s]:.3g} Pa")
    ax.set_xlabel(_STATE_LABEL[along][0])
    ax.set_ylabel(f"{ylabel} (W/(m K))")
    ax.legend(fontsize=6)
    ax.grid(True, which="both", alpha=0.3)


def plot_table(table: EtcTable, out: str | os.PathLike, *, component: str = "k") -> Path:
    """Write a PNG: k vs stress (log-log), k vs porosity, and, with several diameters, k, solid
    fraction and coordination number vs diameter; with several gas pressures k vs pressure and
    with several temperatures k vs temperature (at the highest stress). Error bars: sample std
    over replicates."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    if component != "k" and component not in _COMP:
        raise ValueError(f"component must be k, xx, yy or zz, got {component!r}")
    p = table.points
    y, ye, ylabel = _series(table, component)
    ok = p["n_replicates"] > 0
    if not np.any(ok):
        raise ValueError("the table has no finished grid point to plot")
    ye = np.where(np.isfinite(ye), ye, 0.0)
    several_d = len(table.axes["diameter"]) > 1
    state_axes = [a for a in ("gas_pressure", "temperature") if np.sum(np.isfinite(table.axes[a])) > 1]
    ncol = (3 if several_d else 2) + len(state_axes)
    fig, axs = plt.subplots(1, ncol, figsize=(5.0 * ncol, 4.2), constrained_layout=True)
    others = table.varying_axes()
    idx = p["index"]
    # (a) holds one curve per combination of the other axes; with state axes that is many: keep it
    # to the stress dependence and show the state dependence in its own panels
    # (a) k vs stress along each branch (all other axes fixed): Fig. 9
    ax = axs[0]
    keys = [tuple(r) for r in idx[:, 1:]]
    for key in dict.fromkeys(keys):
        m = ok & np.array([k == key for k in keys])
        if not np.any(m):
            continue
        o = np.argsort(p["target_stress"][m])
        i0 = int(np.flatnonzero(m)[0])
        ax.errorbar(p["target_stress"][m][o], y[m][o], yerr=ye[m][o], marker="o", ms=4, capsize=3,
                    label=_group_label(table, i0, others))
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("target stress σ (Pa)")
    ax.set_ylabel(f"{ylabel} (W/(m K))")
    ax.set_title("ETC vs stress")
    if 1 < len(set(keys)) <= 8:
        ax.legend(fontsize=7)
    ax.grid(True, which="both", alpha=0.3)
    # (b) k vs porosity, one series per stress level
    ax = axs[1]
    cmap = plt.get_cmap("viridis")
    ns = len(table.axes["stress"])
    rest = [tuple(r) for r in idx[:, 2:]]  # axes other than stress and packing
    groups = list(dict.fromkeys(rest))
    markers = "sodv^<>p"
    for s in range(ns):
        for gi, g in enumerate(groups):
            m = ok & (idx[:, 0] == s) & np.array([r == g for r in rest])
            if not np.any(m):
                continue
            o = np.argsort(p["porosity_mean"][m])
            xe = np.where(np.isfinite(p["porosity_std"][m]), p["porosity_std"][m], 0.0)
            lab = f"σ = {table.axes['stress'][s]:.3g} Pa" if gi == 0 else None
            ax.errorbar(p["porosity_mean"][m][o], y[m][o], xerr=xe[o], yerr=ye[m][o], marker=markers[gi % 8],
                        ms=4, capsize=3, color=cmap(s / max(ns - 1, 1)), label=lab)
    ax.set_yscale("log")
    ax.set_xlabel("porosity φ (-)")
    ax.set_ylabel(f"{ylabel} (W/(m K))")
    ax.set_title("ETC vs porosity")
    ax.legend(fontsize=7)
    ax.grid(True, alpha=0.3)
    # (c) Figs. 13-14: k, solid fraction and coordination vs diameter (at the highest stress)
    if several_d:
        ax = axs[2]
        s = int(idx[ok, 0].max())
        m = ok & (idx[:, 0] == s)
        for key in dict.fromkeys(tuple(r) for r in idx[m][:, [1, 3, 4, 5]]):
            mm = m & np.all(idx[:, [1, 3, 4, 5]] == np.array(key), axis=1)
            o = np.argsort(p["diameter"][mm])
            d = p["diameter"][mm][o] * 1e3
            ax.errorbar(d, y[mm][o], yerr=ye[mm][o], marker="o", capsize=3, label=f"{ylabel} {table.axes['packing'][key[0]]}")
        ax.set_xlabel("mean diameter d (mm)")
        ax.set_ylabel(f"{ylabel} (W/(m K))")
        ax.set_title(f"ETC vs particle size at σ = {table.axes['stress'][s]:.3g} Pa")
        ax2 = ax.twinx()
        for key in dict.fromkeys(tuple(r) for r in idx[m][:, [1, 3, 4, 5]]):
            mm = m & np.all(idx[:, [1, 3, 4, 5]] == np.array(key), axis=1)
            o = np.argsort(p["diameter"][mm])
            sf_e = np.where(np.isfinite(p["solid_fraction_std"][mm]), p["solid_fraction_std"][mm], 0.0)
            ax2.errorbar(p["diameter"][mm][o] * 1e3, p["solid_fraction_mean"][mm][o], yerr=sf_e[o], ls="--",
                         color="gray", marker="^", capsize=3)
        ax2.set_ylabel("solid fraction (-)", color="gray")
        ax.legend(fontsize=7, loc="upper left")
        ax.grid(True, alpha=0.3)
    for k, along in enumerate(state_axes):
        _state_panel(axs[(3 if several_d else 2) + k], table, y, ye, ok, along, ylabel)
    name = table.provenance.get("sweep", {}).get("name", "")
    fig.suptitle(f"granetc ETC table {name!r}: mean ± std over replicates", fontsize=10)
    try:
        return atomic_write(out, lambda tmp: fig.savefig(tmp, dpi=120))
    finally:
        plt.close(fig)
