"""Running a validated scene: each kind calls its package through the agreed API, nothing more.

Only the stages a scene's effects call for run: a frozen packing never reaches ``dem.compress``,
a scene without ``contact-conduction`` never imports ``dem.thermal`` (so no thermal state exists),
and ``rough-contact`` off means ``dem.thermal`` is called without it (the roughness kernel is
never evaluated). Every file is written atomically.
"""
from __future__ import annotations

import dataclasses
import json
import logging
import os
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np

from .loader import Scene, factory

__all__ = ["run_scene", "build_packing", "read_packing_file", "MECHANICS_EFFECTS", "THERMAL_EFFECTS",
           "atomic_write_json"]

logger = logging.getLogger(__name__)

#: effects that dem.compress takes, and effects that dem.thermal takes
MECHANICS_EFFECTS = frozenset({"gravity", "friction", "rolling-resistance"})
THERMAL_EFFECTS = frozenset({"contact-conduction", "rough-contact", "wall-conduction", "thermal-expansion",
                             "transient", "heat-source"})


def _unavailable(what: str, exc: Exception) -> ValueError:
    return ValueError(f"{what} is not available yet in this build ({type(exc).__name__}: {exc})")


def _import(module: str, what: str):
    import importlib

    try:
        return importlib.import_module(module)
    except ImportError as exc:
        raise _unavailable(what, exc) from None


def _attr(mod, name: str, what: str):
    try:
        return getattr(mod, name)
    except AttributeError as exc:
        raise _unavailable(what, exc) from None


# ---------------------------------------------------------------- output helpers
def _plain(x: Any) -> Any:
    if isinstance(x, dict):
        return {str(k): _plain(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_plain(v) for v in x]
    if isinstance(x, np.ndarray):
        return _plain(x.tolist())
    if isinstance(x, (np.floating,)):
        return float(x)
    if isinstance(x, (np.integer,)):
        return int(x)
    if isinstance(x, (np.bool_,)):
        return bool(x)
    if isinstance(x, frozenset | set):
        return sorted(_plain(v) for v in x)
    if dataclasses.is_dataclass(x) and not isinstance(x, type):
        return _plain(dataclasses.asdict(x))
    if isinstance(x, Path):
        return str(x)
    return x


def atomic_write_json(path: Path, data: Any) -> None:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "w") as fh:
            json.dump(_plain(data), fh, indent=2, sort_keys=True)
            fh.write("\n")
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def _atomic(path: Path, write) -> Path:
    """Call ``write(tmp_path)`` then rename onto ``path`` (keeps the suffix so writers pick the format)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.stem}.tmp{path.suffix}")
    try:
        write(tmp)
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    return path


def _summary(obj) -> dict[str, Any]:
    s = getattr(obj, "summary", None)
    return _plain(s() if callable(s) else {})


# ---------------------------------------------------------------- packings
def read_packing_file(path: Path):
    """(Packing, ContactNetwork or None) from a packing file through ``dem.io``."""
    io = _import("dem.io", "reading packing files (dem.io)")
    path = Path(path)
    if path.suffix.lower() == ".npz":
        out = _attr(io, "load_packing", "dem.io.load_packing")(path)
    else:
        out = _attr(io, "read_lammps_dump", "dem.io.read_lammps_dump")(path)
    if isinstance(out, tuple):
        packing = out[0]
        contacts = out[1] if len(out) > 1 else None
    else:
        packing, contacts = out, getattr(out, "contacts", None)
    return packing, contacts


def build_packing(scene: Scene):
    """The initial packing of a scene (``[packing]``): generated or read. Returns (packing, contacts|None)."""
    spec = scene.packing
    if spec is None:
        raise ValueError(f"kind = {scene.kind!r} needs a [packing] section")
    import dem

    if spec.lattice == "file":
        return read_packing_file(scene.resolve(spec.file))
    radius = 0.5 * spec.diameter
    periodic = spec.periodic if spec.periodic is not None else (False, False, False)
    if spec.lattice == "chain":
        p = dem.chain(spec.n, radius, axis=spec.axis or 0)
        if spec.periodic is not None:
            # periodic lateral axes: a square array of chains 2.5 d apart (images never touch, and the
            # cell list's periodic edge of >= 2 (d + skin) holds); the end walls carry the stress
            per = np.asarray(periodic, dtype=bool)
            if per[spec.axis or 0]:
                raise ValueError("[packing].periodic: the chain axis must have walls (not periodic)")
            lo, hi = p.box_lo.copy(), p.box_hi.copy()
            lo[per], hi[per] = -1.25 * spec.diameter, 1.25 * spec.diameter
            p = dem.Packing(p.positions, p.radii, lo, hi, per)
        return p, None
    if spec.lattice in ("sc", "bcc", "fcc"):
        return dem.LATTICES[spec.lattice](spec.cells, radius, periodic=periodic), None
    random_loose = _attr(dem, "random_loose", "random packings (dem.random_loose)")
    kw: dict[str, Any] = {"periodic": periodic, "seed": spec.seed if spec.seed is not None else 0}
    for k in ("diameter_std", "solid_fraction", "aspect"):
        if getattr(spec, k) is not None:
            kw[k] = getattr(spec, k)
    return random_loose(spec.n, spec.diameter, **kw), None


def _compression_settings(scene: Scene):
    cls = factory("compression")
    return scene.compression if scene.compression is not None else cls.from_mapping({})


def _progress_printer(label: str):
    import sys

    def show(step: int, info: dict) -> None:
        print(f"\r{label}: step {step}, unbalanced force ratio {info.get('unbalanced_force_ratio', float('nan')):.2e}",
              end="", file=sys.stderr, flush=True)
    return show


def compress_scene(scene: Scene, packing, progress: bool = False):
    """``dem.compress`` with the scene's mechanics effects; returns (result, seconds)."""
    import dem

    compress = _attr(dem, "compress", "mechanics (dem.compress)")
    settings = _compression_settings(scene)
    stress = scene.loading.stress_xyz
    stress_arg = stress[0] if len(set(stress)) == 1 else stress
    t0 = time.perf_counter()
    res = compress(packing, (scene.material,), stress_arg, effects=scene.effects & MECHANICS_EFFECTS,
                   settings=settings, progress=_progress_printer(f"compress {packing.n} spheres") if progress else None)
    if progress:
        import sys

        print(file=sys.stderr)
    return res, time.perf_counter() - t0


