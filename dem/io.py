"""Packing files: the granetc ``.npz`` format, LAMMPS/LIGGGHTS dumps, VTU export.

The ``.npz`` packing format (version 1), all SI units:

==================  ===========  =====  =================================================
key                 shape        unit   meaning
==================  ===========  =====  =================================================
format              ()           -      the string ``"granetc-packing"``
version             ()           -      1
positions           (N, 3)       m      sphere centres
radii               (N,)         m      sphere radii
box_lo, box_hi      (3,)         m      box corners (wall positions on non-periodic axes)
periodic            (3,)         -      periodic axes (bool)
material_ids        (N,)         -      index into ``materials`` (int64)
materials           ()           -      optional JSON list of material tables (``Material.to_dict``)
contact_i/j         (M,)         -      optional contacts, i < j
contact_branch      (M, 3)       m      X_j - X_i (minimum image)
contact_normal_force (M,)        N      compressive normal force
contact_overlap     (M,)         m      r_i + r_j - |branch|
wall_particle/id    (W,)         -      sphere-wall contacts (wall ids of ``dem.packing``)
wall_branch         (W, 3)       m      centre -> contact point on the wall
wall_normal_force   (W,)         N
wall_overlap        (W,)         m
==================  ===========  =====  =================================================

The contact keys are all present or all absent.
"""
from __future__ import annotations

import json
import os
import tempfile
import zipfile
from pathlib import Path

import numpy as np

from .materials import Material
from .network import ContactNetwork
from .packing import Packing

__all__ = ["save_packing", "load_packing", "read_lammps_dump", "write_vtu", "FORMAT", "VERSION"]

