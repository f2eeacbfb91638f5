r"""Linear spring-dashpot contact law (paper Eq. 2 with f = 1).

.. math::

    F_n = k_n \delta - c_n v_n, \qquad F_t = -k_t u_t - c_t v_t,\quad |F_t| \le \mu F_n,

with constant stiffnesses tied to the material so the law needs no extra input:
:math:`k_n = 0.2 E^* R^*` (N/m; the Hertz secant stiffness :math:`\tfrac43 E^*\sqrt{R^*\delta}` at the
moderate overlap :math:`\delta = 0.0225 R^*`, soft enough to resolve a contact in ~20 automatic time steps) and
:math:`k_t = (4 G^*/E^*) k_n` (the Hertz-Mindlin ratio, :math:`2(1-\nu)/(2-\nu)` for one material).
Damping :math:`c = 2\zeta\sqrt{k m^*}`: a contact that ends when the overlap returns to zero has the
restitution coefficient :math:`e = \exp(-\pi\zeta/\sqrt{1-\zeta^2})`; the kernels end contacts when the
force returns to zero (no tension), which gives the slightly larger value of
``restitution_no_tension`` (Schwager & Poeschel 2007).
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

__all__ = ["coefficients", "normal_force", "normal_stiffness", "restitution_no_tension"]


@njit(cache=True)
def coefficients(overlap, r_eff, m_eff, e_star, g_star, zeta):  # pragma: no cover - jitted
    """(k_n, k_t, c_n, c_t): normal and tangential stiffness (N/m) and damping (N s/m)."""
    kn = 0.2 * e_star * r_eff
    kt = 4.0 * g_star / e_star * kn
    return kn, kt, 2.0 * zeta * math.sqrt(kn * m_eff), 2.0 * zeta * math.sqrt(kt * m_eff)


def normal_stiffness(r_eff: float, e_star: float) -> float:
    """k_n = 0.2 E* R* (N/m)."""
    return 0.2 * e_star * r_eff


def normal_force(overlap, r_eff, e_star):
    """Elastic force F = k_n max(delta, 0) = 0.2 E* R* max(delta, 0) (N); scalars or arrays."""
    return 0.2 * e_star * r_eff * np.maximum(overlap, 0.0)


def restitution_no_tension(zeta: float) -> float:
    """Restitution of a linear spring-dashpot whose contact ends when the force (not the overlap) is zero.

    With omega_0^2 = k/m, beta = zeta omega_0, omega = sqrt(omega_0^2 - beta^2) and zeta < 1/sqrt(2):
    e = exp(-beta/omega (pi - arctan(2 beta omega / (omega^2 - beta^2)))) (Schwager & Poeschel 2007).
    """
    if zeta <= 0.0:
        return 1.0
    w = math.sqrt(1.0 - zeta * zeta)
    return math.exp(-zeta / w * (math.pi - math.atan2(2.0 * zeta * w, w * w - zeta * zeta)))
