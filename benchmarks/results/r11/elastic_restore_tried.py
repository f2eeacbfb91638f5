"""The elastic restore of the stiffness continuation (issue 12 round 11): move a static packing so that every
touching contact has the overlap its force needs under stiffer contacts.

A static packing of soft spheres (Young's moduli f E) is in force balance with its contact forces F_c. The same
forces balance the same spheres with the real moduli if each contact's overlap becomes the one that gives F_c
there: delta_c' = delta_c (E*_old / E*_new)^(1 / alpha) for a law F_n ∝ E* delta^alpha (Hertz alpha = 3/2, linear
1), the tangential springs scaled alike (F_t / F_n ∝ u_t / delta for both laws). Stretching the packing affinely
(round 5's restore) gives every contact the same strain instead: the weak contacts open and the strong ones keep up
to ~5x their force, and the spheres re-settle for most of the last stage's steps. Here the displacements are

    u_p = E (x_p - c) + w_p,

an affine stretch E = diag(eps_a) of the servo-controlled axes (walls and periodic cell move with it) plus the
least-norm fluctuation w, found from the linearised overlaps of the touching contacts,

    pair (i, j), n = l / |l|, l = x_j - x_i (nearest image):  d delta = -sum_a n_a l_a eps_a - n . (w_j - w_i)
    sphere p - wall (axis a, gap h, s = +1 above / -1 below):   d delta = -h eps_a + s w_pa

with LSQR (scipy), a few Gauss-Newton passes. A random packing has fewer contacts (Z ~ 4.4) than translational
degrees of freedom (3 per sphere), so the overlaps can be met exactly; a crystal has more, and gets the least-squares
fit (what is left, the dynamics re-settle).
"""
from __future__ import annotations

import numpy as np

__all__ = ["pair_overlaps", "wall_overlaps", "restore_displacements"]


def pair_overlaps(pos, rad, lo, length, periodic, i, j):
    """(delta, l): overlaps r_i + r_j - |l| (m) and branch vectors l = x_j - x_i (nearest image on the periodic
    axes, m) of the pairs (i, j)."""
    l = pos[j] - pos[i]
    for a in np.flatnonzero(periodic):
        l[:, a] -= length[a] * np.round(l[:, a] / length[a])
    return rad[i] + rad[j] - np.sqrt(np.einsum("ij,ij->i", l, l)), l


def wall_overlaps(pos, rad, wall_pos, p, w):
    """(delta, h, s): overlaps r_p - h (m), gaps h >= ... of the sphere centres to the walls (m) and the side s (+1:
    the wall above the sphere, the upper wall of its axis; -1 below) of the sphere-wall pairs (p, w), wall w on axis
    w // 2."""
    a = w // 2
    s = np.where(w % 2 == 1, 1.0, -1.0)
    h = s * (wall_pos[w] - pos[p, a])
    return rad[p] - h, h, s


def restore_displacements(n: int, i, j, l, p, w, h, s, d_pair, d_wall, axes, scale: float,
                          tol: float = 1e-10) -> tuple[np.ndarray, np.ndarray, float]:
    """One linearised pass: the least-norm (w, eps) whose overlap changes are ``d_pair`` on the pairs (i, j) with
    branch vectors ``l`` and ``d_wall`` on the sphere-wall pairs (p, w) with gaps ``h`` and sides ``s`` (m).

    Args:
        n: number of spheres.
        axes: the axes that stretch (servo-controlled walls or periodic cell): eps_a is 0 on the others.
        scale: a length (m) the eps columns are scaled by, so that the least norm weighs a stretch like a
            displacement of that size (the box's mean length: the affine part carries the uniform expansion).
        tol: LSQR's relative tolerances.

    Returns:
        (w (n, 3) m, eps (3,) -, relative residual |A z - b| / |b|).
    """
    from scipy.sparse import coo_matrix
    from scipy.sparse.linalg import lsqr

    m_pair, m_wall = len(i), len(p)
    axes = [int(a) for a in axes]
    b = np.concatenate([d_pair, d_wall])
    if b.size == 0 or not np.any(b):
        return np.zeros((n, 3)), np.zeros(3), 0.0
    nrm = l / np.linalg.norm(l, axis=1)[:, None]
    rows, cols, vals = [], [], []
    r_pair = np.arange(m_pair)
    for a in range(3):  # -n . (w_j - w_i)
        rows += [r_pair, r_pair]
        cols += [3 * j + a, 3 * i + a]
        vals += [-nrm[:, a], nrm[:, a]]
    r_wall = m_pair + np.arange(m_wall)
    a_wall = w // 2
    rows.append(r_wall)
    cols.append(3 * p + a_wall)
    vals.append(s)
    for k, a in enumerate(axes):  # the stretch columns, eps_a = z_a / scale
        rows += [r_pair, r_wall[a_wall == a]]
        cols += [np.full(m_pair, 3 * n + k), np.full(int(np.count_nonzero(a_wall == a)), 3 * n + k)]
        vals += [-nrm[:, a] * l[:, a] / scale, -h[a_wall == a] / scale]
    mat = coo_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                     shape=(m_pair + m_wall, 3 * n + len(axes))).tocsr()
    z = lsqr(mat, b, atol=tol, btol=tol, iter_lim=20 * (m_pair + m_wall) + 100)[0]
    res = float(np.linalg.norm(mat @ z - b) / np.linalg.norm(b))
    eps = np.zeros(3)
    for k, a in enumerate(axes):
        eps[a] = z[3 * n + k] / scale
    return z[:3 * n].reshape(n, 3), eps, res
