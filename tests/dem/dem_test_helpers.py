"""Shared helpers of the dem tests."""
from __future__ import annotations

import numpy as np

from dem.compress import CompressionSettings, _Engine, _mechanics_flags
from dem.packing import Packing


def engine(positions, radii, materials, *, effects=(), box=0.1, fixed_walls=True, **settings):
    """An _Engine on spheres in a big box whose walls do not move (unit tests of the kernels)."""
    pos = np.asarray(positions, float)
    pk = Packing(pos, np.asarray(radii, float), np.full(3, -box), np.full(3, box))
    kw = dict(local_damping=0.0, wall_damping=0.0, parallel_min_particles=10**9)
    kw.update(settings)
    mech, *_ = _mechanics_flags(effects)
    eng = _Engine(pk, tuple(materials), np.full(3, 1.0), mech, CompressionSettings(**kw))
    if fixed_walls:
        eng.wall_mode[:] = 2
    return eng


def unsort(eng, arr):
    """Engine arrays are in spatially sorted order: back to the packing's order."""
    out = np.empty_like(arr)
    out[eng.order] = arr
    return out