def mechanics(scene: Scene, progress: bool = False) -> dict[str, Any]:
    """Packing + (unless frozen) compression. Returns a dict with packing, contacts, summary, timings."""
    t0 = time.perf_counter()
    packing, contacts = build_packing(scene)
    timings = {"packing": time.perf_counter() - t0}
    if scene.frozen:
        if contacts is None:
            raise ValueError("[packing].file has no contact forces; it cannot be used as a frozen packing")
        return {"packing": packing, "contacts": contacts, "summary": {"mechanics": "skipped (frozen packing)"},
                "timings": timings, "result": None}
    res, dt = compress_scene(scene, packing, progress)
    timings["compress"] = dt
    return {"packing": res.packing, "contacts": res.contacts, "summary": _summary(res), "timings": timings,
            "result": res}


def _roughness(scene: Scene, packing, contacts):
    """Per-contact roughness for [packing].rough_pairs (material surfaces on those pairs, smooth elsewhere)."""
    pairs = scene.packing.rough_pairs if scene.packing is not None else None
    if not pairs or "rough-contact" not in scene.effects:
        return None
    th = _import("dem.thermal", "the thermal network (dem.thermal)")
    cr = _attr(th, "ContactRoughness", "per-contact roughness (dem.thermal.ContactRoughness)")
    base = cr.from_materials(packing, contacts, (scene.material,))
    want = {(min(a, b), max(a, b)) for a, b in pairs}
    have = set(zip(contacts.i.tolist(), contacts.j.tolist()))
    missing = sorted(want - have)
    if missing:
        raise ValueError(f"[packing].rough_pairs: spheres {list(missing[0])} are not in contact")
    mask = np.array([(int(a), int(b)) in want for a, b in zip(contacts.i, contacts.j)], dtype=bool)
    return dataclasses.replace(base, eta=np.where(mask, base.eta, 0.0), wall_eta=np.zeros_like(base.wall_eta))


