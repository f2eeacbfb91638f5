"""Sphere packings: geometry only (positions, radii, box), plus lattice generators.

Walls are the faces of the box on every non-periodic axis. Wall ids are
``2*axis + side`` with side 0 the lower face (inward normal +e_axis) and side 1
the upper face (inward normal -e_axis): x-lo=0, x-hi=1, y-lo=2, y-hi=3, z-lo=4, z-hi=5.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

__all__ = ["Packing", "wall_id", "WALL_NAMES", "chain", "simple_cubic", "bcc", "fcc", "LATTICES"]

WALL_NAMES = ("x-lo", "x-hi", "y-lo", "y-hi", "z-lo", "z-hi")


def wall_id(axis: int, side: int) -> int:
    """Wall id of the lower (side 0) or upper (side 1) face normal to ``axis``."""
    return 2 * axis + side


def _as_array(name: str, a, shape, dtype) -> np.ndarray:
    arr = np.ascontiguousarray(a, dtype=dtype)
    if arr.ndim != len(shape) or any(s is not None and s != n for s, n in zip(shape, arr.shape)):
        raise ValueError(f"{name} must have shape {tuple('N' if s is None else s for s in shape)}, got {arr.shape}")
    return arr


@dataclass(frozen=True)
class Packing:
    """Spheres in an axis-aligned box.

    Attributes:
        positions ((N, 3) ndarray): sphere centres (m).
        radii ((N,) ndarray): sphere radii (m).
        box_lo ((3,) ndarray): lower box corner (m); a wall on non-periodic axes.
        box_hi ((3,) ndarray): upper box corner (m).
        periodic ((3,) bool ndarray): periodic axes (no walls there).
        material_ids ((N,) int ndarray): index into the materials tuple used
            with this packing (0 when there is one material).
    """

    positions: np.ndarray
    radii: np.ndarray
    box_lo: np.ndarray
    box_hi: np.ndarray
    periodic: np.ndarray = field(default_factory=lambda: np.zeros(3, dtype=bool))
    material_ids: np.ndarray | None = None

    def __post_init__(self) -> None:
        pos = _as_array("positions", self.positions, (None, 3), np.float64)
        n = pos.shape[0]
        if n == 0:
            raise ValueError("a packing needs at least one particle, got 0")
        rad = _as_array("radii", self.radii, (n,), np.float64)
        lo = _as_array("box_lo", self.box_lo, (3,), np.float64)
        hi = _as_array("box_hi", self.box_hi, (3,), np.float64)
        per = _as_array("periodic", self.periodic, (3,), bool)
        mid = np.zeros(n, dtype=np.int64) if self.material_ids is None else _as_array(
            "material_ids", self.material_ids, (n,), np.int64)
        if not np.all(np.isfinite(pos)):
            raise ValueError("positions contain NaN or infinite values")
        if not np.all(np.isfinite(rad)) or np.any(rad <= 0):
            bad = int(np.flatnonzero(~(np.isfinite(rad) & (rad > 0)))[0])
            raise ValueError(f"radii must be finite and > 0 m; particle {bad} has radius {rad[bad]!r}")
        if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi)) and np.all(hi > lo)):
            raise ValueError(f"box must have box_hi > box_lo on every axis, got lo={lo.tolist()} hi={hi.tolist()}")
        if np.any(mid < 0):
            raise ValueError("material_ids must be >= 0")
        if np.any(2 * rad.max() > (hi - lo)):
            axis = int(np.argmin(hi - lo))
            raise ValueError(f"box ({(hi - lo)[axis]:g} m along {'xyz'[axis]}) is smaller than the largest particle "
                             f"(diameter {2 * rad.max():g} m); enlarge the box")
        for name, arr in (("positions", pos), ("radii", rad), ("box_lo", lo), ("box_hi", hi),
                          ("periodic", per), ("material_ids", mid)):
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)

    @property
    def n(self) -> int:
        """Number of particles."""
        return int(self.positions.shape[0])

    @property
    def lengths(self) -> np.ndarray:
        """Box edge lengths (m)."""
        return self.box_hi - self.box_lo

    @property
    def volume(self) -> float:
        """Box volume (m^3)."""
        return float(np.prod(self.lengths))

    @property
    def solid_volume(self) -> float:
        """Sum of sphere volumes (m^3), overlaps not subtracted."""
        return float(4.0 / 3.0 * math.pi * np.sum(self.radii ** 3))

    @property
    def solid_fraction(self) -> float:
        """Solid volume over box volume (-)."""
        return self.solid_volume / self.volume

    @property
    def porosity(self) -> float:
        """1 - solid fraction (-)."""
        return 1.0 - self.solid_fraction

    @property
    def wall_ids(self) -> tuple[int, ...]:
        """Ids of the walls that exist (faces on non-periodic axes)."""
        return tuple(wall_id(a, s) for a in range(3) if not self.periodic[a] for s in (0, 1))

    def with_positions(self, positions: np.ndarray, box_lo=None, box_hi=None) -> "Packing":
        """A copy with new positions (and optionally a new box)."""
        return Packing(positions, self.radii, self.box_lo if box_lo is None else box_lo,
                       self.box_hi if box_hi is None else box_hi, self.periodic, self.material_ids)


def _lattice(basis: np.ndarray, cells, a: float, radius: float, periodic) -> Packing:
    nx, ny, nz = (int(c) for c in cells)
    if min(nx, ny, nz) < 1:
        raise ValueError(f"cells must be >= 1 on every axis, got {cells}")
    if not (math.isfinite(radius) and radius > 0):
        raise ValueError(f"radius must be > 0 m, got {radius!r}")
    g = np.stack(np.meshgrid(np.arange(nx), np.arange(ny), np.arange(nz), indexing="ij"), -1).reshape(-1, 3)
    pos = (g[:, None, :] + basis[None, :, :]).reshape(-1, 3) * a
    per = np.asarray(periodic, dtype=bool) if periodic is not None else np.zeros(3, dtype=bool)
    lengths = np.array([nx, ny, nz], dtype=float) * a
    # Walls touch the outermost spheres; periodic axes use the lattice period.
    lo = np.where(per, 0.0, pos.min(0) - radius)
    hi = np.where(per, lengths, pos.max(0) + radius)
    if np.any(per):
        pos = pos + np.where(per, 0.25 * a, 0.0)  # keep images away from the seam
    return Packing(pos, np.full(len(pos), radius), lo, hi, per)


def chain(n: int, radius: float, axis: int = 0) -> Packing:
    """``n`` touching spheres in a row along ``axis``, first centre at 0, walls touching both ends.

    The paper's section 4.1.1 chain is ``chain(11, 1e-3)``: walls at x = -1 mm and 21 mm.
    """
    if n < 1:
        raise ValueError(f"a chain needs n >= 1 spheres, got {n}")
    pos = np.zeros((n, 3))
    pos[:, axis] = 2.0 * radius * np.arange(n)
    lo = np.full(3, -1.5 * radius)
    hi = np.full(3, 1.5 * radius)  # lateral walls stay clear of the chain
    lo[axis] = -radius
    hi[axis] = pos[-1, axis] + radius
    return Packing(pos, np.full(n, radius), lo, hi)


def simple_cubic(cells, radius: float, periodic=None) -> Packing:
    """Touching spheres on a simple cubic lattice of ``cells`` = (nx, ny, nz) sites."""
    return _lattice(np.zeros((1, 3)), cells, 2.0 * radius, radius, periodic)


def bcc(cells, radius: float, periodic=None) -> Packing:
    """Body-centred cubic lattice of ``cells`` unit cells (2 spheres each), touching along <111>."""
    return _lattice(np.array([[0, 0, 0], [0.5, 0.5, 0.5]]), cells, 4.0 * radius / math.sqrt(3.0), radius, periodic)


def fcc(cells, radius: float, periodic=None) -> Packing:
    """Face-centred cubic lattice of ``cells`` unit cells (4 spheres each), touching along <110>."""
    basis = np.array([[0, 0, 0], [0.5, 0.5, 0], [0.5, 0, 0.5], [0, 0.5, 0.5]])
    return _lattice(basis, cells, 2.0 * math.sqrt(2.0) * radius, radius, periodic)


LATTICES = {"chain": chain, "sc": simple_cubic, "bcc": bcc, "fcc": fcc}
