"""O(N) neighbour search: a cell list that builds a Verlet pair list with a skin.

Cells are cubes of edge >= d_max + skin (d_max the largest diameter), so every pair
within reach ``r_i + r_j + skin`` lies in the 27 cells around a particle, for any size
ratio (10:1 and beyond: correctness never depends on the ratio, only the cost per
cell does). Periodic axes use the minimum image and need a box length of at least
2 (d_max + skin) so that a pair never touches through two images.

The pair list is a half list in CSR form: for particle i, ``nbr[ptr[i]:ptr[i+1]]`` are
the j > i (sorted) within reach. ``brute_force_pairs`` is the O(N^2) reference.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

__all__ = ["build_pairs", "brute_force_pairs", "pair_list", "check_periodic_box"]


@njit(cache=True)
def _cell_setup(pos, lo, length, periodic, cell_size):  # pragma: no cover - jitted
    n = pos.shape[0]
    nc = np.empty(3, np.int64)
    for a in range(3):
        nc[a] = max(1, int(math.floor(length[a] / cell_size)))
    cell = np.empty(n, np.int64)
    for p in range(n):
        c = 0
        for a in range(3):
            s = (pos[p, a] - lo[a]) / length[a]
            if periodic[a]:
                s -= math.floor(s)
            k = int(math.floor(s * nc[a]))
            if k < 0:
                k = 0
            elif k >= nc[a]:
                k = nc[a] - 1
            c = c * nc[a] + k
        cell[p] = c
    ncell = nc[0] * nc[1] * nc[2]
    start = np.zeros(ncell + 1, np.int64)
    for p in range(n):
        start[cell[p] + 1] += 1
    for c in range(ncell):
        start[c + 1] += start[c]
    fill = start[:-1].copy()
    members = np.empty(n, np.int64)
    for p in range(n):
        members[fill[cell[p]]] = p
        fill[cell[p]] += 1
    return nc, cell, start, members


@njit(cache=True)
def _offsets(nc, periodic):  # pragma: no cover - jitted
    # neighbour cell offsets per axis without visiting one cell twice
    offs = np.zeros((3, 3), np.int64)
    noff = np.zeros(3, np.int64)
    for a in range(3):
        if nc[a] >= 3 or (nc[a] == 2 and not periodic[a]):
            offs[a, 0], offs[a, 1], offs[a, 2] = -1, 0, 1
            noff[a] = 3
        elif nc[a] == 2:
            offs[a, 0], offs[a, 1] = 0, 1
            noff[a] = 2
        else:
            noff[a] = 1
    return offs, noff


@njit(cache=True)
def _visit(p, pos, rad, length, periodic, skin, nc, cell, start, members, offs, noff, out):  # pragma: no cover
    # the candidates q > p of particle p into out (as many as fit); returns how many there are
    c = cell[p]
    cz = c % nc[2]
    cy = (c // nc[2]) % nc[1]
    cx = c // (nc[1] * nc[2])
    cnt = 0
    # p's data and the box in registers; the arithmetic below is that of an axis loop, term by term (the same list)
    xp = pos[p, 0]
    yp = pos[p, 1]
    zp = pos[p, 2]
    rp = rad[p]
    lx = length[0]
    ly = length[1]
    lz = length[2]
    px = periodic[0]
    py = periodic[1]
    pz = periodic[2]
    for ox in range(noff[0]):
        kx = cx + offs[0, ox]
        if kx < 0 or kx >= nc[0]:
            if not periodic[0]:
                continue
            kx %= nc[0]
        for oy in range(noff[1]):
            ky = cy + offs[1, oy]
            if ky < 0 or ky >= nc[1]:
                if not periodic[1]:
                    continue
                ky %= nc[1]
            for oz in range(noff[2]):
                kz = cz + offs[2, oz]
                if kz < 0 or kz >= nc[2]:
                    if not periodic[2]:
                        continue
                    kz %= nc[2]
                k = (kx * nc[1] + ky) * nc[2] + kz
                # a cell's members are in ascending order (_cell_setup): skip a cell with none above p, and the
                # members up to p, without reading their positions (about half the cells around p have none)
                first = start[k]
                e = start[k + 1]
                if first == e or members[e - 1] <= p:
                    continue
                while members[first] <= p:
                    first += 1
                for m in range(first, e):
                    q = members[m]
                    dx = pos[q, 0] - xp
                    dy = pos[q, 1] - yp
                    dz = pos[q, 2] - zp
                    if px:
                        dx -= lx * math.floor(dx / lx + 0.5)
                    if py:
                        dy -= ly * math.floor(dy / ly + 0.5)
                    if pz:
                        dz -= lz * math.floor(dz / lz + 0.5)
                    d2 = dx * dx + dy * dy + dz * dz
                    reach = rp + rad[q] + skin
                    if d2 < reach * reach:
                        if cnt < out.shape[0]:  # (a full buffer counts on: build_pairs sees the overflow)
                            out[cnt] = q
                        cnt += 1
    return cnt


#: particles per chunk of the one-pass build, and the room per chunk in candidates per particle (a chunk that needs
#: more searches its rows again, into the list; a random packing has 3-4 per particle, an FCC bed ~6)
PAIR_CHUNK = 128
PAIR_ROOM = 16


@njit(cache=True, parallel=True)
def build_pairs(pos, rad, lo, length, periodic, skin):  # pragma: no cover - jitted
    """Half pair list (CSR) of all pairs with centre distance < r_i + r_j + skin.

    Args:
        pos ((N, 3) float64): centres (m). rad ((N,) float64): radii (m).
        lo ((3,) float64): box corner (m). length ((3,) float64): box edges (m).
        periodic ((3,) bool): periodic axes. skin (float): extra reach (m), >= 0.

    Returns:
        ptr ((N+1,) int64), nbr ((M,) int64): j > i sorted, for i in CSR rows.

    One search pass (issue 12 round 12; before, one pass counted and a second filled): chunks of ``PAIR_CHUNK``
    particles write their candidates into their own part of a buffer, which is then copied into place. The counts
    are exact even where a chunk's part is too small, so such a chunk only searches its rows again, into the list.
    """
    n = pos.shape[0]
    cell_size = 2.0 * rad.max() + skin
    nc, cell, start, members = _cell_setup(pos, lo, length, periodic, cell_size)
    offs, noff = _offsets(nc, periodic)
    nchunk = (n + PAIR_CHUNK - 1) // PAIR_CHUNK
    room = PAIR_CHUNK * PAIR_ROOM
    buf = np.empty(nchunk * room, np.int64)
    count = np.zeros(n, np.int64)
    over = np.zeros(nchunk, np.bool_)
    for c in prange(nchunk):
        w = c * room
        end = w + room
        for p in range(c * PAIR_CHUNK, min(n, (c + 1) * PAIR_CHUNK)):
            k = _visit(p, pos, rad, length, periodic, skin, nc, cell, start, members, offs, noff, buf[w:end])
            count[p] = k
            w += k
            if w > end:  # (the rest of the chunk counts on into an empty view)
                over[c] = True
                w = end
    ptr = np.zeros(n + 1, np.int64)
    for p in range(n):
        ptr[p + 1] = ptr[p] + count[p]
    nbr = np.empty(ptr[n], np.int64)
    for c in prange(nchunk):
        p0 = c * PAIR_CHUNK
        p1 = min(n, p0 + PAIR_CHUNK)
        if over[c]:
            for p in range(p0, p1):
                _visit(p, pos, rad, length, periodic, skin, nc, cell, start, members, offs, noff,
                       nbr[ptr[p]:ptr[p + 1]])
        else:
            nbr[ptr[p0]:ptr[p1]] = buf[c * room:c * room + (ptr[p1] - ptr[p0])]
    for p in prange(n):
        row = nbr[ptr[p]:ptr[p + 1]]
        # insertion sort: rows are short
        for a in range(1, row.shape[0]):
            v = row[a]
            b = a - 1
            while b >= 0 and row[b] > v:
                row[b + 1] = row[b]
                b -= 1
            row[b + 1] = v
    return ptr, nbr


def check_periodic_box(length, periodic, d_max: float, skin: float) -> None:
    """ValueError unless every periodic box edge is >= 2 (d_max + skin)."""
    for a in range(3):
        if periodic[a] and length[a] < 2.0 * (d_max + skin):
            raise ValueError(f"periodic box edge along {'xyz'[a]} ({length[a]:g} m) must be at least twice the "
                             f"largest diameter plus skin ({2 * (d_max + skin):g} m); use more particles or cells")


def pair_list(positions, radii, box_lo, box_hi, periodic, skin: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """All pairs i < j with |x_j - x_i| < r_i + r_j + skin (minimum image on periodic axes), O(N).

    Returns:
        (i, j) ((M,) int64 each), sorted by i then j.
    """
    pos = np.ascontiguousarray(positions, dtype=np.float64)
    rad = np.ascontiguousarray(radii, dtype=np.float64)
    lo = np.ascontiguousarray(box_lo, dtype=np.float64)
    length = np.ascontiguousarray(box_hi, dtype=np.float64) - lo
    per = np.ascontiguousarray(periodic, dtype=np.bool_)
    if skin < 0 or not math.isfinite(skin):
        raise ValueError(f"skin must be a finite number >= 0 m, got {skin!r}")
    check_periodic_box(length, per, 2.0 * float(rad.max()), skin)
    ptr, nbr = build_pairs(pos, rad, lo, length, per, float(skin))
    i = np.repeat(np.arange(len(rad), dtype=np.int64), np.diff(ptr))
    return i, nbr


def brute_force_pairs(positions, radii, box_lo, box_hi, periodic, skin: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """O(N^2) NumPy reference for ``pair_list`` (tests only)."""
    pos = np.asarray(positions, dtype=float)
    rad = np.asarray(radii, dtype=float)
    length = np.asarray(box_hi, dtype=float) - np.asarray(box_lo, dtype=float)
    per = np.asarray(periodic, dtype=bool)
    d = pos[None, :, :] - pos[:, None, :]
    d = np.where(per, d - length * np.floor(d / length + 0.5), d)
    dist2 = np.einsum("ijk,ijk->ij", d, d)
    reach = rad[:, None] + rad[None, :] + skin
    ii, jj = np.nonzero(np.triu(dist2 < reach * reach, k=1))
    return ii.astype(np.int64), jj.astype(np.int64)