def thermal(scene: Scene, packing, contacts) -> tuple[Any, float]:
    """``dem.thermal.compute_etc`` with the scene's thermal effects; returns (EtcResult, seconds)."""
    th = _import("dem.thermal", "the thermal network (dem.thermal)")
    compute_etc = _attr(th, "compute_etc", "the ETC computation (dem.thermal.compute_etc)")
    settings = scene.thermal if scene.thermal is not None else factory("thermal").from_mapping({})
    t0 = time.perf_counter()
    etc = compute_etc(packing, contacts, (scene.material,), settings, effects=scene.effects & THERMAL_EFFECTS,
                      roughness=_roughness(scene, packing, contacts))
    return etc, time.perf_counter() - t0


# ---------------------------------------------------------------- plots and files
def _write_packing_files(scene: Scene, out: Path, packing, contacts, fields: dict | None = None) -> list[str]:
    written = []
    if scene.output.packing:
        try:
            import dem.io as io

            _atomic(out / "packing.npz", lambda p: io.save_packing(p, packing, contacts))
            written.append("packing.npz")
        except (ImportError, AttributeError, TypeError) as exc:
            logger.warning("packing.npz not written: %s", exc)
    if scene.output.vtu:
        try:
            import dem.io as io

            if fields:
                _atomic(out / "packing.vtu", lambda p: io.write_vtu(p, packing, fields))
            else:
                _atomic(out / "packing.vtu", lambda p: io.write_vtu(p, packing))
            written.append("packing.vtu")
        except (ImportError, AttributeError, TypeError) as exc:
            logger.warning("packing.vtu not written: %s", exc)
    return written


def _temperatures(etc, axis: int = 0):
    """Particle temperatures (N,) of the gradient along ``axis`` from an EtcResult, or None."""
    dirs = getattr(etc, "directions", None)
    if dirs:
        d = dirs.get("xyz"[axis]) or next(iter(dirs.values()))
        return np.asarray(d.temperatures, dtype=float)
    for name in ("temperatures", "particle_temperatures", "T"):
        t = getattr(etc, name, None)
        if t is None:
            continue
        if isinstance(t, dict):
            t = t.get("xyz"[axis], t.get(axis, next(iter(t.values()))))
        t = np.asarray(t, dtype=float)
        if t.ndim == 2:
            t = t[axis] if t.shape[0] <= 3 else t[:, axis]
        return t
    return None


