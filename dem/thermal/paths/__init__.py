"""Heat paths: conductance providers keyed by the effect that switches them on.

``HEAT_PATHS[effect]`` is a ``HeatPath`` whose ``edges(ctx)`` returns ``PathEdges``: particle pairs
(i, j), their branch vectors l_ij = X_j - X_i (through the image the heat crosses), conductances
h_ij, and sphere-wall couplings. ``dem.thermal.network.assemble_network`` runs every enabled path
and sums parallel paths on the same pair; pairs need not touch (gas lens, radiation between near
neighbours), the solver and the flux averages take any edge with its own branch vector.

Today: ``contact-conduction`` (``contact.SolidContact``: h_s = 2 k a, Eqs. 14-15, with
``rough-contact``'s R_s in series, Eqs. 16-19: a *series* effect of that path, declared by
``SolidContact.series``, not a path of its own).

Adding a heat path is one module plus one registry line:

1. ``dem/thermal/paths/<name>.py`` with a ``HeatPath`` subclass whose ``edges(ctx)`` returns
   ``PathEdges`` (vectorised NumPy or a Numba kernel; no Python loop over pairs);
2. one line ``"<effect-name>": <Class>(),`` in ``HEAT_PATHS`` below (the effect must be registered
   in ``dem.effects``).

Nothing else changes: ``compute_etc``, the boundary modes and the solvers take the new edges as they are.
"""
from __future__ import annotations

from .base import HeatPath, PathContext, PathEdges
from .contact import SolidContact

__all__ = ["HEAT_PATHS", "HeatPath", "PathContext", "PathEdges", "SolidContact", "series_effects"]

#: effect name -> heat path (parallel paths; run in this order)
HEAT_PATHS: dict[str, HeatPath] = {
    "contact-conduction": SolidContact(),
}


def series_effects() -> dict[str, str]:
    """Effect -> the heat path it modifies in series (e.g. ``rough-contact`` -> ``contact-conduction``)."""
    return {e: name for name, p in HEAT_PATHS.items() for e in p.series}
