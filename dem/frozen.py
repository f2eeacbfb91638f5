"""A packing used as it is: its contacts and forces from the geometry or from a per-contact file, no mechanics.

``freeze(packing, materials)`` takes the packing's overlaps as contacts and the material's elastic
law for their normal forces (``dem.detect_contacts``). ``freeze(packing, materials,
file_contacts=read_lammps_contacts(...))`` takes the sphere-sphere contacts and forces a DEM code
wrote (LIGGGHTS ``compute pair/gran/local``); sphere-wall contacts then come from the overlaps with
the box faces. ``crop`` cuts a packing to a region (the RVE) and ``particle_extent`` gives the box
the particles fill. ``frozen_result`` turns a known contact state into a ``CompressionResult``.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import averages
from .compress import CompressionResult, detect_contacts
from .network import ContactNetwork
from .packing import Packing

__all__ = ["frozen_result", "freeze", "FrozenState", "crop", "particle_extent", "box_excess"]


def particle_extent(packing: Packing) -> tuple[np.ndarray, np.ndarray]:
    """(lo, hi): the box the spheres fill, min/max of centre -+ radius per axis (m)."""
    return ((packing.positions - packing.radii[:, None]).min(0),
            (packing.positions + packing.radii[:, None]).max(0))


def box_excess(packing: Packing, lo, hi) -> np.ndarray:
    """(3,) how much the box [lo, hi] exceeds the particles' extent per axis, in mean diameters (-)."""
    elo, ehi = particle_extent(packing)
    d = 2.0 * float(packing.radii.mean())
    return (np.maximum(np.asarray(elo) - lo, 0.0) + np.maximum(np.asarray(hi) - ehi, 0.0)) / d


def crop(packing: Packing, lo, hi) -> tuple[Packing, np.ndarray]:
    """The spheres whose centres lie in [lo, hi] (m), in a packing whose box is that region.

    An axis stays periodic only when the region spans the packing's period on it. Returns
    (packing, indices of the kept spheres in the original packing).
    """
    lo = np.asarray(lo, float).reshape(3)
    hi = np.asarray(hi, float).reshape(3)
    if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi)) and np.all(hi > lo)):
        raise ValueError(f"region must have XHI > XLO on every axis, got lo={lo.tolist()} hi={hi.tolist()}")
    x = packing.positions
    keep = np.flatnonzero(np.all((x >= lo) & (x <= hi), axis=1))
    if keep.size == 0:
        raise ValueError(f"region lo={lo.tolist()} hi={hi.tolist()} m holds no sphere centre")
    per = packing.periodic & np.isclose(lo, packing.box_lo, rtol=0, atol=1e-12) & \
        np.isclose(hi, packing.box_hi, rtol=0, atol=1e-12)
    try:
        out = Packing(x[keep], packing.radii[keep], lo, hi, per, packing.material_ids[keep])
    except ValueError as exc:
        raise ValueError(f"region: {exc}") from None
    return out, keep


@dataclass(frozen=True)
class FrozenState:
    """Contacts of a packing used as it is, and where they came from.

    Attributes:
        contacts: the contact network (normal forces >= 0 N).
        forces ((M, 3) ndarray or None): full force i exerts on j (N), when the file gave it.
        source: ``"overlaps"`` (forces from the elastic law) or ``"contacts file"``.
        info: JSON-ready details (counts, tolerance, clipped tensile forces, contact areas).
    """

    contacts: ContactNetwork
    forces: np.ndarray | None
    source: str
    info: dict


def _sub_contacts(fc, keep: np.ndarray, n_old: int):
    """Restrict file contacts (indices into the uncropped packing) to kept spheres, renumbered."""
    new = np.full(n_old, -1, np.int64)
    new[keep] = np.arange(keep.size)
    ok = (new[fc.i] >= 0) & (new[fc.j] >= 0)
    return new[fc.i][ok], new[fc.j][ok], fc.force[ok], None if fc.contact_area is None else fc.contact_area[ok]


