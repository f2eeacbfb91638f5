"""Contact networks with prescribed forces, for tests and benchmarks before (or without) mechanics.

``lattice_network`` finds the touching pairs of a lattice packing and assigns forces;
for a simple cubic lattice under wall stress sigma, ``F = sigma d^2`` per contact along
the loaded axis is the exact static solution. ``random_network`` builds a random
geometric graph with random positive forces (a stand-in for a compressed random packing).

The closed forms of a lattice in a periodic cell (docs/thermal.md, "Lattices in a periodic cell"):
``lattice_families`` (the contact families of SC, BCC, FCC), ``lattice_forces`` (force per family
from the stress, Love-Weber inverted), ``lattice_etc`` (K = (1/V_p) sum_k h_k l_k (x) l_k with
Hertz h = 2 k a) and ``lattice_stress_network`` (a frozen lattice with the forces of a stress).
"""
from __future__ import annotations

import math

import numpy as np
from scipy.spatial import cKDTree

from ..network import ContactNetwork
from ..packing import Packing

__all__ = ["lattice_network", "random_network", "neighbour_pairs", "wall_contacts", "LATTICE_DIRECTIONS",
           "lattice_constant", "lattice_families", "lattice_forces", "lattice_etc", "lattice_stress_network"]

#: one unit contact direction per contact family (+n and -n are one family) of each cubic lattice
LATTICE_DIRECTIONS: dict[str, np.ndarray] = {
    "sc": np.eye(3),
    "bcc": np.array([[1, 1, 1], [-1, 1, 1], [1, -1, 1], [-1, -1, 1]], dtype=float) / math.sqrt(3.0),
    "fcc": np.array([[1, 1, 0], [1, -1, 0], [1, 0, 1], [1, 0, -1], [0, 1, 1], [0, 1, -1]], dtype=float) / math.sqrt(2.0),
}
#: particles per cubic unit cell
_PER_CELL = {"sc": 1, "bcc": 2, "fcc": 4}


def lattice_constant(lattice: str, radius: float) -> float:
    """Cubic cell edge a (m) of touching spheres: SC 2r, BCC 4r/sqrt(3), FCC 2 sqrt(2) r (``dem.LATTICES``)."""
    d = 2.0 * radius
    return {"sc": d, "bcc": 2.0 * d / math.sqrt(3.0), "fcc": math.sqrt(2.0) * d}[_check_lattice(lattice)]


def _check_lattice(lattice: str) -> str:
    if lattice not in LATTICE_DIRECTIONS:
        raise ValueError(f"lattice must be one of {', '.join(LATTICE_DIRECTIONS)}, got {lattice!r}")
    return lattice


def lattice_families(lattice: str, radius: float, stretch=(1.0, 1.0, 1.0)) -> tuple[np.ndarray, float]:
    """Branch vectors of the contact families and the volume per particle of a (stretched) lattice.

    Args:
        lattice: ``"sc"``, ``"bcc"`` or ``"fcc"``.
        radius: sphere radius r (m); the unstretched branch length is 2r.
        stretch: (3,) factors L / L0 of the cell lengths against the touching lattice (a compressed
            cell has stretch < 1; its contacts overlap by 2r - |l|).

    Returns:
        (l ((K, 3) ndarray, one branch vector per family (m)), V_p (m^3)).
    """
    st = np.asarray(stretch, dtype=float)
    n0 = LATTICE_DIRECTIONS[_check_lattice(lattice)]
    a = lattice_constant(lattice, radius)
    return 2.0 * radius * n0 * st, float(a ** 3 * np.prod(st) / _PER_CELL[lattice])


