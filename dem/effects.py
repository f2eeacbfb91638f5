"""The one registry of effects a scene can switch on.

Each entry says what physics the effect adds, which layer implements it
(``mechanics``: ``dem.compress``; ``thermal``: ``dem.thermal.compute_etc``;
``continuum``: the dolfinx bed solver), which scene parameters only it reads
and which other effects it requires. Everything else derives from this table:
the scene validation in ``granetc``, ``granetc scene describe``/``check``, the
effect tables in docs/scenes.md (a test compares them), and the effect subsets
``MECHANICS_EFFECTS``/``THERMAL_EFFECTS`` handed to each layer. An effect that
nothing implements is not registered.

Adding an effect: one ``Effect(...)`` line here, plus the code in its layer
that reads it (a heat path module in ``dem.thermal.paths``, named by ``heat_path``;
a flag of the step kernel; a term of the continuum form). See docs/architecture.md.
"""
from __future__ import annotations

import difflib
from dataclasses import dataclass
from typing import Iterable

__all__ = ["Effect", "EFFECTS", "LAYERS", "MECHANICS_EFFECTS", "THERMAL_EFFECTS", "CONTINUUM_EFFECTS",
           "effects_of_layers", "validate_effects"]

#: layer -> what implements it
LAYERS: dict[str, str] = {
    "mechanics": "dem.compress (the DEM step kernel)",
    "thermal": "dem.thermal.compute_etc (the particle heat network)",
    "continuum": "continuum.solve_steady / solve_transient (dolfinx)",
}


@dataclass(frozen=True)
class Effect:
    """One effect.

    Attributes:
        name: the name scenes use (``effects = ["friction", ...]``).
        layers: the layers that implement it (keys of :data:`LAYERS`).
        summary: what it adds, one line with its equation.
        params: ``(section, key)`` scene parameters read only by this effect; giving one while the effect
            is off is an error.
        sections: scene tables read only by this effect (same rule).
        requires: other effects it cannot work without.
        setting: ``(section, key, value)``: the effect *is* this setting (on exactly when the setting has
            that value), e.g. ``wall-conduction`` <=> ``[thermal].bc = "walls"``.
        heat_path: ``"module:Class"`` of the heat path in ``dem.thermal.paths`` that implements a thermal
            effect (``dem.thermal.paths.HEAT_PATHS`` is built from these), or None.
    """

    name: str
    layers: tuple[str, ...]
    summary: str
    params: tuple[tuple[str, str], ...] = ()
    sections: tuple[str, ...] = ()
    requires: tuple[str, ...] = ()
    setting: tuple[str, str, str] | None = None
    heat_path: str | None = None

    def __post_init__(self) -> None:
        bad = set(self.layers) - set(LAYERS)
        if bad or not self.layers:
            raise ValueError(f"effect {self.name!r}: layers must be some of {', '.join(LAYERS)}, got {self.layers}")


_ALL = (
    Effect("gravity", ("mechanics",), "body force m g on every sphere; the lower wall normal to g is fixed",
           params=(("compression", "gravity"),)),
    Effect("friction", ("mechanics",),
           "tangential spring-dashpot with history and Coulomb cap |F_t| <= mu |F_n| (Eq. 3)",
           params=(("material", "friction"),)),
    Effect("rolling-resistance", ("mechanics",), "rolling-resistance torque mu_r r_eff |F_n| opposing relative rolling",
           params=(("material", "rolling_friction"),)),
    Effect("contact-conduction", ("thermal",), "smooth Hertzian contact conductance h = 2 k a (Eqs. 14-15)",
           params=(("material", "conductivity"), ("material", "specific_heat")), sections=("thermal",),
           heat_path="contact:SolidContact"),
    Effect("rough-contact", ("thermal",), "Bahrami rough-surface resistance R_s in series (Eqs. 16-19)",
           params=(("material", "roughness"), ("material", "slope"), ("material", "vickers_microhardness"),
                   ("material", "brinell_hardness"), ("packing", "rough_pairs"),
                   ("thermal", "slope_convention")),
           requires=("contact-conduction",)),
    Effect("wall-conduction", ("thermal",), "sphere-wall conductance; the walls normal to the gradient are hot/cold",
           requires=("contact-conduction",), setting=("thermal", "bc", "walls")),
    Effect("gas-conduction", ("thermal",),
           "gas lens between neighbours (Cheng et al. 1999) with the Smoluchowski jump: "
           "H = int 2 pi r dr / (L_i/k_i + L_j/k_j + (s + l)/k_f)",
           sections=("gas",), requires=("contact-conduction",), heat_path="gas:GasLens"),
    Effect("radiation", ("thermal",),
           "grey exchange between near neighbours, linearised: h = 4 sigma T^3 e/(2 - e) A F",
           sections=("radiation",), requires=("contact-conduction",), heat_path="radiation:Radiation"),
    Effect("transient", ("thermal", "continuum"),
           "time-dependent heat equation (explicit Eq. 8 to Eq. 21 in an RVE; rho c dT/dt in a bed)",
           setting=("thermal", "solver", "explicit"), sections=("time",)),
    Effect("heat-source", ("continuum",), "volumetric heat source Q (W/m^3) in the bed", sections=("source",)),
)

#: effect name -> Effect
EFFECTS: dict[str, Effect] = {e.name: e for e in _ALL}


def effects_of_layers(*layers: str) -> frozenset[str]:
    """Names of the effects implemented by any of ``layers``."""
    return frozenset(e.name for e in _ALL if set(e.layers) & set(layers))


MECHANICS_EFFECTS = effects_of_layers("mechanics")
THERMAL_EFFECTS = effects_of_layers("thermal")
CONTINUUM_EFFECTS = effects_of_layers("continuum")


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
    for e in sorted(s):
        for need in EFFECTS[e].requires:
            if need not in s:
                raise ValueError(f"effect {e!r} needs effect {need!r}; add it to effects")
    return s