def _plot_profile(path: Path, packing, temps, axis: int, title: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    x = packing.positions[:, axis]
    ok = np.isfinite(temps)
    fig, ax = plt.subplots(figsize=(5, 3.5))
    ax.plot(x[ok] * 1e3, temps[ok], ".", ms=3)
    ax.set_xlabel(f"{'xyz'[axis]} (mm)")
    ax.set_ylabel("T (K)")
    ax.set_title(title)
    fig.tight_layout()
    _atomic(path, lambda p: fig.savefig(p, dpi=120))
    plt.close(fig)


# ---------------------------------------------------------------- kinds
def _run_pack(scene: Scene, out: Path, progress: bool) -> dict[str, Any]:
    mech = mechanics(scene, progress)
    files = _write_packing_files(scene, out, mech["packing"], mech["contacts"])
    s = mech["summary"]
    report = [f"{mech['packing'].n} spheres; solid fraction {s.get('solid_fraction', float('nan')):.4f}; "
              f"coordination number {s.get('coordination_number', float('nan')):.3f}"]
    return {"mechanics": s, "timings": mech["timings"], "files": files, "report": report}


def _rve_one(scene: Scene, out: Path | None, progress: bool) -> dict[str, Any]:
    mech = mechanics(scene, progress)
    etc, dt = thermal(scene, mech["packing"], mech["contacts"])
    timings = dict(mech["timings"], thermal=dt)
    s = _summary(etc)
    res = {"mechanics": mech["summary"], "thermal": s, "timings": timings}
    k_e = {str(k): float(v) for k, v in dict(getattr(etc, "k_e", {}) or {}).items()}
    res["k_e"] = k_e
    tensor = getattr(etc, "tensor", None)
    if tensor is not None:
        res["etc_tensor"] = np.asarray(tensor, dtype=float).tolist()
    res["report"] = ["k_e: " + ", ".join(f"{k} {v:.6g} W/(m K)" for k, v in k_e.items())]
    if tensor is not None and scene.thermal is not None and len(scene.thermal.directions) == 3:
        ev = np.linalg.eigvalsh(0.5 * (np.asarray(tensor) + np.asarray(tensor).T))
        res["report"].append("ETC tensor eigenvalues: " + ", ".join(f"{v:.4g}" for v in ev) + " W/(m K)")
    if out is not None:
        axis = scene.thermal.axes[0] if scene.thermal is not None else 0
        temps = _temperatures(etc, axis)
        fields = {"temperature": temps} if temps is not None and temps.shape == (mech["packing"].n,) else None
        res["files"] = _write_packing_files(scene, out, mech["packing"], mech["contacts"], fields)
        if scene.output.png and temps is not None:
            _plot_profile(out / "temperature.png", mech["packing"], temps, axis,
                          f"{scene.name}: particle temperatures")
            res["files"].append("temperature.png")
        if temps is not None and temps.size <= 100:
            res["temperatures"] = temps.tolist()
        pairs = scene.packing.rough_pairs if scene.packing is not None else None
        if temps is not None and pairs:
            ci, cj = mech["contacts"].i, mech["contacts"].j
            drops = np.abs(temps[ci] - temps[cj])
            rough = {(min(a, b), max(a, b)) for a, b in pairs}
            is_rough = np.array([(int(a), int(b)) in rough for a, b in zip(ci, cj)], dtype=bool)
            res["rough_pair_jumps"] = {f"{a}-{b}": float(abs(temps[a] - temps[b])) for a, b in sorted(rough)}
            res["max_smooth_jump"] = float(drops[~is_rough].max()) if np.any(~is_rough) else None
            res["report"].append("temperature jump at the rough contact(s): " + ", ".join(
                f"{k}: {v:.6g} K" for k, v in res["rough_pair_jumps"].items())
                + (f"; largest smooth-contact jump {res['max_smooth_jump']:.6g} K"
                   if res["max_smooth_jump"] is not None else ""))
    return res


def _run_rve(scene: Scene, out: Path, progress: bool) -> dict[str, Any]:
    if not scene.cases:
        return _rve_one(scene, out, progress)
    rows = []
    report = [f"{'case':<24} {'N':>6} " + " ".join(f"{'k_e ' + d:>12}" for d in "xyz")]
    timings: dict[str, float] = {}
    for case in scene.cases:
        r = _rve_one(case, None, progress)
        n = r["mechanics"].get("n_particles") or r["thermal"].get("n_particles")
        rows.append({"name": case.name, "n_particles": n, "k_e": r["k_e"], "etc_tensor": r.get("etc_tensor"),
                     "mechanics": r["mechanics"], "thermal": r["thermal"], "timings": r["timings"]})
        report.append(f"{case.name:<24} {n!s:>6} " + " ".join(
            f"{r['k_e'][d]:>12.6g}" if d in r["k_e"] else f"{'':>12}" for d in "xyz"))
        for k, v in r["timings"].items():
            timings[k] = timings.get(k, 0.0) + v
    if scene.output.png:
        _plot_cases(out / "cases.png", scene.name, rows)
    return {"cases": rows, "timings": timings, "report": report,
            "files": ["cases.png"] if scene.output.png else []}


def _plot_cases(path: Path, name: str, rows) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 3.5))
    labels = [r["name"] for r in rows]
    vals = [next(iter(r["k_e"].values()), np.nan) for r in rows]
    ax.bar(range(len(rows)), vals)
    ax.set_xticks(range(len(rows)), labels, rotation=30, ha="right", fontsize=8)
    ax.set_ylabel("k_e (W/(m K))")
    ax.set_title(name)
    fig.tight_layout()
    _atomic(path, lambda p: fig.savefig(p, dpi=120))
    plt.close(fig)


