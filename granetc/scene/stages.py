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
    if path.suffix.lower() == ".data":
        dem.io.read_lammps_data(path)  # a readable LAMMPS data file: no forces, no materials
        return False, None
    dem.io.read_lammps_dump(path)  # a readable dump: no forces, no materials
    return False, None


def _no_mode_error(path: Path) -> ValueError:
    return ValueError(f"packing file {path.name!r} has no contact forces: say how to use it: --frozen "
                      "([loading].mode = \"frozen\": as it is, contacts from overlaps or --contacts FILE), --relax "
                      "([loading].mode = \"relax\": re-equilibrate with the walls fixed) or --stress PA "
                      "([loading].stress: re-compress)")


def mechanics_sections(data: Mapping[str, Any], effects: frozenset[str], base_dir: Path, kind: str) -> dict:
    """Validated [material], [packing], [loading], [compression], [output] of a DEM kind.

    ``mode`` is [loading].mode resolved (``LoadingSpec.resolved_mode``): a generated packing is
    compressed unless told otherwise, a .npz file with contact forces is frozen, a file without forces
    needs an explicit mode (or a stress). ``frozen`` is ``mode == "frozen"``. ``materials`` is the
    material tuple indexed by the packing's material ids: the file's own materials when [material] is
    not given and the file stores them.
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
    has_forces = False
    if packing.lattice == "file":
        path = base_dir / packing.file if not Path(packing.file).is_absolute() else Path(packing.file)
        if not path.is_file():
            raise ValueError(f"[packing].file {str(path)!r} does not exist")
        has_forces, file_materials = _file_info(path)
        if file_materials is not None and "material" not in data:
            out["materials"] = file_materials
            out["material"] = file_materials[0]
        if packing.contacts is not None:
            cpath = base_dir / packing.contacts if not Path(packing.contacts).is_absolute() else Path(packing.contacts)
            if not cpath.is_file():
                raise ValueError(f"[packing].contacts {str(cpath)!r} does not exist")
    mode = loading.resolved_mode(packing.lattice != "file", has_forces)
    if mode is None:
        raise _no_mode_error(path)
    out["mode"] = mode
    out["frozen"] = mode == "frozen"
    if packing.contacts is not None and mode != "frozen":
        raise ValueError(f"[packing].contacts is only used with [loading].mode = \"frozen\" (the mode is {mode!r}); "
                         "remove it or add --frozen")
    if out["frozen"] and has_forces and loading.gap_tolerance is not None:
        raise ValueError("[loading].gap_tolerance is unused: the .npz file stores its contacts and forces, which a "
                         "frozen packing uses as they are; remove it")
    if out["frozen"]:
        if packing.lattice != "file":
            raise ValueError("[loading].mode = \"frozen\" needs a packing file ([packing].lattice = \"file\"): a "
                             "generated packing has no mechanical state until it is compressed")
        extra = sorted(set(data.get("compression") or {}) - {"contact_model"})
        if extra:
            raise ValueError(f"[compression] is unused: this is a frozen packing (no mechanics runs; only "
                             f"[compression].contact_model is read, for the forces of the overlaps); remove {extra[0]}")
        mech = MECHANICS_EFFECTS & effects
        if mech:
            raise ValueError(f"effect {sorted(mech)[0]!r} is unused: this is a frozen packing (no mechanics runs); "
                             "remove it")
    check_memory(_n_spheres(packing), "[packing]")
    return out


def _n_spheres(spec: PackingSpec) -> int:
    """Spheres a generated packing will have (0 for files, which are already in memory when read)."""
    per_cell = {"sc": 1, "bcc": 2, "fcc": 4}
    if spec.lattice in per_cell:
        return per_cell[spec.lattice] * int(np.prod(spec.cells))
    return int(spec.n or 0)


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
def _read_file(scene: Scene):
    """(packing, stored contacts or None, atom ids or None) of [packing].file."""
    import dem.io

    path = scene.resolve(scene.packing.file)
    if path.suffix.lower() == ".npz":
        packing, contacts, _ = dem.io.load_packing(path)
        return packing, contacts, None
    if path.suffix.lower() == ".data":
        packing, _ = dem.io.read_lammps_data(path)
        return packing, None, np.arange(1, packing.n + 1, dtype=np.int64)
    packing, ids, _ = dem.io.read_lammps_atoms(path)
    return packing, None, ids


#: a box that exceeds the particles' extent by more than this many mean diameters is reported
BOX_EXCESS_DIAMETERS = 1.0


def _region(scene: Scene, packing, is_dump: bool) -> tuple[np.ndarray, np.ndarray, str]:
    """(lo, hi, where it came from) of the RVE region of a packing file."""
    from dem.frozen import particle_extent

    spec = scene.packing
    if spec.region is not None:
        return np.array(spec.region[:3]), np.array(spec.region[3:]), "[packing].region"
    if not is_dump:
        return packing.box_lo.copy(), packing.box_hi.copy(), "the file's box"
    elo, ehi = particle_extent(packing)
    per = packing.periodic
    lo = np.where(per, packing.box_lo, np.maximum(packing.box_lo, elo))
    hi = np.where(per, packing.box_hi, np.minimum(packing.box_hi, ehi))
    return lo, hi, "the particles' extent (within the file's box)"


def _refuse_coincident(name: str, packing) -> None:
    """Two spheres at one centre have no contact normal (the force kernel would divide by zero): an input error."""
    from scipy.spatial import cKDTree

    if packing.n < 2:
        return
    tol = 1e-9 * 2.0 * float(packing.radii.mean())
    pairs = cKDTree(packing.positions).query_pairs(tol, output_type="ndarray")
    if pairs.size:
        i, j = (int(v) for v in pairs[0])
        raise ValueError(f"packing file {name!r}: {len(pairs)} pair(s) of spheres share a centre (first: {i} and {j}, "
                         f"at {packing.positions[i].tolist()} m); remove the duplicates")


def build_packing(scene: Scene, details: dict | None = None):
    """The initial packing of a scene: generated or read (and cut to its region). Returns
    (Packing, ContactNetwork or None); ``details`` (if given) receives the region report and, for a
    dump, ``ids`` and ``keep`` (the kept spheres of the file)."""
    import dem

    spec: PackingSpec = scene.packing
    if spec.lattice == "file":
        from dem.frozen import box_excess, crop

        packing, contacts, ids = _read_file(scene)
        _refuse_coincident(scene.packing.file, packing)
        lo, hi, where = _region(scene, packing, ids is not None)
        info: dict[str, Any] = {"file_box_lo": packing.box_lo.tolist(), "file_box_hi": packing.box_hi.tolist(),
                                "region_lo": lo.tolist(), "region_hi": hi.tolist(), "region_source": where,
                                "n_file_particles": packing.n}
        excess = box_excess(packing, packing.box_lo, packing.box_hi)
        excess[packing.periodic] = 0.0
        if np.any(excess > BOX_EXCESS_DIAMETERS):
            a = int(np.argmax(excess))
            info["file_box_excess_diameters"] = excess.tolist()
            msg = (f"the file's box is much larger than the packing ({excess[a]:.1f} mean diameters of empty space "
                   f"along {'xyz'[a]})")
            info["warning"] = msg + (": averaging over it would count empty space; the RVE is "
                                     f"{where}" if spec.region is not None or ids is not None else
                                     ": the RVE box is the file's box; give [packing].region (--region) to cut it")
        keep = np.arange(packing.n)
        if not (np.array_equal(lo, packing.box_lo) and np.array_equal(hi, packing.box_hi)):
            if contacts is not None and scene.sections.get("frozen"):
                raise ValueError("[packing].region with a frozen .npz file that stores contacts is not supported; "
                                 "drop the region, or save the packing without contacts (its overlaps are used)")
            contacts = None  # mechanics runs on the cut packing: its contacts are found anew
            packing, keep = crop(packing, lo, hi)
            if spec.region is not None:
                rex = box_excess(packing, lo, hi)
                rex[packing.periodic] = 0.0
                if np.any(rex > BOX_EXCESS_DIAMETERS):
                    a = int(np.argmax(rex))
                    info["warning"] = (f"[packing].region is much larger than the spheres it holds ({rex[a]:.1f} "
                                       f"mean diameters of empty space along {'xyz'[a]}): averages count empty space")
        info["n_particles"] = packing.n
        if details is not None:
            details.update(region=info, ids=ids, keep=keep)
        return packing, contacts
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


def _progress_printer(label: str, settings, total_steps: int | None = None):
    """Convergence on stderr with an ETA: from the trend of the static criteria, or the step count."""
    from .progress import printer

    def describe(step: int, info: Mapping) -> str:
        return (f"step {step}, unbalanced force ratio {info.get('unbalanced_force_ratio', float('nan')):.2e}, "
                f"stress error {info.get('stress_error', float('nan')):.2e}")

    tol = None if total_steps is not None else {
        "unbalanced_force_ratio": settings.unbalanced_force_tol, "kinetic_energy_ratio": settings.kinetic_energy_tol,
        "stress_error": settings.stress_tol}
    return printer(label, describe, tolerances=tol, total_steps=total_steps)


def _freeze(scene: Scene, packing, contacts, materials, settings, details):
    """(result, source text, frozen report) of a frozen packing."""
    import dem.io
    from dem.frozen import freeze, frozen_result

    model = settings.contact_model
    if contacts is not None:  # a .npz that stores its contact state
        res = frozen_result(packing, contacts, materials, contact_model=model)
        rep = {"contacts": "the .npz file's stored contacts", "forces": "the .npz file's stored normal forces",
               "n_contacts": contacts.n_contacts, "n_wall_contacts": contacts.n_wall_contacts}
        return res, "file (frozen: contact forces from the file)", rep
    spec = scene.packing
    file_contacts = None
    if spec.contacts is not None:
        ids = details["ids"]
        if ids is None:
            raise ValueError("[packing].contacts needs a LAMMPS/LIGGGHTS dump (atom ids) as [packing].file")
        file_contacts = dem.io.read_lammps_contacts(scene.resolve(spec.contacts), ids)
    gap = scene.loading.gap_tolerance or 0.0
    fs = freeze(packing, materials, contact_model=model, gap_tolerance=gap, file_contacts=file_contacts,
                keep=details.get("keep"), n_original=details.get("region", {}).get("n_file_particles"))
    res = frozen_result(packing, fs.contacts, materials, contact_model=model, forces=fs.forces)
    rep = {"contacts": "contacts file " + Path(spec.contacts).name if file_contacts is not None else
           "overlaps of the packing", **fs.info}
    if file_contacts is None:
        rep["forces"] = f"{model} elastic law of the material at the overlaps"
    src = ("file (frozen: contacts and forces from the contacts file; wall contacts from overlaps)"
           if file_contacts is not None else f"file (frozen: contacts from overlaps, forces from the {model} law)")
    return res, src, rep


def mechanics(scene: Scene, progress: bool = False) -> dict[str, Any]:
    """Packing + its mechanical state ([loading].mode): packing, contacts, materials, result, summary, timings."""
    import dem

    t0 = time.perf_counter()
    details: dict[str, Any] = {}
    packing, contacts = build_packing(scene, details)
    timings = {"packing": time.perf_counter() - t0}
    materials = _materials_for(scene, packing)
    settings = scene.compression if scene.compression is not None else dem.CompressionSettings()
    mode = scene.sections.get("mode", "frozen" if scene.frozen else "compress")
    frozen_report = None
    steps = scene.loading.steps
    show = _progress_printer(f"{mode} {packing.n} spheres", settings, steps) if progress else None
    where = "file" if scene.packing.lattice == "file" else "generated"
    t1 = time.perf_counter()
    if mode == "frozen":
        res, source, frozen_report = _freeze(scene, packing, contacts, materials, settings, details)
    elif mode == "compress" and steps is None:
        res = dem.compress(packing, materials, _stress_argument(scene), effects=scene.effects & MECHANICS_EFFECTS,
                           settings=settings, progress=show)
        source = f"{where}, compressed"
    else:
        walls = "servo" if mode == "compress" else "fixed"
        sim = dem.simulate(packing, materials, steps=steps, walls=walls,
                           stress=_stress_argument(scene) if walls == "servo" else None,
                           effects=scene.effects & MECHANICS_EFFECTS, settings=settings, progress=show)
        res = sim.averages
        source = (f"{where}, {steps} steps with {walls} walls" if steps is not None else
                  f"{where}, relaxed with fixed walls")
    if progress and mode != "frozen" and sys.stderr.isatty():
        print(file=sys.stderr)
    if mode != "frozen":
        timings["compress" if mode == "compress" and steps is None else "simulate"] = time.perf_counter() - t1
    summary = res.summary()
    summary.pop("timings", None)
    summary["packing_source"] = source
    summary["max_overlap_ratio"] = overlap_ratio(res.packing, res.contacts)
    summary["mode"] = mode
    if steps is not None:
        summary["steps_requested"] = int(steps)
    if frozen_report is not None:
        summary["frozen_contacts"] = frozen_report
    if "region" in details:
        summary["region"] = details["region"]
        if "warning" in details["region"]:
            print(f"WARNING: {details['region']['warning']}", file=sys.stderr)
    return {"packing": res.packing, "contacts": res.contacts, "materials": materials, "result": res,
            "summary": summary, "timings": timings}


# ------------------------------------------------------------------------------------------- heat
def _roughness(scene: Scene, packing, contacts, materials):
    """Per-contact roughness for [packing].rough_pairs (rough on those pairs, smooth elsewhere)."""
    pairs = scene.packing.rough_pairs
    if not pairs or "rough-contact" not in scene.effects:
        return None
    from dem.thermal import ContactRoughness

    th = scene.sections.get("thermal")
    slope_convention = th.slope_convention if th is not None else "physical"
    base = ContactRoughness.from_materials(packing, contacts, materials, slope_convention=slope_convention)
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


def thermal(scene: Scene, mech: Mapping[str, Any], settings=None, progress: bool = False):
    """``dem.thermal.compute_etc`` with the scene's thermal effects; returns (EtcResult, seconds)."""
    from dem.thermal import ThermalSettings, compute_etc

    packing, contacts = mech["packing"], mech["contacts"]
    s = settings if settings is not None else (scene.thermal or ThermalSettings())
    if scene.sections.get("border_diameters") is not None and settings is None:
        s = s.replace(border_thickness=scene.border_diameters * 2.0 * float(packing.radii.mean()))
    path_settings = scene.path_settings  # built with the kind's sections (path_settings_section)
    show = None
    if progress and s.solver == "explicit":
        from .progress import printer

        shows = {d: printer(f"explicit heat ({d}) {packing.n} spheres",
                            lambda st, info: f"step {st}, |q_out - q_in|/q_in {info['imbalance']:.2e} (zeta "
                                             f"{info['zeta']:.1e})", tolerances={"imbalance": s.zeta})
                 for d in "xyz"}

        def show(direction: str, step: int, info: Mapping) -> None:
            shows[direction](step, info)
    t0 = time.perf_counter()
    etc = compute_etc(packing, contacts, mech["materials"], s, effects=scene.effects & THERMAL_EFFECTS,
                      roughness=_roughness(scene, packing, contacts, mech["materials"]), path_settings=path_settings,
                      progress=show)
    if show is not None and sys.stderr.isatty():
        print(file=sys.stderr)
    return etc, time.perf_counter() - t0


