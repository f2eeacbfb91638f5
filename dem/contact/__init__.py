"""Contact laws of the DEM (paper Eq. 2-3): one module per law.

``CONTACT_MODELS`` maps the ``contact_model`` setting onto the law module.
Each law module exports an ``@njit`` scalar kernel ``coefficients(overlap,
r_eff, m_eff, e_star, g_star, zeta)`` returning the normal stiffness, the
tangential stiffness and the two damping coefficients, so the force kernels
can inline it, plus plain-Python helpers for analytic checks.
"""
from __future__ import annotations

import math
from typing import Sequence

import numpy as np

from ..materials import Material
from . import hertz, linear

__all__ = ["CONTACT_MODELS", "damping_ratio", "pair_tables", "PAIR_E", "PAIR_G", "PAIR_ZETA", "PAIR_MU",
           "PAIR_MUR", "N_PAIR"]

CONTACT_MODELS = {"hertz": hertz, "linear": linear}

# column layout of the pair tables
PAIR_E, PAIR_G, PAIR_ZETA, PAIR_MU, PAIR_MUR = 0, 1, 2, 3, 4
N_PAIR = 5


def damping_ratio(restitution: float) -> float:
    """Damping ratio zeta = -ln e / sqrt(ln^2 e + pi^2) (-) of a linear spring-dashpot with restitution e."""
    if restitution >= 1.0:
        return 0.0
    le = math.log(restitution)
    return -le / math.sqrt(le * le + math.pi ** 2)


def effective_moduli(a: Material, b: Material) -> tuple[float, float]:
    """Hertz-Mindlin effective moduli (E*, G*) (Pa) of two materials.

    1/E* = (1 - nu_a^2)/E_a + (1 - nu_b^2)/E_b and
    1/G* = 2 (2 - nu_a)(1 + nu_a)/E_a + 2 (2 - nu_b)(1 + nu_b)/E_b.
    """
    e = 1.0 / ((1 - a.poisson_ratio ** 2) / a.youngs_modulus + (1 - b.poisson_ratio ** 2) / b.youngs_modulus)
    g = 1.0 / (2 * (2 - a.poisson_ratio) * (1 + a.poisson_ratio) / a.youngs_modulus
               + 2 * (2 - b.poisson_ratio) * (1 + b.poisson_ratio) / b.youngs_modulus)
    return e, g


def pair_tables(materials: Sequence[Material]) -> tuple[np.ndarray, np.ndarray]:
    """Per material pair and per material-wall constants for the kernels.

    Returns:
        pair ((M, M, 5) ndarray): E* (Pa), G* (Pa), damping ratio zeta (-), friction mu (-),
            rolling friction mu_r (-) of every material pair; mixed pairs use the mean of
            restitution, mu and mu_r.
        wall ((M, 5) ndarray): the same for a sphere against a wall, the wall being made of the
            sphere's own material (so E* = E / (2 (1 - nu^2))).
    """
    m = len(materials)
    pair = np.zeros((m, m, N_PAIR))
    wall = np.zeros((m, N_PAIR))
    for a, ma in enumerate(materials):
        for b, mb in enumerate(materials):
            e, g = effective_moduli(ma, mb)
            pair[a, b] = (e, g, damping_ratio(0.5 * (ma.restitution + mb.restitution)),
                          0.5 * (ma.friction + mb.friction), 0.5 * (ma.rolling_friction + mb.rolling_friction))
        wall[a] = pair[a, a]
    return pair, wall
