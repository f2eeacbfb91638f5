"""The ETC table: per grid point, mean and spread of the ETC tensor and of the packing state.

File format: one HDF5 file (h5py), self-describing::

    /                 attrs: format="granetc-etc-table", format_version, created,
                             provenance (JSON: spec, fingerprint, ladders and seeds,
                             package versions, failures), description
    /axes/<name>      grid axes: stress (Pa), packing (labels), diameter (m),
                      material (names), roughness (m, NaN = material's), hardness (Pa, NaN = material's),
                      gas_pressure (Pa, NaN = vacuum), temperature (K, NaN = the settings' default)
    /points/<column>  one row per grid point (ordered packing, diameter, material,
                      roughness, hardness, gas_pressure, temperature, then stress ascending);
                      attrs units, description
    /rves/<column>    one row per RVE (the raw replicates the statistics come from)

Every dataset carries ``units`` and ``description`` attributes. ``*_std`` columns
are sample standard deviations (ddof = 1) over the replicates, NaN with fewer
than two. Tables written before the gas-pressure and temperature axes existed load with
both axes ``[NaN]`` (vacuum, default temperature). ``k`` is the isotropic part trace(K)/3; ``ke`` the paper's scalar
``k_e = -<q>_i / g_i`` per direction x, y, z (NaN where not computed).
"""
from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from .store import SweepStore, atomic_write, now_utc

__all__ = ["EtcTable", "build_table", "save_table", "load_table", "format_table", "TABLE_FORMAT", "AXES"]

TABLE_FORMAT = "granetc-etc-table"
TABLE_VERSION = 1
#: grid axes in index order (stress first)
AXES = ("stress", "packing", "diameter", "material", "roughness", "hardness", "gas_pressure", "temperature")
#: axes added after the first tables were written (padded with [NaN] when an old table is loaded)
_LATE_AXES = ("gas_pressure", "temperature")
_DIRS = ("x", "y", "z")

#: column -> (units, description), for points (``*_mean``/``*_std`` share their base entry) and RVEs
COLUMNS: dict[str, tuple[str, str]] = {
    "index": ("1", "indices into /axes (stress, packing, diameter, material, roughness, hardness, gas_pressure, "
                   "temperature)"),
    "target_stress": ("Pa", "target (servo) stress of the compression, compressive positive"),
    "packing": ("", "packing protocol label (porosity branch)"),
    "diameter": ("m", "mean particle diameter"),
    "material": ("", "material name or table"),
    "roughness": ("m", "RMS surface roughness override (NaN: the material's)"),
    "hardness": ("Pa", "Vickers microhardness override (NaN: the material's)"),
    "gas_pressure": ("Pa", "gas pressure in the pores (NaN: vacuum, gas-conduction off)"),
    "temperature": ("K", "RVE temperature seen by the gas and radiation paths (NaN: the settings' default)"),
    "n_replicates": ("1", "replicates that finished (the statistics are over these)"),
    "n_failed": ("1", "replicates whose ladder failed at or before this stress"),
    "n_missing": ("1", "replicates not run (yet)"),
    "K": ("W/(m K)", "ETC tensor"),
    "k": ("W/(m K)", "isotropic ETC trace(K)/3"),
    "ke": ("W/(m K)", "scalar ETC k_e = -<q>_i/g_i per direction x, y, z"),
    "stress": ("Pa", "Love-Weber stress tensor as reported by dem"),
    "mean_stress": ("Pa", "mean normal stress |trace(sigma)|/3, compressive positive"),
    "solid_fraction": ("1", "solid volume fraction"),
    "porosity": ("1", "porosity 1 - solid fraction"),
    "coordination": ("1", "mechanical coordination number (rattlers excluded)"),
    "n_rattlers": ("1", "rattlers (particles with < 2 contacts... as counted by dem)"),
    "n_floating": ("1", "particles not thermally connected to a boundary"),
    "asymmetry": ("1", "relative asymmetry of K, |K - K^T| / |K|"),
    "n_particles": ("1", "particles in the RVE"),
    "point": ("1", "row of /points this RVE belongs to"),
    "ladder": ("", "ladder key in the sweep store"),
    "replicate": ("1", "replicate number"),
    "seed": ("1", "packing seed (upscale.spec.ladder_seed)"),
    "converged": ("1", "1 if the compression reached the static tolerances, 0 if max_steps ran out"),
    "n_unconverged": ("1", "replicates whose compression did not reach the static tolerances"),
    "time_compress": ("s", "wall time of the compression step"),
    "time_thermal": ("s", "wall time of the thermal solve"),
}