FORMAT = "granetc-packing"
VERSION = 1
_CONTACT_KEYS = {"contact_i": "i", "contact_j": "j", "contact_branch": "branch",
                 "contact_normal_force": "normal_force", "contact_overlap": "overlap",
                 "wall_particle": "wall_particle", "wall_id": "wall_id", "wall_branch": "wall_branch",
                 "wall_normal_force": "wall_normal_force", "wall_overlap": "wall_overlap"}


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def atomic_write(path, write) -> Path:
    """Call ``write(tmp)`` on a temporary file beside ``path``, then rename it onto ``path``.

    A crash or Ctrl-C leaves either the old file or the new one, never a half-written one.
    The temporary name keeps the suffix, so writers that pick a format from it still work.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp" + path.suffix, dir=path.parent)
    os.close(fd)
    try:
        write(tmp)
        # mkstemp makes 0600 files; data files should get the mode any other file gets (umask)
        os.chmod(tmp, 0o666 & ~_umask())
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    return path


def save_packing(path, packing: Packing, contacts: ContactNetwork | None = None,
                 materials: tuple[Material, ...] | None = None) -> None:
    """Write ``packing`` (and optionally its contacts and materials) to a ``.npz`` file, atomically."""
    path = Path(path)
    if path.suffix.lower() != ".npz":
        raise ValueError(f"packing files end in .npz, got {str(path)!r}")
    data = {"format": np.array(FORMAT), "version": np.array(VERSION), "positions": packing.positions,
            "radii": packing.radii, "box_lo": packing.box_lo, "box_hi": packing.box_hi,
            "periodic": packing.periodic, "material_ids": packing.material_ids}
    if materials is not None:
        if isinstance(materials, Material):
            materials = (materials,)
        data["materials"] = np.array(json.dumps([m.to_dict() for m in materials]))
    if contacts is not None:
        for key, attr in _CONTACT_KEYS.items():
            data[key] = getattr(contacts, attr)

    def write(tmp):
        with open(tmp, "wb") as f:
            np.savez_compressed(f, **data)

    atomic_write(path, write)


def load_packing(path) -> tuple[Packing, ContactNetwork | None, tuple[Material, ...] | None]:
    """Read a ``.npz`` packing file.

    Returns:
        (packing, contacts or None, materials or None).

    Raises:
        ValueError: missing, unreadable or malformed file.
    """
    p = Path(path)
    if not p.is_file():
        raise ValueError(f"packing file {str(path)!r} does not exist")
    try:
        with np.load(p, allow_pickle=False) as z:
            d = {k: z[k] for k in z.files}
    except (OSError, ValueError, zipfile.BadZipFile, EOFError) as exc:
        raise ValueError(f"packing file {str(path)!r} is not a readable .npz file: {exc}") from None
    if str(d.get("format", "")) != FORMAT:
        raise ValueError(f"packing file {str(path)!r} is not a granetc packing (no format = {FORMAT!r} key)")
    if int(d.get("version", -1)) != VERSION:
        raise ValueError(f"packing file {str(path)!r} has format version {d.get('version')}, expected {VERSION}")
    missing = [k for k in ("positions", "radii", "box_lo", "box_hi", "periodic", "material_ids") if k not in d]
    if missing:
        raise ValueError(f"packing file {str(path)!r} lacks key(s) {', '.join(missing)}")
    try:
        pk = Packing(d["positions"], d["radii"], d["box_lo"], d["box_hi"], d["periodic"], d["material_ids"])
    except ValueError as exc:
        raise ValueError(f"packing file {str(path)!r}: {exc}") from None
    contacts = None
    present = [k for k in _CONTACT_KEYS if k in d]
    if present:
        if len(present) != len(_CONTACT_KEYS):
            raise ValueError(f"packing file {str(path)!r} has some contact keys but lacks "
                             f"{', '.join(sorted(set(_CONTACT_KEYS) - set(present)))}")
        try:
            contacts = ContactNetwork(**{attr: d[key] for key, attr in _CONTACT_KEYS.items()})
        except ValueError as exc:
            raise ValueError(f"packing file {str(path)!r}: bad contacts: {exc}") from None
        if contacts.n_contacts and max(int(contacts.i.max()), int(contacts.j.max())) >= pk.n:
            raise ValueError(f"packing file {str(path)!r}: contacts refer to particles beyond N = {pk.n}")
    materials = None
    if "materials" in d:
        try:
            # files of granetc 0.1 carry an "expansion" coefficient that nothing used (always 0): drop it
            tables = [{k: v for k, v in m.items() if not (k == "expansion" and v == 0.0)}
                      for m in json.loads(str(d["materials"]))]
            materials = tuple(Material.from_mapping(m) for m in tables)
        except (json.JSONDecodeError, TypeError) as exc:
            raise ValueError(f"packing file {str(path)!r}: bad materials entry: {exc}") from None
    return pk, contacts, materials


def read_lammps_dump(path) -> Packing:
    """Last frame of a LAMMPS/LIGGGHTS text dump (``ITEM: ATOMS id type x y z radius ...``).

    Positions come from ``x y z`` (or unwrapped ``xu yu zu``, or scaled ``xs ys zs``), radii from
    ``radius`` (or ``diameter``/2). Material ids are the atom types minus the smallest type. The box
    comes from ``ITEM: BOX BOUNDS``; ``pp`` axes are periodic, ``f``/``s``/``m`` axes have walls there.
    Atoms are ordered by id. Units: the dump must be in SI (LIGGGHTS ``units si``).

    Raises:
        ValueError: unreadable file, no ATOMS section, missing columns, or a malformed frame.
    """
    p = Path(path)
    if not p.is_file():
        raise ValueError(f"dump file {str(path)!r} does not exist")
    try:
        lines = p.read_text().splitlines()
    except (OSError, UnicodeDecodeError) as exc:
        raise ValueError(f"dump file {str(path)!r} is not readable text: {exc}") from None
    starts = [k for k, ln in enumerate(lines) if ln.startswith("ITEM: TIMESTEP")]
    if not starts:
        raise ValueError(f"dump file {str(path)!r} is not a LAMMPS dump (no 'ITEM: TIMESTEP')")
    frame = lines[starts[-1]:]
    try:
        k = next(i for i, ln in enumerate(frame) if ln.startswith("ITEM: NUMBER OF ATOMS"))
        n = int(frame[k + 1].split()[0])
        k = next(i for i, ln in enumerate(frame) if ln.startswith("ITEM: BOX BOUNDS"))
        flags = frame[k].split()[3:]
        bounds = np.array([[float(v) for v in frame[k + 1 + a].split()[:2]] for a in range(3)])
        k = next(i for i, ln in enumerate(frame) if ln.startswith("ITEM: ATOMS"))
    except (StopIteration, IndexError, ValueError) as exc:
        raise ValueError(f"dump file {str(path)!r}: malformed last frame header ({exc or 'missing section'})") from None
    cols = frame[k].split()[2:]
    if len(flags) >= 3 and flags[0] in ("xy", "xz", "yz"):
        raise ValueError(f"dump file {str(path)!r}: triclinic boxes are not supported")
    per = np.array([len(flags) > a and flags[a] == "pp" for a in range(3)])
    rows = frame[k + 1:k + 1 + n]
    if len(rows) != n:
        raise ValueError(f"dump file {str(path)!r}: last frame announces {n} atoms but has {len(rows)} lines")
    for ln_no, r in enumerate(rows):
        if len(r.split()) != len(cols):
            raise ValueError(f"dump file {str(path)!r}: atom line {ln_no + 1} of the last frame has "
                             f"{len(r.split())} values, the header names {len(cols)} columns {cols}")
    try:
        data = np.array([[float(v) for v in r.split()] for r in rows], dtype=float)
    except ValueError as exc:
        raise ValueError(f"dump file {str(path)!r}: non-numeric atom line ({exc})") from None
    if data.ndim != 2 or data.shape[1] != len(cols):
        raise ValueError(f"dump file {str(path)!r}: atom lines do not have the {len(cols)} columns {cols}")
    col = {c: i for i, c in enumerate(cols)}

    def pick(*names):
        for nm in names:
            if all(c in col for c in nm):
                return nm
        return None

    xyz = pick(("x", "y", "z"), ("xu", "yu", "zu"), ("xs", "ys", "zs"))
    if xyz is None:
        raise ValueError(f"dump file {str(path)!r}: no x y z columns in {cols}")
    pos = data[:, [col[c] for c in xyz]]
    if xyz[0] == "xs":
        pos = bounds[:, 0] + pos * (bounds[:, 1] - bounds[:, 0])
    if "radius" in col:
        rad = data[:, col["radius"]]
    elif "diameter" in col:
        rad = 0.5 * data[:, col["diameter"]]
    else:
        raise ValueError(f"dump file {str(path)!r}: no radius (or diameter) column in {cols}")
    order = np.argsort(data[:, col["id"]], kind="stable") if "id" in col else np.arange(n)
    mid = None
    if "type" in col:
        t = data[:, col["type"]].astype(np.int64)
        mid = (t - t.min())[order]
    try:
        return Packing(pos[order], rad[order], bounds[:, 0], bounds[:, 1], per, mid)
    except ValueError as exc:
        raise ValueError(f"dump file {str(path)!r}: {exc}") from None


def write_vtu(path, packing: Packing, point_data: dict | None = None) -> None:
    """Write the sphere centres as VTK vertices with ``radius`` (m) and ``material_id`` fields (ParaView:
    Glyph filter, sphere glyph scaled by ``radius``). Extra ``point_data`` arrays of length N are added."""
    import meshio

    path = Path(path)
    if path.suffix.lower() != ".vtu":
        raise ValueError(f"VTU files end in .vtu, got {str(path)!r}")
    pd = {"radius": packing.radii, "material_id": packing.material_ids.astype(np.int32)}
    for k, v in (point_data or {}).items():
        v = np.asarray(v)
        if v.shape[0] != packing.n:
            raise ValueError(f"point_data {k!r} has {v.shape[0]} values for {packing.n} particles")
        pd[k] = v
    mesh = meshio.Mesh(packing.positions, [("vertex", np.arange(packing.n).reshape(-1, 1))], point_data=pd)
    atomic_write(path, lambda tmp: meshio.write(tmp, mesh, file_format="vtu"))