def lattice_forces(lattice: str, radius: float, stress, stretch=(1.0, 1.0, 1.0)) -> np.ndarray:
    """Normal force per contact family (N) that carries ``stress`` (Love-Weber inverted).

    sigma = (1/V_p) sum_k F_k |l_k| m_k (x) m_k (compressive positive; one contact per family and
    particle, m_k = l_k/|l_k|). The 3 (SC), 4 (BCC) or 6 (FCC) dyads m_k (x) m_k are linearly
    independent, so the forces are unique when they exist.

    Raises:
        ValueError: the lattice cannot carry the stress with normal forces (e.g. a diagonal
            anisotropic stress on BCC), or it needs a tensile contact. Forces below 1e-10 of the
            largest are returned as 0 (rounding of the stress).
    """
    sig = np.asarray(stress, dtype=float).reshape(3, 3)
    l, vp = lattice_families(lattice, radius, stretch)
    ln = np.linalg.norm(l, axis=1)
    m = l / ln[:, None]
    iu = np.triu_indices(3)
    basis = np.stack([np.outer(mk, mk)[iu] * lk / vp for mk, lk in zip(m, ln)], axis=1)  # (6, K)
    target = 0.5 * (sig + sig.T)[iu]
    f, *_ = np.linalg.lstsq(basis, target, rcond=None)
    scale = np.abs(target).max()
    if np.abs(basis @ f - target).max() > 1e-9 * scale:
        raise ValueError(f"a {lattice} lattice with frictionless contacts cannot carry the stress {sig.tolist()} Pa "
                         "(its contact dyads do not span it)")
    fmax = np.abs(f).max()
    if np.any(f < -1e-10 * fmax):
        raise ValueError(f"the stress {sig.tolist()} Pa needs tensile contacts in a {lattice} lattice")
    # forces below 1e-10 of the largest are rounding of the stress (Love-Weber sums): zero them, since
    # h ~ F^(1/3) would turn 1e-12 into a conductance of 1e-4 of the loaded families'
    return np.where(f > 1e-10 * fmax, f, 0.0)


def lattice_etc(lattice: str, radius: float, stress, material, stretch=(1.0, 1.0, 1.0), *,
                modulus_form: str = "standard") -> np.ndarray:
    """Closed-form ETC tensor (W/(m K)) of a lattice carrying ``stress`` in a periodic cell.

    Every particle of a Bravais lattice is equivalent, so the linear field T = G.X is the exact
    steady solution and K = (1/V_p) sum_k h_k l_k (x) l_k, with the Hertz conductance
    h_k = 2 k a_k, a_k = (3 F_k r_e / (4 E*))^(1/3), r_e = r/2, F_k from :func:`lattice_forces`.
    """
    from .smooth_conductance import inverse_effective_modulus

    f = lattice_forces(lattice, radius, stress, stretch)
    l, vp = lattice_families(lattice, radius, stretch)
    inv_ee = float(inverse_effective_modulus(material.youngs_modulus, material.poisson_ratio,
                                             material.youngs_modulus, material.poisson_ratio, modulus_form))
    a = np.cbrt(0.75 * f * (0.5 * radius) * inv_ee)
    h = 2.0 * material.conductivity * a
    return np.einsum("k,ki,kj->ij", h, l, l) / vp


def lattice_stress_network(packing: Packing, lattice: str, stress, *, stretch=(1.0, 1.0, 1.0),
                           tol: float = 1e-9) -> ContactNetwork:
    """The touching pairs of a (periodic) lattice packing with the family forces of ``stress``.

    Each contact gets the force of the family its branch is most aligned with; the Love-Weber
    stress of the result (``dem.averages.love_weber_stress``) is ``stress``.
    """
    f = lattice_forces(lattice, float(packing.radii.max()), stress, stretch)
    i, j, br = neighbour_pairs(packing, 1.0 + tol)
    l, _ = lattice_families(lattice, float(packing.radii.max()), stretch)
    m = l / np.linalg.norm(l, axis=1)[:, None]
    fam = np.argmax(np.abs(br @ m.T), axis=1) if i.size else np.zeros(0, dtype=np.int64)
    d = np.linalg.norm(br, axis=1)
    wp, wid, wbr, wov = wall_contacts(packing, tol)
    if wp.size:
        raise ValueError("lattice_stress_network is for fully periodic lattices (the packing has walls)")
    return ContactNetwork(i, j, br, f[fam], packing.radii[i] + packing.radii[j] - d, wp, wid, wbr,
                          np.zeros(0), wov)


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
