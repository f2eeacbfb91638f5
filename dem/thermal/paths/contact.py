"""The solid contact path: smooth Hertzian conductance h_s = 2 k a (Eqs. 14-15), with the
Bahrami rough-surface resistance R_s in series when ``rough-contact`` is on (Eqs. 16-19)."""
from __future__ import annotations

from ..conductance import contact_conductances
from .base import HeatPath, PathContext, PathEdges

__all__ = ["SolidContact"]


class SolidContact(HeatPath):
    """One edge per ContactNetwork contact and one coupling per sphere-wall contact, in the
    network's order (so ``detail`` is the ``ContactConductances`` of exactly these contacts)."""

    series = frozenset({"rough-contact"})

    def edges(self, ctx: PathContext) -> PathEdges:
        c = ctx.contacts
        cond = contact_conductances(ctx.packing, c, ctx.materials,
                                    effects=ctx.effects & ({"contact-conduction"} | self.series),
                                    modulus_form=ctx.settings.modulus_form, roughness=ctx.roughness,
                                    wall_material=ctx.wall_material,
                                    slope_convention=ctx.settings.slope_convention)
        return PathEdges(c.i, c.j, c.branch, cond.h, c.wall_particle, c.wall_id, c.wall_branch, cond.wall_h,
                         detail=cond)
