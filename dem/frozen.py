"""A packing used as it is: its mechanical state from known contact forces, without running mechanics."""
from __future__ import annotations

import numpy as np

from . import averages
from .compress import CompressionResult

__all__ = ["frozen_result"]


def frozen_result(packing, contacts, materials, *, contact_model: str = "hertz") -> CompressionResult:
    """A CompressionResult (``frozen=True``) for a packing whose contact forces are known.

    Stress is the Love-Weber average of the given forces; nothing is integrated, so the convergence
    measures are NaN/0 and ``converged`` is True by definition.
    """
    sigma = averages.love_weber_stress(packing, contacts)
    z, nr = averages.coordination_number(packing.n, contacts)
    return CompressionResult(packing, contacts, sigma, packing.solid_fraction, packing.porosity, z, nr,
                             averages.fabric_tensor(contacts), float("nan"), 0.0, 0.0, True, 0, 0.0,
                             contact_model=contact_model, frozen=True,
                             target_stress=np.full(3, np.nan), wall_stress=np.full(3, np.nan))
