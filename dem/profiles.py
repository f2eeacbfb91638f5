"""Binned profiles of a bed (solid fraction, coordination, stress, temperature), its steady heat solve, windows'
ETC tensors, the wall heat transfer coefficient alpha_w and the wall-zone model's film and layer (SI units;
issue 13).

Everything is vectorised over particles and contacts (``np.bincount``): the bins are slabs normal to
``axis`` between ``lo`` and ``hi``; the spread of a bin is the standard deviation (ddof = 1) of the same
quantity over ``groups`` sub-columns of the cross-section (a gx x gy grid, gx gy = groups, a particle in the
sub-column of its centre). Conventions (docs/dem.md, "The reference bed"):

- solid fraction: the exact volume of every sphere inside the slab (sphere-slab intersection, overlaps of
  touching spheres not subtracted) over the slab volume; per sub-column, the slab part of spheres whose centre
  is in the sub-column over the sub-column's slab volume.
- coordination: contacts with a normal force > 0 (sphere-sphere and sphere-wall) per particle, over the
  particles whose centre is in the bin (rattlers included).
- stress: the Love-Weber stress of the particles whose centre is in the bin, over the slab volume:
  sigma = (1/V) sum_p sum_c f_c (x) (x_c - x_p) with each sphere-sphere contact split between its two
  particles in proportion to their radii (the parts add up to f (x) l), each wall contact given to its
  particle; compressive positive. sigma_v = sigma_aa on the profile axis, sigma_h the mean of the other two.
- T: the mean temperature of the particles with centres in the bin (NaN = floating: skipped).
"""
from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from .frozen import crop
from .network import ContactNetwork
from .packing import Packing

if TYPE_CHECKING:  # dem.thermal is imported where it is used: ``import dem`` loads no thermal module
    from .thermal.etc import EtcResult
    from .thermal.settings import ThermalSettings

__all__ = ["Profile", "bed_profiles", "sphere_slab_volumes", "BedHeat", "bed_heat", "packing_heat", "window_etc",
           "segment_fractions", "window_average", "WindowTensor", "in_situ_windows", "WINDOW_ESTIMATORS",
           "WallCoefficient", "wall_coefficient", "WallZone", "wall_zone", "SideWallZone", "side_wall_zone",
           "PROFILE_UNITS",
           "exact_model_fraction_within_spread", "spread_at_scale", "ProfileChi2", "profile_chi2"]

#: how a window's ETC tensor is measured: "in-situ" (the whole bed solved three times, each window's volume
#: averages of flux and gradient: :func:`in_situ_windows`) or "border" (the window cut out and solved on its
#: own with border regions: :func:`window_etc`)
WINDOW_ESTIMATORS = ("in-situ", "border")

#: profile name -> unit
PROFILE_UNITS = {"solid_fraction": "-", "coordination": "-", "sigma_v": "Pa", "sigma_h": "Pa", "T": "K"}


@dataclass(frozen=True)
class Profile:
    """One binned profile.

    Attributes:
        name: "solid_fraction", "coordination", "sigma_v", "sigma_h" or "T".
        unit: "-", "-", "Pa", "Pa", "K".
        centres ((B,)): bin centres along the profile axis (m, in the packing's coordinates).
        mean ((B,)): the value per bin (NaN where a bin holds nothing to average).
        std ((B,)): spread per bin: std (ddof=1) over the ``groups`` sub-columns (NaN with one group).
        count ((B,)): particles (centres) per bin.
    """

    name: str
    unit: str
    centres: np.ndarray = field(repr=False)
    mean: np.ndarray = field(repr=False)
    std: np.ndarray = field(repr=False)
    count: np.ndarray = field(repr=False)

    def to_dict(self) -> dict[str, Any]:
        def lst(a):
            return [float(v) if math.isfinite(float(v)) else None for v in a]

        return {"name": self.name, "unit": self.unit, "centres": lst(self.centres), "mean": lst(self.mean),
                "std": lst(self.std), "count": [int(v) for v in self.count]}


def sphere_slab_volumes(centres: np.ndarray, radii: np.ndarray, edges: np.ndarray) -> np.ndarray:
    """(N, B) exact volume of each sphere between consecutive planes ``edges`` (m^3), along one axis.

    The part of a sphere of radius r below a plane at depth u = clip(t - (c - r), 0, 2r) into it is the cap
    pi u^2 (3 r - u) / 3; the slab part is the difference of two caps.
    """
    c = np.asarray(centres, float)[:, None]
    r = np.asarray(radii, float)[:, None]
    u = np.clip(np.asarray(edges, float)[None, :] - (c - r), 0.0, 2.0 * r)
    cap = math.pi * u * u * (3.0 * r - u) / 3.0
    return np.diff(cap, axis=1)


def _int_at_least(name: str, v, least: int, what: str = "") -> int:
    """``v`` as an int, or a ValueError naming ``name`` if it is not an integer >= ``least``."""
    if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < least:
        raise ValueError(f"{name} must be an integer >= {least}{what}, got {v!r}")
    return int(v)


def _grid(groups: int) -> tuple[int, int]:
    _int_at_least("groups", groups, 1, " (sub-columns of the cross-section)")
    gx = max(d for d in range(1, int(math.isqrt(int(groups))) + 1) if groups % d == 0)
    return gx, int(groups) // gx


def _std_over_groups(cell: np.ndarray) -> np.ndarray:
    """(B,) std (ddof=1) over the finite entries of each row of (B, G); NaN with fewer than two."""
    ok = np.isfinite(cell)
    k = ok.sum(axis=1)
    x = np.where(ok, cell, 0.0)
    with np.errstate(invalid="ignore", divide="ignore"):
        m = x.sum(axis=1) / k
        var = np.where(ok, (cell - m[:, None]) ** 2, 0.0).sum(axis=1) / (k - 1)
    return np.where(k >= 2, np.sqrt(var), np.nan)


