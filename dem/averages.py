"""Averages over a static packing: Love-Weber stress, coordination number, fabric tensor.

Sign convention: compressive stress is positive. For a contact with normal force
f_n >= 0 along the unit branch direction n and branch vector l (from the first to
the second body; for a sphere-wall contact from the centre to the contact point),
the contact contributes f_n n (x) l / V to the stress, V being the box volume.
"""
from __future__ import annotations

import numpy as np

from .network import ContactNetwork
from .packing import Packing

__all__ = ["love_weber_stress", "coordination_number", "fabric_tensor", "mean_stress"]


def love_weber_stress(packing: Packing, contacts: ContactNetwork, *, forces: np.ndarray | None = None,
                      wall_forces: np.ndarray | None = None) -> np.ndarray:
    """Love-Weber average stress sigma = (1/V) sum_c f_c (x) l_c (Pa), compressive positive.

    Sums sphere-sphere contacts (l = X_j - X_i) and sphere-wall contacts (l = wall_branch).

    Args:
        packing: the packing (its box volume is V, m^3).
        contacts: the contact network.
        forces ((M, 3) ndarray, optional): full force that i exerts on j (N); default: the
            normal force along the branch, f_n l/|l|.
        wall_forces ((W, 3) ndarray, optional): full force a sphere exerts on its wall (N);
            default: normal force along the wall branch.

    Returns:
        (3, 3) ndarray: stress tensor (Pa); sigma[a, b] = (1/V) sum f_a l_b.
    """
    def along(branch, fn):
        ln = np.linalg.norm(branch, axis=1)
        with np.errstate(invalid="ignore", divide="ignore"):
            u = np.where(ln[:, None] > 0, branch / ln[:, None], 0.0)
        return fn[:, None] * u

    f = along(contacts.branch, contacts.normal_force) if forces is None else np.asarray(forces, float)
    fw = along(contacts.wall_branch, contacts.wall_normal_force) if wall_forces is None else \
        np.asarray(wall_forces, float)
    s = f.T @ contacts.branch + fw.T @ contacts.wall_branch
    return s / packing.volume


def mean_stress(stress: np.ndarray) -> float:
    """Mean (isotropic) stress p = tr(sigma)/3 (Pa)."""
    return float(np.trace(stress) / 3.0)


def coordination_number(n_particles: int, contacts: ContactNetwork, *, min_contacts: int = 2,
                        include_walls: bool = True) -> tuple[float, int]:
    """Mechanical coordination number with rattlers excluded.

    Only force-carrying contacts (normal force > 0) count. Rattlers are removed
    iteratively: a particle with fewer than ``min_contacts`` contacts among non-rattlers
    (wall contacts count when ``include_walls``) is a rattler, and removing it may make
    its neighbours rattlers. With the default 2 this is Thornton's mechanical
    coordination number (particles with 0 or 1 contact cannot be in equilibrium), made
    iterative.

    Returns:
        (z, n_rattlers): z = (2 C_ss + C_sw) / N_nr over the N_nr non-rattlers (C_sw only
        when ``include_walls``), and the number of rattlers.
    """
    n = int(n_particles)
    if n <= 0:
        raise ValueError(f"n_particles must be >= 1, got {n_particles}")
    act = contacts.normal_force > 0
    i = contacts.i[act]
    j = contacts.j[act]
    if i.size and max(int(i.max()), int(j.max())) >= n:
        raise ValueError("contacts refer to particles >= n_particles")
    wall_count = np.zeros(n, np.int64)
    if include_walls:
        wact = contacts.wall_normal_force > 0
        np.add.at(wall_count, contacts.wall_particle[wact], 1)
    alive = np.ones(n, bool)
    while True:
        keep = alive[i] & alive[j]
        deg = np.bincount(i[keep], minlength=n) + np.bincount(j[keep], minlength=n) + wall_count
        new_alive = alive & (deg >= min_contacts)
        if np.array_equal(new_alive, alive):
            break
        alive = new_alive
    n_nr = int(alive.sum())
    if n_nr == 0:
        return 0.0, n
    keep = alive[i] & alive[j]
    z = (2.0 * int(keep.sum()) + int(wall_count[alive].sum())) / n_nr
    return float(z), n - n_nr


def fabric_tensor(contacts: ContactNetwork) -> np.ndarray:
    """Fabric tensor phi = <n (x) n> over force-carrying sphere-sphere contacts (-), trace 1.

    Returns zeros when there is no contact.
    """
    act = contacts.normal_force > 0
    b = contacts.branch[act]
    if b.shape[0] == 0:
        return np.zeros((3, 3))
    u = b / np.linalg.norm(b, axis=1)[:, None]
    return u.T @ u / u.shape[0]
