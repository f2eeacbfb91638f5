"""Random polydisperse loose packings (random sequential addition with a cell grid, O(N))."""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from .packing import Packing

__all__ = ["random_loose", "truncated_normal_diameters", "LOOSE_SOLID_FRACTION"]

#: default solid fraction of ``random_loose`` (-): loose enough for fast random placement
LOOSE_SOLID_FRACTION = 0.35


#: largest relative spread for which mean - 2 std stays above the 5 %-of-the-mean cut, so the mean is unbiased
MAX_DIAMETER_STD = 0.475


def truncated_normal_diameters(n: int, diameter: float, diameter_std: float, rng: np.random.Generator) -> np.ndarray:
    """n diameters (m) from a normal distribution with mean ``diameter`` and standard deviation
    ``diameter_std * diameter``, truncated to mean +- 2 std and to >= 0.05 * mean (values outside are redrawn)."""
    sd = diameter_std * diameter
    lo = max(diameter - 2.0 * sd, 0.05 * diameter)
    hi = diameter + 2.0 * sd
    out = rng.normal(diameter, sd, n) if sd > 0 else np.full(n, float(diameter))
    bad = (out < lo) | (out > hi)
    while np.any(bad):
        out[bad] = rng.normal(diameter, sd, int(bad.sum()))
        bad = (out < lo) | (out > hi)
    return out


@njit(cache=True)
def _rsa(rad, order, lo, length, periodic, trials, start, pos, head, nxt, nc, cell_size):  # pragma: no cover
    """Place spheres in ``order`` at the first trial point that overlaps nothing; returns (placed, used)."""
    t = start
    ntr = trials.shape[0]
    placed = 0
    for oi in range(order.shape[0]):
        p = order[oi]
        r = rad[p]
        ok = False
        while t < ntr:
            x = np.empty(3)
            for a in range(3):
                if periodic[a]:
                    x[a] = lo[a] + trials[t, a] * length[a]
                else:
                    x[a] = lo[a] + r + trials[t, a] * (length[a] - 2.0 * r)
            t += 1
            c = np.empty(3, np.int64)
            for a in range(3):
                k = int(math.floor((x[a] - lo[a]) / length[a] * nc[a]))
                c[a] = min(max(k, 0), nc[a] - 1)
            ok = True
            for ox in range(-1, 2):
                for oy in range(-1, 2):
                    for oz in range(-1, 2):
                        kk = np.array([c[0] + ox, c[1] + oy, c[2] + oz])
                        skip = False
                        for a in range(3):
                            if kk[a] < 0 or kk[a] >= nc[a]:
                                if periodic[a]:
                                    kk[a] %= nc[a]
                                else:
                                    skip = True
                        if skip:
                            continue
                        # with fewer than 3 cells a periodic offset can repeat a cell: harmless (read-only)
                        cc = (kk[0] * nc[1] + kk[1]) * nc[2] + kk[2]
                        q = head[cc]
                        while q >= 0:
                            d2 = 0.0
                            for a in range(3):
                                dx = pos[q, a] - x[a]
                                if periodic[a]:
                                    dx -= length[a] * math.floor(dx / length[a] + 0.5)
                                d2 += dx * dx
                            s = r + rad[q]
                            if d2 < s * s:
                                ok = False
                                break
                            q = nxt[q]
                        if not ok:
                            break
                    if not ok:
                        break
                if not ok:
                    break
            if ok:
                for a in range(3):
                    pos[p, a] = x[a]
                cc = (c[0] * nc[1] + c[1]) * nc[2] + c[2]
                nxt[p] = head[cc]
                head[cc] = p
                placed += 1
                break
        if not ok:
            break
    return placed, t


def random_loose(n: int, diameter: float, *, diameter_std: float = 0.25,
                 solid_fraction: float = LOOSE_SOLID_FRACTION, aspect=(1.0, 1.0, 1.0),
                 periodic=(False, False, False), seed: int = 0) -> Packing:
    """A loose random packing of ``n`` polydisperse non-overlapping spheres in a box.

    Diameters are normal with mean ``diameter`` (m) and standard deviation ``diameter_std * diameter``,
    truncated at mean +- 2 std (and at >= 5 % of the mean). The box has edge ratios ``aspect`` and the
    volume that gives ``solid_fraction``; spheres are placed largest first at uniform random points
    (random sequential addition, checked against a cell grid: O(N)), inside the walls on
    non-periodic axes. Deterministic per ``seed`` (``np.random.default_rng``).

    Raises:
        ValueError: bad arguments, or a solid fraction too high for random placement (> ~0.35).
    """
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
        raise ValueError(f"n must be an integer >= 1 particles, got {n!r}")
    if not (isinstance(diameter, (int, float)) and math.isfinite(diameter) and diameter > 0):
        raise ValueError(f"diameter must be a finite number > 0 m, got {diameter!r}")
    if not (math.isfinite(diameter_std) and 0 <= diameter_std <= MAX_DIAMETER_STD):
        # above 0.475 the lower cut at 5 % of the mean is inside mean - 2 std: the distribution is no longer
        # symmetric and the mean diameter drifts up (std 1.0 gave a 4.98 mm mean for 4 mm)
        raise ValueError(f"diameter_std must be a fraction of the mean diameter in [0, {MAX_DIAMETER_STD}] (larger "
                         f"spreads shift the mean of the truncated distribution), got {diameter_std!r}")
    if not (math.isfinite(solid_fraction) and 0 < solid_fraction <= 0.4):
        raise ValueError(f"solid_fraction must be in (0, 0.4] for random loose placement, got {solid_fraction!r}")
    asp = np.asarray(aspect, dtype=float)
    if asp.shape != (3,) or not np.all(np.isfinite(asp)) or np.any(asp <= 0):
        raise ValueError(f"aspect must be three numbers > 0, got {aspect!r}")
    per = np.asarray(periodic, dtype=bool)
    if per.shape != (3,):
        raise ValueError(f"periodic must be three booleans, got {periodic!r}")
    rng = np.random.default_rng(seed)
    d = truncated_normal_diameters(int(n), float(diameter), float(diameter_std), rng)
    rad = 0.5 * d
    volume = float(np.sum(math.pi / 6.0 * d ** 3)) / solid_fraction
    length = asp * (volume / float(np.prod(asp))) ** (1.0 / 3.0)
    if np.any(length <= d.max()):
        raise ValueError(f"box ({length.min():g} m) too small for the largest sphere ({d.max():g} m); "
                         "use more particles or a less extreme aspect")
    lo = np.zeros(3)
    cell_size = float(d.max())
    nc = np.maximum(1, np.floor(length / cell_size)).astype(np.int64)
    order = np.argsort(-d, kind="stable").astype(np.int64)
    pos = np.zeros((n, 3))
    head = np.full(int(np.prod(nc)), -1, np.int64)
    nxt = np.full(n, -1, np.int64)
    placed_total = 0
    budget = 200 * n + 10_000
    used_total = 0
    while placed_total < n:
        batch = max(4 * (n - placed_total), 1024)
        trials = rng.random((batch, 3))
        placed, used = _rsa(rad, order[placed_total:], lo, length, per, trials, 0, pos, head, nxt, nc, cell_size)
        placed_total += placed
        used_total += used
        if used_total > budget:
            raise ValueError(f"random placement stalled at {placed_total} of {n} spheres: solid_fraction "
                             f"{solid_fraction:g} is too dense for random sequential addition; use <= 0.35")
    return Packing(pos, rad, lo, length, per)
