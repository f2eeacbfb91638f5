"""Writing a thermal RVE result: network .npz, ParaView .vtu, PNG plots (all writes atomic)."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from ..io import atomic_write, write_npz

__all__ = ["export_network", "write_vtu", "plot_result"]


def _direction(result, direction):
    if direction is None:
        direction = next(iter(result.directions))
    if direction not in result.directions:
        raise ValueError(f"direction {direction!r} was not computed; have {', '.join(result.directions)}")
    return direction, result.directions[direction]


def export_network(path, packing, contacts, result, direction: str | None = None) -> Path:
    """Write the contact network and the solution of one direction to an .npz file.

    Keys: positions, radii, box_lo, box_hi, periodic, pairs (M, 2), branch (M, 3), normal_force,
    conductance (W/K), heat_flow (W, from pairs[:, 0] to pairs[:, 1]), temperature (K, NaN floating),
    wall_particle, wall_id, wall_branch, wall_normal_force, wall_conductance, wall_heat_flow
    (particle to wall), temperatures_<d> and heat_flow_<d> for every computed direction, and
    etc_tensor, k_e_<d>.
    """
    d, r = _direction(result, direction)
    c = result.conductances
    arrays = dict(positions=packing.positions, radii=packing.radii, box_lo=packing.box_lo, box_hi=packing.box_hi,
                  periodic=packing.periodic, material_ids=packing.material_ids,
                  pairs=np.stack([contacts.i, contacts.j], axis=1), branch=contacts.branch,
                  normal_force=contacts.normal_force, overlap=contacts.overlap, conductance=c.h,
                  heat_flow=r.contact_heat_flow, temperature=r.temperatures,
                  wall_particle=contacts.wall_particle, wall_id=contacts.wall_id, wall_branch=contacts.wall_branch,
                  wall_normal_force=contacts.wall_normal_force, wall_overlap=contacts.wall_overlap,
                  wall_conductance=c.wall_h, wall_heat_flow=r.wall_heat_flow, etc_tensor=result.tensor,
                  direction=np.array(d), modulus_form=np.array(result.modulus_form), bc=np.array(result.bc))
    for name, rr in result.directions.items():
        arrays[f"temperatures_{name}"] = rr.temperatures
        arrays[f"heat_flow_{name}"] = rr.contact_heat_flow
        arrays[f"k_e_{name}"] = np.array(rr.k_e)

    return atomic_write(path, lambda tmp: write_npz(tmp, arrays))


def write_vtu(path, packing, contacts, result, direction: str | None = None) -> Path:
    """ParaView file: particles as vertices (temperature, radius) and contacts as lines (heat flow).

    Contacts across a periodic seam are drawn from particle i along its branch vector to a
    ghost point, so lines never span the box.
    """
    import meshio

    d, r = _direction(result, direction)
    n = packing.n
    X = packing.positions
    i, j = contacts.i, contacts.j
    seam = ~np.all(np.isclose(X[j] - X[i], contacts.branch, rtol=0, atol=1e-9 * packing.lengths.max()), axis=1)
    ghosts = X[i[seam]] + contacts.branch[seam]
    pts = np.concatenate([X, ghosts])
    jj = j.copy()
    jj[seam] = n + np.arange(int(seam.sum()))
    temp = np.concatenate([r.temperatures, r.temperatures[j[seam]]])
    rad = np.concatenate([packing.radii, packing.radii[j[seam]]])
    verts = np.arange(n).reshape(-1, 1)
    lines = np.stack([i, jj], axis=1)
    cells = [("vertex", verts), ("line", lines)]
    nan_l = np.full(lines.shape[0], np.nan)
    zero_v = np.zeros(n)
    cell_data = {"heat_flow": [zero_v, np.abs(r.contact_heat_flow)],
                 "conductance": [zero_v, result.conductances.h],
                 "normal_force": [zero_v, contacts.normal_force],
                 "temperature": [r.temperatures, nan_l]}
    mesh = meshio.Mesh(pts, cells, point_data={"temperature": temp, "radius": rad}, cell_data=cell_data)
    return atomic_write(path, lambda tmp: meshio.write(tmp, mesh, file_format="vtu"))


def plot_result(prefix, packing, contacts, result, direction: str | None = None, *, slab: float | None = None):
    """Two PNGs: ``PREFIX_profile.png`` (particle temperature against position along the gradient,
    with the best-fit line) and ``PREFIX_network.png`` (heat-flow network in a slab through the
    middle, line width proportional to heat flow, as the paper's Fig. 6d/f).

    Returns:
        (profile_path, network_path).
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.collections import LineCollection

    d, r = _direction(result, direction)
    a = "xyz".index(d)
    X = packing.positions
    T = r.temperatures
    ok = np.isfinite(T)
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot(X[ok, a], T[ok], ".", ms=3, alpha=0.6, label="particles")
    xs = np.linspace(X[ok, a].min(), X[ok, a].max(), 2)
    xm, tm = X[ok, a].mean(), T[ok].mean()
    ax.plot(xs, tm + r.gradient[a] * (xs - xm), "r-", label=f"best fit, g = {r.gradient[a]:.4g} K/m")
    ax.set_xlabel(f"{d} (m)")
    ax.set_ylabel("temperature (K)")
    ax.set_title(f"k_e,{d} = {r.k_e:.4g} W/m/K ({result.bc}, {result.solver})")
    ax.legend(loc="best")
    fig.tight_layout()
    p1 = Path(f"{prefix}_profile.png")
    atomic_write(p1, lambda tmp: fig.savefig(tmp, dpi=120, format="png"))
    plt.close(fig)
    # network: project on the plane (a, b) within a slab normal to the third axis
    b = (a + 1) % 3
    c3 = 3 - a - b
    mid = 0.5 * (packing.box_lo[c3] + packing.box_hi[c3])
    half = slab if slab is not None else 2.0 * float(packing.radii.mean())
    sel = (np.abs(X[contacts.i, c3] - mid) < half) & (np.abs(X[contacts.i, c3] + contacts.branch[:, c3] - mid) < half)
    segs = np.stack([X[contacts.i][:, [a, b]], (X[contacts.i] + contacts.branch)[:, [a, b]]], axis=1)[sel]
    q = np.abs(r.contact_heat_flow[sel])
    qmax = q.max() if q.size and q.max() > 0 else 1.0
    fig, ax = plt.subplots(figsize=(6, 6))
    ax.add_collection(LineCollection(segs, linewidths=0.2 + 4.0 * q / qmax, colors="firebrick"))
    ax.set_xlim(packing.box_lo[a], packing.box_hi[a])
    ax.set_ylim(packing.box_lo[b], packing.box_hi[b])
    ax.set_aspect("equal")
    ax.set_xlabel(f"{'xyz'[a]} (m)")
    ax.set_ylabel(f"{'xyz'[b]} (m)")
    ax.set_title(f"heat-flow network, gradient along {d} (width ~ heat flow)")
    fig.tight_layout()
    p2 = Path(f"{prefix}_network.png")
    atomic_write(p2, lambda tmp: fig.savefig(tmp, dpi=120, format="png"))
    plt.close(fig)
    return p1, p2
