"""Contact networks with prescribed forces, for tests and benchmarks before (or without) mechanics.

``lattice_network`` finds the touching pairs of a lattice packing and assigns forces;
for a simple cubic lattice under wall stress sigma, ``F = sigma d^2`` per contact along
the loaded axis is the exact static solution. ``random_network`` builds a random
geometric graph with random positive forces (a stand-in for a compressed random packing).
"""
from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from ..network import ContactNetwork
from ..packing import Packing

__all__ = ["lattice_network", "random_network", "neighbour_pairs", "wall_contacts"]


def neighbour_pairs(packing: Packing, cutoff_factor: float = 1.0 + 1e-9):
    """Pairs (i < j) with |X_j - X_i| <= cutoff_factor (r_i + r_j), minimum image on periodic axes.

    Returns:
        (i, j, branch) with branch = X_j - X_i (minimum image) (m).
    """
    X = packing.positions - packing.box_lo
    L = packing.lengths
    per = packing.periodic
    box = np.where(per, L, 4.0 * (L + np.abs(X).max()))
    Xw = np.where(per, np.mod(X, L), X + 0.5 * box - 0.5 * L)
    Xw = np.minimum(Xw, np.nextafter(box, 0))
    tree = cKDTree(Xw, boxsize=box)
    rmax = packing.radii.max()
    pairs = tree.query_pairs(2.0 * rmax * cutoff_factor, output_type="ndarray")
    if pairs.size == 0:
        z = np.zeros(0, dtype=np.int64)
        return z, z, np.zeros((0, 3))
    i, j = np.minimum(pairs[:, 0], pairs[:, 1]).astype(np.int64), np.maximum(pairs[:, 0], pairs[:, 1]).astype(np.int64)
    br = packing.positions[j] - packing.positions[i]
    br = np.where(per, br - L * np.round(br / L), br)
    d = np.linalg.norm(br, axis=1)
    keep = d <= cutoff_factor * (packing.radii[i] + packing.radii[j])
    i, j, br = i[keep], j[keep], br[keep]
    order = np.lexsort((j, i))
    return i[order], j[order], br[order]


def wall_contacts(packing: Packing, tol: float = 1e-9):
    """Sphere-wall contacts: particles within r (1 + tol) of a wall face.

    Returns:
        (particle, wall_id, wall_branch, overlap).
    """
    parts, ids, branches, overlaps = [], [], [], []
    X, r = packing.positions, packing.radii
    for a in range(3):
        if packing.periodic[a]:
            continue
        for side, face in ((0, packing.box_lo[a]), (1, packing.box_hi[a])):
            dist = np.abs(X[:, a] - face)
            sel = np.flatnonzero(dist <= r * (1.0 + tol))
            b = np.zeros((sel.size, 3))
            b[:, a] = face - X[sel, a]
            parts.append(sel)
            ids.append(np.full(sel.size, 2 * a + side))
            branches.append(b)
            overlaps.append(r[sel] - dist[sel])
    if not parts:
        z = np.zeros(0, dtype=np.int64)
        return z, z.copy(), np.zeros((0, 3)), np.zeros(0)
    return (np.concatenate(parts).astype(np.int64), np.concatenate(ids).astype(np.int64),
            np.concatenate(branches), np.concatenate(overlaps))