def bed_profiles(packing: Packing, contacts: ContactNetwork, *, axis: int = 2, bins: int = 20,
                 lo: float | None = None, hi: float | None = None, temperatures: np.ndarray | None = None,
                 groups: int = 4, forces: np.ndarray | None = None,
                 wall_forces: np.ndarray | None = None, region_lo=None, region_hi=None) -> dict[str, Profile]:
    """Profiles along ``axis`` in ``bins`` slabs between ``lo`` and ``hi`` (default: the box), see the module doc.

    Args:
        packing, contacts: the bed and its contact network (normal forces).
        axis: profile axis (0, 1, 2).
        bins: number of slabs.
        lo, hi: the profile's range along ``axis`` (m); default the box faces.
        temperatures: (N,) particle temperatures (K, NaN = floating) for a "T" profile.
        groups: sub-columns of the cross-section for the spread (a gx x gy grid with gx gy = groups).
        forces ((M, 3), optional): full force i exerts on j per contact (N), e.g. ``CompressionResult.contact_forces``;
            default the normal force along the branch.
        wall_forces ((W, 3), optional): full force each sphere exerts on its wall (N); default the normal force.
        region_lo, region_hi ((3,), optional): the cross-section the bins span on the two lateral axes (m; the
            profile axis' entries are ignored: ``lo``/``hi`` set it); default the box. The bins' volume is the
            region's, the solid in it each sphere's part inside the region's cross-section, and the other profiles
            (coordination, stress, T) count the spheres with centres inside: e.g. ``region_hi[2]`` = the measured
            free surface, so the bins' volume ends at the surface and not at the box top (for a profile across x),
            or the interior away from the side walls. The sub-columns of ``groups`` split the region.

    Returns:
        {"solid_fraction", "coordination", "sigma_v", "sigma_h"[, "T"]: Profile}.
    """
    if axis not in (0, 1, 2):
        raise ValueError(f"axis must be 0, 1 or 2, got {axis!r}")
    _int_at_least("bins", bins, 1)
    gx, gy = _grid(groups)
    lo = float(packing.box_lo[axis]) if lo is None else float(lo)
    hi = float(packing.box_hi[axis]) if hi is None else float(hi)
    if not (math.isfinite(lo) and math.isfinite(hi) and hi > lo):
        raise ValueError(f"profile range must have hi > lo (m), got lo={lo!r} hi={hi!r}")
    n = packing.n
    X, R = packing.positions, packing.radii
    edges = np.linspace(lo, hi, bins + 1)
    centres = 0.5 * (edges[:-1] + edges[1:])
    # bin of each centre (outside the range: -1, left out)
    b = np.floor((X[:, axis] - lo) / (hi - lo) * bins).astype(np.int64)
    b = np.where(X[:, axis] == hi, bins - 1, b)
    inside = (b >= 0) & (b < bins)
    # sub-column of each centre
    lat = [a for a in range(3) if a != axis]
    blo = np.array(packing.box_lo, float) if region_lo is None else np.asarray(region_lo, float).reshape(3).copy()
    bhi = np.array(packing.box_hi, float) if region_hi is None else np.asarray(region_hi, float).reshape(3).copy()
    if not (np.all(np.isfinite(blo[lat])) and np.all(np.isfinite(bhi[lat])) and np.all(bhi[lat] > blo[lat])):
        raise ValueError(f"region_hi must exceed region_lo on the lateral axes {lat} (m), got "
                         f"{blo.tolist()} .. {bhi.tolist()}")
    L = bhi - blo
    in_lat = np.ones(n, bool)
    for ax in lat:
        in_lat &= (X[:, ax] >= blo[ax]) & (X[:, ax] <= bhi[ax])
    inside &= in_lat
    cx = np.clip(np.floor((X[:, lat[0]] - blo[lat[0]]) / L[lat[0]] * gx).astype(np.int64), 0, gx - 1)
    cy = np.clip(np.floor((X[:, lat[1]] - blo[lat[1]]) / L[lat[1]] * gy).astype(np.int64), 0, gy - 1)
    grp = cx * gy + cy
    G = gx * gy
    area = float(L[lat[0]] * L[lat[1]])
    thick = (hi - lo) / bins
    v_bin = area * thick
    v_cell = v_bin / G
    bi = np.where(inside, b, 0)
    cell = bi * G + grp
    w_in = inside.astype(float)

    def per_bin(values):  # (N,) -> (B,) sums over centres in bins, and (B, G) per sub-column
        v = values * w_in
        return (np.bincount(bi, v, minlength=bins)[:bins],
                np.bincount(cell, v, minlength=bins * G)[:bins * G].reshape(bins, G))

    count, count_cell = per_bin(np.ones(n))
    out: dict[str, Profile] = {}
    # solid fraction: every sphere's exact slab parts (whole bins), per sub-column by centre
    vol = sphere_slab_volumes(X[:, axis], R, edges)  # (N, B)
    if region_lo is not None or region_hi is not None:
        # each sphere's share inside the region's cross-section: the product of its slab fractions on the two
        # lateral axes (exact for a sphere the region cuts on one axis; a sphere cut by a profile face and a
        # region face at once is rare)
        share = np.ones(n)
        for ax in lat:
            share *= sphere_slab_volumes(X[:, ax], R, np.array([blo[ax], bhi[ax]]))[:, 0] / (4.0 / 3.0 * math.pi * R ** 3)
        vol *= share[:, None]
    phi = vol.sum(axis=0) / v_bin
    phi_cell = np.zeros((bins, G))
    np.add.at(phi_cell.T, grp, vol)  # (G, B) += per particle rows: vectorised scatter over particles
    phi_cell /= v_cell
    out["solid_fraction"] = Profile("solid_fraction", "-", centres, phi, _std_over_groups(phi_cell),
                                    count.astype(np.int64))
    # coordination: force-carrying contacts per particle
    c = contacts
    act = c.normal_force > 0
    wact = c.wall_normal_force > 0
    deg = (np.bincount(c.i[act], minlength=n) + np.bincount(c.j[act], minlength=n)
           + np.bincount(c.wall_particle[wact], minlength=n)).astype(float)
    zs, zc = per_bin(deg)
    with np.errstate(invalid="ignore", divide="ignore"):
        z = np.where(count > 0, zs / count, np.nan)
        z_cell = np.where(count_cell > 0, zc / count_cell, np.nan)
    out["coordination"] = Profile("coordination", "-", centres, z, _std_over_groups(z_cell), count.astype(np.int64))
    # stress: per-particle Love-Weber sums (only the needed components: aa and the two lateral diagonals)
    if forces is None:
        ln = np.linalg.norm(c.branch, axis=1)
        with np.errstate(invalid="ignore", divide="ignore"):
            f = np.where(ln[:, None] > 0, c.normal_force[:, None] * c.branch / ln[:, None], 0.0)
    else:
        f = np.asarray(forces, float).reshape(c.n_contacts, 3)
    if wall_forces is None:
        lw = np.linalg.norm(c.wall_branch, axis=1)
        with np.errstate(invalid="ignore", divide="ignore"):
            fw = np.where(lw[:, None] > 0, c.wall_normal_force[:, None] * c.wall_branch / lw[:, None], 0.0)
    else:
        fw = np.asarray(wall_forces, float).reshape(c.n_wall_contacts, 3)
    diag = f * c.branch                     # (M, 3): f_a l_a
    wdiag = fw * c.wall_branch
    wi = R[c.i] / (R[c.i] + R[c.j])
    sig = np.zeros((n, 3))
    for a in range(3):  # three components, each one bincount over all contacts
        sig[:, a] = (np.bincount(c.i, diag[:, a] * wi, minlength=n) + np.bincount(c.j, diag[:, a] * (1.0 - wi),
                                                                                   minlength=n)
                     + np.bincount(c.wall_particle, wdiag[:, a], minlength=n))
    sv, sv_cell = per_bin(sig[:, axis])
    sh, sh_cell = per_bin(0.5 * (sig[:, lat[0]] + sig[:, lat[1]]))
    out["sigma_v"] = Profile("sigma_v", "Pa", centres, sv / v_bin, _std_over_groups(sv_cell / v_cell),
                             count.astype(np.int64))
    out["sigma_h"] = Profile("sigma_h", "Pa", centres, sh / v_bin, _std_over_groups(sh_cell / v_cell),
                             count.astype(np.int64))
    if temperatures is not None:
        t = np.asarray(temperatures, float)
        if t.shape != (n,):
            raise ValueError(f"temperatures must have shape ({n},) (K per particle), got {t.shape}")
        ok = np.isfinite(t) & inside
        tq = np.where(ok, t, 0.0)
        wk = ok.astype(float)
        ts = np.bincount(bi, tq, minlength=bins)[:bins]
        tn = np.bincount(bi, wk, minlength=bins)[:bins]
        tc = np.bincount(cell, tq, minlength=bins * G)[:bins * G].reshape(bins, G)
        tcn = np.bincount(cell, wk, minlength=bins * G)[:bins * G].reshape(bins, G)
        with np.errstate(invalid="ignore", divide="ignore"):
            tm = np.where(tn > 0, ts / tn, np.nan)
            tm_cell = np.where(tcn > 0, tc / tcn, np.nan)
        out["T"] = Profile("T", "K", centres, tm, _std_over_groups(tm_cell), tn.astype(np.int64))
    return out


