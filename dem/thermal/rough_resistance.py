"""Rough-surface contact resistance of Bahrami et al., Eqs. (16)-(19) of Zhang et al. (2011).

    R_s = 0.565 H* (eta/s) / (k F),   H* = c1 ((eta/eta0) / s)^c2,   eta0 = 1 um,   (16)
    s = 0.152 eta^0.4  (eta in um) when the slope is not given,                     (17)
        (``slope_convention="paper"``: eta in metres, the evaluation Table 2 implies)
    c1 = H_BGM (4.0 - 5.77 kappa + 4.0 kappa^2 - 0.61 kappa^3),
    c2 = -0.57 + 0.82 kappa - 0.41 kappa^2 + 0.06 kappa^3,  kappa = H_B / H_BGM,       (18)
    R_tot = R_s + 1/h_bar,   h = 1/R_tot.                                             (19)

With a Vickers microhardness H_mic: c1 = H_mic, c2 = 0. The roughness eta and
slope s of a contact combine those of the two surfaces by root sum of squares.
Zero force means zero conductance (infinite R_s), never a division by zero.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

__all__ = ["ETA0", "H_BGM", "SLOPE_CONVENTIONS", "ContactRoughness", "hardness_coefficients", "slope_from_roughness",
           "rough_resistance", "rough_resistance_reference", "series_conductance", "series_conductance_reference"]

#: reference roughness eta0 of Eq. (16) (m)
ETA0 = 1.0e-6
#: H_BGM of Eq. (18) (Pa)
H_BGM = 3.178e9
#: how Eq. (17) is evaluated -> the unit of eta inside the power law (m): ``"physical"`` (eta in
#: micrometres, Bahrami's correlation) or ``"paper"`` (eta in metres: the slope is 1e6^0.4 = 251.2x
#: smaller, R_s 251.2x larger, which is what the paper's Table 2 rough column implies)
SLOPE_CONVENTIONS: dict[str, float] = {"physical": ETA0, "paper": 1.0}


def hardness_coefficients(material) -> tuple[float, float]:
    """(c1 (Pa), c2 (-)) of a material: Vickers c1 = H_mic, c2 = 0, or Brinell Eq. (18)."""
    if material.vickers_microhardness is not None:
        return float(material.vickers_microhardness), 0.0
    if material.brinell_hardness is not None:
        kappa = material.brinell_hardness / H_BGM
        c1 = H_BGM * (4.0 - 5.77 * kappa + 4.0 * kappa ** 2 - 0.61 * kappa ** 3)
        c2 = -0.57 + 0.82 * kappa - 0.41 * kappa ** 2 + 0.06 * kappa ** 3
        return float(c1), float(c2)
    raise ValueError(f"material {material.name!r} has neither vickers_microhardness nor brinell_hardness; "
                     "the rough-contact effect needs one of them")


def slope_from_roughness(eta, convention: str = "physical"):
    """Eq. (17): RMS slope s = 0.152 (eta / eta_unit)^0.4 (-) from RMS roughness eta (m).

    ``convention``: ``"physical"`` (eta_unit = 1 um, Bahrami's correlation) or ``"paper"`` (eta_unit =
    1 m: eta in metres inside the power law, which reproduces the paper's Table 2 rough column).
    """
    return 0.152 * np.power(np.asarray(eta, dtype=float) / _slope_unit(convention), 0.4)


def _slope_unit(convention: str) -> float:
    try:
        return SLOPE_CONVENTIONS[convention]
    except KeyError:
        raise ValueError(f"slope convention must be one of {', '.join(map(repr, SLOPE_CONVENTIONS))}, "
                         f"got {convention!r}") from None


def _surface_slope(material, convention: str = "physical") -> float:
    if material.slope is not None:
        return float(material.slope)
    return float(slope_from_roughness(material.roughness, convention))


@njit(cache=True)
def rough_resistance(force, conductivity, c1, c2, eta, slope):  # pragma: no cover - compiled
    """R_s of Eq. (16) per contact (K/W).

    Args:
        force ((M,) float64): normal force F (N).
        conductivity ((M,) float64): k of the contact (W/m/K).
        c1 ((M,) float64): hardness coefficient c1 (Pa).
        c2 ((M,) float64): exponent c2 (-).
        eta ((M,) float64): combined RMS roughness (m); 0 means a smooth contact (R_s = 0).
        slope ((M,) float64): combined RMS slope (-).

    Returns:
        (M,) float64: R_s (K/W); +inf where F <= 0 on a rough contact.
    """
    m = force.shape[0]
    out = np.zeros(m)
    for c in range(m):
        if eta[c] <= 0.0:
            continue
        if force[c] <= 0.0:
            out[c] = np.inf
            continue
        ratio = eta[c] / slope[c]
        hstar = c1[c] * ((eta[c] / 1.0e-6) / slope[c]) ** c2[c]
        out[c] = 0.565 * hstar * ratio / (conductivity[c] * force[c])
    return out


@njit(cache=True)
def series_conductance(h_smooth, r_s):  # pragma: no cover - compiled
    """Eq. (19): h = 1 / (R_s + 1/h_bar) = h_bar / (1 + h_bar R_s) (W/K); 0 where h_bar = 0 or R_s = inf."""
    m = h_smooth.shape[0]
    out = np.zeros(m)
    for c in range(m):
        h = h_smooth[c]
        if h > 0.0 and r_s[c] < np.inf:
            out[c] = h / (1.0 + h * r_s[c])
    return out


def rough_resistance_reference(force, conductivity, c1, c2, eta, slope) -> np.ndarray:
    """Plain NumPy version of :func:`rough_resistance` (for tests)."""
    force, k, c1, c2, eta, s = (np.asarray(v, dtype=float) for v in (force, conductivity, c1, c2, eta, slope))
    with np.errstate(divide="ignore", invalid="ignore"):
        hstar = c1 * ((eta / ETA0) / s) ** c2
        r = 0.565 * hstar * (eta / s) / (k * force)
    r = np.where(force > 0, r, np.inf)
    return np.where(eta > 0, r, 0.0)


def series_conductance_reference(h_smooth, r_s) -> np.ndarray:
    """Plain NumPy version of :func:`series_conductance`."""
    h = np.asarray(h_smooth, dtype=float)
    r = np.asarray(r_s, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        out = 1.0 / (1.0 / h + r)
    return np.where((h > 0) & np.isfinite(r), out, 0.0)


def _per_contact(name, v, n):
    a = np.ascontiguousarray(np.broadcast_to(np.asarray(v, dtype=float), (n,)), dtype=float).copy()
    if not np.all(np.isfinite(a)):
        raise ValueError(f"roughness {name} contains NaN or infinite values")
    a.setflags(write=False)
    return a


@dataclass(frozen=True)
class ContactRoughness:
    """Per-contact roughness parameters of Eq. (16) for sphere-sphere and sphere-wall contacts.

    A contact with ``eta == 0`` is smooth (R_s = 0), so ``eta`` doubles as the rough mask:
    one rough contact in a chain is ``eta`` zero everywhere except there.

    Attributes:
        c1 ((M,) ndarray): hardness coefficient c1 (Pa) per sphere-sphere contact.
        c2 ((M,) ndarray): exponent c2 (-).
        eta ((M,) ndarray): combined RMS roughness (m), >= 0.
        slope ((M,) ndarray): combined RMS slope (-), > 0 where eta > 0.
        wall_c1, wall_c2, wall_eta, wall_slope ((W,) ndarray): the same for sphere-wall contacts.
    """

    c1: np.ndarray
    c2: np.ndarray
    eta: np.ndarray
    slope: np.ndarray
    wall_c1: np.ndarray
    wall_c2: np.ndarray
    wall_eta: np.ndarray
    wall_slope: np.ndarray

    def __post_init__(self) -> None:
        for pre in ("", "wall_"):
            eta = np.asarray(getattr(self, pre + "eta"), dtype=float)
            n = eta.shape[0]
            for f in ("c1", "c2", "eta", "slope"):
                object.__setattr__(self, pre + f, _per_contact(pre + f, getattr(self, pre + f), n))
            eta = getattr(self, pre + "eta")
            if np.any(eta < 0):
                raise ValueError(f"roughness {pre}eta must be >= 0 m")
            rough = eta > 0
            if np.any(getattr(self, pre + "slope")[rough] <= 0) or np.any(getattr(self, pre + "c1")[rough] <= 0):
                raise ValueError(f"rough contacts need {pre}slope > 0 and {pre}c1 > 0 Pa")

    @property
    def n_contacts(self) -> int:
        return int(self.eta.shape[0])

    @property
    def n_wall_contacts(self) -> int:
        return int(self.wall_eta.shape[0])

    @classmethod
    def uniform(cls, contacts, *, c1: float, c2: float = 0.0, eta: float, slope: float | None = None,
                mask=None, wall_mask=None, slope_convention: str = "physical") -> "ContactRoughness":
        """The same combined (c1, c2, eta, s) on the contacts selected by ``mask`` / ``wall_mask``.

        Args:
            contacts: the ``ContactNetwork``.
            c1: hardness coefficient (Pa), e.g. a Vickers microhardness.
            c2: exponent (-), 0 for Vickers.
            eta: combined RMS roughness of the contact (m).
            slope: combined RMS slope (-); None means Eq. (17) applied to ``eta``.
            slope_convention: how Eq. (17) is evaluated (``SLOPE_CONVENTIONS``).
            mask: bool (M,) of rough sphere-sphere contacts (default all).
            wall_mask: bool (W,) of rough sphere-wall contacts (default all); False for none.
        """
        m, w = contacts.n_contacts, contacts.n_wall_contacts
        s = float(slope_from_roughness(eta, slope_convention)) if slope is None else float(slope)
        mk = np.ones(m, bool) if mask is None else np.broadcast_to(np.asarray(mask, bool), (m,))
        wk = np.ones(w, bool) if wall_mask is None else np.broadcast_to(np.asarray(wall_mask, bool), (w,))
        return cls(np.full(m, c1), np.full(m, c2), np.where(mk, eta, 0.0), np.full(m, s),
                   np.full(w, c1), np.full(w, c2), np.where(wk, eta, 0.0), np.full(w, s))

    @classmethod
    def from_materials(cls, packing, contacts, materials, *, wall_material=None,
                       slope_convention: str = "physical") -> "ContactRoughness":
        """Per-contact parameters from the materials of the two surfaces.

        eta = sqrt(eta_i^2 + eta_j^2) and s = sqrt(s_i^2 + s_j^2) (s_i from Eq. (17) when the
        material has no slope, evaluated by ``slope_convention``); c1, c2 from the softer surface
        (smaller c1). A wall is a surface of the particle's material unless ``wall_material`` is given.
        """
        _slope_unit(slope_convention)
        mats = tuple(materials)
        eta_m = np.array([m.roughness for m in mats])
        s_m = np.array([_surface_slope(m, slope_convention) if m.roughness > 0 else 0.0 for m in mats])
        coef = [hardness_coefficients(m) if m.roughness > 0 else (math.inf, 0.0) for m in mats]
        c1_m = np.array([c[0] for c in coef])
        c2_m = np.array([c[1] for c in coef])
        mid = packing.material_ids
        if mid.max(initial=0) >= len(mats):
            raise ValueError(f"packing uses material id {int(mid.max())} but only {len(mats)} material(s) given")

        def combine(c1a, c2a, c1b, c2b, ea, eb, sa, sb):
            eta = np.sqrt(ea ** 2 + eb ** 2)
            s = np.sqrt(sa ** 2 + sb ** 2)
            soft_a = c1a <= c1b
            c1 = np.where(soft_a, c1a, c1b)
            c2 = np.where(soft_a, c2a, c2b)
            c1 = np.where(np.isfinite(c1), c1, 0.0)
            return c1, c2, eta, s

        mi, mj = mid[contacts.i], mid[contacts.j]
        c1, c2, eta, s = combine(c1_m[mi], c2_m[mi], c1_m[mj], c2_m[mj], eta_m[mi], eta_m[mj],
                                 s_m[mi], s_m[mj])
        mw = mid[contacts.wall_particle]
        if wall_material is None:
            wc1, wc2, weta, ws = c1_m[mw], c2_m[mw], eta_m[mw], s_m[mw]
        else:
            wm = wall_material
            wcoef = hardness_coefficients(wm) if wm.roughness > 0 else (math.inf, 0.0)
            w = mw.shape[0]
            wc1, wc2 = np.full(w, wcoef[0]), np.full(w, wcoef[1])
            weta = np.full(w, wm.roughness)
            ws = np.full(w, _surface_slope(wm, slope_convention) if wm.roughness > 0 else 0.0)
        wall = combine(c1_m[mw], c2_m[mw], wc1, wc2, eta_m[mw], weta, s_m[mw], ws)
        return cls(c1, c2, eta, s, *wall)
