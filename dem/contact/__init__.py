"""Contact laws of the DEM (paper Eq. 2-3): one module per law, chosen through ``CONTACT_MODELS``.

``CONTACT_MODELS`` maps the ``contact_model`` setting onto a ``ContactLaw`` entry: the law's
name, its ``@njit`` scalar kernel ``coefficients(overlap, r_eff, m_eff, e_star, g_star, zeta) ->
(k_n, k_t, c_n, c_t)`` (secant normal stiffness F_n/delta, tangential stiffness, normal and tangential
damping), its elastic normal force ``normal_force(overlap, r_eff, e_star)`` (NumPy, for frozen
packings) and a one-line description. ``dem.kernels.make_advance(contact_model, ...)`` compiles the
law's ``coefficients`` into the time-step kernel; ``CompressionSettings`` and ``detect_contacts``
accept exactly the keys of the registry.

Adding a contact law is one module and one registry line:

1. ``dem/contact/<name>.py`` with ``coefficients`` (``@njit(cache=True)``, scalar arguments and
   result as above, valid for overlap >= 0) and ``normal_force`` (accepts arrays);
2. one ``ContactLaw(...)`` line in ``CONTACT_MODELS`` below.

Nothing else (kernels, settings validation, CLI, caches) names the laws.
"""
from __future__ import annotations

import difflib
import math
from dataclasses import dataclass
from typing import Callable, Sequence

import numpy as np

from ..materials import Material
from . import hertz, linear

__all__ = ["CONTACT_MODELS", "ContactLaw", "contact_law", "damping_ratio", "effective_moduli", "pair_tables",
           "PAIR_E", "PAIR_G", "PAIR_ZETA", "PAIR_MU", "PAIR_MUR", "N_PAIR"]


@dataclass(frozen=True)
class ContactLaw:
    """Registry entry of one contact law.

    Attributes:
        name: the ``contact_model`` key.
        coefficients: ``@njit`` kernel ``(overlap, r_eff, m_eff, e_star, g_star, zeta) -> (k_n, k_t, c_n, c_t)``
            in SI units; the force kernels inline it.
        normal_force: elastic normal force ``(overlap, r_eff, e_star) -> F_n`` (N), NumPy-vectorised,
            zero for overlap <= 0; equals ``k_n * overlap`` of ``coefficients``.
        description: one line for help texts.
    """

    name: str
    coefficients: Callable
    normal_force: Callable
    description: str


CONTACT_MODELS: dict[str, ContactLaw] = {law.name: law for law in (
    ContactLaw("hertz", hertz.coefficients, hertz.normal_force, "Hertz-Mindlin with Tsuji damping (Eq. 2, f = sqrt)"),
    ContactLaw("linear", linear.coefficients, linear.normal_force, "linear spring-dashpot (Eq. 2, f = 1)"),
)}


def contact_law(name: str) -> ContactLaw:
    """The registry entry of ``name``; an unknown name is a ValueError listing the valid ones."""
    try:
        return CONTACT_MODELS[name]
    except (KeyError, TypeError):
        close = difflib.get_close_matches(str(name), list(CONTACT_MODELS), n=1)
        hint = f" (did you mean {close[0]!r}?)" if close else ""
        raise ValueError(f"unknown contact_model {name!r}{hint}; valid: {', '.join(CONTACT_MODELS)}") from None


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