# ----------------------------------------------------------------------------- heat


@dataclass(frozen=True)
class BedHeat:
    """A steady heat solve of a bed between a hot and a cold wall.

    Attributes:
        temperatures ((N,)): particle temperatures (K), NaN for floating particles.
        heat_flow_W: {"hot": W into the bed through the hot wall, "cold": W out through the cold wall}.
        axis: the axis normal to the two walls (hot = the lower wall, cold = the upper one).
        hot_temperature, cold_temperature: the walls' temperatures (K).
        etc: the underlying network solve (``dem.thermal.compute_etc``, bc = "walls").
    """

    temperatures: np.ndarray = field(repr=False)
    heat_flow_W: dict
    axis: int
    hot_temperature: float
    cold_temperature: float
    etc: EtcResult = field(repr=False)


def _thermal_settings(settings: ThermalSettings | None, bc: str, **changes) -> ThermalSettings:
    from .thermal.settings import ThermalSettings

    s = ThermalSettings() if settings is None else settings
    if not isinstance(s, ThermalSettings):
        raise ValueError("settings must be a dem.thermal.ThermalSettings")
    if settings is not None and s.bc != bc:
        raise ValueError(f"this solve uses bc={bc!r}; the given thermal settings have bc={s.bc!r}")
    return s.replace(bc=bc, **changes)


def packing_heat(packing: Packing, contacts: ContactNetwork, material, *, axis: int = 0, hot_temperature: float,
                 cold_temperature: float, effects=frozenset({"contact-conduction"}),
                 settings: ThermalSettings | None = None, path_settings=None) -> BedHeat:
    """The steady solve of ``bed_heat`` on any packing with walls on ``axis`` (lower wall hot, upper cold, other
    walls adiabatic)."""
    if axis not in (0, 1, 2):
        raise ValueError(f"axis must be 0, 1 or 2, got {axis!r}")
    th, tc = hot_temperature, cold_temperature
    if not (isinstance(th, (int, float)) and isinstance(tc, (int, float)) and math.isfinite(th)
            and math.isfinite(tc) and tc > 0 and th > tc):
        raise ValueError(f"hot_temperature must be above cold_temperature (> 0 K), got hot={th!r} cold={tc!r}")
    s = _thermal_settings(settings, "walls", directions="xyz"[axis], delta_t=float(th - tc),
                          t0=0.5 * float(th + tc))
    from .thermal.etc import compute_etc

    etc = compute_etc(packing, contacts, material, s, effects=effects, path_settings=path_settings)
    d = etc.directions["xyz"[axis]]
    return BedHeat(d.temperatures, {"hot": float(d.heat_in), "cold": float(d.heat_out)}, int(axis), float(th),
                   float(tc), etc)


def bed_heat(bed, material, *, axis: int = 0, hot_temperature: float, cold_temperature: float,
             effects=frozenset({"contact-conduction"}), settings: ThermalSettings | None = None,
             path_settings=None) -> BedHeat:
    """Steady heat flow through a ``ColumnBed`` between its lower (hot) and upper (cold) wall on ``axis``.

    The other walls are adiabatic. ``axis = 2`` (hot bottom, cold top) needs a lid (``spec.surcharge > 0``): a
    free surface touches no top wall. ``settings`` (bc "walls") gives the solver options; its directions,
    delta_t and t0 are set from ``axis`` and the two temperatures.
    """
    from .column import ColumnBed

    if not isinstance(bed, ColumnBed):
        raise ValueError("bed must be a dem.column.ColumnBed (settle_column or ColumnBed.load)")
    if axis == 2 and bed.spec.surcharge <= 0:
        raise ValueError("axis=2 (hot bottom, cold top) needs a lid on the bed: settle it with surcharge > 0, "
                         "or heat it across a side (axis 0 or 1)")
    return packing_heat(bed.packing, bed.contacts, material, axis=axis, hot_temperature=hot_temperature,
                        cold_temperature=cold_temperature, effects=effects, settings=settings,
                        path_settings=path_settings)


def _sub_network(contacts: ContactNetwork, keep: np.ndarray, n_old: int) -> ContactNetwork:
    new = np.full(n_old, -1, np.int64)
    new[keep] = np.arange(keep.size)
    ok = (new[contacts.i] >= 0) & (new[contacts.j] >= 0)
    i, j = new[contacts.i[ok]], new[contacts.j[ok]]
    zi, z3, z = np.zeros(0, np.int64), np.zeros((0, 3)), np.zeros(0)
    # crop keeps the original order, so i < j stays i < j, sorted by i
    return ContactNetwork(i, j, contacts.branch[ok], contacts.normal_force[ok], contacts.overlap[ok],
                          zi, zi, z3, z, z)


