"""The gas path: particle–fluid–particle conduction through the gas lens between neighbours.

Model: Cheng, Yu & Zulli, Chem. Eng. Sci. 54 (1999) 4199 (the "Voronoi polyhedron" particle–fluid–
particle model), in the unequal-sphere form of Gan, Zhou & Yu, Chem. Eng. Sci. 144 (2016) 201, with the
Smoluchowski temperature jump (VDI Heat Atlas D6.3). Heat flows parallel to the line of centres. Sphere i
(radius R_i, conductivity k_i) and j at centre distance d share the radical plane at D_i = (R_i^2 - R_j^2 +
d^2)/(2d) from i; the Voronoi face between them is approximated by a disc of radius
r_c = 0.56 (R_i + R_j)/2 (1 - eps)^(-1/3) on it (Yang, Zou & Yu, Phys. Rev. E 62 (2000) 3900; eps the
packing's porosity), and each particle owns the double cone from its centre through that disc. A ring of
radius r crosses the solid from the cone to the surface, L_i(r) = sqrt(R_i^2 - r^2) - r D_i / r_c,i, then the
gas gap s(r) = d - sqrt(R_i^2 - r^2) - sqrt(R_j^2 - r^2):

    H = int_{r_in}^{r_out} 2 pi r dr / [ L_i(r)/k_i + L_j(r)/k_j + (s(r) + l)/k_f ]

with l the modified mean free path (``GasSettings.jump_length``; 0 for a continuum gas, inf in vacuum),
r_in the radius of the overlap circle of touching/overlapping spheres (0 apart; inside it the solid contact
path carries the heat), and r_out = R_s r_c,s / sqrt(r_c,s^2 + D_s^2) where the cone of the smaller sphere s
meets its surface; the larger sphere's cone is chosen to meet its surface at the same radius. A
sphere–wall gap is the mirror image: the wall is the mid-plane of the sphere and its image at 2 h
(h: centre -> wall), so h_wall = 2 H(R, R, 2h) with the jump length doubled (the wall has its own jump).

Pairs (and walls) whose surface gap is at most ``cutoff`` mean diameters get an edge (a ``cKDTree`` pair
search, minimum image on periodic axes); contacting pairs are among them. The integral is a composite
8-point Gauss–Legendre rule on geometrically graded panels towards r_in, down to 1/32 of the width x* of
the integrand's peak there (x* from the value, slope and curvature of the denominator at r_in; at most 41
panels), agreeing with adaptive quadrature to 1e-6 or better (tested); one Numba loop over pairs.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..gas import GasSettings
from .base import HeatPath, PathContext, PathEdges, near_pairs, near_walls

__all__ = ["GasLens", "lens_conductance", "packing_porosity", "VORONOI_FACTOR"]

#: Voronoi face radius r_c = VORONOI_FACTOR * R_mean * (1 - eps)^(-1/3) (Cheng et al. 1999)
VORONOI_FACTOR = 0.56

_GL_X, _GL_W = np.polynomial.legendre.leggauss(8)
_PANELS = 40  # geometric panels [W/2^(k+1), W/2^k], k < 40, plus [0, W/2^40]


@njit(cache=True)
def _denominator(r, r1, r2, d, cot1, cot2, ik1, ik2, ikf, ell):  # pragma: no cover - jitted
    s1 = math.sqrt(max(r1 * r1 - r * r, 0.0))
    s2 = math.sqrt(max(r2 * r2 - r * r, 0.0))
    gap = max(d - s1 - s2, 0.0)
    l1 = max(s1 - r * cot1, 0.0)
    l2 = max(s2 - r * cot2, 0.0)
    return l1 * ik1 + l2 * ik2 + (gap + ell) * ikf


@njit(cache=True)
def _lens(r1, r2, d, k1, k2, kf, ell, face_factor, glx, glw, panels):  # pragma: no cover - jitted
    if not (ell < np.inf) or d <= 0.0:
        return 0.0
    d1 = (r1 * r1 - r2 * r2 + d * d) / (2.0 * d)
    d2 = d - d1
    rc = face_factor * 0.5 * (r1 + r2)
    if r1 <= r2:
        r_out = r1 * rc / math.sqrt(rc * rc + d1 * d1)
        cot1 = d1 / rc
        cot2 = math.sqrt(max(r2 * r2 - r_out * r_out, 0.0)) / r_out
    else:
        r_out = r2 * rc / math.sqrt(rc * rc + d2 * d2)
        cot2 = d2 / rc
        cot1 = math.sqrt(max(r1 * r1 - r_out * r_out, 0.0)) / r_out
    r_in = math.sqrt(max(r1 * r1 - d1 * d1, 0.0)) if d < r1 + r2 else 0.0
    if r_out <= r_in:
        return 0.0
    ik1 = 1.0 / k1
    ik2 = 1.0 / k2
    ikf = 1.0 / kf
    w = r_out - r_in
    # the integrand peaks within x* of r_in: D(r_in + x) ~ D0 + D1 x + D2 x^2 with D1 from the slope of the
    # gap, D2 from its curvature (1/R_i + 1/R_j)/2; grade the panels down to x*/32 (the rest is smooth)
    d0 = _denominator(r_in, r1, r2, d, cot1, cot2, ik1, ik2, ikf, ell)
    a1 = math.sqrt(max(r1 * r1 - r_in * r_in, 1e-300))
    a2 = math.sqrt(max(r2 * r2 - r_in * r_in, 1e-300))
    dd1 = r_in * (1.0 / a1 + 1.0 / a2) * ikf
    dd2 = 0.5 * (1.0 / r1 + 1.0 / r2) * ikf
    xs = math.sqrt(d0 / dd2)
    if dd1 > 0.0:
        xs = min(xs, d0 / dd1)
    need = panels if xs <= 0.0 else int(math.ceil(math.log(max(w / xs, 1.0)) / math.log(2.0))) + 5
    n_pan = min(panels, max(need, 4))
    total = 0.0
    hi = w
    for p in range(n_pan + 1):
        lo = 0.0 if p == n_pan else 0.5 * hi
        half = 0.5 * (hi - lo)
        mid = 0.5 * (hi + lo)
        acc = 0.0
        for q in range(glx.shape[0]):
            r = r_in + mid + half * glx[q]
            acc += glw[q] * r / _denominator(r, r1, r2, d, cot1, cot2, ik1, ik2, ikf, ell)
        total += acc * half
        hi = lo
    return 2.0 * math.pi * total


@njit(cache=True)  # serial: ~0.4 us per pair; a thread pool costs more than it saves at these sizes
def _lens_many(r1, r2, d, k1, k2, kf, ell, face_factor, glx, glw, panels):  # pragma: no cover - jitted
    n = d.shape[0]
    out = np.empty(n)
    for e in range(n):
        out[e] = _lens(r1[e], r2[e], d[e], k1[e], k2[e], kf, ell, face_factor[e], glx, glw, panels)
    return out


def lens_conductance(r1, r2, d, k1, k2, k_f: float, jump_length: float, porosity: float) -> np.ndarray:
    """Gas-lens conductance H (W/K) of sphere pairs (module docstring), vectorised over pairs.

    Args:
        r1, r2: radii (m); d: centre distance (m); k1, k2: solid conductivities (W/(m K)) (arrays or scalars).
        k_f: gas conductivity (W/(m K)); jump_length: l (m), 0 continuum, inf vacuum.
        porosity: eps of the packing (sets the Voronoi face radius), in (0, 1).
    """
    r1, r2, d, k1, k2 = (np.array(v, dtype=float) for v in  # copies: contiguous and writeable
                         np.broadcast_arrays(*(np.atleast_1d(np.asarray(v, dtype=float)) for v in (r1, r2, d, k1, k2))))
    ff = np.full(d.shape, VORONOI_FACTOR * (1.0 - porosity) ** (-1.0 / 3.0))
    return _lens_many(r1, r2, d, k1, k2, float(k_f), float(jump_length), ff, _GL_X, _GL_W, _PANELS)


def packing_porosity(packing) -> float:
    """1 - (sphere volume)/(box volume) (-), clipped to [0.2, 0.9]: the mean porosity the Voronoi face
    radius of the lens uses."""
    eps = 1.0 - float(np.sum(4.0 / 3.0 * np.pi * packing.radii ** 3)) / float(packing.volume)
    return float(np.clip(eps, 0.2, 0.9))


class GasLens(HeatPath):
    """Effect ``gas-conduction``: one edge per pair within the gap cutoff (contacting ones included) and
    one coupling per sphere–wall gap within it, h = the gas-lens conductance. ``detail`` is a dict with the
    gas data used (k_f, jump_length, mean_free_path, porosity, cutoff in m)."""

    settings_class = GasSettings

    def edges(self, ctx: PathContext) -> PathEdges:
        gs: GasSettings = ctx.settings_for("gas-conduction", GasSettings)
        pk = ctx.packing
        kf, ell = gs.k_f, gs.jump_length
        eps = packing_porosity(pk)
        gap = gs.cutoff * 2.0 * float(pk.radii.mean())
        detail = {"k_f": kf, "jump_length": ell, "mean_free_path": gs.mean_free_path, "porosity": eps,
                  "cutoff": gap, "pressure": gs.pressure, "temperature": gs.temperature}
        empty = PathEdges.no_walls(np.zeros(0, np.int64), np.zeros(0, np.int64), np.zeros((0, 3)), np.zeros(0),
                                   detail)
        if not ell < math.inf:  # vacuum: no gas, no pair search
            return empty
        ks = np.array([m.conductivity for m in ctx.materials], dtype=float)[pk.material_ids]
        r = pk.radii
        i, j, br = near_pairs(pk, gap)
        h = lens_conductance(r[i], r[j], np.linalg.norm(br, axis=1), ks[i], ks[j], kf, ell, eps)
        wp, wid, wbr, dist = near_walls(pk, 0.5 * gap)
        hw = 2.0 * lens_conductance(r[wp], r[wp], 2.0 * dist, ks[wp], ks[wp], kf, 2.0 * ell, eps)
        keep, wkeep = h > 0, hw > 0
        return PathEdges(i[keep], j[keep], br[keep], h[keep], wp[wkeep], wid[wkeep], wbr[wkeep], hw[wkeep],
                         detail=detail)
