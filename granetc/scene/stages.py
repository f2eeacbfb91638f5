"""Stages shared by the DEM kinds (pack, rve, compare): their sections, the packing, mechanics, heat.

Only the stages a scene's effects call for run: a frozen packing never reaches ``dem.compress``, a
scene without ``contact-conduction`` never imports ``dem.thermal``, and ``rough-contact`` off means
``dem.thermal`` is called without it.
"""
from __future__ import annotations

import dataclasses
import sys
import time
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from dem.effects import EFFECTS, MECHANICS_EFFECTS, THERMAL_EFFECTS

from .core import Scene, check_settings
from .files import atomic_write, save_figure
from .schema import (DEFAULT_DIAMETER, LoadingSpec, OutputSpec, PackingSpec, build_dataclass, build_material,
                     package_section)

__all__ = ["mechanics_sections", "thermal_section", "path_sections", "path_settings_section", "build_packing",
           "mechanics", "thermal",
           "write_packing_files", "plot_profile", "thermal_summary"]


# ------------------------------------------------------------------------------------------- sections
def _file_info(path: Path) -> tuple[bool, tuple | None]:
    """(has contact forces, materials stored in the file or None) of a packing file."""
    import dem.io

    if path.suffix.lower() == ".npz":
        _, contacts, materials = dem.io.load_packing(path)
        return contacts is not None, materials
    dem.io.read_lammps_dump(path)  # a readable dump: no forces, no materials
    return False, None


def mechanics_sections(data: Mapping[str, Any], effects: frozenset[str], base_dir: Path, kind: str) -> dict:
    """Validated [material], [packing], [loading], [compression], [output] of a DEM kind.

    A packing file with contact forces is *frozen* (mechanics skipped) unless [loading].stress is given,
    which re-compresses it. ``materials`` is the material tuple indexed by the packing's material ids: the
    file's own materials when [material] is not given and the file stores them.
    """
    from dem import CompressionSettings

    out: dict[str, Any] = {"packing": None, "compression": None, "frozen": False}
    material = build_material(data.get("material", "zhang2011"), base_dir)
    if "rough-contact" in effects:
        if not material.roughness > 0:
            raise ValueError("effect 'rough-contact' needs [material].roughness > 0 (m), the RMS surface roughness")
        if material.vickers_microhardness is None and material.brinell_hardness is None:
            raise ValueError("effect 'rough-contact' needs [material].vickers_microhardness or brinell_hardness (Pa)")
    out["material"] = material
    out["materials"] = (material,)
    if "packing" not in data:
        raise ValueError(f"kind = {kind!r} needs a [packing] section (lattice = \"random\", \"sc\", ... or file)")
    packing = out["packing"] = build_dataclass(PackingSpec, data["packing"], "[packing]")
    out["loading"] = loading = build_dataclass(LoadingSpec, data.get("loading", {}), "[loading]")
    out["output"] = build_dataclass(OutputSpec, data.get("output", {}), "[output]")
    if data.get("compression"):  # an empty table means the package defaults
        out["compression"] = package_section("compression", CompressionSettings, data["compression"])
    if packing.lattice == "file":
        path = base_dir / packing.file if not Path(packing.file).is_absolute() else Path(packing.file)
        if not path.is_file():
            raise ValueError(f"[packing].file {str(path)!r} does not exist")
        has_forces, file_materials = _file_info(path)
        if file_materials is not None and "material" not in data:
            out["materials"] = file_materials
            out["material"] = file_materials[0]
        out["frozen"] = has_forces and loading.stress is None
    if out["frozen"]:
        if "compression" in data:
            raise ValueError("[compression] is unused: the packing file has contact forces and no [loading].stress "
                             "is given (a frozen packing), so mechanics is skipped; remove it")
        mech = MECHANICS_EFFECTS & effects
        if mech:
            raise ValueError(f"effect {sorted(mech)[0]!r} is unused: the packing file has contact forces and no "
                             "[loading].stress is given (a frozen packing), so mechanics is skipped; remove it")
    return out


def thermal_section(data: Mapping[str, Any], effects: frozenset[str]):
    """Validated [thermal] (``dem.thermal.ThermalSettings``) with the registry's setting rules.

    ``border_thickness`` may be given as a multiple of the mean diameter (``"2d"``); it is resolved
    against the packing at run time, so it is returned separately as ``border_diameters``.
    """
    from dem.thermal import ThermalSettings

    table = dict(data.get("thermal") or {})
    border_diameters = None
    bt = table.get("border_thickness")
    if isinstance(bt, str):
        s = bt.strip()
        try:
            if not s.endswith("d"):
                raise ValueError
            border_diameters = float(s[:-1])
        except ValueError:
            raise ValueError(f"[thermal].border_thickness must be metres (e.g. 8e-3) or a multiple of the mean "
                             f"diameter (e.g. \"2d\"), got {bt!r}") from None
        if not border_diameters > 0:
            raise ValueError(f"[thermal].border_thickness must be > 0, got {bt!r}")
        del table["border_thickness"]
    settings = package_section("thermal", ThermalSettings, table)
    check_settings(data, "thermal", settings, effects)
    return settings, border_diameters