def window_etc(packing: Packing, contacts: ContactNetwork, material, lo, hi, *,
               settings: ThermalSettings | None = None, effects=frozenset({"contact-conduction"}),
               path_settings=None) -> EtcResult:
    """The ETC tensor of the spheres with centres in the box [lo, hi] (m): three gradient directions, border
    regions (``bc = "border"``; ``settings`` gives the border thickness and solver options). The window's
    sphere-sphere contacts keep their forces; its faces are not walls (no wall contacts)."""
    sub, keep = crop(packing, lo, hi)
    net = _sub_network(contacts, keep, packing.n)
    from .thermal.etc import compute_etc

    s = _thermal_settings(settings, "border", directions="xyz")
    return compute_etc(sub, net, material, s, effects=effects, path_settings=path_settings)


def segment_fractions(start, branch, lo, hi) -> np.ndarray:
    """(M,) fraction of each segment ``start + t branch``, t in [0, 1], that lies inside the box [lo, hi] (m).

    Slab clipping (Liang-Barsky) on the three axes, vectorised over the segments.
    """
    x0 = np.asarray(start, float).reshape(-1, 3)
    d = np.asarray(branch, float).reshape(-1, 3)
    lo = np.asarray(lo, float).reshape(3)
    hi = np.asarray(hi, float).reshape(3)
    t0 = np.zeros(x0.shape[0])
    t1 = np.ones(x0.shape[0])
    for a in range(3):
        da, xa = d[:, a], x0[:, a]
        par = da == 0.0
        with np.errstate(divide="ignore", invalid="ignore"):
            ta = (lo[a] - xa) / da
            tb = (hi[a] - xa) / da
        enter = np.where(par, -np.inf, np.minimum(ta, tb))
        leave = np.where(par, np.inf, np.maximum(ta, tb))
        out = par & ((xa < lo[a]) | (xa > hi[a]))
        t0 = np.maximum(t0, enter)
        t1 = np.where(out, -np.inf, np.minimum(t1, leave))
    return np.clip(t1 - t0, 0.0, 1.0)


def window_average(positions, temperatures, edge_i, branch, flow, lo, hi, *, lengths=None,
                   periodic=None) -> tuple[np.ndarray, np.ndarray, int]:
    """Volume averages of a solved heat network over the box [lo, hi] (m): ``(q (3,) W/m^2, g (3,) K/m, n)``.

    The flux is the heat carried along the branch segments, cut by the window's faces:
    q = (1/V) sum_e f_e Q_e l_e, with Q_e the heat along edge e from its particle i (W), l_e its branch (m) from
    X_i and f_e the fraction of the segment [X_i, X_i + l_e] inside the window (:func:`segment_fractions`; on
    ``periodic`` axes of period ``lengths`` the segment's images one period either side count too, so a window
    that is the whole periodic cell gives every edge f = 1). The gradient g is the least-squares fit of the
    temperatures (K, NaN skipped) against the centres inside the window
    (:func:`dem.thermal.averages.best_fit_gradient`); n is the number of those centres.
    """
    from .thermal.averages import best_fit_gradient

    X = np.asarray(positions, float)
    lo = np.asarray(lo, float).reshape(3)
    hi = np.asarray(hi, float).reshape(3)
    V = float(np.prod(hi - lo))
    ei = np.asarray(edge_i, np.int64)
    br = np.asarray(branch, float).reshape(-1, 3)
    Q = np.asarray(flow, float)
    start = X[ei]
    per = np.zeros(3, bool) if periodic is None else np.asarray(periodic, bool).reshape(3)
    if per.any():
        L = np.asarray(lengths, float).reshape(3)
        shifts = np.array([(a, b, c) for a in (-1, 0, 1) for b in (-1, 0, 1) for c in (-1, 0, 1)], float)
        shifts = shifts[np.all((shifts == 0) | per[None, :], axis=1)] * L[None, :]
    else:
        shifts = np.zeros((1, 3))
    f = np.zeros(ei.size)
    for s in shifts:  # at most 27 images, each a vectorised clip over all edges
        f += segment_fractions(start + s, br, lo, hi)
    q = (f * Q) @ br / V
    T = np.asarray(temperatures, float)
    sel = np.all((X >= lo) & (X <= hi), axis=1) & np.isfinite(T)
    g = best_fit_gradient(X[sel], T[sel])
    return q, g, int(sel.sum())


@dataclass(frozen=True)
class WindowTensor:
    """The ETC tensor of one window of a solved bed (:func:`in_situ_windows`).

    Attributes:
        lo, hi ((3,)): the window's corners (m).
        tensor ((3, 3)): K = -[q_x q_y q_z][g_x g_y g_z]^-1 (W/(m K)), columns = the three solves.
        symmetric ((3, 3)): (K + K^T)/2.
        asymmetry: |K - K^T| / |K + K^T| (Frobenius).
        flux ((3, 3)): column a = the window's mean flux of solve a (W/m^2).
        gradient ((3, 3)): column a = the window's fitted gradient of solve a (K/m).
        n_particles: centres inside the window (with a temperature).
        volume: the window's volume (m^3).
    """

    lo: np.ndarray = field(repr=False)
    hi: np.ndarray = field(repr=False)
    tensor: np.ndarray
    symmetric: np.ndarray = field(repr=False)
    asymmetry: float
    flux: np.ndarray = field(repr=False)
    gradient: np.ndarray = field(repr=False)
    n_particles: int
    volume: float

    @property
    def k(self) -> float:
        """trace(K)/3 (W/(m K))."""
        return float(np.trace(self.tensor)) / 3.0


