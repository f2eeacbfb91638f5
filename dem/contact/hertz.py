r"""Hertz-Mindlin contact law with viscous damping (paper Eq. 2 with f = sqrt, Silbert et al. 2001).

Normal force (N) and tangential force:

.. math::

    F_n = \tfrac43 E^* \sqrt{R^* \delta}\,\delta - c_n v_n, \qquad
    F_t = -k_t u_t - c_t v_t,\quad |F_t| \le \mu F_n,

with :math:`k_t = 8 G^* \sqrt{R^*\delta}`. Eq. (2)'s prefactor :math:`f=\sqrt{\delta/d}` times a constant
:math:`K_n` is exactly this stiffness with :math:`K_n = \tfrac43 E^*\sqrt{R^* d}`. The damping follows
Tsuji et al. (1992) as in LIGGGHTS ``hertz``: :math:`c_n = 2\sqrt{5/6}\,\zeta\sqrt{S_n m^*}`,
:math:`S_n = 2E^*\sqrt{R^*\delta}` (and the same with :math:`S_t = 8G^*\sqrt{R^*\delta}`), so the
restitution coefficient does not depend on the impact velocity.

Symbols: overlap delta (m), effective radius 1/R* = 1/r_i + 1/r_j (m), effective mass
m* = m_i m_j/(m_i + m_j) (kg), E*, G* from ``dem.contact.effective_moduli`` (Pa), damping
ratio zeta from the restitution coefficient (``dem.contact.damping_ratio``).
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

__all__ = ["coefficients", "normal_force", "tangential_stiffness"]

_SQ56 = 2.0 * math.sqrt(5.0 / 6.0)


@njit(cache=True)
def coefficients(overlap, r_eff, m_eff, e_star, g_star, zeta):  # pragma: no cover - jitted
    """(k_n, k_t, c_n, c_t): secant normal stiffness F_n/delta (N/m), tangential stiffness (N/m),
    normal and tangential damping coefficients (N s/m) at ``overlap`` (m) >= 0."""
    sq = math.sqrt(r_eff * overlap)
    sn = 2.0 * e_star * sq
    st = 8.0 * g_star * sq
    return (2.0 / 3.0) * sn, st, _SQ56 * zeta * math.sqrt(sn * m_eff), _SQ56 * zeta * math.sqrt(st * m_eff)


def normal_force(overlap, r_eff, e_star):
    """Elastic Hertz force F = 4/3 E* sqrt(R*) max(delta, 0)^(3/2) (N); scalars or arrays."""
    return 4.0 / 3.0 * e_star * np.sqrt(r_eff) * np.maximum(overlap, 0.0) ** 1.5


def overlap_for_force(force: float, r_eff: float, e_star: float) -> float:
    """Inverse of ``normal_force``: delta = (3 F / (4 E* sqrt(R*)))^(2/3) (m)."""
    return (3.0 * force / (4.0 * e_star * math.sqrt(r_eff))) ** (2.0 / 3.0)


def tangential_stiffness(overlap: float, r_eff: float, g_star: float) -> float:
    """Mindlin tangential stiffness k_t = 8 G* sqrt(R* delta) (N/m)."""
    return 8.0 * g_star * math.sqrt(r_eff * max(overlap, 0.0))