def lattice_network(packing: Packing, force=1.0, wall_force=None, *, tol: float = 1e-9) -> ContactNetwork:
    """Touching pairs of a lattice packing with prescribed normal forces.

    Args:
        packing: a lattice (``dem.simple_cubic`` etc.) or any packing of exactly touching spheres.
        force: normal force per contact (N): a scalar, or (3,) forces by the axis the branch vector
            is most aligned with (for a simple cubic lattice under wall stresses sigma_a:
            F_a = sigma_a d^2 is the exact static solution), or an (M,) array.
        wall_force: force per sphere-wall contact (N): scalar or (3,) by wall axis; default: ``force``
            by axis (scalar force: the same).
        tol: relative tolerance on touching (|l| <= (1 + tol)(r_i + r_j)).
    """
    i, j, br = neighbour_pairs(packing, 1.0 + tol)
    d = np.linalg.norm(br, axis=1)
    f = np.asarray(force, dtype=float)
    if f.ndim == 0:
        fc = np.full(i.size, float(f))
    elif f.shape == (3,):
        fc = f[np.argmax(np.abs(br), axis=1)] if i.size else np.zeros(0)
    else:
        fc = np.broadcast_to(f, (i.size,)).astype(float)
    wp, wid, wbr, wov = wall_contacts(packing, tol)
    if wall_force is None and f.ndim == 1 and f.shape != (3,):
        raise ValueError("per-contact forces need an explicit wall_force (N)")
    wf = f if wall_force is None else np.asarray(wall_force, dtype=float)
    if wf.ndim == 0:
        fw = np.full(wp.size, float(wf))
    elif wf.shape == (3,):
        fw = wf[wid // 2]
    else:
        fw = np.broadcast_to(wf, (wp.size,)).astype(float)
    return ContactNetwork(i, j, br, fc, packing.radii[i] + packing.radii[j] - d, wp, wid, wbr, fw, wov)


def random_network(n: int = 2000, *, diameter: float = 4e-3, std: float = 0.25, coordination: float = 7.0,
                   mean_force: float = 1.0, force_shape: float = 1.0, periodic=False, seed: int = 0,
                   zero_force_fraction: float = 0.0, jitter: float | None = None) -> tuple[Packing, ContactNetwork]:
    """A random geometric graph standing in for a compressed random packing.

    With ``jitter`` (a fraction of the nearest-neighbour distance) the centres are the sites of
    an FCC lattice (cubic symmetry, hence an isotropic ETC on average) displaced by uniform random
    offsets of that size: a more homogeneous, statistically isotropic stand-in. Otherwise:
    uniform random centres in a cube sized for solid fraction ~0.6, normal radii (std ``std``
    of the diameter, truncated to [0.5, 1.5] d), contacts between pairs closer than a cutoff
    chosen for the requested mean coordination, gamma-distributed forces (mean ``mean_force`` N,
    shape ``force_shape``; 1 is exponential), sphere-wall contacts for centres within r of a wall.
    """
    rng = np.random.default_rng(seed)
    d = np.clip(rng.normal(diameter, std * diameter, n), 0.5 * diameter, 1.5 * diameter)
    r = 0.5 * d
    vol = np.sum(np.pi / 6.0 * d ** 3) / 0.6
    side = vol ** (1.0 / 3.0)
    per = np.asarray(np.broadcast_to(periodic, (3,)), dtype=bool)
    lo = np.zeros(3)
    hi = np.full(3, side)
    if jitter is None:
        X = rng.uniform(0.0, side, (n, 3))
    else:
        m = max(1, int(round((n / 4) ** (1.0 / 3.0))))
        basis = np.array([[0, 0, 0], [0.5, 0.5, 0], [0.5, 0, 0.5], [0, 0.5, 0.5]])
        g = np.stack(np.meshgrid(*(np.arange(m),) * 3, indexing="ij"), -1).reshape(-1, 3)
        sites = ((g[:, None, :] + basis[None]) .reshape(-1, 3) + 0.25) * (side / m)
        n = sites.shape[0]
        d = np.clip(rng.normal(diameter, std * diameter, n), 0.5 * diameter, 1.5 * diameter)
        r = 0.5 * d
        vol = side ** 3
        nn = side / m / np.sqrt(2.0)
        X = sites + rng.uniform(-jitter * nn, jitter * nn, (n, 3))
    # keep centres at least r inside the walls
    X = np.where(per, X, np.clip(X, r[:, None], side - r[:, None]))
    # cutoff factor c: pairs with |l| < c (r_i + r_j); Poisson points: Z = n/V * 4/3 pi (c d)^3
    c = (coordination * vol / n / (4.0 / 3.0 * np.pi * np.mean(d ** 3))) ** (1.0 / 3.0)
    pk0 = Packing(X, r, lo, hi, per)
    i, j, br = neighbour_pairs(pk0, c)
    # radii so that every contact is touching or overlapping is not needed by the thermal layer;
    # overlap is reported relative to the drawn radii.
    dist = np.linalg.norm(br, axis=1)
    f = rng.gamma(force_shape, mean_force / force_shape, i.size)
    if zero_force_fraction > 0:
        f[rng.random(i.size) < zero_force_fraction] = 0.0
    wp, wid, wbr, wov = wall_contacts(pk0, 1e-9)
    fw = rng.gamma(force_shape, mean_force / force_shape, wp.size)
    net = ContactNetwork(i, j, br, f, r[i] + r[j] - dist, wp, wid, wbr, fw, wov)
    return pk0, net