def _units(name: str) -> tuple[str, str]:
    base = name
    for suf in ("_mean", "_std"):
        if name.endswith(suf):
            base = name[: -len(suf)]
    u, d = COLUMNS.get(base, ("", ""))
    if name.endswith("_std"):
        d = "sample standard deviation of " + d
    elif name.endswith("_mean"):
        d = "mean of " + d
    return u, d


@dataclass
class EtcTable:
    """An ETC table in memory (see the module docstring for the columns).

    Attributes:
        axes: grid axis name -> values.
        points: column -> array with one row per grid point.
        rves: column -> array with one row per RVE.
        provenance: inputs, seeds, versions, date, failures.
    """

    axes: dict[str, np.ndarray]
    points: dict[str, np.ndarray]
    rves: dict[str, np.ndarray]
    provenance: dict[str, Any] = field(default_factory=dict)

    @property
    def n_points(self) -> int:
        return int(len(self.points["target_stress"]))

    def units(self, column: str) -> str:
        return _units(column)[0]

    def varying_axes(self) -> list[str]:
        """Axes (other than stress) with more than one value."""
        return [a for a in AXES[1:] if len(self.axes[a]) > 1]

    def mask(self, **selection: Any) -> np.ndarray:
        """Rows whose axis values match ``selection`` (e.g. ``diameter=6e-3, packing="random"``).

        Values match exactly for strings and to a relative 1e-9 for numbers; an
        axis may also be given by its index with ``<axis>_index=i``.
        """
        m = np.ones(self.n_points, dtype=bool)
        col = {a: i for i, a in enumerate(AXES)}
        for key, val in selection.items():
            if key.endswith("_index"):
                ax = key[: -len("_index")]
                if ax not in col:
                    raise ValueError(f"unknown axis {ax!r}; axes: {', '.join(AXES)}")
                m &= self.points["index"][:, col[ax]] == int(val)
                continue
            if key not in col:
                raise ValueError(f"unknown axis {key!r}; axes: {', '.join(AXES)}")
            values = self.axes[key]
            if values.dtype.kind in "OUS":
                hits = [i for i, v in enumerate(values) if str(v) == str(val)]
            else:
                v = float(val)
                hits = [i for i, x in enumerate(values)
                        if (math.isnan(x) and math.isnan(v)) or abs(x - v) <= 1e-9 * max(abs(x), abs(v))]
            if not hits:
                raise ValueError(f"{key}={val!r} is not in the table; values: {', '.join(map(str, values))}")
            m &= np.isin(self.points["index"][:, col[key]], hits)
        return m

    def data_equal(self, other: "EtcTable") -> bool:
        """Same axes, points and RVE columns (NaN == NaN), ignoring dates, timings and versions."""
        def same(a: dict, b: dict, skip=()) -> bool:
            if set(a) - set(skip) != set(b) - set(skip):
                return False
            for k in a:
                if k in skip:
                    continue
                x, y = np.asarray(a[k]), np.asarray(b[k])
                if x.shape != y.shape:
                    return False
                if x.dtype.kind in "fc":
                    if not np.array_equal(x, y, equal_nan=True):
                        return False
                elif not np.array_equal(x.astype(str), y.astype(str)):
                    return False
            return True
        return same(self.axes, other.axes) and same(self.points, other.points) and \
            same(self.rves, other.rves, skip=("time_compress", "time_thermal"))