def freeze(packing: Packing, materials, *, contact_model: str = "hertz", gap_tolerance: float = 0.0,
           file_contacts=None, keep: np.ndarray | None = None, n_original: int | None = None) -> FrozenState:
    """The contact state of ``packing`` as it is.

    Args:
        packing: the packing (e.g. cropped to the RVE region with ``crop``).
        materials: tuple of ``Material`` indexed by the material ids (or one).
        contact_model: elastic law of the overlap-derived forces (``dem.contact.CONTACT_MODELS``).
        gap_tolerance: gap (m) under which non-overlapping spheres still count as touching (zero force).
        file_contacts: a ``dem.io.LammpsContacts`` (its i, j index the packing, or the uncropped packing
            when ``keep``/``n_original`` say how it was cropped). Normal forces are -f.n (n from i to j);
            tensile values (damping at separation) are clipped to 0 and counted.
        keep, n_original: the ``crop`` indices and the particle count before cropping.
    """
    geo = detect_contacts(packing, materials, contact_model=contact_model, tolerance=gap_tolerance)
    info = {"gap_tolerance": float(gap_tolerance), "contact_model": contact_model}
    if file_contacts is None:
        info.update(n_contacts=geo.n_contacts, n_wall_contacts=geo.n_wall_contacts,
                    forces="elastic law of the material at the overlaps", walls="overlaps with the box faces")
        return FrozenState(geo, None, "overlaps", info)
    if keep is not None:
        i, j, f, area = _sub_contacts(file_contacts, keep, n_original)
    else:
        i, j, f, area = file_contacts.i, file_contacts.j, file_contacts.force, file_contacts.contact_area
    x = packing.positions
    br = x[j] - x[i]
    per = packing.periodic
    length = packing.lengths
    br = np.where(per, br - length * np.floor(br / length + 0.5), br)
    dist = np.linalg.norm(br, axis=1)
    if np.any(dist == 0):
        raise ValueError("contacts file: a contact joins two spheres at the same position")
    n = br / dist[:, None]
    fn = -np.einsum("ij,ij->i", f, n)
    tensile = fn < 0
    ov = packing.radii[i] + packing.radii[j] - dist
    net = ContactNetwork(i, j, br, np.maximum(fn, 0.0), ov, geo.wall_particle, geo.wall_id, geo.wall_branch,
                         geo.wall_normal_force, geo.wall_overlap)
    info.update(n_contacts=net.n_contacts, n_wall_contacts=net.n_wall_contacts,
                forces="contacts file (normal force -f.n of the file's force vectors)",
                walls="overlaps with the box faces (elastic law)", n_tensile_clipped=int(tensile.sum()),
                n_file_entries_outside=int(file_contacts.i.size - i.size), timestep=int(file_contacts.timestep),
                n_overlap_contacts=geo.n_contacts)
    if net.n_contacts:
        info["max_gap"] = float(max(0.0, -ov.min()))
    if area is not None:
        info["contact_area_mean"] = float(area.mean()) if area.size else None
    # the full vector: with the tensile part clipped, keep the tangential part only
    fvec = -f - np.where(tensile, fn, 0.0)[:, None] * n
    return FrozenState(net, fvec, "contacts file", info)


def frozen_result(packing, contacts, materials, *, contact_model: str = "hertz",
                  forces: np.ndarray | None = None) -> CompressionResult:
    """A CompressionResult (``frozen=True``) for a packing whose contact forces are known.

    Stress is the Love-Weber average of the given forces (``forces``: full force i exerts on j, N;
    default the normal forces); nothing is integrated, so the convergence measures are NaN/0 and
    ``converged`` is True by definition.
    """
    sigma = averages.love_weber_stress(packing, contacts, forces=forces)
    z, nr = averages.coordination_number(packing.n, contacts)
    return CompressionResult(packing, contacts, sigma, packing.solid_fraction, packing.porosity, z, nr,
                             averages.fabric_tensor(contacts), float("nan"), 0.0, 0.0, True, 0, 0.0,
                             contact_model=contact_model, frozen=True,
                             target_stress=np.full(3, np.nan), wall_stress=np.full(3, np.nan),
                             contact_forces=forces)
