"""The radiation path: grey radiative exchange between near neighbours, linearised about one temperature.

Short-range exchange-factor model (in the spirit of the particle-scale radiation models of Cheng & Yu,
Ind. Eng. Chem. Res. 52 (2013) 12202, and Zhou, Yu & Zulli, AIChE J. 55 (2009) 868: in a packed bed a
sphere exchanges radiation with the spheres around it). Sphere i sees neighbour j (centre distance d,
surface gap g = d - R_i - R_j within ``cutoff`` mean diameters) with the point-to-sphere view factor of its
centre, attenuated by the void it looks through (Beer–Lambert over the gap with the mean beam length of a
random bed, l_b = 2/3 eps/(1 - eps) d_mean, eps the packing's porosity),

    F0_ij = (1 - sqrt(1 - (R_j/d)^2)) / 2 * exp(-g / l_b),

and a wall at distance h from its centre like its mirror image (radius R_i at 2h). A sphere sees only
other surfaces (the enclosure rule): F_ij = F0_ij / sum_k F0_ik, so sum_j F_ij = 1. With grey surfaces of
emissivity e the exchange of a sphere with its enclosure is that of two parallel grey surfaces,
e/(2 - e) = 1/(2/e - 1) (the factor of the Zehner–Bauer–Schlünder k_rad, VDI Heat Atlas D6.3), and
linearising sigma (T_i^4 - T_j^4) about T:

    h_ij = 4 sigma T^3 e/(2 - e) (A_i F_ij + A_j F_ji)/2        (A = 4 pi R^2; symmetrised: reciprocity)
    h_iw = 4 sigma T^3 e/(2 - e) A_i F_iw                        (sphere -> wall)

The attenuation makes the result converge with the cutoff (measured on compressed_500 at 1000 K, radiative
increment of k_e relative to ZBS: cutoff 0.5 -> 0.72, 1.0 -> 0.87, 1.5 -> 0.96, 2.0 -> 1.03, 3.0 -> 1.09); the
default 1.5 (gap up to 1.5 diameters, ~3 beam lengths) keeps the pair count moderate (~35 edges per sphere).
The particles are isothermal (no internal resistance in series; fine for k_s >> 4 sigma T^3 d).
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any, Mapping

import numpy as np

from ..._mapping import reject_unknown_keys
from ..gas import STEFAN_BOLTZMANN
from .base import HeatPath, PathContext, PathEdges, near_pairs, near_walls
from .gas import packing_porosity

__all__ = ["Radiation", "RadiationSettings", "view_factor"]


@dataclass(frozen=True)
class RadiationSettings:
    """Radiation between near neighbours (TOML table ``[radiation]``), read by the ``radiation`` path.

    Attributes:
        emissivity: grey emissivity e of the particle (and wall) surfaces, in (0, 1].
        temperature: temperature T (K) the exchange sigma (T_i^4 - T_j^4) is linearised about.
        cutoff: largest surface gap of a pair that exchanges radiation, as a fraction of the mean
            diameter (-), > 0 (the enclosure of each sphere; see the module docstring for convergence).
    """

    emissivity: float = 0.9
    temperature: float = 300.0
    cutoff: float = 1.5

    def __post_init__(self) -> None:
        def num(v):
            return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)

        if not (num(self.emissivity) and 0 < self.emissivity <= 1):
            raise ValueError(f"radiation emissivity must be in (0, 1], got {self.emissivity!r}")
        if not (num(self.temperature) and self.temperature > 0):
            raise ValueError(f"radiation temperature must be a number > 0 K, got {self.temperature!r}")
        if not (num(self.cutoff) and self.cutoff > 0):
            raise ValueError(f"radiation cutoff must be a number > 0 (a fraction of the mean diameter), "
                             f"got {self.cutoff!r}")

    @property
    def exchange(self) -> float:
        """4 sigma T^3 e/(2 - e) (W/(m^2 K)): the linearised exchange per unit of A F."""
        e = self.emissivity
        return 4.0 * STEFAN_BOLTZMANN * self.temperature ** 3 * e / (2.0 - e)

    def replace(self, **changes: Any) -> "RadiationSettings":
        return dataclasses.replace(self, **changes)

    def to_dict(self) -> dict[str, Any]:
        return dataclasses.asdict(self)

    @classmethod
    def from_mapping(cls, d: Mapping[str, Any]) -> "RadiationSettings":
        """Build from a TOML/JSON table; unknown keys are an error with a "did you mean" hint."""
        reject_unknown_keys(d, cls, "radiation")
        return cls(**dict(d))


def view_factor(r_other, d) -> np.ndarray:
    """Point-to-sphere view factor (1 - sqrt(1 - (R/d)^2))/2 of a sphere of radius R at centre distance d."""
    x = np.clip(np.asarray(r_other, dtype=float) / np.asarray(d, dtype=float), 0.0, 1.0)
    return 0.5 * (1.0 - np.sqrt(1.0 - x * x))


class Radiation(HeatPath):
    """Effect ``radiation``: one edge per pair within the cutoff, one coupling per wall within half of it
    (the mirror image obeys the same cutoff). ``detail``: dict with the exchange coefficient, beam length and
    cutoff (m)."""

    settings_class = RadiationSettings

    def edges(self, ctx: PathContext) -> PathEdges:
        rs: RadiationSettings = ctx.settings_for("radiation", RadiationSettings)
        pk = ctx.packing
        r, n = pk.radii, pk.n
        gap = rs.cutoff * 2.0 * float(r.mean())
        i, j, br = near_pairs(pk, gap)
        d = np.linalg.norm(br, axis=1)
        wp, wid, wbr, dist = near_walls(pk, 0.5 * gap)
        eps = packing_porosity(pk)
        lb = 2.0 * eps / (3.0 * (1.0 - eps)) * 2.0 * float(r.mean())
        att = np.exp(-np.maximum(d - r[i] - r[j], 0.0) / lb)
        attw = np.exp(-2.0 * np.maximum(dist - r[wp], 0.0) / lb)
        f_ij, f_ji = view_factor(r[j], d) * att, view_factor(r[i], d) * att
        f_w = view_factor(r[wp], 2.0 * dist) * attw
        total = np.bincount(i, f_ij, n) + np.bincount(j, f_ji, n) + np.bincount(wp, f_w, n)
        norm = np.divide(1.0, total, out=np.zeros(n), where=total > 0)
        area = 4.0 * np.pi * r ** 2
        c = rs.exchange
        h = c * 0.5 * (area[i] * f_ij * norm[i] + area[j] * f_ji * norm[j])
        hw = c * area[wp] * f_w * norm[wp]
        return PathEdges(i, j, br, h, wp, wid, wbr, hw,
                         detail={"exchange": c, "cutoff": gap, "beam_length": lb, "temperature": rs.temperature,
                                 "emissivity": rs.emissivity})
