"""Jitted per-check work of the adaptive time step (``CompressionSettings.max_time_step_factor`` > 1).

``contact_limit_ratio`` is min_p m_p / sum_c k_c over the particles with touching contacts (s^2), k_c =
1.5 F_n / delta the tangent stiffness of a Hertz contact (an upper bound for a linear one), sphere and
wall contacts; one parallel pass over the particles that gathers each particle's pairs through the
engine's incidence list (both sides of every pair, no scatter), instead of NumPy bincounts over all
candidates.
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
