"""Heat paths: conductance providers keyed by the effect that switches them on.

``HEAT_PATHS[effect]`` is a ``HeatPath`` whose ``edges(ctx)`` returns ``PathEdges``: particle pairs
(i, j), their branch vectors l_ij = X_j - X_i (through the image the heat crosses), conductances
h_ij, and sphere-wall couplings. ``dem.thermal.network.assemble_network`` runs every enabled path
and sums parallel paths on the same pair; pairs need not touch (gas lens, radiation between near
neighbours), the solver and the flux averages take any edge with its own branch vector.

Paths: ``contact-conduction`` (``contact.SolidContact``: h_s = 2 k a, Eqs. 14-15, with
``rough-contact``'s R_s in series, Eqs. 16-19: a *series* effect of that path, declared by
``SolidContact.series``, not a path of its own), ``gas-conduction`` (``gas.GasLens``: the gas lens with
the Smoluchowski jump, ``GasSettings``) and ``radiation`` (``radiation.Radiation``, ``RadiationSettings``),
which add edges between near neighbours that do not touch. A path's parameters: ``settings_class``,
carried by ``compute_etc(path_settings=...)`` on ``PathContext.path_settings``.

Adding a heat path is one module plus one registry line:

1. ``dem/thermal/paths/<name>.py`` with a ``HeatPath`` subclass whose ``edges(ctx)`` returns
   ``PathEdges`` (vectorised NumPy or a Numba kernel; no Python loop over pairs);
2. one ``Effect(..., layers=("thermal",), heat_path="<name>:<Class>")`` line in ``dem/effects.py``:
   ``HEAT_PATHS`` below is built from the effect registry, so the effect, its scene parameters, its
   docs row and its path are one entry.

Nothing else changes: ``compute_etc``, the boundary modes and the solvers take the new edges as they are.
"""
from __future__ import annotations

import importlib

from ...effects import EFFECTS
from .base import HeatPath, PathContext, PathEdges
from .contact import SolidContact

__all__ = ["HEAT_PATHS", "HeatPath", "PathContext", "PathEdges", "SolidContact", "series_effects"]



def _path(spec: str) -> HeatPath:
    module, cls = spec.split(":")
    return getattr(importlib.import_module(f"{__name__}.{module}"), cls)()


#: effect name -> heat path (parallel paths; run in registry order), from ``dem.effects.EFFECTS``
HEAT_PATHS: dict[str, HeatPath] = {e.name: _path(e.heat_path) for e in EFFECTS.values() if e.heat_path}


def series_effects() -> dict[str, str]:
    """Effect -> the heat path it modifies in series (e.g. ``rough-contact`` -> ``contact-conduction``)."""
    return {e: name for name, p in HEAT_PATHS.items() for e in p.series}
