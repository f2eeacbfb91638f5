"""Packing files: the granetc ``.npz`` format, LAMMPS/LIGGGHTS dumps, data files and per-contact dumps, VTU export.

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
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .materials import Material
from .network import ContactNetwork
from .packing import Packing

__all__ = ["save_packing", "load_packing", "read_lammps_dump", "read_lammps_atoms", "read_lammps_contacts",
           "LammpsContacts", "PAIR_GRAN_LOCAL_LAYOUTS", "write_lammps_data", "read_lammps_data", "write_lammps_dump",
           "write_vtu", "FORMAT", "VERSION"]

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


def write_npz(path, arrays) -> None:
    """``np.savez_compressed`` of ``arrays`` (name -> array) into the file ``path``, without pickles.

    numpy's own writer leaves its ZipFile open when a write fails (a full disk), and the interpreter later
    prints "Exception ignored in ZipFile.__del__" with a traceback; here the archive is closed by a
    ``with`` block, so a failure is one clean OSError.
    """
    with zipfile.ZipFile(path, "w", compression=zipfile.ZIP_DEFLATED, allowZip64=True) as zf:
        for name, value in arrays.items():
            with zf.open(f"{name}.npy", "w", force_zip64=True) as fh:
                np.lib.format.write_array(fh, np.asanyarray(value), allow_pickle=False)


def read_npz(path, what: str) -> dict[str, np.ndarray]:
    """Every array of the .npz file ``path`` (no pickles); a missing or unreadable file is a ValueError that
    names it as ``what`` (e.g. "packing file")."""
    p = Path(path)
    if not p.is_file():
        raise ValueError(f"{what} {str(path)!r} does not exist")
    try:
        with np.load(p, allow_pickle=False) as z:
            return {k: z[k] for k in z.files}
    except (OSError, ValueError, zipfile.BadZipFile, EOFError) as exc:
        raise ValueError(f"{what} {str(path)!r} is not a readable .npz file: {exc}") from None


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

    atomic_write(path, lambda tmp: write_npz(tmp, data))


def load_packing(path) -> tuple[Packing, ContactNetwork | None, tuple[Material, ...] | None]:
    """Read a ``.npz`` packing file.

    Returns:
        (packing, contacts or None, materials or None).

    Raises:
        ValueError: missing, unreadable or malformed file.
    """
    d = read_npz(path, "packing file")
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
        _check_contacts_match(path, pk, contacts)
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


def _check_contacts_match(path, pk: Packing, contacts: ContactNetwork) -> None:
    """Stored contacts must describe these positions: branch vectors are the (minimum-image) centre
    differences and overlaps are r_i + r_j - |l|, to 1e-4 of the mean diameter.

    Not tighter: a packing saved by ``dem.compress`` holds the positions after its last step and the overlaps
    of the force evaluation before it, which differ by up to ~1e-5 d (seen: 1.3e-8 m at d = 4 mm); an
    edited or mixed-up file is off by a fair part of a diameter."""
    if not contacts.n_contacts:
        return
    tol = 1e-4 * 2.0 * float(pk.radii.mean())
    d = pk.positions[contacts.j] - pk.positions[contacts.i]
    per = np.asarray(pk.periodic, dtype=bool)
    L = pk.box_hi - pk.box_lo
    d[:, per] -= L[per] * np.round(d[:, per] / L[per])
    bad = np.flatnonzero(np.abs(d - contacts.branch).max(axis=1) > tol)
    ov = pk.radii[contacts.i] + pk.radii[contacts.j] - np.linalg.norm(contacts.branch, axis=1)
    bad_ov = np.flatnonzero(np.abs(ov - contacts.overlap) > tol)
    if bad.size or bad_ov.size:
        k = int(bad[0] if bad.size else bad_ov[0])
        raise ValueError(f"packing file {str(path)!r}: {max(bad.size, bad_ov.size)} stored contact(s) contradict the "
                         f"positions (first: spheres {int(contacts.i[k])}-{int(contacts.j[k])}); the file was edited "
                         "or mixed up, re-detect its contacts (granetc pack FILE --frozen) or re-save it")


def _read_text(path, what: str) -> list[str]:
    p = Path(path)
    if not p.is_file():
        raise ValueError(f"{what} file {str(path)!r} does not exist")
    try:
        return p.read_text().splitlines()
    except (OSError, UnicodeDecodeError) as exc:
        raise ValueError(f"{what} file {str(path)!r} is not readable text: {exc}") from None


def _check_units(lines, path, what: str) -> None:
    """Refuse a dump that declares (``dump_modify units yes``) units other than SI, or several unit styles."""
    units = {lines[k + 1].strip() for k, ln in enumerate(lines[:-1]) if ln.startswith("ITEM: UNITS")}
    if len(units) > 1:
        raise ValueError(f"{what} file {str(path)!r} mixes unit styles {sorted(units)}; granetc reads SI only "
                         "(LIGGGHTS 'units si')")
    if units and units != {"si"}:
        raise ValueError(f"{what} file {str(path)!r} is in LAMMPS units {units.pop()!r}; granetc reads SI only: "
                         "rerun with 'units si' or convert the file to m, kg, s")


def _last_frame(lines, path, what: str) -> list[str]:
    starts = [k for k, ln in enumerate(lines) if ln.startswith("ITEM: TIMESTEP")]
    if not starts:
        raise ValueError(f"{what} file {str(path)!r} is not a LAMMPS dump (no 'ITEM: TIMESTEP')")
    return lines[starts[-1]:]


def _table(rows, cols, path, what: str, section: str) -> np.ndarray:
    for ln_no, r in enumerate(rows):
        if len(r.split()) != len(cols):
            raise ValueError(f"{what} file {str(path)!r}: {section} line {ln_no + 1} of the last frame has "
                             f"{len(r.split())} values, the header names {len(cols)} columns {cols}")
    try:
        data = np.array([[float(v) for v in r.split()] for r in rows], dtype=float).reshape(len(rows), len(cols))
    except ValueError as exc:
        raise ValueError(f"{what} file {str(path)!r}: non-numeric {section} line ({exc})") from None
    if not np.all(np.isfinite(data)):
        raise ValueError(f"{what} file {str(path)!r}: {section} lines hold NaN or infinite values")
    return data


def read_lammps_atoms(path) -> tuple[Packing, np.ndarray, int]:
    """Last frame of a LAMMPS/LIGGGHTS text dump: (packing, atom ids in packing order, timestep).

    See ``read_lammps_dump``; the ids (int64, sorted) let per-contact files (``read_lammps_contacts``)
    refer to the packing's particles.
    """
    what = "dump"
    lines = _read_text(path, what)
    frame = _last_frame(lines, path, what)
    _check_units(lines, path, what)
    try:
        timestep = int(frame[1].split()[0])
        k = next(i for i, ln in enumerate(frame) if ln.startswith("ITEM: NUMBER OF ATOMS"))
        n = int(frame[k + 1].split()[0])
        k = next(i for i, ln in enumerate(frame) if ln.startswith("ITEM: BOX BOUNDS"))
        flags = frame[k].split()[3:]
        if flags[:3] and flags[0] in ("xy", "xz", "yz"):
            raise ValueError(f"dump file {str(path)!r}: triclinic boxes ({' '.join(flags[:3])}) are not supported; "
                             "granetc packings are axis-aligned boxes")
        bounds = np.array([[float(v) for v in frame[k + 1 + a].split()[:2]] for a in range(3)])
        if any(len(frame[k + 1 + a].split()) > 2 for a in range(3)):
            raise ValueError(f"dump file {str(path)!r}: triclinic boxes (tilt factors in BOX BOUNDS) are not "
                             "supported; granetc packings are axis-aligned boxes")
        k = next(i for i, ln in enumerate(frame) if ln.startswith("ITEM: ATOMS"))
    except (StopIteration, IndexError) as exc:
        raise ValueError(f"dump file {str(path)!r}: malformed last frame header ({exc or 'missing section'})") from None
    except ValueError as exc:
        if str(exc).startswith("dump file"):
            raise
        raise ValueError(f"dump file {str(path)!r}: malformed last frame header ({exc})") from None
    cols = frame[k].split()[2:]
    per = np.array([len(flags) > a and flags[a] == "pp" for a in range(3)])
    rows = frame[k + 1:k + 1 + n]
    if len(rows) != n:
        raise ValueError(f"dump file {str(path)!r}: last frame announces {n} atoms but has {len(rows)} lines")
    data = _table(rows, cols, path, what, "atom")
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
        raise ValueError(f"dump file {str(path)!r}: no radius (or diameter) column in {cols}; add 'radius' to the "
                         "dump's columns (dump ... custom ... id type x y z radius)")
    ids = data[:, col["id"]].astype(np.int64) if "id" in col else np.arange(1, n + 1, dtype=np.int64)
    order = np.argsort(ids, kind="stable")
    ids = ids[order]
    if n > 1 and np.any(np.diff(ids) == 0):
        raise ValueError(f"dump file {str(path)!r}: atom id {int(ids[np.flatnonzero(np.diff(ids) == 0)[0]])} "
                         "appears twice in the last frame")
    mid = None
    if "type" in col:
        t = data[:, col["type"]].astype(np.int64)
        mid = (t - t.min())[order]
    try:
        pk = Packing(pos[order], rad[order], bounds[:, 0], bounds[:, 1], per, mid)
    except ValueError as exc:
        raise ValueError(f"dump file {str(path)!r}: {exc}") from None
    return pk, ids, timestep


def read_lammps_dump(path) -> Packing:
    """Last frame of a LAMMPS/LIGGGHTS text dump (``ITEM: ATOMS id type x y z radius ...``).

    Positions come from ``x y z`` (or unwrapped ``xu yu zu``, or scaled ``xs ys zs``), radii from
    ``radius`` (or ``diameter``/2). Material ids are the atom types minus the smallest type. The box
    comes from ``ITEM: BOX BOUNDS``; ``pp`` axes are periodic, ``f``/``s``/``m`` axes have walls there.
    Atoms are ordered by id. Units: the dump must be in SI (LIGGGHTS ``units si``); a dump that declares
    other units (``dump_modify units yes``) is refused.

    Raises:
        ValueError: unreadable file, no ATOMS section, missing columns, a triclinic box, non-SI units,
            or a malformed frame.
    """
    return read_lammps_atoms(path)[0]


@dataclass(frozen=True)
class LammpsContacts:
    """Per-contact data of a LAMMPS/LIGGGHTS ``dump local`` of ``compute pair/gran/local``.

    Attributes:
        i, j ((M,) int64): particle indices in the packing (0-based, i < j).
        force ((M, 3) ndarray): force on particle i from particle j (N), as the compute reports it
            (normal + tangential).
        contact_area ((M,) ndarray or None): contact area (m^2) when the file has it.
        timestep: the frame's timestep.
        n_dropped: entries naming a particle that is not in the packing (e.g. cut by a region).
    """

    i: np.ndarray
    j: np.ndarray
    force: np.ndarray
    contact_area: np.ndarray | None
    timestep: int
    n_dropped: int = 0


#: column layouts of ``compute pair/gran/local`` (LIGGGHTS 3.x), by the keywords given to the compute
PAIR_GRAN_LOCAL_LAYOUTS = {
    ("id", "force"): ("id1", "id2", "periodic", "fx", "fy", "fz"),
    ("id", "force", "contactArea"): ("id1", "id2", "periodic", "fx", "fy", "fz", "area"),
    ("pos", "id", "force"): ("x1", "y1", "z1", "x2", "y2", "z2", "id1", "id2", "periodic", "fx", "fy", "fz"),
    ("pos", "id", "force", "contactArea"): ("x1", "y1", "z1", "x2", "y2", "z2", "id1", "id2", "periodic",
                                            "fx", "fy", "fz", "area"),
}


def read_lammps_contacts(path, ids, *, keywords: tuple[str, ...] | None = None) -> LammpsContacts:
    """Last frame of a ``dump local`` of LIGGGHTS' ``compute pair/gran/local`` (SI units).

    The compute must report ids and forces: ``compute pgl all pair/gran/local id force contactArea``
    (``contactArea`` optional; ``pos`` may come first), dumped with ``dump d all local N file c_pgl[1]
    c_pgl[2] ...`` listing all its columns. The layout is taken from the number of columns
    (``PAIR_GRAN_LOCAL_LAYOUTS``) unless ``keywords`` names the compute's keywords.

    Args:
        path: the local dump.
        ids: atom ids of the packing's particles in packing order (``read_lammps_atoms``).
        keywords: the compute's keywords, e.g. ("id", "force"), when the column count is ambiguous.

    Raises:
        ValueError: unreadable file, an unknown layout, non-SI units, self-contacts.
    """
    what = "contacts"
    lines = _read_text(path, what)
    frame = _last_frame(lines, path, what)
    _check_units(lines, path, what)
    try:
        timestep = int(frame[1].split()[0])
        k = next(i for i, ln in enumerate(frame) if ln.startswith("ITEM: NUMBER OF ENTRIES"))
        m = int(frame[k + 1].split()[0])
        k = next(i for i, ln in enumerate(frame) if ln.startswith("ITEM: ENTRIES"))
    except (StopIteration, IndexError, ValueError) as exc:
        raise ValueError(f"contacts file {str(path)!r}: not a 'dump local' frame (needs ITEM: NUMBER OF ENTRIES "
                         f"and ITEM: ENTRIES; {exc or 'missing section'})") from None
    rows = frame[k + 1:k + 1 + m]
    if len(rows) != m:
        raise ValueError(f"contacts file {str(path)!r}: last frame announces {m} entries but has {len(rows)} lines")
    ncol = len(rows[0].split()) if rows else len(frame[k].split()) - 2
    if keywords is not None:
        layout = PAIR_GRAN_LOCAL_LAYOUTS.get(tuple(keywords))
        if layout is None:
            raise ValueError(f"contacts file: compute keywords {list(keywords)} are not one of "
                             f"{[list(k) for k in PAIR_GRAN_LOCAL_LAYOUTS]}")
    else:
        found = [lay for lay in PAIR_GRAN_LOCAL_LAYOUTS.values() if len(lay) == ncol]
        if len(found) != 1:
            raise ValueError(f"contacts file {str(path)!r}: {ncol} columns per entry match no known "
                             "'compute pair/gran/local' layout; define the compute with 'id force' or "
                             "'id force contactArea' (optionally 'pos' first) and dump all its columns")
        layout = found[0]
    data = _table(rows, layout, path, what, "entry") if m else np.zeros((0, len(layout)))
    c = {name: a for a, name in enumerate(layout)}
    ids = np.asarray(ids, dtype=np.int64)
    a_id = data[:, c["id1"]].astype(np.int64)
    b_id = data[:, c["id2"]].astype(np.int64)
    if np.any(a_id == b_id):
        raise ValueError(f"contacts file {str(path)!r}: an entry joins atom {int(a_id[a_id == b_id][0])} to itself")
    ia = np.searchsorted(ids, a_id)
    ib = np.searchsorted(ids, b_id)
    ok = (ia < ids.size) & (ib < ids.size)
    ok[ok] &= (ids[ia[ok]] == a_id[ok]) & (ids[ib[ok]] == b_id[ok])
    f = data[:, [c["fx"], c["fy"], c["fz"]]][ok]
    ia, ib = ia[ok], ib[ok]
    area = data[ok, c["area"]] if "area" in c else None
    swap = ia > ib
    f[swap] *= -1.0  # force on the lower index from the higher one
    i, j = np.where(swap, ib, ia), np.where(swap, ia, ib)
    o = np.lexsort((j, i))
    return LammpsContacts(i[o], j[o], f[o], None if area is None else area[o], timestep, int((~ok).sum()))


def write_lammps_data(path, packing: Packing, materials) -> Path:
    """A LAMMPS/LIGGGHTS data file (``atom_style sphere``/``granular``; SI units), atomically.

    Atoms lines are ``id type diameter density x y z``: ids 1..N in packing order, type = material id + 1,
    density from ``materials[material_id]``. The box is the packing's box; periodicity is not part of
    a data file (say ``boundary p f f`` etc. in the input script). Numbers are written with 17
    significant digits, so reading it back (``read_lammps_data``) gives the same floats.
    """
    if isinstance(materials, Material):
        materials = (materials,)
    materials = tuple(materials)
    top = int(packing.material_ids.max())
    if top >= len(materials):
        raise ValueError(f"the packing uses material id {top} but only {len(materials)} material(s) were given")
    rho = np.array([m.density for m in materials])[packing.material_ids]
    ntypes = top + 1
    head = [f"LAMMPS data file written by granetc (SI units; atom_style sphere: id type diameter density x y z)",
            "", f"{packing.n} atoms", f"{ntypes} atom types", ""]
    head += [f"{packing.box_lo[a]:.17g} {packing.box_hi[a]:.17g} {'xyz'[a]}lo {'xyz'[a]}hi" for a in range(3)]
    head += ["", "Atoms", ""]
    body = [f"{k + 1} {int(packing.material_ids[k]) + 1} {2.0 * packing.radii[k]:.17g} {rho[k]:.17g} "
            f"{packing.positions[k, 0]:.17g} {packing.positions[k, 1]:.17g} {packing.positions[k, 2]:.17g}"
            for k in range(packing.n)]
    text = "\n".join(head + body) + "\n"
    return atomic_write(path, lambda tmp: Path(tmp).write_text(text))


def read_lammps_data(path, *, periodic=(False, False, False)) -> tuple[Packing, np.ndarray]:
    """A LAMMPS data file with ``atom_style sphere``/``granular`` Atoms lines (``id type diameter density x y z``).

    Returns (packing, per-atom density in kg/m^3). Material ids are types - 1. The file does not say
    which axes are periodic: pass ``periodic``. SI units.
    """
    what = "data"
    lines = _read_text(path, what)
    n = None
    box = np.full((3, 2), np.nan)
    atoms_at = None
    for k, ln in enumerate(lines):
        s = ln.split("#")[0].split()
        if len(s) == 2 and s[1] == "atoms":
            n = int(s[0])
        elif len(s) == 4 and s[2:] in (["xlo", "xhi"], ["ylo", "yhi"], ["zlo", "zhi"]):
            box["xyz".index(s[2][0])] = [float(s[0]), float(s[1])]
        elif len(s) >= 6 and s[3:6] == ["xy", "xz", "yz"]:
            raise ValueError(f"data file {str(path)!r}: triclinic boxes (xy xz yz tilt) are not supported")
        elif s[:1] == ["Atoms"]:
            style = ln.split("#")[1].strip() if "#" in ln else "sphere"
            if style not in ("sphere", "granular"):
                raise ValueError(f"data file {str(path)!r}: Atoms section is atom_style {style!r}; granetc reads "
                                 "sphere/granular (id type diameter density x y z)")
            atoms_at = k
            break
    if n is None or atoms_at is None or not np.all(np.isfinite(box)):
        raise ValueError(f"data file {str(path)!r} is not a LAMMPS data file (needs 'N atoms', the box lines and an "
                         "Atoms section)")
    rows = [ln.split("#")[0] for ln in lines[atoms_at + 1:] if ln.split("#")[0].strip()][:n]
    if len(rows) != n or any(len(r.split()) < 7 for r in rows):
        raise ValueError(f"data file {str(path)!r}: expected {n} Atoms lines 'id type diameter density x y z'")
    data = _table([" ".join(r.split()[:7]) for r in rows], ["id", "type", "diameter", "density", "x", "y", "z"],
                  path, what, "Atoms")
    order = np.argsort(data[:, 0], kind="stable")
    data = data[order]
    try:
        pk = Packing(data[:, 4:7], 0.5 * data[:, 2], box[:, 0], box[:, 1], np.asarray(periodic, bool),
                     data[:, 1].astype(np.int64) - 1)
    except ValueError as exc:
        raise ValueError(f"data file {str(path)!r}: {exc}") from None
    return pk, data[:, 3].copy()


def write_lammps_dump(path, packing: Packing, *, timestep: int = 0) -> Path:
    """A one-frame LAMMPS text dump ``ITEM: ATOMS id type x y z radius`` (SI), atomically.

    Periodic axes are flagged ``pp``, the others ``ff``; 17 significant digits, so ``read_lammps_dump``
    gives back the same packing.
    """
    flags = " ".join("pp" if p else "ff" for p in packing.periodic)
    head = ["ITEM: TIMESTEP", str(int(timestep)), "ITEM: NUMBER OF ATOMS", str(packing.n), f"ITEM: BOX BOUNDS {flags}"]
    head += [f"{packing.box_lo[a]:.17g} {packing.box_hi[a]:.17g}" for a in range(3)]
    head.append("ITEM: ATOMS id type x y z radius")
    body = [f"{k + 1} {int(packing.material_ids[k]) + 1} {packing.positions[k, 0]:.17g} "
            f"{packing.positions[k, 1]:.17g} {packing.positions[k, 2]:.17g} {packing.radii[k]:.17g}"
            for k in range(packing.n)]
    text = "\n".join(head + body) + "\n"
    return atomic_write(path, lambda tmp: Path(tmp).write_text(text))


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
