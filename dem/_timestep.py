"""Jitted per-check work of the adaptive time step (``CompressionSettings.max_time_step_factor`` > 1).

``contact_limit_ratio`` is min_p m_p / sum_c k_c over the particles with touching contacts (s^2), k_c =
1.5 F_n / delta the tangent stiffness of a Hertz contact (an upper bound for a linear one), sphere and
wall contacts, with the F_n the caller passes: since issue 12 round 11 the contact law's elastic force at the
overlap (``dem.compress._Engine.elastic_normal_forces``), not the stored force with its dashpot part; one parallel
pass over the particles that gathers each particle's pairs through the engine's incidence list (both sides of
every pair, no scatter), instead of NumPy bincounts over all candidates.

``servo_limit_ratio`` is the same ratio for the servo-controlled degrees of freedom: min over the servo walls
and the servo-controlled periodic cell axes of m_w / K_w (s^2), m_w the wall's (cell axis') mass and K_w the
stiffness of that degree of freedom as the servo law moves it (derivations in its docstring). The particle
ratio alone missed it: a light servo cell under a large step collapsed (docs/dem.md "Cap 3 and periodic cells").
"""
from __future__ import annotations

import numpy as np
from numba import njit, prange


@njit(cache=True)
def _stiffness(p, inc_ptr, inc_idx, pfn, pov, wptr, wfn, wov):  # pragma: no cover - jitted
    """sum_c 1.5 F_n / delta over particle p's touching sphere and wall contacts (N/m)."""
    k = 0.0
    for e in range(inc_ptr[p], inc_ptr[p + 1]):
        c = inc_idx[e]
        if c < 0:
            c = -c - 1
        if pov[c] > 0.0:
            k += 1.5 * pfn[c] / pov[c]
    for e in range(wptr[p], wptr[p + 1]):
        if wov[e] > 0.0:
            k += 1.5 * wfn[e] / wov[e]
    return k


@njit(cache=True, parallel=True)
def contact_limit_ratio(mass, inc_ptr, inc_idx, pfn, pov, wptr, wfn, wov):  # pragma: no cover - jitted
    """min_p mass[p] / sum_c 1.5 pfn[c] / pov[c] over the particles whose contact stiffness sum is > 0
    (s^2); inf when there is none. ``inc_ptr``/``inc_idx``: per-particle incident pairs (k for the i side,
    -(k + 1) for the j side; ``dem.kernels.incidence``); ``wptr``: per-particle rows of the wall candidates.
    Only contacts with overlap > 0 count. The per-particle ratios go to an array and the minimum is taken
    after the parallel loop: Debian 13's Numba (0.60) fails on a min-reduction inside the loop whose body
    also accumulates ("unexpected cycle in lookup()" in its parfor reduction analysis)."""
    n = mass.shape[0]
    ratio = np.empty(n)
    for p in prange(n):
        k = _stiffness(p, inc_ptr, inc_idx, pfn, pov, wptr, wfn, wov)
        ratio[p] = mass[p] / k if k > 0.0 else np.inf
    best = np.inf
    for p in range(n):
        if ratio[p] < best:
            best = ratio[p]
    return best


