"""The heat-path interface: what a conductance provider receives and what it returns."""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np

__all__ = ["HeatPath", "PathContext", "PathEdges"]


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
    """

    packing: Any
    contacts: Any
    materials: tuple
    effects: frozenset
    settings: Any
    roughness: Any = None
    wall_material: Any = None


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

    def edges(self, ctx: PathContext) -> PathEdges:  # pragma: no cover - interface
        raise NotImplementedError