def sweep_spec(scene: Scene):
    """The upscale sweep spec: [sweep] plus the scene's effects, [material], [compression], [thermal]."""
    table = dict(scene.data.get("sweep", {}))
    for key in ("mechanics_effects", "thermal_effects"):
        if key in table:
            raise ValueError(f"[sweep].{key}: list the effects once, in the top-level effects = [...]")
    for key in ("material", "compression", "thermal"):
        if key in scene.data:
            if key in table:
                raise ValueError(f"[sweep].{key} and [{key}] both given; keep one")
            table[key] = [scene.data[key]] if key == "material" else scene.data[key]
    table["mechanics_effects"] = sorted(scene.effects & MECHANICS_EFFECTS)
    table["thermal_effects"] = sorted(scene.effects & THERMAL_EFFECTS)
    try:
        return factory("sweep").from_mapping(table)
    except (TypeError, ValueError) as exc:
        if "not available yet" in str(exc):
            raise
        raise ValueError(f"[sweep] {str(exc).splitlines()[0]}") from None


def _run_sweep(scene: Scene, out: Path, progress: bool) -> dict[str, Any]:
    up = _import("upscale", "sweeps (upscale)")
    spec = sweep_spec(scene)
    run_sweep = _attr(up, "run_sweep", "sweeps (upscale.run_sweep)")
    t0 = time.perf_counter()
    sweep_out = run_sweep(spec, out / "sweep")
    t_sweep = time.perf_counter() - t0
    res: dict[str, Any] = {"sweep": _summary(sweep_out) if sweep_out is not None else {},
                           "timings": {"sweep": t_sweep}, "report": [], "files": ["sweep/"]}
    law_spec = scene.law
    if law_spec is not None:
        from .. import compare as _cmp

        t1 = time.perf_counter()
        law, fit = _cmp.fit_law_from_sweep(out / "sweep", law_spec.form)
        _cmp.save_law(law, out / law_spec.file)
        res["timings"]["law_fit"] = time.perf_counter() - t1
        res["law"] = {"form": law_spec.form, "file": law_spec.file, "fit": _plain(fit)}
        res["files"].append(law_spec.file)
        res["report"].append(f"law {law_spec.form}: {json.dumps(_plain(fit), default=str)[:200]}")
    return res


def _run_bed(scene: Scene, out: Path, progress: bool) -> dict[str, Any]:
    cont = _import("continuum", "the bed solver (continuum)")
    cfg = scene.bed
    if scene.output.dir is not None:
        cfg = dataclasses.replace(cfg, output=dataclasses.replace(cfg.output, directory=str(out)))
    solve = _attr(cont, "solve_transient" if cfg.time is not None else "solve_steady", "the bed solver")
    t0 = time.perf_counter()
    sol = solve(cfg)
    summary = _plain(sol.summary() if callable(getattr(sol, "summary", None)) else getattr(sol, "summary", sol))
    if not isinstance(summary, dict):
        summary = {"result": summary}
    rep = [f"T in [{summary.get('min_T', float('nan')):.6g}, {summary.get('max_T', float('nan')):.6g}] K"]
    return {"bed": summary, "timings": {"bed": time.perf_counter() - t0}, "report": rep,
            "files": [cfg.output.directory]}


def run_scene(scene: Scene, progress: bool = False) -> dict[str, Any]:
    """Run a validated scene; writes <out>/summary.json and returns the summary."""
    from .describe import plan

    out = scene.out_dir
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    if scene.kind == "pack":
        res = _run_pack(scene, out, progress)
    elif scene.kind == "rve":
        res = _run_rve(scene, out, progress)
    elif scene.kind == "sweep":
        res = _run_sweep(scene, out, progress)
    elif scene.kind == "bed":
        res = _run_bed(scene, out, progress)
    else:
        from .. import compare

        res = compare.run_compare(scene, out, progress)
    res = {"scene": scene.name, "kind": scene.kind, "plan": plan(scene), **res}
    res.setdefault("timings", {})["total"] = time.perf_counter() - t0
    if scene.output.json:
        atomic_write_json(out / "summary.json", res)
    return _plain(res)