@njit(cache=True, parallel=True)
def servo_limit_ratio(wall_mode, wall_mass, ww, wfn, wov, cell_mode, cell_mass, pos, length, periodic, ptr, pj,
                      pfn, pov, servo_gain):  # pragma: no cover - jitted
    """min over the servo walls (``wall_mode == 1``) and the servo cell axes (``cell_mode == 1``) of m / K (s^2);
    inf when none has a touching contact.

    A servo wall w (``dem.kernels`` step (5)): m_w dv/dt = g (F_w - sigma A), F_w = sum_c f_n over its touching
    contacts; moving it by dx into the packing changes every one of their overlaps by dx, so
    K_w = g sum_c k_c with k_c = 1.5 f_n / delta (the Hertz tangent stiffness, as in ``contact_limit_ratio``).

    A servo cell axis a (``dem.kernels`` step (6)): m_c dL_a/dt' = g (sigma_aa - sigma) V / L_a with
    sigma_aa V = sum_c f_n n_a l_a (Love-Weber, l the branch vector through the nearest image, n = l / |l|), and
    the code moves L_a by an affine stretch of every position (x_a -> lo_a + (x_a - lo_a) L_a'/L_a), so
    dL_a stretches each branch by dl_a = l_a dL_a / L_a, which opens the overlap by n_a dl_a and changes
    f_n by -k_c n_a l_a dL_a / L_a; hence d(sigma_aa V / L_a)/dL_a = -sum_c k_c (n_a l_a / L_a)^2 (the terms
    in f_n / L_a, of relative size delta / |l|, dropped) and K_a = g sum_c k_c (n_a l_a / L_a)^2. (sigma V / L_a
    = sigma A does not depend on L_a.) Only the normal stiffness counts here, as for the particles; the
    tangential springs' share (up to ~k_t/k_n x 2/3 of it for isotropic contacts, less once they slide) is
    left to the margin of ``contact_time_step_factor``.

    ``ww``/``wfn``/``wov``: per wall candidate its wall, normal force (N) and overlap (m); ``ptr``/``pj``: the
    half pair list (CSR), ``pfn``/``pov`` per pair; ``pos``, ``length``, ``periodic``: for the branch vectors.
    """
    best = np.inf
    kw = np.zeros(6)
    for e in range(ww.shape[0]):
        if wov[e] > 0.0:
            kw[ww[e]] += 1.5 * wfn[e] / wov[e]
    for w in range(6):
        if wall_mode[w] == 1 and kw[w] > 0.0:
            r = wall_mass[w] / (servo_gain * kw[w])
            if r < best:
                best = r
    if cell_mode[0] == 1 or cell_mode[1] == 1 or cell_mode[2] == 1:
        n = pos.shape[0]
        kc = np.zeros((n, 3))
        lx, ly, lz = length[0], length[1], length[2]
        for i in prange(n):
            for k in range(ptr[i], ptr[i + 1]):
                if pov[k] <= 0.0:
                    continue
                j = pj[k]
                dx = pos[j, 0] - pos[i, 0]
                dy = pos[j, 1] - pos[i, 1]
                dz = pos[j, 2] - pos[i, 2]
                if periodic[0]:
                    dx -= lx * np.floor(dx / lx + 0.5)
                if periodic[1]:
                    dy -= ly * np.floor(dy / ly + 0.5)
                if periodic[2]:
                    dz -= lz * np.floor(dz / lz + 0.5)
                d2 = dx * dx + dy * dy + dz * dz
                if d2 <= 0.0:
                    continue
                s = 1.5 * pfn[k] / pov[k] / d2  # k_c (n_a l_a)^2 = k_c l_a^4 / |l|^2
                kc[i, 0] += s * dx ** 4
                kc[i, 1] += s * dy ** 4
                kc[i, 2] += s * dz ** 4
        for a in range(3):
            if cell_mode[a] != 1:
                continue
            ka = 0.0
            for i in range(n):
                ka += kc[i, a]
            ka /= length[a] * length[a]
            if ka > 0.0:
                r = cell_mass[a] / (servo_gain * ka)
                if r < best:
                    best = r
    return best


@njit(cache=True, parallel=True)
def rotation_limit_ratio(inv_inertia, rad, mat, kt_tab, wall_kt, pi, pj, inc_ptr, inc_idx, pfn, pov, wptr, wfn,
                         wov):  # pragma: no cover - jitted
    """min_p I_p / (r_p^2 sum_c k_t,c) over the particles with touching contacts (s^2): the ratio of a sphere's
    rotation, its tangential springs k_t acting at the lever arm r_p on its moment of inertia I_p = 0.4 m_p r_p^2;
    inf when there is none. k_t,c = kt_tab[a, b] 1.5 F_n / delta (the Mindlin k_t = 8 G* sqrt(R* delta) over the
    Hertz tangent 2 E* sqrt(R* delta), i.e. kt_tab = 4 G* / E*; 0 without friction) for a pair of materials a, b,
    and wall_kt[a] 1.5 F_n / delta for a wall contact (0 for frictionless walls). ``pi``/``pj``: both ends of every
    pair; the rest as in ``contact_limit_ratio``.

    With k_t / k_n = 2 (1 - nu) / (2 - nu) (~0.86 at nu = 0.25) and I = 0.4 m r^2 this ratio is ~0.47 of the
    translational one, so a step set by the normal stiffness alone is ~1.5 times too long for the spin modes
    (docs/dem.md "round 8: a lattice that would not come to rest")."""
    n = inv_inertia.shape[0]
    ratio = np.empty(n)
    for p in prange(n):
        k = 0.0
        for e in range(inc_ptr[p], inc_ptr[p + 1]):
            c = inc_idx[e]
            if c < 0:
                c = -c - 1
            if pov[c] > 0.0:
                k += kt_tab[mat[pi[c]], mat[pj[c]]] * 1.5 * pfn[c] / pov[c]
        for e in range(wptr[p], wptr[p + 1]):
            if wov[e] > 0.0:
                k += wall_kt[mat[p]] * 1.5 * wfn[e] / wov[e]
        ratio[p] = 1.0 / (inv_inertia[p] * rad[p] * rad[p] * k) if k > 0.0 else np.inf
    best = np.inf
    for p in range(n):
        if ratio[p] < best:
            best = ratio[p]
    return best
