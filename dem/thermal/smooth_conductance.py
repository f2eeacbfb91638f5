"""Smooth Hertzian contact conductance, Eqs. (14)-(15) of Zhang et al. (2011).

    h_bar = 2 k a,   a = (3 F r_e / (4 E_e))^(1/3),   1/r_e = 1/r_i + 1/r_j.

The effective modulus has two forms (``modulus_form``):

* ``"standard"`` (default): 1/E_e = (1 - nu_i^2)/E_i + (1 - nu_j^2)/E_j, standard
  Hertz theory; the paper's Table 2 numbers are consistent with it.
* ``"paper"``: 1/E_e = (1 - nu_i)/E_i + (1 - nu_j)/E_j, as printed in Eq. (15b).

Sphere-wall contacts use the same law with 1/r_e = 1/r (a wall is a half-space).
Zero force gives zero conductance.
"""
from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["MODULUS_FORMS", "inverse_effective_modulus", "smooth_conductance", "smooth_conductance_reference",
           "contact_radius"]

MODULUS_FORMS = ("standard", "paper")


def inverse_effective_modulus(e_i, nu_i, e_j, nu_j, modulus_form: str = "standard") -> np.ndarray:
    """1/E_e of Eq. (15b) (1/Pa), elementwise.

    Args:
        e_i, e_j: Young's moduli of the two bodies (Pa).
        nu_i, nu_j: Poisson ratios (-).
        modulus_form: ``"standard"`` uses (1 - nu^2), ``"paper"`` the printed (1 - nu).
    """
    if modulus_form == "standard":
        return (1.0 - np.square(nu_i)) / e_i + (1.0 - np.square(nu_j)) / e_j
    if modulus_form == "paper":
        return (1.0 - np.asarray(nu_i)) / e_i + (1.0 - np.asarray(nu_j)) / e_j
    raise ValueError(f"modulus_form must be one of {MODULUS_FORMS}, got {modulus_form!r}")


@njit(cache=True)
def smooth_conductance(force, inv_re, conductivity, inv_ee):  # pragma: no cover - compiled
    """h_bar = 2 k (3 F r_e / 4 E_e)^(1/3) per contact (W/K).

    Args:
        force ((M,) float64): compressive normal force F >= 0 (N).
        inv_re ((M,) float64): 1/r_e = 1/r_i + 1/r_j (1/m); 1/r for a sphere-wall contact.
        conductivity ((M,) float64): conductivity k of the contact (W/m/K).
        inv_ee ((M,) float64): 1/E_e (1/Pa).

    Returns:
        (M,) float64: conductance (W/K); 0 where F <= 0.
    """
    m = force.shape[0]
    out = np.zeros(m)
    for c in range(m):
        f = force[c]
        if f > 0.0:
            a = (0.75 * f * inv_ee[c] / inv_re[c]) ** (1.0 / 3.0)
            out[c] = 2.0 * conductivity[c] * a
    return out


@njit(cache=True)
def contact_radius(force, inv_re, inv_ee):  # pragma: no cover - compiled
    """Hertz contact radius a = (3 F r_e / 4 E_e)^(1/3) (m); 0 where F <= 0."""
    m = force.shape[0]
    out = np.zeros(m)
    for c in range(m):
        if force[c] > 0.0:
            out[c] = (0.75 * force[c] * inv_ee[c] / inv_re[c]) ** (1.0 / 3.0)
    return out


def smooth_conductance_reference(force, inv_re, conductivity, inv_ee) -> np.ndarray:
    """Plain NumPy version of :func:`smooth_conductance` (for tests)."""
    force = np.asarray(force, dtype=float)
    r_e = 1.0 / np.asarray(inv_re, dtype=float)
    e_e = 1.0 / np.asarray(inv_ee, dtype=float)
    a = np.cbrt(3.0 * np.maximum(force, 0.0) * r_e / (4.0 * e_e))
    return np.where(force > 0, 2.0 * np.asarray(conductivity) * a, 0.0)
