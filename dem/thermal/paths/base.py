"""The heat-path interface: what a conductance provider receives and what it returns."""
from __future__ import annotations

from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any, ClassVar, Mapping

import numpy as np
from scipy.spatial import cKDTree

__all__ = ["HeatPath", "PathContext", "PathEdges", "near_pairs", "near_walls"]


@dataclass(frozen=True)
class PathContext:
    """Everything a heat path may read (one per ``compute_etc`` call).

    Attributes:
        packing: the ``dem.Packing``.
        contacts: the ``dem.ContactNetwork`` (normal forces); paths between near neighbours
            that do not touch find their own pairs (``dem.neighbours``, ``dem.thermal.testing``).
        materials: tuple of ``Material`` indexed by ``packing.material_ids``.
        effects: the enabled effects (validated, implied ones included).
        settings: the ``ThermalSettings`` (``modulus_form`` etc.).
        roughness: per-contact ``ContactRoughness`` or None.
        wall_material: material of the walls or None (each particle's own).
        path_settings: effect name -> the settings object of that heat path (``HeatPath.settings_class``);
            a path whose settings are not given uses ``settings_class()`` (``settings_for``).
    """

    packing: Any
    contacts: Any
    materials: tuple
    effects: frozenset
    settings: Any
    roughness: Any = None
    wall_material: Any = None
    path_settings: Mapping[str, Any] = field(default_factory=lambda: MappingProxyType({}))

    def settings_for(self, name: str, cls: type) -> Any:
        """The settings of heat path ``name``: the given object, or ``cls()`` (its defaults)."""
        s = self.path_settings.get(name)
        return cls() if s is None else s


@dataclass(frozen=True)
class PathEdges:
    """The conductances one heat path contributes.

    Attributes:
        i, j ((E,) int): particle pairs; a pair need not be in the ContactNetwork.
        branch ((E, 3) float): X_j - X_i through the image the heat crosses (minimum image on
            periodic axes) (m). The flux averages use it, so it must be the real path.
        h ((E,) float): conductance of each edge (W/K), >= 0.
        wall_particle ((B,) int): particle of each sphere-wall coupling.
        wall_id ((B,) int): wall index 0..5 (``dem.wall_id``) of each coupling.
        wall_branch ((B, 3) float): particle centre -> point on the wall (m).
        wall_h ((B,) float): conductance of each wall coupling (W/K), >= 0.
        detail: the path's own record (``ContactConductances`` for the solid contact path), or None.
    """

    i: np.ndarray
    j: np.ndarray
    branch: np.ndarray
    h: np.ndarray
    wall_particle: np.ndarray
    wall_id: np.ndarray
    wall_branch: np.ndarray
    wall_h: np.ndarray
    detail: Any = field(default=None, repr=False)

    @classmethod
    def no_walls(cls, i, j, branch, h, detail=None) -> "PathEdges":
        """Edges between particles only (a path that does not couple to walls)."""
        z = np.zeros(0, dtype=np.int64)
        return cls(i, j, branch, h, z, z.copy(), np.zeros((0, 3)), np.zeros(0), detail)

    def checked(self, name: str, n: int) -> "PathEdges":
        """The same edges as contiguous int64/float64 arrays; ValueError if shapes or values are wrong."""
        i = np.ascontiguousarray(self.i, dtype=np.int64)
        j = np.ascontiguousarray(self.j, dtype=np.int64)
        br = np.ascontiguousarray(self.branch, dtype=float).reshape(-1, 3)
        h = np.ascontiguousarray(self.h, dtype=float)
        wp = np.ascontiguousarray(self.wall_particle, dtype=np.int64)
        wid = np.ascontiguousarray(self.wall_id, dtype=np.int64)
        wbr = np.ascontiguousarray(self.wall_branch, dtype=float).reshape(-1, 3)
        wh = np.ascontiguousarray(self.wall_h, dtype=float)
        if not (i.shape == j.shape == h.shape == (br.shape[0],)) or i.ndim != 1:
            raise ValueError(f"heat path {name!r}: i, j, h and branch disagree in length "
                             f"({i.shape}, {j.shape}, {h.shape}, {br.shape})")
        if not (wp.shape == wid.shape == wh.shape == (wbr.shape[0],)):
            raise ValueError(f"heat path {name!r}: wall_particle, wall_id, wall_h and wall_branch disagree in length")
        for what, idx in (("edge", i), ("edge", j), ("wall coupling", wp)):
            if idx.size and (idx.min() < 0 or idx.max() >= n):
                bad = int(idx.min()) if idx.min() < 0 else int(idx.max())
                raise ValueError(f"heat path {name!r}: {what} refers to particle {bad} but the packing has {n}")
        if wid.size and (wid.min() < 0 or wid.max() > 5):
            raise ValueError(f"heat path {name!r}: wall ids must be 0..5")
        for what, v in (("h", h), ("wall_h", wh)):
            if v.size and not (np.all(np.isfinite(v)) and v.min() >= 0):
                raise ValueError(f"heat path {name!r}: {what} must be finite and >= 0 W/K")
        return PathEdges(i, j, br, h, wp, wid, wbr, wh, self.detail)


