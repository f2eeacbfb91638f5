"""The contact network of a static packing: the interface between mechanics and heat.

Mechanics (``dem.compress``) produces it; the thermal network (``dem.thermal``)
consumes it. A frozen packing imported with known forces can build one directly.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["ContactNetwork"]


def _arr(a, dtype, shape, name):
    arr = np.ascontiguousarray(a, dtype=dtype)
    if arr.shape != shape:
        raise ValueError(f"{name} must have shape {shape}, got {arr.shape}")
    arr.setflags(write=False)
    return arr


@dataclass(frozen=True)
class ContactNetwork:
    """Sphere-sphere and sphere-wall contacts with their normal forces.

    Attributes:
        i ((M,) int64): first particle of each sphere-sphere contact (i < j, sorted by i).
        j ((M,) int64): second particle.
        branch ((M, 3) ndarray): branch vector X_j - X_i, minimum image across periodic axes (m).
        normal_force ((M,) ndarray): compressive normal force magnitude (N), >= 0.
        overlap ((M,) ndarray): r_i + r_j - |branch| (m), >= 0 for touching spheres.
        wall_particle ((W,) int64): particle of each sphere-wall contact.
        wall_id ((W,) int64): wall of that contact (see ``dem.packing.wall_id``).
        wall_branch ((W, 3) ndarray): vector from the particle centre to the contact point on the wall (m).
        wall_normal_force ((W,) ndarray): compressive normal force (N), >= 0.
        wall_overlap ((W,) ndarray): r - distance to the wall (m).
    """

    i: np.ndarray
    j: np.ndarray
    branch: np.ndarray
    normal_force: np.ndarray
    overlap: np.ndarray
    wall_particle: np.ndarray
    wall_id: np.ndarray
    wall_branch: np.ndarray
    wall_normal_force: np.ndarray
    wall_overlap: np.ndarray

    def __post_init__(self) -> None:
        m = int(np.asarray(self.i).shape[0])
        w = int(np.asarray(self.wall_particle).shape[0])
        for name, dtype, shape in (("i", np.int64, (m,)), ("j", np.int64, (m,)), ("branch", np.float64, (m, 3)),
                                   ("normal_force", np.float64, (m,)), ("overlap", np.float64, (m,)),
                                   ("wall_particle", np.int64, (w,)), ("wall_id", np.int64, (w,)),
                                   ("wall_branch", np.float64, (w, 3)), ("wall_normal_force", np.float64, (w,)),
                                   ("wall_overlap", np.float64, (w,))):
            object.__setattr__(self, name, _arr(getattr(self, name), dtype, shape, name))
        if m and np.any(self.i >= self.j):
            raise ValueError("contacts must have i < j")
        if np.any(self.normal_force < 0) or np.any(self.wall_normal_force < 0):
            raise ValueError("normal forces must be >= 0 N (compressive)")
        if not (np.all(np.isfinite(self.normal_force)) and np.all(np.isfinite(self.wall_normal_force))):
            raise ValueError("normal forces contain NaN or infinite values")

    @property
    def n_contacts(self) -> int:
        """Number of sphere-sphere contacts."""
        return int(self.i.shape[0])

    @property
    def n_wall_contacts(self) -> int:
        """Number of sphere-wall contacts."""
        return int(self.wall_particle.shape[0])

    @classmethod
    def empty(cls) -> "ContactNetwork":
        z = np.zeros(0)
        zi = np.zeros(0, dtype=np.int64)
        return cls(zi, zi, np.zeros((0, 3)), z, z, zi, zi, np.zeros((0, 3)), z, z)
