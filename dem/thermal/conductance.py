"""Per-contact thermal conductances of a contact network (Eqs. 14-19), composed from the effects."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..effects import validate_effects
from . import rough_resistance as _rough
from . import smooth_conductance as _smooth
from .rough_resistance import ContactRoughness

__all__ = ["ContactConductances", "contact_conductances", "as_materials"]


def as_materials(materials) -> tuple:
    """A tuple of ``Material`` from one material, a sequence, or None (the ``zhang2011`` preset)."""
    from ..materials import Material, get_material

    if materials is None:
        return (get_material("zhang2011"),)
    if isinstance(materials, Material):
        return (materials,)
    mats = tuple(materials)
    if not mats or not all(isinstance(m, Material) for m in mats):
        raise ValueError("materials must be a Material or a non-empty sequence of Material")
    return mats


@dataclass(frozen=True)
class ContactConductances:
    """Conductances of every sphere-sphere and sphere-wall contact.

    Attributes:
        h ((M,) ndarray): total conductance 1/R_tot per sphere-sphere contact (W/K).
        wall_h ((W,) ndarray): the same per sphere-wall contact (W/K).
        h_smooth ((M,) ndarray): smooth conductance h_bar of Eq. (14) (W/K).
        wall_h_smooth ((W,) ndarray): h_bar of sphere-wall contacts (W/K).
        r_s ((M,) ndarray | None): rough resistance R_s of Eq. (16) (K/W); None when
            the rough-contact effect is off (the roughness kernel was not evaluated).
        wall_r_s ((W,) ndarray | None): R_s of sphere-wall contacts (K/W).
        contact_radius ((M,) ndarray): Hertz contact radius a (m).
        modulus_form: which Eq. (15b) form was used.
    """

    h: np.ndarray
    wall_h: np.ndarray
    h_smooth: np.ndarray
    wall_h_smooth: np.ndarray
    r_s: np.ndarray | None
    wall_r_s: np.ndarray | None
    contact_radius: np.ndarray
    modulus_form: str

    @property
    def rough(self) -> bool:
        return self.r_s is not None


def contact_conductances(packing, contacts, materials=None, *, effects=frozenset({"contact-conduction"}),
                         modulus_form: str = "standard", roughness: ContactRoughness | None = None,
                         wall_material=None, slope_convention: str = "physical") -> ContactConductances:
    """Conductances of all contacts for the enabled effects.

    Only ``contact-conduction`` (Eq. 14) and ``rough-contact`` (Eqs. 16-19) change the
    conductance; a smooth run never evaluates the roughness kernel.

    Args:
        packing: the ``Packing`` (radii, material ids).
        contacts: the ``ContactNetwork`` (normal forces).
        materials: a ``Material`` or a sequence indexed by ``packing.material_ids``.
        effects: the enabled effects (validated); must include ``contact-conduction``.
        modulus_form: ``"standard"`` or ``"paper"`` (Eq. 15b).
        roughness: per-contact roughness overriding the materials' (needs ``rough-contact``).
        wall_material: material of the walls (half-spaces); default: each particle's own.
        slope_convention: how Eq. (17) turns a material's roughness into its slope when the material
            gives none (``dem.thermal.rough_resistance.SLOPE_CONVENTIONS``); unused with ``roughness``.

    Raises:
        ValueError: missing ``contact-conduction``, or roughness given without ``rough-contact``.
    """
    eff = validate_effects(effects)
    if "contact-conduction" not in eff:
        raise ValueError("the thermal network needs effect 'contact-conduction'; add it to effects")
    rough = "rough-contact" in eff
    if roughness is not None and not rough:
        raise ValueError("per-contact roughness was given but effect 'rough-contact' is off; add it to effects")
    mats = as_materials(materials)
    mid = packing.material_ids
    if int(mid.max(initial=0)) >= len(mats):
        raise ValueError(f"packing uses material id {int(mid.max())} but only {len(mats)} material(s) given")
    k_m = np.array([m.conductivity for m in mats])
    e_m = np.array([m.youngs_modulus for m in mats])
    nu_m = np.array([m.poisson_ratio for m in mats])
    inv_r = 1.0 / packing.radii
    i, j = contacts.i, contacts.j
    mi, mj = mid[i], mid[j]
    inv_re = np.ascontiguousarray(inv_r[i] + inv_r[j])
    k_c = np.ascontiguousarray(2.0 * k_m[mi] * k_m[mj] / (k_m[mi] + k_m[mj]))
    inv_ee = np.ascontiguousarray(_smooth.inverse_effective_modulus(e_m[mi], nu_m[mi], e_m[mj], nu_m[mj],
                                                                    modulus_form), dtype=float)
    wp = contacts.wall_particle
    mw = mid[wp]
    inv_re_w = np.ascontiguousarray(inv_r[wp])
    if wall_material is None:
        k_w = np.ascontiguousarray(k_m[mw])
        inv_ee_w = _smooth.inverse_effective_modulus(e_m[mw], nu_m[mw], e_m[mw], nu_m[mw], modulus_form)
    else:
        kw = wall_material.conductivity
        k_w = np.ascontiguousarray(2.0 * k_m[mw] * kw / (k_m[mw] + kw))
        inv_ee_w = _smooth.inverse_effective_modulus(e_m[mw], nu_m[mw], wall_material.youngs_modulus,
                                                     wall_material.poisson_ratio, modulus_form)
    inv_ee_w = np.ascontiguousarray(inv_ee_w, dtype=float)
    f = np.ascontiguousarray(contacts.normal_force)
    fw = np.ascontiguousarray(contacts.wall_normal_force)
    h_s = _smooth.smooth_conductance(f, inv_re, k_c, inv_ee)
    hw_s = _smooth.smooth_conductance(fw, inv_re_w, k_w, inv_ee_w)
    a = _smooth.contact_radius(f, inv_re, inv_ee)
    if not rough:
        return ContactConductances(h_s, hw_s, h_s, hw_s, None, None, a, modulus_form)
    if roughness is None:
        roughness = ContactRoughness.from_materials(packing, contacts, mats, wall_material=wall_material,
                                                    slope_convention=slope_convention)
    if roughness.n_contacts != contacts.n_contacts or roughness.n_wall_contacts != contacts.n_wall_contacts:
        raise ValueError(f"roughness has {roughness.n_contacts}/{roughness.n_wall_contacts} sphere/wall contacts, "
                         f"the network {contacts.n_contacts}/{contacts.n_wall_contacts}")
    r_s = _rough.rough_resistance(f, k_c, roughness.c1, roughness.c2, roughness.eta, roughness.slope)
    r_sw = _rough.rough_resistance(fw, k_w, roughness.wall_c1, roughness.wall_c2, roughness.wall_eta,
                                   roughness.wall_slope)
    h = _rough.series_conductance(h_s, r_s)
    hw = _rough.series_conductance(hw_s, r_sw)
    return ContactConductances(h, hw, h_s, hw_s, r_s, r_sw, a, modulus_form)