def _stats(values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Mean and sample std over axis 0 ignoring NaN; (NaN, NaN) with no values, std NaN with one."""
    v = np.asarray(values, dtype=float)
    shape = v.shape[1:]
    if v.shape[0] == 0:
        return np.full(shape, np.nan), np.full(shape, np.nan)
    cnt = np.sum(np.isfinite(v), axis=0)
    with np.errstate(invalid="ignore", divide="ignore"):
        s = np.where(np.isfinite(v), v, 0.0).sum(axis=0)
        mean = np.where(cnt > 0, s / np.maximum(cnt, 1), np.nan)
        dev = np.where(np.isfinite(v), v - mean, 0.0)
        var = np.where(cnt > 1, (dev ** 2).sum(axis=0) / np.maximum(cnt - 1, 1), np.nan)
    return mean, np.sqrt(var)


def _isotropic(K: np.ndarray, ke: np.ndarray) -> float:
    d = np.diag(K)
    if np.all(np.isfinite(d)):
        return float(np.mean(d))
    fin = ke[np.isfinite(ke)]
    return float(np.mean(fin)) if fin.size else float("nan")


def build_table(store: SweepStore | str | os.PathLike) -> EtcTable:
    """Aggregate the records of a sweep store into an :class:`EtcTable`."""
    if not isinstance(store, SweepStore):
        store = SweepStore(store)
    man = store.read_manifest()
    from .spec import SweepSpec

    spec = SweepSpec.from_mapping(man["spec"])
    ax = spec.axes
    axes: dict[str, np.ndarray] = {
        "stress": np.asarray(spec.stress, dtype=float),
        "packing": np.asarray(ax["packing"], dtype=object),
        "diameter": np.asarray(spec.diameter, dtype=float),
        "material": np.asarray(ax["material"], dtype=object),
        "roughness": np.asarray([np.nan if r is None else r for r in spec.roughness], dtype=float),
        "hardness": np.asarray([np.nan if h is None else h for h in spec.hardness], dtype=float),
        "gas_pressure": np.asarray([np.nan if g is None else g for g in spec.gas_pressure], dtype=float),
        "temperature": np.asarray([np.nan if t is None else t for t in spec.temperature], dtype=float),
    }
    records = store.records()
    failures = store.failures()
    fail_rung = {f["ladder"]: int(f["rung"]) for f in failures}
    # grid points in the order (packing, diameter, material, roughness, hardness, gas_pressure,
    # temperature, stress); ladders of stores made before the gas axes have 5 indices
    n_other = len(AXES) - 1

    def _ix(index: Any) -> tuple[int, ...]:
        t = tuple(int(i) for i in index)
        return t + (0,) * (n_other - len(t))

    other = sorted({_ix(L["index"]) for L in man["ladders"]})
    ns = len(spec.stress)
    point_of: dict[tuple[int, ...], int] = {}
    index_rows = []
    for o in other:
        for s in range(ns):
            point_of[(s,) + o] = len(index_rows)
            index_rows.append((s,) + o)
    P = len(index_rows)
    index = np.asarray(index_rows, dtype=np.int64).reshape(P, len(AXES))
    # RVE columns
    R = len(records)
    rv: dict[str, Any] = {
        "point": np.zeros(R, dtype=np.int64), "ladder": np.empty(R, dtype=object),
        "replicate": np.zeros(R, dtype=np.int64), "seed": np.zeros(R, dtype=np.int64),
        "K": np.full((R, 3, 3), np.nan), "k": np.full(R, np.nan), "ke": np.full((R, 3), np.nan),
        "stress": np.full((R, 3, 3), np.nan), "mean_stress": np.full(R, np.nan),
        "solid_fraction": np.full(R, np.nan), "porosity": np.full(R, np.nan), "coordination": np.full(R, np.nan),
        "n_rattlers": np.zeros(R), "n_floating": np.zeros(R), "n_particles": np.zeros(R, dtype=np.int64),
        "asymmetry": np.full(R, np.nan), "converged": np.ones(R, dtype=np.int64), "time_compress": np.full(R, np.nan), "time_thermal": np.full(R, np.nan),
    }
    for r, rec in enumerate(records):
        rv["point"][r] = point_of[(int(rec["rung"]),) + _ix(rec["index"])]
        rv["ladder"][r] = rec["ladder"]
        rv["replicate"][r] = int(rec["replicate"])
        rv["seed"][r] = int(rec["seed"])
        K = np.asarray(rec["K"], dtype=float)
        rv["K"][r] = K
        ke = np.asarray([rec.get("k_e", {}).get(d, np.nan) for d in _DIRS], dtype=float)
        rv["ke"][r] = ke
        rv["k"][r] = _isotropic(K, ke)
        st = np.asarray(rec["stress_tensor"], dtype=float)
        rv["stress"][r] = st
        rv["mean_stress"][r] = float(rec.get("mean_stress", abs(np.trace(st) / 3.0)))
        rv["solid_fraction"][r] = float(rec["solid_fraction"])
        rv["porosity"][r] = float(rec.get("porosity", 1.0 - float(rec["solid_fraction"])))
        rv["coordination"][r] = float(rec["coordination_number"])
        rv["n_rattlers"][r] = float(rec.get("n_rattlers", 0))
        rv["n_floating"][r] = float(rec.get("n_floating", 0))
        rv["n_particles"][r] = int(rec.get("n_particles", 0))
        rv["asymmetry"][r] = float(rec.get("asymmetry", np.nan))
        rv["converged"][r] = int(bool(rec.get("converged", True)))
        t = rec.get("timings", {})
        rv["time_compress"][r] = float(t.get("compress", np.nan))
        rv["time_thermal"][r] = float(t.get("thermal", np.nan))
    # point columns
    pt: dict[str, Any] = {
        "index": index,
        "target_stress": axes["stress"][index[:, 0]],
        "packing": axes["packing"][index[:, 1]],
        "diameter": axes["diameter"][index[:, 2]],
        "material": axes["material"][index[:, 3]],
        "roughness": axes["roughness"][index[:, 4]],
        "hardness": axes["hardness"][index[:, 5]],
        "gas_pressure": axes["gas_pressure"][index[:, 6]],
        "temperature": axes["temperature"][index[:, 7]],
        "n_replicates": np.bincount(rv["point"], minlength=P).astype(np.int64),
    }
    n_failed = np.zeros(P, dtype=np.int64)
    for L in man["ladders"]:
        fr = fail_rung.get(L["key"])
        if fr is None:
            continue
        for s in range(fr, ns):
            if not store.record_path(L["key"], s).is_file():
                n_failed[point_of[(s,) + _ix(L["index"])]] += 1
    pt["n_failed"] = n_failed
    pt["n_unconverged"] = np.bincount(rv["point"], weights=1 - rv["converged"], minlength=P).astype(np.int64)
    pt["n_missing"] = spec.replicates - pt["n_replicates"] - n_failed
    order = np.argsort(rv["point"], kind="stable")
    groups = np.split(order, np.cumsum(np.bincount(rv["point"], minlength=P))[:-1])
    for name in ("K", "k", "ke", "stress", "mean_stress", "solid_fraction", "porosity", "coordination",
                 "asymmetry"):
        shape = rv[name].shape[1:]
        mean = np.full((P,) + shape, np.nan)
        std = np.full((P,) + shape, np.nan)
        for p, g in enumerate(groups):
            mean[p], std[p] = _stats(rv[name][g])
        pt[name + "_mean"], pt[name + "_std"] = mean, std
    for name in ("n_rattlers", "n_floating"):
        pt[name + "_mean"] = np.array([rv[name][g].mean() if len(g) else np.nan for g in groups])
    provenance = {
        "format": TABLE_FORMAT, "format_version": TABLE_VERSION, "created": now_utc(),
        "sweep": {"name": spec.name, "fingerprint": man["fingerprint"], "spec": man["spec"],
                  "store_created": man.get("created")},
        "seeds": {L["key"]: L["seed"] for L in man["ladders"]},
        "versions": man.get("versions", {}),
        "failures": [{k: f.get(k) for k in ("ladder", "rung", "error", "traceback")} for f in failures],
        "stress_variable_note": "target_stress is the servo target; mean_stress_mean the measured mean normal stress",
    }
    return EtcTable(axes, pt, rv, provenance)


def _write_columns(g, cols: Mapping[str, np.ndarray]) -> None:
    import h5py

    for name, arr in cols.items():
        a = np.asarray(arr)
        if a.dtype.kind in "OUS":
            ds = g.create_dataset(name, data=np.asarray([str(x) for x in a], dtype=object),
                                  dtype=h5py.string_dtype())
        else:
            ds = g.create_dataset(name, data=a)
        u, d = _units(name)
        ds.attrs["units"] = u
        ds.attrs["description"] = d


def save_table(table: EtcTable, path: str | os.PathLike) -> Path:
    """Write ``table`` to an HDF5 file atomically (tmp file + ``os.replace``)."""
    import h5py

    def write(tmp: str) -> None:
        with h5py.File(tmp, "w") as f:
            f.attrs["format"] = TABLE_FORMAT
            f.attrs["format_version"] = TABLE_VERSION
            f.attrs["created"] = table.provenance.get("created", now_utc())
            f.attrs["description"] = ("granetc ETC table: mean and sample std over replicate RVEs of the "
                                      "effective thermal conductivity tensor and the packing state per grid point")
            f.attrs["provenance"] = json.dumps(table.provenance, allow_nan=True)
            _write_columns(f.create_group("axes"), table.axes)
            _write_columns(f.create_group("points"), table.points)
            _write_columns(f.create_group("rves"), table.rves)

    return atomic_write(path, write)


def load_table(path: str | os.PathLike) -> EtcTable:
    """Read a table written by :func:`save_table` (or ``granetc sweep``); a sweep directory also works."""
    import h5py

    path = Path(path)
    if path.is_dir():
        path = path / "table.h5"
    if not path.is_file():
        raise ValueError(f"table file {str(path)!r} does not exist")
    try:
        f = h5py.File(path, "r")
    except OSError as exc:
        raise ValueError(f"{str(path)!r} is not an HDF5 file ({exc})") from None
    with f:
        if f.attrs.get("format") != TABLE_FORMAT:
            raise ValueError(f"{str(path)!r} is not a granetc ETC table (format attribute missing)")

        def read(g) -> dict[str, np.ndarray]:
            out = {}
            for k, ds in g.items():
                if h5py.check_string_dtype(ds.dtype) is not None:
                    out[k] = np.asarray([x.decode() if isinstance(x, bytes) else str(x) for x in ds[()]],
                                        dtype=object)
                else:
                    out[k] = ds[()]
            return out
        axes, points = read(f["axes"]), read(f["points"])
        _pad_late_axes(axes, points)
        return EtcTable(axes, points, read(f["rves"]), json.loads(f.attrs["provenance"]))


def _pad_late_axes(axes: dict[str, np.ndarray], points: dict[str, np.ndarray]) -> None:
    """A table written before the gas-pressure/temperature axes: add them as [NaN] (vacuum, default T)."""
    for name in _LATE_AXES:
        if name in axes:
            continue
        axes[name] = np.array([np.nan])
        n = len(points["target_stress"])
        points[name] = np.full(n, np.nan)
        points["index"] = np.column_stack([points["index"], np.zeros(n, dtype=np.int64)])


def _pm(m: float, s: float, fmt: str = ".4g") -> str:
    if not math.isfinite(m):
        return "-"
    return f"{m:{fmt}}" + (f" ± {s:.2g}" if math.isfinite(s) else "")


def format_table(table: EtcTable) -> str:
    """A readable text rendering: provenance header, then one line per grid point."""
    pv = table.provenance
    sw = pv.get("sweep", {})
    lines = [f"granetc ETC table: sweep {sw.get('name', '?')!r} (fingerprint {sw.get('fingerprint', '?')}), "
             f"created {pv.get('created', '?')}",
             f"  {table.n_points} grid points, {len(table.rves['point'])} RVEs, "
             f"{int(np.sum(table.points['n_failed']))} failed, {int(np.sum(table.points['n_missing']))} missing; "
             f"versions: " + ", ".join(f"{k} {v}" for k, v in pv.get("versions", {}).items()),
             "  units: stress Pa, d m, gas_pressure Pa (nan: vacuum), temperature K, k W/(m K); "
             "values are mean ± sample std over replicates"]
    extra = table.varying_axes()
    head = ["sigma", *extra, "n", "fail", "porosity", "Z", "k", "k_xx", "k_yy", "k_zz"]
    rows = []
    p = table.points
    for i in range(table.n_points):
        row = [f"{p['target_stress'][i]:.4g}"]
        for a in extra:
            v = p[a][i]
            row.append(str(v) if isinstance(v, str) else f"{v:.4g}")
        row += [str(p["n_replicates"][i]), str(p["n_failed"][i]),
                _pm(p["porosity_mean"][i], p["porosity_std"][i], ".4f"),
                _pm(p["coordination_mean"][i], p["coordination_std"][i], ".3f"),
                _pm(p["k_mean"][i], p["k_std"][i])]
        row += [_pm(p["K_mean"][i, a, a], p["K_std"][i, a, a]) for a in range(3)]
        rows.append(row)
    widths = [max(len(h), *(len(r[c]) for r in rows)) if rows else len(h) for c, h in enumerate(head)]
    lines.append("  ".join(h.rjust(w) for h, w in zip(head, widths)))
    lines += ["  ".join(c.rjust(w) for c, w in zip(r, widths)) for r in rows]
    for fl in pv.get("failures", []):
        lines.append(f"  failed: {fl['ladder']} at stress rung {fl['rung']}: {fl['error']}")
    return "\n".join(lines)