def thermal_summary(etc) -> dict[str, Any]:
    """The ETC summary without timings; with fewer than three gradient directions the tensor is not
    measured (its minimum-norm estimate has meaningless columns), so ``etc_tensor``/``etc_symmetric`` are null."""
    s = etc.summary()
    s.pop("timings", None)
    if len(etc.directions) < 3:
        s["etc_tensor"] = s["etc_symmetric"] = None
    return s


# ------------------------------------------------------------------------------------------- files
def write_packing_files(scene: Scene, out: Path, packing, contacts, materials,
                        fields: Mapping[str, np.ndarray] | None = None,
                        parts: tuple[str, ...] = ("packing", "vtu")) -> list[str]:
    """The packing files [output] asks for, of ``parts``: ``packing.npz`` (with contacts and materials)
    and ``packing.vtu`` (with ``fields`` as point data)."""
    import dem.io

    written = []
    if scene.output.packing and "packing" in parts:
        atomic_write(out / "packing.npz", lambda p: dem.io.save_packing(p, packing, contacts, tuple(materials)))
        written.append("packing.npz")
    if scene.output.vtu and "vtu" in parts:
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


#: bytes per sphere a DEM run needs at most (state arrays, cell list, Verlet pairs, contact history), measured
#: generously so that the refusal comes before the allocation does
BYTES_PER_SPHERE = 4096


def check_memory(n: int, what: str) -> None:
    """Refuse a packing of ``n`` spheres whose DEM state would not fit in the available memory."""
    need = n * BYTES_PER_SPHERE
    avail = _available_memory()
    if avail is not None and need > 0.8 * avail:
        raise ValueError(f"{what}: {n} spheres need about {need / 2**30:.1f} GiB, more than 80 % of the "
                         f"{avail / 2**30:.1f} GiB available; use fewer spheres")


def _available_memory() -> int | None:
    try:
        with open("/proc/meminfo") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        return None
    return None


#: overlap / radius above which Hertz contact theory (small strains) is stretched: a warning
OVERLAP_WARNING = 0.01


def overlap_ratio(packing, contacts) -> float:
    """Largest overlap relative to the smaller radius of its contact (sphere-sphere and sphere-wall), (-)."""
    r = packing.radii
    a = contacts.overlap / np.minimum(r[contacts.i], r[contacts.j]) if contacts.n_contacts else np.zeros(0)
    b = contacts.wall_overlap / r[contacts.wall_particle] if contacts.n_wall_contacts else np.zeros(0)
    both = np.concatenate([a, b])
    return float(both.max()) if both.size else 0.0