def path_sections() -> tuple[str, ...]:
    """The scene tables of the heat-path effects other than [thermal] (``[gas]``, ``[radiation]``, ...)."""
    return tuple(dict.fromkeys(sec for e in EFFECTS.values() if e.heat_path for sec in e.sections
                               if sec != "thermal"))


def path_settings_section(data: Mapping[str, Any], effects: frozenset[str]) -> dict[str, Any]:
    """Effect name -> settings of its heat path, for every enabled effect with a heat path, a section and a
    ``settings_class``: ``settings_class.from_mapping`` of that table (its defaults when the table is absent).

    Generic over the registry: a new heat path with settings needs nothing here. Imports ``dem.thermal``
    only when such an effect is on.
    """
    wanted = [e for e in EFFECTS.values() if e.name in effects and e.heat_path and e.sections]
    if not wanted:
        return {}
    from dem.thermal import HEAT_PATHS

    out = {}
    for e in wanted:
        cls = HEAT_PATHS[e.name].settings_class
        if cls is not None:
            section = e.sections[0]
            out[e.name] = package_section(section, cls, data.get(section) or {})
    return out


# ------------------------------------------------------------------------------------------- packing
def build_packing(scene: Scene):
    """The initial packing of a scene: generated or read. Returns (Packing, ContactNetwork or None)."""
    import dem
    import dem.io

    spec: PackingSpec = scene.packing
    if spec.lattice == "file":
        path = scene.resolve(spec.file)
        if path.suffix.lower() == ".npz":
            packing, contacts, _ = dem.io.load_packing(path)
            return packing, contacts
        return dem.io.read_lammps_dump(path), None
    diameter = spec.diameter if spec.diameter is not None else DEFAULT_DIAMETER
    periodic = spec.periodic if spec.periodic is not None else (False, False, False)
    if spec.lattice == "chain":
        axis = spec.axis or 0
        p = dem.chain(spec.n, 0.5 * diameter, axis=axis)
        if any(periodic):
            # periodic lateral axes: a square array of chains 2.5 d apart (images never touch, and the
            # cell list's periodic edge of >= 2 (d + skin) holds); the end walls carry the stress
            per = np.asarray(periodic, dtype=bool)
            if per[axis]:
                raise ValueError("[packing].periodic: the chain axis must have walls (not periodic)")
            lo, hi = p.box_lo.copy(), p.box_hi.copy()
            lo[per], hi[per] = -1.25 * diameter, 1.25 * diameter
            p = dem.Packing(p.positions, p.radii, lo, hi, per)
        return p, None
    if spec.lattice in ("sc", "bcc", "fcc"):
        return dem.LATTICES[spec.lattice](spec.cells, 0.5 * diameter, periodic=periodic), None
    kw: dict[str, Any] = {"periodic": periodic, "seed": spec.seed if spec.seed is not None else 0}
    for k in ("diameter_std", "solid_fraction", "aspect"):
        if getattr(spec, k) is not None:
            kw[k] = getattr(spec, k)
    return dem.random_loose(spec.n, diameter, **kw), None


def _materials_for(scene: Scene, packing) -> tuple:
    mats = scene.materials
    top = int(packing.material_ids.max()) if packing.n else 0
    if top >= len(mats):
        if len(mats) != 1:
            raise ValueError(f"the packing uses material id {top} but only {len(mats)} materials are known")
        mats = mats * (top + 1)
    return mats


def _stress_argument(scene: Scene):
    stress = scene.loading.stress_xyz
    if scene.packing.lattice == "chain":  # a chain is loaded along its axis; the lateral walls stay put
        axis = scene.packing.axis or 0
        return tuple(stress[axis] if a == axis else 0.0 for a in range(3))
    return stress[0] if len(set(stress)) == 1 else stress


def _progress_printer(label: str):
    def show(step: int, info: dict) -> None:
        print(f"\r{label}: step {step}, unbalanced force ratio {info.get('unbalanced_force_ratio', float('nan')):.2e}, "
              f"stress error {info.get('stress_error', float('nan')):.2e}", end="", file=sys.stderr, flush=True)
    return show


