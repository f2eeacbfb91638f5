"""Particle materials: mechanical and thermal constants in SI units.

The paper's Table 1 (Zhang et al. 2011) is the preset ``zhang2011``.
"""
from __future__ import annotations

import dataclasses
import json
import math
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping

from ._mapping import reject_unknown_keys

__all__ = ["Material", "MATERIALS", "get_material", "load_material"]


@dataclass(frozen=True, slots=True)
class Material:
    """A particle material.

    Attributes:
        name: label used in output.
        density: solid density (kg/m^3).
        youngs_modulus: Young's modulus E (Pa).
        poisson_ratio: Poisson ratio nu (-), in (-1, 0.5).
        friction: Coulomb sliding friction coefficient mu (-), Eq. (3).
        restitution: normal coefficient of restitution e (-), in (0, 1]; sets
            the viscous damping gamma_n of Eq. (2).
        rolling_friction: rolling-resistance coefficient mu_r (-), used only by
            the ``rolling-resistance`` effect.
        conductivity: solid thermal conductivity k (W/m/K).
        specific_heat: specific heat capacity c (J/kg/K).
        roughness: RMS surface roughness eta of one surface (m), used only by
            the ``rough-contact`` effect (Eq. 16).
        slope: RMS surface slope s of one surface (-); None means Eq. (17),
            s = 0.152 eta^0.4 with eta in micrometres.
        vickers_microhardness: effective Vickers microhardness H_mic (Pa):
            c1 = H_mic, c2 = 0 in Eq. (16). Exclusive with brinell_hardness.
        brinell_hardness: Brinell hardness H_B of the bulk (Pa): c1, c2 from
            Eq. (18), valid for 1.3 GPa <= H_B <= 7.6 GPa.
    """

    name: str = "custom"
    density: float = 2.7e3
    youngs_modulus: float = 6.89e10
    poisson_ratio: float = 0.23
    friction: float = 0.5
    restitution: float = 0.5
    rolling_friction: float = 0.0
    conductivity: float = 1.0e2
    specific_heat: float = 8.0e2
    roughness: float = 0.13e-6
    slope: float | None = None
    vickers_microhardness: float | None = 2.3e8
    brinell_hardness: float | None = None

    def __post_init__(self) -> None:
        def positive(field: str, unit: str) -> None:
            v = getattr(self, field)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise ValueError(f"material {self.name!r}: {field} must be a finite number > 0 {unit}, got {v!r}")

        def nonneg(field: str, unit: str) -> None:
            v = getattr(self, field)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0):
                raise ValueError(f"material {self.name!r}: {field} must be a finite number >= 0 {unit}, got {v!r}")

        positive("density", "kg/m^3")
        positive("youngs_modulus", "Pa")
        positive("conductivity", "W/m/K")
        positive("specific_heat", "J/kg/K")
        nonneg("friction", "(-)")
        nonneg("rolling_friction", "(-)")
        nonneg("roughness", "m")
        if not (-1.0 < self.poisson_ratio < 0.5):
            raise ValueError(f"material {self.name!r}: poisson_ratio must be in (-1, 0.5), got {self.poisson_ratio!r}")
        if not (0.0 < self.restitution <= 1.0):
            raise ValueError(f"material {self.name!r}: restitution must be in (0, 1], got {self.restitution!r}")
        if self.slope is not None:
            positive("slope", "(-)")
        if self.vickers_microhardness is not None and self.brinell_hardness is not None:
            raise ValueError(
                f"material {self.name!r}: give either vickers_microhardness or brinell_hardness, not both")
        if self.vickers_microhardness is not None:
            positive("vickers_microhardness", "Pa")
        if self.brinell_hardness is not None:
            positive("brinell_hardness", "Pa")
            if not (1.3e9 <= self.brinell_hardness <= 7.6e9):
                raise ValueError(
                    f"material {self.name!r}: brinell_hardness {self.brinell_hardness:g} Pa is outside the validity "
                    "range of Eq. (18), 1.3e9..7.6e9 Pa; give vickers_microhardness instead")

    @property
    def shear_modulus(self) -> float:
        """Shear modulus G = E / (2 (1 + nu)) (Pa)."""
        return self.youngs_modulus / (2.0 * (1.0 + self.poisson_ratio))

    def replace(self, **changes: Any) -> "Material":
        """A copy with some fields changed (validated again)."""
        return dataclasses.replace(self, **changes)

    def to_dict(self) -> dict[str, Any]:
        return dataclasses.asdict(self)

    @classmethod
    def from_mapping(cls, d: Mapping[str, Any], *, base: "Material | None" = None) -> "Material":
        """Build from a TOML/JSON table; unknown keys are an error.

        A key ``preset = "zhang2011"`` starts from that preset and overrides it.
        """
        d = dict(d)
        preset = d.pop("preset", None)
        if preset is not None:
            base = get_material(preset)
        reject_unknown_keys(d, cls, "material")
        if base is not None:
            return dataclasses.replace(base, **d)
        return cls(**d)


#: Named presets. ``zhang2011`` is Table 1 of the founding paper (restitution is
#: not given there; 0.5 is our choice and only affects how fast packings settle).
MATERIALS: dict[str, Material] = {
    "zhang2011": Material(name="zhang2011"),
}


def get_material(name: str) -> Material:
    """A preset by name, e.g. ``"zhang2011"``."""
    try:
        return MATERIALS[name]
    except KeyError:
        raise ValueError(f"unknown material {name!r}; presets: {', '.join(sorted(MATERIALS))}, "
                         "or give a .toml/.json file") from None


def load_material(spec: str) -> Material:
    """A preset name or a path to a TOML/JSON file with material keys."""
    if spec in MATERIALS:
        return MATERIALS[spec]
    p = Path(spec)
    if p.suffix.lower() in (".toml", ".json"):
        if not p.is_file():
            raise ValueError(f"material file {spec!r} does not exist")
        try:
            data = tomllib.loads(p.read_text()) if p.suffix.lower() == ".toml" else json.loads(p.read_text())
        except (tomllib.TOMLDecodeError, json.JSONDecodeError) as exc:
            raise ValueError(f"material file {spec!r} is not valid {p.suffix[1:].upper()}: {exc}") from None
        data.setdefault("name", p.stem)
        return Material.from_mapping(data, base=MATERIALS["zhang2011"] if "preset" not in data else None)
    return get_material(spec)