class HeatPath:
    """A heat path: a conductance provider the network assembles (subclass and register it).

    ``HEAT_PATHS[effect]`` runs when that effect is enabled. All paths act in parallel: the network
    sums the conductances of every path on the same particle pair (and the same wall coupling).

    Class attributes:
        series: effects this path applies *in series with itself* (they modify its conductance,
            they add no path): the path reads them from ``ctx.effects``. The solid contact path
            declares ``{"rough-contact"}`` (1/h = 1/h_s + R_s). A series effect whose path is
            off is an error.
    """

    series: ClassVar[frozenset[str]] = frozenset()
    #: the frozen settings dataclass of this path (with ``from_mapping``), or None; the scene layer builds
    #: it from the table named by the effect's ``sections`` and ``compute_etc(path_settings=)`` carries it
    settings_class: ClassVar[type | None] = None

    def edges(self, ctx: PathContext) -> PathEdges:  # pragma: no cover - interface
        raise NotImplementedError


def near_pairs(packing, gap: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Particle pairs whose surfaces are at most ``gap`` (m) apart, touching and overlapping ones included.

    A ``cKDTree`` over the centres (``boxsize`` on periodic axes: minimum image). Returns
    ``(i, j, branch)`` with i < j, sorted, and ``branch = X_j - X_i`` through the nearest image (m).

    Raises:
        ValueError: a periodic box shorter than twice the search reach (a pair would meet through two images).
    """
    X = packing.positions - packing.box_lo
    L = np.asarray(packing.lengths, dtype=float)
    per = np.asarray(packing.periodic, dtype=bool)
    r = packing.radii
    reach = 2.0 * float(r.max()) + gap if r.size else 0.0
    if np.any(per & (L < 2.0 * reach)):
        raise ValueError(f"a periodic box length {L[per].min():g} m is shorter than twice the near-neighbour reach "
                         f"{reach:g} m (largest diameter + gap cutoff); use a smaller cutoff or a larger box")
    z = np.zeros(0, dtype=np.int64)
    if packing.n < 2:
        return z, z.copy(), np.zeros((0, 3))
    box = np.where(per, L, 4.0 * (L + np.abs(X).max() + reach))
    Xw = np.where(per, np.mod(X, L), X + 0.5 * box - 0.5 * L)
    Xw = np.minimum(Xw, np.nextafter(box, 0))
    pairs = cKDTree(Xw, boxsize=box).query_pairs(reach, output_type="ndarray")
    if pairs.size == 0:
        return z, z.copy(), np.zeros((0, 3))
    i = np.minimum(pairs[:, 0], pairs[:, 1]).astype(np.int64)
    j = np.maximum(pairs[:, 0], pairs[:, 1]).astype(np.int64)
    br = packing.positions[j] - packing.positions[i]
    br = np.where(per, br - L * np.round(br / L), br)
    keep = np.linalg.norm(br, axis=1) - r[i] - r[j] <= gap
    i, j, br = i[keep], j[keep], br[keep]
    order = np.lexsort((j, i))
    return i[order], j[order], br[order]


def near_walls(packing, gap: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Particles whose surface is at most ``gap`` (m) from a wall (non-periodic axes).

    Returns ``(particle, wall_id, wall_branch, distance)``: ``wall_branch`` from the centre to the foot of
    the perpendicular on the wall (m), ``distance`` centre -> wall (m, > 0 inside the box).
    """
    X, r = packing.positions, packing.radii
    parts, ids, brs, dist = [], [], [], []
    for a in range(3):
        if packing.periodic[a]:
            continue
        for side, face in ((0, packing.box_lo[a]), (1, packing.box_hi[a])):
            h = np.abs(X[:, a] - face)
            sel = np.flatnonzero(h - r <= gap)
            b = np.zeros((sel.size, 3))
            b[:, a] = face - X[sel, a]
            parts.append(sel)
            ids.append(np.full(sel.size, 2 * a + side, dtype=np.int64))
            brs.append(b)
            dist.append(h[sel])
    if not parts:
        z = np.zeros(0, dtype=np.int64)
        return z, z.copy(), np.zeros((0, 3)), np.zeros(0)
    return (np.concatenate(parts).astype(np.int64), np.concatenate(ids), np.concatenate(brs),
            np.concatenate(dist))