def mechanics(scene: Scene, progress: bool = False) -> dict[str, Any]:
    """Packing + (unless frozen) compression: packing, contacts, materials, result, summary, timings."""
    import dem
    from dem.frozen import frozen_result

    t0 = time.perf_counter()
    packing, contacts = build_packing(scene)
    timings = {"packing": time.perf_counter() - t0}
    materials = _materials_for(scene, packing)
    settings = scene.compression if scene.compression is not None else dem.CompressionSettings()
    if scene.frozen:
        res = frozen_result(packing, contacts, materials, contact_model=settings.contact_model)
        source = "file (frozen: contact forces from the file)"
    else:
        t1 = time.perf_counter()
        res = dem.compress(packing, materials, _stress_argument(scene), effects=scene.effects & MECHANICS_EFFECTS,
                           settings=settings,
                           progress=_progress_printer(f"compress {packing.n} spheres") if progress else None)
        if progress:
            print(file=sys.stderr)
        timings["compress"] = time.perf_counter() - t1
        source = "file, compressed" if scene.packing.lattice == "file" else "generated, compressed"
    summary = res.summary()
    summary.pop("timings", None)
    summary["packing_source"] = source
    return {"packing": res.packing, "contacts": res.contacts, "materials": materials, "result": res,
            "summary": summary, "timings": timings}


# ------------------------------------------------------------------------------------------- heat
def _roughness(scene: Scene, packing, contacts, materials):
    """Per-contact roughness for [packing].rough_pairs (rough on those pairs, smooth elsewhere)."""
    pairs = scene.packing.rough_pairs
    if not pairs or "rough-contact" not in scene.effects:
        return None
    from dem.thermal import ContactRoughness

    base = ContactRoughness.from_materials(packing, contacts, materials)
    mask = rough_mask(contacts, pairs, packing.n)
    return dataclasses.replace(base, eta=np.where(mask, base.eta, 0.0), wall_eta=np.zeros_like(base.wall_eta))


def rough_mask(contacts, pairs, n: int) -> np.ndarray:
    """(M,) bool: the contacts listed in ``pairs`` (sphere index pairs of a packing of ``n``)."""
    p = np.asarray(pairs, dtype=np.int64).reshape(-1, 2)
    if p.size and p.max() >= n:
        raise ValueError(f"[packing].rough_pairs: sphere {int(p.max())} does not exist (the packing has {n})")
    key = np.minimum(contacts.i, contacts.j).astype(np.int64) * n + np.maximum(contacts.i, contacts.j)
    want = p.min(axis=1) * n + p.max(axis=1)
    found = np.isin(want, key)
    if not found.all():
        raise ValueError(f"[packing].rough_pairs: spheres {p[~found][0].tolist()} are not in contact")
    return np.isin(key, want)


def thermal(scene: Scene, mech: Mapping[str, Any], settings=None):
    """``dem.thermal.compute_etc`` with the scene's thermal effects; returns (EtcResult, seconds)."""
    from dem.thermal import ThermalSettings, compute_etc

    packing, contacts = mech["packing"], mech["contacts"]
    s = settings if settings is not None else (scene.thermal or ThermalSettings())
    if scene.sections.get("border_diameters") is not None and settings is None:
        s = s.replace(border_thickness=scene.border_diameters * 2.0 * float(packing.radii.mean()))
    path_settings = scene.sections.get("path_settings")
    if path_settings is None:
        path_settings = path_settings_section(scene.data, scene.effects)
    t0 = time.perf_counter()
    etc = compute_etc(packing, contacts, mech["materials"], s, effects=scene.effects & THERMAL_EFFECTS,
                      roughness=_roughness(scene, packing, contacts, mech["materials"]), path_settings=path_settings)
    return etc, time.perf_counter() - t0


def thermal_summary(etc) -> dict[str, Any]:
    """The ETC summary with only the measured entries of the tensor (NaN -> null elsewhere)."""
    s = etc.summary()
    s.pop("timings", None)
    return s


# ------------------------------------------------------------------------------------------- files
def write_packing_files(scene: Scene, out: Path, packing, contacts, materials,
                        fields: Mapping[str, np.ndarray] | None = None) -> list[str]:
    import dem.io

    written = []
    if scene.output.packing:
        atomic_write(out / "packing.npz", lambda p: dem.io.save_packing(p, packing, contacts, tuple(materials)))
        written.append("packing.npz")
    if scene.output.vtu:
        atomic_write(out / "packing.vtu", lambda p: dem.io.write_vtu(p, packing, dict(fields or {})))
        written.append("packing.vtu")
    return written


def plot_profile(path: Path, packing, temps: np.ndarray, axis: int, title: str) -> None:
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
    save_figure(fig, path)
