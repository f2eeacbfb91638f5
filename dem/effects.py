"""The registry of effects a scene can switch on.

Each effect names the physics it adds. The engine composes only the kernels
and arrays the enabled effects need (DESIGN.md "Scenes and effects").
"""
from __future__ import annotations

import difflib
from typing import Iterable

__all__ = ["EFFECTS", "validate_effects"]

#: effect name -> (layer, what it adds)
EFFECTS: dict[str, tuple[str, str]] = {
    "gravity": ("dem", "body force rho g on every sphere (needs gravity vector, m/s^2)"),
    "friction": ("dem", "tangential spring-dashpot with Coulomb cap |F_t| <= mu |F_n| (Eq. 3)"),
    "rolling-resistance": ("dem", "rolling-resistance torque mu_r r_e |F_n| opposing relative rolling"),
    "contact-conduction": ("dem", "smooth Hertzian contact conductance h = 2 k a (Eq. 14)"),
    "rough-contact": ("dem", "Bahrami rough-surface resistance R_s in series (Eqs. 16-19)"),
    "wall-conduction": ("dem", "sphere-wall conductance; walls carry their own temperature"),
    "thermal-expansion": ("dem", "radius grows with temperature, r = r0 (1 + beta (T - T_ref))"),
    "transient": ("any", "time-dependent heat equation instead of the steady state"),
    "heat-source": ("any", "volumetric heat source Q (W/m^3)"),
}

#: effects that need another effect to be on
REQUIRES: dict[str, tuple[str, ...]] = {
    "rough-contact": ("contact-conduction",),
    "wall-conduction": ("contact-conduction",),
    "thermal-expansion": ("contact-conduction",),
}


def validate_effects(effects: Iterable[str]) -> frozenset[str]:
    """Check names and dependencies; return the effect set.

    Raises:
        ValueError: an unknown effect (with the closest valid name) or a missing dependency.
    """
    out = []
    for e in effects:
        if not isinstance(e, str) or e not in EFFECTS:
            close = difflib.get_close_matches(str(e), EFFECTS, n=1)
            hint = f" (did you mean {close[0]!r}?)" if close else ""
            raise ValueError(f"unknown effect {e!r}{hint}; valid effects: {', '.join(EFFECTS)}")
        out.append(e)
    s = frozenset(out)
    for e in s:
        for need in REQUIRES.get(e, ()):
            if need not in s:
                raise ValueError(f"effect {e!r} needs effect {need!r}; add it to effects")
    return s