def _tensor_of(qs: np.ndarray, gs: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
    if np.all(np.isfinite(gs)) and abs(np.linalg.det(gs)) > 0:
        K = -qs @ np.linalg.inv(gs)
    else:
        K = np.full((3, 3), np.nan)
    sym = 0.5 * (K + K.T)
    with np.errstate(invalid="ignore", divide="ignore"):
        asym = float(np.linalg.norm(K - K.T) / np.linalg.norm(K + K.T))
    return K, sym, asym


def in_situ_windows(packing: Packing, contacts: ContactNetwork, material, windows, *, region_hi=None,
                    border_thickness: float | None = None, settings: ThermalSettings | None = None,
                    effects=frozenset({"contact-conduction"}), path_settings=None
                    ) -> tuple[list[WindowTensor], EtcResult]:
    """ETC tensors of windows measured inside the whole solved bed (the in-situ estimator).

    The whole bed (the spheres with centres in [box_lo, ``region_hi``], default the box; for a column with a free
    surface pass the top of its highest sphere) is solved three times with an affine border
    (``bc = "border"``: the spheres within ``border_thickness`` (m, default 1 mean diameter) of the region's
    faces held at the linear field of a unit mean gradient along x, y, z); its walls are not heat paths. For each
    window (lo, hi) (m) the volume averages of :func:`window_average` give K = -[q_x q_y q_z][g_x g_y g_z]^-1:
    the window conducts as it does inside the bed, with its neighbours around it instead of a border of its own.
    Returns (one :class:`WindowTensor` per window, the whole bed's ``EtcResult``).
    """
    from .thermal.assembly import assemble_network
    from .thermal.conductance import as_materials
    from .thermal.etc import _path_settings, compute_etc
    from .thermal.paths import PathContext

    hi_box = np.asarray(packing.box_hi, float) if region_hi is None else np.minimum(
        np.asarray(region_hi, float).reshape(3), packing.box_hi)
    sub, keep = crop(packing, packing.box_lo, hi_box)
    net = _sub_network(contacts, keep, packing.n)
    d = 2.0 * float(sub.radii.mean())
    t = d if border_thickness is None else float(border_thickness)
    eff = frozenset(effects) - {"wall-conduction"}
    s = _thermal_settings(settings, "border", directions="xyz", border_thickness=t)
    etc = compute_etc(sub, net, material, s, effects=eff, path_settings=path_settings)
    # every heat path's edges (the result carries only the contact path's flows): the same network again
    from .effects import validate_effects
    from .thermal.boundary import BOUNDARY_MODES

    full = set(validate_effects(eff)) | BOUNDARY_MODES["border"].implied_effects
    ctx = PathContext(sub, net, as_materials(material), frozenset(full), s,
                      path_settings=_path_settings(path_settings, full))
    tn = assemble_network(ctx)
    flows = {}
    for a in "xyz":
        T = etc.directions[a].temperatures
        nan = ~np.isfinite(T)
        tq = np.where(nan, 0.0, T)
        qe = tn.h * (tq[tn.i] - tq[tn.j])
        qe[nan[tn.i] | nan[tn.j]] = 0.0
        flows[a] = (T, qe)
    out = []
    for lo, hi in windows:
        lo = np.asarray(lo, float).reshape(3)
        hi = np.asarray(hi, float).reshape(3)
        if not np.all(hi > lo):
            raise ValueError(f"a window must have hi > lo on every axis (m), got lo={lo.tolist()} hi={hi.tolist()}")
        qs, gs, ns = np.zeros((3, 3)), np.zeros((3, 3)), []
        for a, key in enumerate("xyz"):
            T, qe = flows[key]
            qs[:, a], gs[:, a], n_in = window_average(sub.positions, T, tn.i, tn.branch, qe, lo, hi)
            ns.append(n_in)
        K, sym, asym = _tensor_of(qs, gs)
        out.append(WindowTensor(lo, hi, K, sym, asym, qs, gs, int(min(ns)), float(np.prod(hi - lo))))
    return out, etc


@dataclass(frozen=True)
class WallCoefficient:
    """The wall heat transfer coefficient of the two-parameter model, from a bed's steady temperature profile.

    Attributes:
        alpha_w: (Q / A) / |T_wall - T_line(wall)| (W/(m^2 K)).
        bulk_k: the bulk conductivity (Q / A) / |dT/dx| from the same fit (W/(m K)).
        bulk_gradient: the fitted bulk gradient dT/dx (K/m).
        wall_jump: T_wall - T_line(wall) (K).
        residual: rms deviation of the fitted bins from the line (K).
        n_bins: bins in the fit.
    """

    alpha_w: float
    bulk_k: float
    bulk_gradient: float
    wall_jump: float
    residual: float
    n_bins: int = 0

    def to_dict(self) -> dict[str, float]:
        return {"alpha_w": self.alpha_w, "bulk_k": self.bulk_k, "bulk_gradient": self.bulk_gradient,
                "wall_jump": self.wall_jump, "residual": self.residual, "n_bins": self.n_bins}


def wall_coefficient(packing: Packing, heat: BedHeat, *, side: str = "hot", bins: int = 20,
                     margin: float = 2.0) -> WallCoefficient:
    """alpha_w of the hot (lower) or cold (upper) wall on ``heat.axis``.

    The bed is cut into ``bins`` slabs between the two walls; a line is fitted (least squares, one point per
    non-empty bin: its mean particle temperature at the bin centre) to the bins whose centres lie farther than
    ``margin`` mean diameters from both walls, and extrapolated to the wall plane:
    alpha_w = (Q / A) / |T_wall - T_line(wall)|, Q = ``heat.heat_flow_W[side]``, A the wall's area.
    """
    if side not in ("hot", "cold"):
        raise ValueError(f"side must be 'hot' or 'cold', got {side!r}")
    if not (isinstance(margin, (int, float)) and math.isfinite(margin) and margin >= 0):
        raise ValueError(f"margin must be a finite number >= 0 (mean diameters), got {margin!r}")
    a = heat.axis
    prof = bed_profiles(packing, ContactNetwork.empty(), axis=a, bins=bins, temperatures=heat.temperatures,
                        groups=1)["T"]
    d = 2.0 * float(packing.radii.mean())
    lo, hi = float(packing.box_lo[a]), float(packing.box_hi[a])
    x = prof.centres
    sel = (x - lo > margin * d) & (hi - x > margin * d) & np.isfinite(prof.mean)
    if sel.sum() < 2:
        raise ValueError(f"only {int(sel.sum())} bin(s) lie farther than {margin:g} mean diameters from both walls; "
                         "use more bins, a smaller margin, or a wider bed")
    slope, icpt = np.polyfit(x[sel], prof.mean[sel], 1)
    resid = float(np.sqrt(np.mean((prof.mean[sel] - (icpt + slope * x[sel])) ** 2)))
    x_w, t_w = (lo, heat.hot_temperature) if side == "hot" else (hi, heat.cold_temperature)
    jump = float(t_w - (icpt + slope * x_w))
    area = float(np.prod(np.delete(packing.lengths, a)))
    q = float(heat.heat_flow_W[side]) / area
    with np.errstate(divide="ignore"):
        alpha = q / abs(jump) if jump != 0 else math.inf
        k = q / abs(slope) if slope != 0 else math.inf
    return WallCoefficient(float(alpha), float(k), float(slope), jump, resid, int(sel.sum()))


@dataclass(frozen=True)
class WallZone:
    """A wall-zone model of one heated wall, measured from a bed's steady temperature profile: a wall film of
    conductance ``alpha_film`` at the wall plane, then a layer ``layer_thickness`` thick of conductivity
    ``layer_k``, then the bulk (the line of :func:`wall_coefficient`).

    Attributes:
        side: "hot" or "cold".
        alpha_film: the film's conductance (W/(m^2 K)).
        layer_thickness: delta, the layer's thickness from the wall plane (m).
        layer_k: the layer's conductivity (W/(m K)).
        bulk_k: the bulk conductivity of the same bed (W/(m K); :attr:`WallCoefficient.bulk_k`).
        layer_ratio: layer_k / bulk_k (-): the multiplier the wall-zone continuum puts on the law's K.
        first_distance: s_1, the mean distance of the first bin's particle centres from the wall plane (m).
        first_temperature: T_1, their mean temperature (K).
        alpha_w: the two-parameter model's alpha_w of the same profile (W/(m^2 K)); by construction its
            excess resistance (T_wall - T_line(wall))/q, signed along the heat flow, is
            1/alpha_film + delta/layer_k - delta/bulk_k (= 1/alpha_w when it is positive; a layer that conducts
            better than the bulk can make it negative, which alpha_w = q/|jump| does not show).
    """

    side: str
    alpha_film: float
    layer_thickness: float
    layer_k: float
    bulk_k: float
    layer_ratio: float
    first_distance: float
    first_temperature: float
    alpha_w: float

    def to_dict(self) -> dict[str, Any]:
        return {k: getattr(self, k) for k in ("side", "alpha_film", "layer_thickness", "layer_k", "bulk_k",
                                              "layer_ratio", "first_distance", "first_temperature", "alpha_w")}


def wall_zone(packing: Packing, heat: BedHeat, *, side: str = "hot", bins: int = 20, margin: float = 2.0,
              layer: float = 1.0) -> WallZone:
    """The wall-zone model of the hot (lower) or cold (upper) wall on ``heat.axis``, measured from the bed.

    The bulk line is :func:`wall_coefficient`'s (``bins``, ``margin``); the layer spans the wall plane to
    delta = ``layer`` mean diameters (at most ``margin``) and is taken to end on the bulk line, T(delta) =
    T_line(delta). The first bin (``bins`` slabs, the one at the wall) gives s_1 and T_1 (the mean distance and
    temperature of its particles with a temperature; s_1 < delta). With q = Q/A the wall's heat flux:

        layer_k = q (delta - s_1) / |T_1 - T_line(delta)|,   1/alpha_film = |T_wall - T_1| / q - s_1 / layer_k,

    so a 1-D continuum with the film, the layer and the bulk passes through T_1 at s_1 and joins the bulk line at
    delta. A bed whose first bin lies on the bulk line gives layer_k = bulk_k and alpha_film = alpha_w (the
    two-parameter model). A first bin that leaves no positive film resistance or layer conductivity (the layer
    cannot be resolved with these bins) is a ValueError.
    """
    if not (isinstance(layer, (int, float)) and math.isfinite(layer) and 0 < layer <= margin):
        raise ValueError(f"layer must be a number of mean diameters in (0, margin = {margin:g}], got {layer!r}")
    wc = wall_coefficient(packing, heat, side=side, bins=bins, margin=margin)
    a = heat.axis
    d = 2.0 * float(packing.radii.mean())
    lo, hi = float(packing.box_lo[a]), float(packing.box_hi[a])
    x = packing.positions[:, a]
    t = np.asarray(heat.temperatures, float)
    width = (hi - lo) / bins
    x_w, t_w, inward = (lo, heat.hot_temperature, 1.0) if side == "hot" else (hi, heat.cold_temperature, -1.0)
    dist = inward * (x - x_w)
    first = np.isfinite(t) & (dist >= 0) & (dist < width)
    if not first.any():
        raise ValueError(f"the first bin at the {side} wall holds no particle with a temperature; use fewer bins")
    s1, t1 = float(dist[first].mean()), float(t[first].mean())
    delta = layer * d
    if not s1 < delta:
        raise ValueError(f"the layer ({layer:g} mean diameters) must reach beyond the first bin's particle centres "
                         f"({s1 / d:.3g} mean diameters from the {side} wall); make it thicker")
    area = float(np.prod(np.delete(packing.lengths, a)))
    q = abs(float(heat.heat_flow_W[side])) / area
    t_line = lambda s: t_w - wc.wall_jump + wc.bulk_gradient * inward * s  # noqa: E731
    drop = (t1 - t_line(delta)) * (1.0 if side == "hot" else -1.0)  # along the heat flow: > 0
    if not drop > 0:
        raise ValueError(f"the first bin at the {side} wall does not lie upstream of the bulk line at delta "
                         f"({layer:g} mean diameters): the layer conducts no heat; use another layer thickness")
    layer_k = q * (delta - s1) / drop
    r_film = abs(t_w - t1) / q - s1 / layer_k
    if not r_film > 0:
        raise ValueError(f"the layer ({layer:g} mean diameters) leaves no film resistance at the {side} wall (the "
                         "first bin is as far from the wall temperature as the layer alone explains); make it thinner")
    return WallZone(side, 1.0 / r_film, float(delta), float(layer_k), float(wc.bulk_k),
                    float(layer_k / wc.bulk_k), s1, t1, float(wc.alpha_w))


@dataclass(frozen=True)
class SideWallZone:
    """The layers along a bed's adiabatic side walls (parallel to the heat flow), measured from its steady solve.

    Attributes:
        axis: the side walls' normal (the lateral axis that is not z).
        layer_thickness: delta (m) of the continuum's layer at each side wall.
        ratio_lo, ratio_hi: the layer's conductivity over the interior's at the lower / upper side wall (-).
        deficit_lo, deficit_hi: D = int (1 - k(s)/k_interior) ds over the band within ``margin`` of the wall (m):
            the width of interior bed the wall's band fails to conduct.
        interior_k: the interior's conductivity along the heat axis, -<q> / <g> (W/(m K)), farther than
            ``margin`` from both side walls.
        section_k: the same over the whole section (W/(m K)).
        edges ((S+1,)): the slabs' edges across the side axis (m); k ((S,)): each slab's conductivity (W/(m K)).
        porosity_interior, porosity_section: porosity of the measured region, interior and whole section (-).
    """

    axis: int
    layer_thickness: float
    ratio_lo: float
    ratio_hi: float
    deficit_lo: float
    deficit_hi: float
    interior_k: float
    section_k: float
    edges: np.ndarray = field(repr=False)
    k: np.ndarray = field(repr=False)
    porosity_interior: float = math.nan
    porosity_section: float = math.nan

    def to_dict(self) -> dict[str, Any]:
        return {"axis": self.axis, "layer_thickness": self.layer_thickness, "ratio_lo": self.ratio_lo,
                "ratio_hi": self.ratio_hi, "deficit_lo": self.deficit_lo, "deficit_hi": self.deficit_hi,
                "interior_k": self.interior_k, "section_k": self.section_k,
                "section_over_interior": self.section_k / self.interior_k,
                "porosity_interior": self.porosity_interior, "porosity_section": self.porosity_section,
                "edges": np.asarray(self.edges).tolist(), "k": np.asarray(self.k).tolist()}


def side_wall_zone(packing: Packing, contacts: ContactNetwork, material, heat: BedHeat, *,
                   surface_height: float | None = None, wall_margin: float = 2.0, margin: float = 2.0,
                   layer: float = 1.0, slab: float = 0.25, effects=frozenset({"contact-conduction"}),
                   settings: ThermalSettings | None = None, path_settings=None) -> SideWallZone:
    """The side walls' layers of a bed heated across ``heat.axis`` (0 or 1), measured from its solve ``heat``.

    The region: farther than ``wall_margin`` mean diameters from both heated walls, from the bottom to
    ``surface_height`` (m above the box's bottom; default the box top). It is cut into slabs ``slab`` mean
    diameters thick across the side axis (the lateral axis that is not z); each slab's flux along the heat axis is
    :func:`window_average`'s (the heat along the branch segments cut by the slab). The temperature field is 1-D
    along the heat axis, so the slabs' fluxes are their conductivities times one gradient: k(s) / k_interior =
    q(s) / q_interior, the interior the slabs farther than ``margin`` mean diameters from both side walls. For
    each side wall the band within ``margin`` of it fails to conduct the width D = sum (1 - q(s)/q_int) ds of
    interior bed; a layer of delta = ``layer`` mean diameters (at most ``margin``) at that wall with the ratio

        ratio = 1 - D / delta

    (the interior's conductivity beyond it) conducts what the band conducts: a continuum with the interior's k
    and this layer carries the section's heat. A band that fails more than delta (ratio <= 0) is a ValueError
    (a thicker layer). ``effects``, ``settings``, ``path_settings``: those of the solve (the network is
    assembled again to get every heat path's edges).
    """
    from .effects import validate_effects
    from .thermal.assembly import assemble_network
    from .thermal.boundary import BOUNDARY_MODES
    from .thermal.conductance import as_materials
    from .thermal.etc import _path_settings
    from .thermal.paths import PathContext

    a = heat.axis
    if a not in (0, 1):
        raise ValueError(f"side walls are parallel to a lateral heat axis (0 or 1), got heat.axis = {a}")
    for name, v in (("wall_margin", wall_margin), ("margin", margin), ("slab", slab)):
        if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
            raise ValueError(f"{name} must be a finite number > 0 (mean diameters), got {v!r}")
    if not (isinstance(layer, (int, float)) and math.isfinite(layer) and 0 < layer <= margin):
        raise ValueError(f"layer must be a number of mean diameters in (0, margin = {margin:g}], got {layer!r}")
    sa = 1 - a
    p = packing
    d = 2.0 * float(np.mean(p.radii))
    z0 = float(p.box_lo[2])
    H = float(p.box_hi[2] - p.box_lo[2]) if surface_height is None else float(surface_height)
    if not (math.isfinite(H) and H > 0):
        raise ValueError(f"surface_height must be a finite height > 0 (m) above the bottom, got {surface_height!r}")
    s = _thermal_settings(settings, "walls", directions="xyz"[a], delta_t=heat.hot_temperature - heat.cold_temperature,
                          t0=0.5 * (heat.hot_temperature + heat.cold_temperature))
    eff = frozenset(effects)
    full = set(validate_effects(eff)) | BOUNDARY_MODES["walls"].implied_effects
    tn = assemble_network(PathContext(p, contacts, as_materials(material), frozenset(full), s,
                                      path_settings=_path_settings(path_settings, full)))
    T = np.asarray(heat.temperatures, float)
    ok = (tn.i < p.n) & (tn.j < p.n)  # sphere-sphere edges (the walls' couplings are not inside the region)
    ii, jj = tn.i[ok], tn.j[ok]
    tq = np.where(np.isfinite(T), T, 0.0)
    qe = np.where(np.isfinite(T[ii]) & np.isfinite(T[jj]), tn.h[ok] * (tq[ii] - tq[jj]), 0.0)
    x0 = float(p.box_lo[a]) + wall_margin * d
    x1 = float(p.box_hi[a]) - wall_margin * d
    if not x1 > x0:
        raise ValueError(f"no bed lies farther than wall_margin = {wall_margin:g} mean diameters from both heated walls")
    s_lo, W = float(p.box_lo[sa]), float(p.lengths[sa])
    n = max(1, int(round(W / (slab * d))))
    edges = s_lo + np.linspace(0.0, W, n + 1)
    lo3, hi3 = np.array(p.box_lo, float), np.array(p.box_hi, float)
    lo3[a], hi3[a], lo3[2], hi3[2] = x0, x1, z0, z0 + H
    q = np.empty(n)
    for m, (e0, e1) in enumerate(zip(edges[:-1], edges[1:])):
        lo, hi = lo3.copy(), hi3.copy()
        lo[sa], hi[sa] = e0, e1
        q[m] = window_average(p.positions, T, ii, tn.branch[ok], qe, lo, hi)[0][a]
    ds = np.diff(edges)
    dist_lo, dist_hi = edges[1:] - s_lo, s_lo + W - edges[:-1]
    inner = (edges[:-1] - s_lo >= margin * d - 1e-12 * d) & (dist_hi >= margin * d - 1e-12 * d)
    if not inner.any():
        raise ValueError(f"no slab lies farther than margin = {margin:g} mean diameters from both side walls")
    q_int = float(np.sum(q[inner] * ds[inner]) / ds[inner].sum())
    lo_int, hi_int = lo3.copy(), hi3.copy()
    lo_int[sa], hi_int[sa] = edges[:-1][inner][0], edges[1:][inner][-1]
    g = float(window_average(p.positions, T, ii, tn.branch[ok], qe, lo_int, hi_int)[1][a])
    delta = layer * d
    out = {}
    for side, band in (("lo", dist_lo <= margin * d + 1e-12 * d), ("hi", dist_hi <= margin * d + 1e-12 * d)):
        D = float(np.sum((1.0 - q[band] / q_int) * ds[band]))
        r = 1.0 - D / delta
        if not r > 0:
            raise ValueError(f"the {side} side wall's band fails to conduct {D / d:.3g} mean diameters of interior bed, "
                             f"more than the layer ({layer:g} mean diameters): make it thicker")
        out[side] = (D, r)
    # porosity of the region's interior and of its whole section (the spheres' exact slab parts along the side axis)
    X, R = p.positions, p.radii
    sel = (X[:, a] > x0) & (X[:, a] < x1) & (X[:, 2] < z0 + H)
    vol = sphere_slab_volumes(X[sel, sa], R[sel], edges).sum(axis=0)
    v_slab = (x1 - x0) * H * ds
    k = -q / g
    return SideWallZone(sa, float(delta), out["lo"][1], out["hi"][1], out["lo"][0], out["hi"][0], float(-q_int / g),
                        float(np.sum(k * ds) / W), edges, k, float(1.0 - vol[inner].sum() / v_slab[inner].sum()),
                        float(1.0 - vol.sum() / v_slab.sum()))


# ----------------------------------------------------------------------------- the spread's statistics


def exact_model_fraction_within_spread(groups: int, spread_dof: int | None = None) -> float:
    """The mean fraction of bins that an exact model (the bed's expected profile) puts within the spread of
    ``groups`` sub-columns of one bed: P(|t_nu| <= sqrt(groups)), nu = ``spread_dof`` (default groups - 1).

    A bin's cross-section mean deviates from the expected profile by the realisation noise, the true spread of
    the ``groups`` sub-columns over sqrt(groups) (the sub-columns taken independent); the spread it is compared
    with is itself an estimate with nu degrees of freedom (groups - 1 from the sub-columns themselves, more when
    it comes from a finer split, :func:`spread_at_scale`). So |model - bin| <= spread holds with the probability
    P(|t_nu| <= sqrt(groups)): 0.861 for 4 sub-columns (nu = 3), 0.936 with the same spread estimated from 16
    (nu = 15). For 20 independent bins and 4 sub-columns all 20 are within with probability 0.861^20 = 0.050.
    """
    from scipy.stats import t as student_t

    _int_at_least("groups", groups, 2, " (sub-columns)")
    nu = int(groups) - 1 if spread_dof is None else _int_at_least("spread_dof", spread_dof, 1)
    return float(2.0 * student_t.cdf(math.sqrt(groups), int(nu)) - 1.0)


def spread_at_scale(fine_std, fine_groups: int, groups: int) -> np.ndarray:
    """The spread of ``groups`` sub-columns (std of their bin means) estimated from a finer split: the std over
    ``fine_groups`` sub-columns times sqrt(groups / fine_groups) (a coarse sub-column is the mean of
    fine_groups / groups fine ones, taken independent). Same quantity as the coarse std, with fine_groups - 1
    degrees of freedom instead of groups - 1."""
    if not (isinstance(fine_groups, (int, np.integer)) and isinstance(groups, (int, np.integer))
            and fine_groups > groups >= 1):
        raise ValueError(f"fine_groups ({fine_groups!r}) must be an integer above groups ({groups!r})")
    return np.asarray(fine_std, float) * math.sqrt(groups / fine_groups)


@dataclass(frozen=True)
class ProfileChi2:
    """The chi-square of a model profile against a bed's bins (:func:`profile_chi2`).

    Attributes:
        chi2: sum over the bins of (model - bin mean)^2 / se^2, se = the bin mean's standard error (-).
        bins: bins in the sum (finite difference and spread).
        spread_dof: degrees of freedom of each se (fine_groups - 1).
        expected: the mean of chi2 for an exact model, bins nu / (nu - 2) (nu = spread_dof; inf for nu <= 2).
        p_value: P(chi2 >= the observed value) for an exact model (independent bins).
    """

    chi2: float
    bins: int
    spread_dof: int
    expected: float
    p_value: float

    def to_dict(self) -> dict[str, float]:
        return {"chi2": self.chi2, "bins": self.bins, "spread_dof": self.spread_dof, "expected": self.expected,
                "p_value": self.p_value}


def profile_chi2(diff, fine_std, fine_groups: int, *, draws: int = 200_000, seed: int = 0) -> ProfileChi2:
    """The chi-square of a model's profile against the bins of one bed, with the spread's own uncertainty.

    chi2 = sum_i (diff_i / se_i)^2 with diff = model - bin mean (K) and se_i = fine_std_i / sqrt(fine_groups) the
    standard error of the bin's cross-section mean (the std over ``fine_groups`` sub-columns, taken independent,
    over sqrt(fine_groups)). For an exact model (the bed's expected profile) each term is a squared Student t
    with nu = fine_groups - 1 degrees of freedom (se is estimated), i.e. F(1, nu); the p-value is
    P(sum of n independent F(1, nu) >= chi2) from ``draws`` seeded Monte Carlo sums (deterministic). Neighbouring
    bins are correlated (a sub-column warmer in one bin is warmer in the next): the independent-bin null has
    a lighter tail than the true one, so the p-value errs on the strict side.
    """
    d = np.asarray(diff, float)
    s = np.asarray(fine_std, float)
    if d.shape != s.shape:
        raise ValueError(f"diff and fine_std must have the same shape, got {d.shape} and {s.shape}")
    _int_at_least("fine_groups", fine_groups, 2)
    ok = np.isfinite(d) & np.isfinite(s) & (s > 0)
    n = int(ok.sum())
    if n == 0:
        raise ValueError("profile_chi2 needs at least one bin with a finite difference and a spread > 0")
    nu = int(fine_groups) - 1
    chi2 = float(np.sum((d[ok] / (s[ok] / math.sqrt(fine_groups))) ** 2))
    null = _chi2_null(n, nu, int(draws), int(seed))
    expected = n * nu / (nu - 2) if nu > 2 else math.inf
    p = float(draws - np.searchsorted(null, chi2, side="left")) / draws
    return ProfileChi2(chi2, n, nu, float(expected), p)


@functools.lru_cache(maxsize=32)
def _chi2_null(n: int, nu: int, draws: int, seed: int) -> np.ndarray:
    """Sorted sums of n independent F(1, nu) = t_nu^2 (``draws`` seeded draws): profile_chi2's null."""
    rng = np.random.default_rng(seed)
    null = np.zeros(draws)
    for _ in range(n):  # n vectorised draws
        null += rng.standard_t(nu, size=draws) ** 2
    null.sort()
    null.setflags(write=False)
    return null
