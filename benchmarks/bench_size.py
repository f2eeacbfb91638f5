"""Size study: the ETC of random frictional RVEs at 100 kPa against N, for walls, border and periodic.

Per N and seed two packings are made with ``dem.random_loose`` (zhang2011 material, mean diameter 6 mm,
default diameter std) and compressed by ``dem.compress`` to 100 kPa with friction:

* a packing between servo walls (``periodic=(False,)*3``): its ETC tensor with ``bc="walls"`` and with
  ``bc="border"`` (default shell, two mean diameters);
* a fully periodic packing compressed by the servo-controlled cell (``periodic=(True,)*3``): its ETC
  tensor with ``bc="periodic"``.

Recorded per (N, seed, mode): the isotropic k = trace(K)/3, the eigenvalues of K and their spread
(max - min)/k, the compression seconds and the thermal seconds. Compressed packings are cached as .npz
in ``--cache`` so a rerun of the thermal part is cheap. Results are written after every RVE (so a
partial run keeps what finished) to ``--out`` JSON, and the figure (k against N with error bars, seconds
per RVE in a second panel) to ``--png``. The reference value is the mean k at the largest N
with at least ``--min-ref-seeds`` (3) seeds, per mode and (for all modes) that of periodic.

Usage:
    PYTHONPATH=$PWD python benchmarks/bench_size.py --sizes 250 500 1000 2000 --seeds 0 1 2
    PYTHONPATH=$PWD python benchmarks/bench_size.py --plot-only      # table + figure from the JSON

Figures are measurements, never asserted.
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import dem  # noqa: E402
from dem.thermal import ThermalSettings, compute_etc  # noqa: E402

MODES = ("walls", "border", "periodic")
STRESS = 1e5  # Pa
DIAMETER = 6e-3  # m


def _packing(n: int, seed: int, periodic: bool, mat, cache: Path, max_steps: int):
    """Compressed packing (from the cache if present); returns (packing, contacts, info)."""
    tag = "periodic" if periodic else "walls"
    path = cache / f"size_{tag}_n{n}_s{seed}.npz"
    meta = path.with_suffix(".json")
    if path.exists() and meta.exists():
        pk, net, _ = dem.io.load_packing(path)
        info = json.loads(meta.read_text())
        info["cached"] = True
        return pk, net, info
    loose = dem.random_loose(n, DIAMETER, periodic=(periodic,) * 3, seed=seed)
    t = time.perf_counter()
    res = dem.compress(loose, mat, STRESS, effects=frozenset({"friction"}),
                       settings=dem.CompressionSettings(max_steps=max_steps))
    secs = time.perf_counter() - t
    info = {"compress_seconds": secs, "converged": bool(res.converged), "steps": int(res.n_steps),
            "porosity": float(res.porosity), "coordination": float(res.coordination_number),
            "stress_diag": np.diag(res.stress_tensor).tolist()}
    dem.io.save_packing(path, res.packing, res.contacts, (mat,))
    meta.write_text(json.dumps(info))
    info["cached"] = False
    return res.packing, res.contacts, info


def _etc(pk, net, mat, bc: str) -> dict:
    t = time.perf_counter()
    r = compute_etc(pk, net, mat, ThermalSettings(bc=bc, directions="xyz"))
    secs = time.perf_counter() - t
    ev = np.asarray(r.eigenvalues, float)
    k = float(np.trace(r.tensor)) / 3.0
    return {"k": k, "eigenvalues": ev.tolist(), "eig_spread": float((ev.max() - ev.min()) / k),
            "thermal_seconds": secs}


def run(args) -> dict:
    mat = dem.get_material("zhang2011")
    cache = Path(args.cache)
    cache.mkdir(parents=True, exist_ok=True)
    out_path = Path(args.out)
    data = json.loads(out_path.read_text()) if out_path.exists() and not args.fresh else {}
    records = {(r["n"], r["seed"], r["mode"]): r for r in data.get("records", [])}
    data.update({"stress_pa": STRESS, "diameter_m": DIAMETER, "material": "zhang2011",
                 "effects": ["friction", "contact-conduction"], "machine": platform.platform(),
                 "cpus": os.cpu_count()})
    # warm the JIT on a tiny RVE so compile/cache-load time is not in the first record
    if not args.no_warmup:
        for per in (False, True):
            w = dem.compress(dem.random_loose(60, DIAMETER, periodic=(per,) * 3, seed=99), mat, STRESS,
                             settings=dem.CompressionSettings(max_steps=20000))
            for bc in (("walls", "border") if not per else ("periodic",)):
                try:
                    compute_etc(w.packing, w.contacts, mat, ThermalSettings(bc=bc, directions="xyz"))
                except ValueError:
                    pass  # a 60-sphere warm-up may have an empty border interior; only compilation matters
    for n in args.sizes:
        for seed in args.seeds:
            for per, modes in ((False, ("walls", "border")), (True, ("periodic",))):
                if all((n, seed, m) in records and not args.redo_thermal for m in modes):
                    continue
                pk, net, info = _packing(n, seed, per, mat, cache, args.max_steps)
                for m in modes:
                    rec = {"n": n, "seed": seed, "mode": m, **_etc(pk, net, mat, m), **info,
                           "n_contacts": int(net.n_contacts), "load": os.getloadavg()[0]}
                    records[(n, seed, m)] = rec
                    print(f"N={n:5d} seed={seed} {m:8s} k={rec['k']:.4f} spread={rec['eig_spread']:.3f} "
                          f"compress {info['compress_seconds']:.1f} s{' (cached)' if info['cached'] else ''} "
                          f"thermal {rec['thermal_seconds']:.2f} s converged={info['converged']} "
                          f"load {rec['load']:.1f}", flush=True)
                    data["records"] = sorted(records.values(), key=lambda r: (r["n"], r["mode"], r["seed"]))
                    out_path.parent.mkdir(parents=True, exist_ok=True)
                    out_path.write_text(json.dumps(data, indent=1))
    return data


def summary(data: dict, min_ref_seeds: int = 3) -> dict:
    """Per mode and N: mean, std (ddof=1) and standard error of k, mean spread, mean seconds.

    The reference of a mode is its mean at the largest N with at least ``min_ref_seeds`` seeds.
    """
    table = {}
    for m in MODES:
        rows = [r for r in data.get("records", []) if r["mode"] == m]
        for n in sorted({r["n"] for r in rows}):
            rs = [r for r in rows if r["n"] == n]
            k = np.array([r["k"] for r in rs])
            table.setdefault(m, {})[n] = {
                "seeds": len(rs), "k_mean": float(k.mean()),
                "k_std": float(k.std(ddof=1)) if len(k) > 1 else float("nan"),
                "eig_spread": float(np.mean([r["eig_spread"] for r in rs])),
                "compress_s": float(np.mean([r["compress_seconds"] for r in rs])),
                "thermal_s": float(np.mean([r["thermal_seconds"] for r in rs])),
                "all_converged": all(r["converged"] for r in rs),
                "porosity": float(np.mean([r["porosity"] for r in rs]))}
    # references: each mode's own largest-N mean, and the periodic largest-N mean (no boundary layer) for all
    def ref_n(rows):
        full = [n for n, r in rows.items() if r["seeds"] >= min_ref_seeds]
        return max(full) if full else max(rows)

    common = table["periodic"][ref_n(table["periodic"])]["k_mean"] if "periodic" in table else float("nan")
    for m, rows in table.items():
        ref = rows[ref_n(rows)]["k_mean"]
        for n, row in rows.items():
            row["dev_from_own_ref"] = row["k_mean"] / ref - 1.0
            row["dev_from_periodic_ref"] = row["k_mean"] / common - 1.0
            row["sem"] = row["k_std"] / np.sqrt(row["seeds"])
    return table


def _f(x: float) -> str:
    return "–" if not np.isfinite(x) else f"{x:.4f}"


def print_table(table: dict) -> str:
    lines = ["| mode | N | seeds | k mean (W/m/K) | k std (seeds) | std. error | vs own largest N | "
             "vs periodic largest N | eig. spread | porosity | compress s | thermal s |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for m in MODES:
        for n, r in sorted(table.get(m, {}).items()):
            lines.append(f"| {m} | {n} | {r['seeds']} | {r['k_mean']:.4f} | {_f(r['k_std'])} | {_f(r['sem'])} | "
                         f"{100 * r['dev_from_own_ref']:+.1f} % | {100 * r['dev_from_periodic_ref']:+.1f} % | "
                         f"{100 * r['eig_spread']:.1f} % | {r['porosity']:.3f} | "
                         f"{r['compress_s']:.1f} | {r['thermal_s']:.2f} |"
                         + ("" if r["all_converged"] else " (not all converged)"))
    text = "\n".join(lines)
    print(text)
    return text


def plot(table: dict, png: Path) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 4))
    for i, m in enumerate(MODES):
        rows = table.get(m, {})
        if not rows:
            continue
        ns = np.array(sorted(rows))
        shift = 1.0 + 0.03 * (i - 1)  # offset the error bars so they do not overlap
        a1.errorbar(ns * shift, [rows[n]["k_mean"] for n in ns], yerr=np.nan_to_num([rows[n]["k_std"] for n in ns]),
                    marker="o", capsize=3, label=m)
        if m != "border":  # walls and border share the packing between walls: one compression line
            a2.plot(ns, [rows[n]["compress_s"] for n in ns], marker="o", color=f"C{i}",
                    label="compress, " + ("walls packing (walls, border)" if m == "walls" else "periodic cell"))
        a2.plot(ns, [rows[n]["thermal_s"] for n in ns], marker="s", ls="--", color=f"C{i}",
                label=f"thermal, bc={m} (xyz)")
    a1.set_xscale("log")
    a1.set_xlabel("N (spheres)")
    a1.set_ylabel("k = tr(K)/3 (W/m/K), mean +- std over seeds")
    a1.legend()
    a1.set_title("ETC of random RVEs at 100 kPa (zhang2011)")
    a2.set_xscale("log")
    a2.set_yscale("log")
    a2.set_xlabel("N (spheres)")
    a2.set_ylabel("seconds per RVE (2 cores shared with other jobs)")
    a2.legend(fontsize=7)
    fig.tight_layout()
    png.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(png, dpi=120)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--sizes", type=int, nargs="+", default=[250, 500, 1000, 2000])
    p.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    p.add_argument("--out", default=str(ROOT / "benchmarks/results/bench_size.json"))
    p.add_argument("--png", default=str(ROOT / "docs/img/size_study.png"))
    p.add_argument("--cache", default="/tmp/granetc_size_cache", help="directory of cached compressed packings")
    p.add_argument("--max-steps", type=int, default=2_000_000)
    p.add_argument("--fresh", action="store_true", help="ignore records already in --out")
    p.add_argument("--redo-thermal", action="store_true", help="recompute the thermal part (packings from cache)")
    p.add_argument("--no-warmup", action="store_true")
    p.add_argument("--min-ref-seeds", type=int, default=3,
                   help="reference = mean k at the largest N with at least this many seeds [default: 3]")
    p.add_argument("--plot-only", action="store_true", help="only the table and figure from --out")
    args = p.parse_args(argv)
    data = json.loads(Path(args.out).read_text()) if args.plot_only else run(args)
    table = summary(data, args.min_ref_seeds)
    data["summary"] = {m: {str(n): r for n, r in rows.items()} for m, rows in table.items()}
    Path(args.out).write_text(json.dumps(data, indent=1))
    print_table(table)
    plot(table, Path(args.png))


if __name__ == "__main__":
    main()
