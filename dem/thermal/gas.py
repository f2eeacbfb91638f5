"""Interstitial gas: species presets, the ``[gas]`` settings and the Zehner–Bauer–Schlünder correlation.

Species data (``GAS_SPECIES``), SI units:

* ``k_f(T) = k_300 (T / 300 K)^n`` (W/(m K)): power laws through the tabulated conductivities at
  300 K and 1000 K of Incropera & DeWitt, *Fundamentals of Heat and Mass Transfer*, Table A.4
  (air, N2, He, H2; argon from the VDI Heat Atlas, D2.2), within ~3 % over 250–1200 K;
* molar mass M (kg/mol), heat-capacity ratio gamma = c_p/c_v (-);
* thermal accommodation coefficient alpha (-) on technical (oxidised, rough) surfaces, the usual
  engineering values (VDI Heat Atlas D6.3: ~0.8–0.9 for heavy gases, 0.3–0.4 for He and H2);
* hard-sphere molecular diameter d_m (m) from viscosity (Kaye & Laby), for the mean free path
  ``lambda = k_B T / (sqrt(2) pi d_m^2 p)`` (kinetic theory).

Rarefaction (Smoluchowski temperature jump). A gas layer of thickness s between two walls conducts
``k_f / (s + l)`` per unit area, with the *modified mean free path* (VDI Heat Atlas D6.3, Eq. 13)

    l = 2 (2 - alpha)/alpha * sqrt(2 pi R T / M) * k_f / (p (2 c_p - R/M)),   c_p = gamma/(gamma-1) R/M,

which is ``2 M_s lambda`` with ``M_s = (2 - alpha)/alpha * 2 gamma/(gamma + 1) / Pr`` (the jump distance
at each wall is M_s lambda). ``l`` is proportional to 1/p: the Knudsen number of a gap s is
``lambda / s`` and the gap conducts half its continuum value at ``l = s``.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any, Mapping

from .._mapping import reject_unknown_keys

__all__ = ["GasSpecies", "GAS_SPECIES", "GasSettings", "zbs_conductivity", "BOLTZMANN", "GAS_CONSTANT",
           "STEFAN_BOLTZMANN"]

#: Boltzmann constant (J/K), universal gas constant (J/(mol K)), Stefan–Boltzmann constant (W/(m^2 K^4))
BOLTZMANN = 1.380649e-23
GAS_CONSTANT = 8.314462618
STEFAN_BOLTZMANN = 5.670374419e-8


@dataclass(frozen=True)
class GasSpecies:
    """One gas (see the module docstring for the sources).

    Attributes:
        name: preset name.
        k_300: conductivity at 300 K (W/(m K)); ``n``: exponent of ``k_f = k_300 (T/300)^n``.
        molar_mass: M (kg/mol). gamma: c_p/c_v (-). accommodation: alpha (-).
        molecular_diameter: hard-sphere diameter d_m (m).
    """

    name: str
    k_300: float
    n: float
    molar_mass: float
    gamma: float
    accommodation: float
    molecular_diameter: float

    def conductivity(self, temperature: float) -> float:
        """k_f(T) (W/(m K))."""
        return self.k_300 * (temperature / 300.0) ** self.n


#: preset name -> GasSpecies (k_300, n from the 300 K / 1000 K table values)
GAS_SPECIES: dict[str, GasSpecies] = {g.name: g for g in (
    GasSpecies("air", 0.0263, 0.773, 28.97e-3, 1.400, 0.9, 3.72e-10),       # 26.3e-3, 66.7e-3
    GasSpecies("nitrogen", 0.0259, 0.763, 28.013e-3, 1.400, 0.9, 3.75e-10),  # 25.9e-3, 64.7e-3
    GasSpecies("helium", 0.152, 0.702, 4.0026e-3, 5.0 / 3.0, 0.4, 2.18e-10),  # 152e-3, 354e-3
    GasSpecies("argon", 0.0177, 0.732, 39.948e-3, 5.0 / 3.0, 0.9, 3.64e-10),  # 17.7e-3, 42.7e-3
    GasSpecies("hydrogen", 0.183, 0.707, 2.016e-3, 1.405, 0.3, 2.72e-10),    # 183e-3, 429e-3
)}


def _num(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


@dataclass(frozen=True)
class GasSettings:
    """The gas in the pores (TOML table ``[gas]``), read by the ``gas-conduction`` heat path.

    Attributes:
        species: a key of ``GAS_SPECIES``, or None (``"none"`` in TOML): then ``conductivity`` is required
            and the gas is a continuum (no rarefaction, ``l = 0``).
        conductivity: k_f (W/(m K)); overrides the species' k_f(T) (the species still gives the
            rarefaction data, with l scaled by this k_f).
        pressure: gas pressure p (Pa), >= 0; 0 is vacuum (l infinite: no gas conduction).
        temperature: gas temperature T (K) for k_f(T) and l (the network is linear: one T).
        accommodation: alpha in (0, 1], or None for the species' value.
        cutoff: largest surface gap of a non-contacting pair (and sphere–wall gap) that gets a gas
            lens, as a fraction of the mean diameter (-), >= 0.
    """

    species: str | None = "air"
    conductivity: float | None = None
    pressure: float = 1.0e5
    temperature: float = 300.0
    accommodation: float | None = None
    cutoff: float = 0.5

    def __post_init__(self) -> None:
        if self.species == "none":  # TOML has no null
            object.__setattr__(self, "species", None)
        if self.species is not None and self.species not in GAS_SPECIES:
            raise ValueError(f"gas species must be one of {', '.join(map(repr, GAS_SPECIES))} (or none with a "
                             f"conductivity), got {self.species!r}")
        if self.species is None and self.conductivity is None:
            raise ValueError("gas needs a species (e.g. \"air\") or a conductivity (W/(m K))")
        if self.conductivity is not None and not (_num(self.conductivity) and self.conductivity > 0):
            raise ValueError(f"gas conductivity must be a number > 0 W/(m K), got {self.conductivity!r}")
        if not (_num(self.pressure) and self.pressure >= 0):
            raise ValueError(f"gas pressure must be a number >= 0 Pa, got {self.pressure!r}")
        if not (_num(self.temperature) and self.temperature > 0):
            raise ValueError(f"gas temperature must be a number > 0 K, got {self.temperature!r}")
        if self.accommodation is not None:
            if not (_num(self.accommodation) and 0 < self.accommodation <= 1):
                raise ValueError(f"gas accommodation must be in (0, 1], got {self.accommodation!r}")
            if self.species is None:
                raise ValueError("gas accommodation needs a species (the rarefaction data); without one the gas "
                                 "is a continuum")
        if not (_num(self.cutoff) and self.cutoff >= 0):
            raise ValueError(f"gas cutoff must be a number >= 0 (a fraction of the mean diameter), got {self.cutoff!r}")

    # ------------------------------------------------------------------ derived quantities
    @property
    def gas(self) -> GasSpecies | None:
        return GAS_SPECIES[self.species] if self.species is not None else None

    @property
    def k_f(self) -> float:
        """Gas conductivity at ``temperature`` (W/(m K))."""
        return float(self.conductivity) if self.conductivity is not None else self.gas.conductivity(self.temperature)

    @property
    def alpha(self) -> float | None:
        return None if self.gas is None else (self.accommodation if self.accommodation is not None
                                              else self.gas.accommodation)

    @property
    def mean_free_path(self) -> float:
        """Kinetic-theory mean free path lambda = k_B T / (sqrt(2) pi d_m^2 p) (m); inf in vacuum, 0 without
        a species."""
        g = self.gas
        if g is None:
            return 0.0
        if self.pressure == 0:
            return math.inf
        return BOLTZMANN * self.temperature / (math.sqrt(2.0) * math.pi * g.molecular_diameter ** 2 * self.pressure)

    @property
    def jump_length(self) -> float:
        """Modified mean free path l = 2 M_s lambda (m) of the Smoluchowski model (VDI Heat Atlas D6.3):
        a gap s conducts k_f / (s + l) per area. inf in vacuum, 0 without a species."""
        g = self.gas
        if g is None:
            return 0.0
        if self.pressure == 0:
            return math.inf
        a = self.alpha
        r_spec = GAS_CONSTANT / g.molar_mass
        cp = g.gamma / (g.gamma - 1.0) * r_spec
        return (2.0 * (2.0 - a) / a * math.sqrt(2.0 * math.pi * r_spec * self.temperature) * self.k_f
                / (self.pressure * (2.0 * cp - r_spec)))

    def replace(self, **changes: Any) -> "GasSettings":
        return dataclasses.replace(self, **changes)

    def to_dict(self) -> dict[str, Any]:
        return dataclasses.asdict(self)

    @classmethod
    def from_mapping(cls, d: Mapping[str, Any]) -> "GasSettings":
        """Build from a TOML/JSON table; unknown keys are an error with a "did you mean" hint."""
        reject_unknown_keys(d, cls, "gas")
        return cls(**dict(d))


def zbs_conductivity(k_s: float, k_f: float, porosity: float, diameter: float, *, jump_length: float = 0.0,
                     emissivity: float | None = None, temperature: float = 300.0, flattening: float = 0.0,
                     shape_factor: float = 1.25) -> float:
    """Zehner–Bauer–Schlünder stagnant bed conductivity (W/(m K)), VDI Heat Atlas (2010) D6.3, Eqs. (5)–(12).

        k_bed/k_f = (1 - sqrt(1-psi)) psi [ (psi - 1 + 1/k_G)^-1 + k_rad ] + sqrt(1-psi) [phi k_p + (1-phi) k_c]
        k_c = 2/N { B (k_p + k_rad - 1)/(N^2 k_G k_p) ln[(k_p + k_rad)/(B (k_G + (1 - k_G)(k_p + k_rad)))]
                    + (B + 1)/(2B) [k_rad/k_G - B (1 + (1 - k_G) k_rad)] - (B - 1)/(N k_G) }
        N   = (1/k_G)(1 + (k_rad - B k_G)/k_p) - B (1/k_G - 1)(1 + k_rad/k_p)
        B   = C_f ((1 - psi)/psi)^(10/9),  k_p = k_s/k_f,  k_G = 1/(1 + l/d),
        k_rad = 4 sigma / (2/eps - 1) T^3 d / k_f

    Args:
        k_s, k_f: solid and gas conductivity (W/(m K)).
        porosity: psi (-). diameter: particle diameter d (m).
        jump_length: the Smoluchowski modified mean free path l (m) (``GasSettings.jump_length``).
        emissivity: eps for the radiative terms, None for none.
        temperature: T (K) of the radiative terms.
        flattening: phi, the relative contact (flattening) area; 0 for point contacts (Zehner–Schlünder 1970).
        shape_factor: C_f (1.25 for spheres).
    """
    psi = porosity
    kp = k_s / k_f
    kg = 1.0 / (1.0 + jump_length / diameter)
    kr = 0.0 if emissivity is None else 4.0 * STEFAN_BOLTZMANN / (2.0 / emissivity - 1.0) * temperature ** 3 \
        * diameter / k_f
    B = shape_factor * ((1.0 - psi) / psi) ** (10.0 / 9.0)
    N = (1.0 / kg) * (1.0 + (kr - B * kg) / kp) - B * (1.0 / kg - 1.0) * (1.0 + kr / kp)
    kc = 2.0 / N * (B * (kp + kr - 1.0) / (N ** 2 * kg * kp)
                    * math.log((kp + kr) / (B * (kg + (1.0 - kg) * (kp + kr))))
                    + (B + 1.0) / (2.0 * B) * (kr / kg - B * (1.0 + (1.0 - kg) * kr)) - (B - 1.0) / (N * kg))
    s = math.sqrt(1.0 - psi)
    return k_f * ((1.0 - s) * psi * (1.0 / (psi - 1.0 + 1.0 / kg) + kr)
                  + s * (flattening * kp + (1.0 - flattening) * kc))
