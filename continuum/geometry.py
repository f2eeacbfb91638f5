"""Meshes for the bed: gmsh builders (cylinder, box), user files, and builtin structured meshes.

Gmsh models are built and converted on rank 0 only and distributed by dolfinx
(``gmshio.model_to_mesh``). Boundary names live in ``MeshData.tags`` (name -> facet tag id).
"""
from __future__ import annotations

import logging
import math
import os
import tempfile
from dataclasses import dataclass
from typing import Any

import numpy as np

from . import _compat
from .config import Geometry
from .fields import GeometryInfo

__all__ = ["MeshData", "cylinder_model", "box_model", "build_mesh", "BOX_TAGS", "CYLINDER_TAGS"]

logger = logging.getLogger(__name__)

#: facet tag ids of the builders
CYLINDER_TAGS = {"bottom": 1, "top": 2, "wall": 3}
BOX_TAGS = {"xmin": 1, "xmax": 2, "ymin": 3, "ymax": 4, "bottom": 5, "top": 6}
INTERVAL_TAGS = {"xmin": 1, "xmax": 2}


@dataclass(frozen=True)
class MeshData:
    """A distributed mesh with named boundary tags.

    Attributes:
        mesh: the dolfinx mesh.
        facet_tags: MeshTags of dimension tdim - 1.
        cell_tags: MeshTags of cells, or None.
        tags: boundary name -> facet tag id.
        info: bounding box, radius and axis for the fields.
    """

    mesh: Any
    facet_tags: Any
    cell_tags: Any
    tags: dict[str, int]
    info: GeometryInfo


def _gmsh_init() -> Any:
    gmsh = _compat.gmsh_initialize()
    gmsh.option.setNumber("General.Terminal", 0)
    return gmsh


def cylinder_model(model: Any, *, radius: float, height: float, mesh_size: float) -> Any:
    """Packed-bed tube: a cylinder of ``radius`` (m) along z from 0 to ``height`` (m).

    Physical groups: volume "bed" (1); surfaces "bottom" (1, z = 0), "top" (2, z = height),
    "wall" (3). Returns the model with a generated 3-D mesh of size ``mesh_size`` (m).
    """
    model.add("bed_cylinder")
    vol = model.occ.addCylinder(0.0, 0.0, 0.0, 0.0, 0.0, height, radius)
    model.occ.synchronize()
    groups: dict[str, list[int]] = {name: [] for name in CYLINDER_TAGS}
    for dim, tag in model.getBoundary([(3, vol)], oriented=False):
        z = model.occ.getCenterOfMass(dim, tag)[2]
        if abs(z) < 1e-9 * max(height, 1.0):
            groups["bottom"].append(tag)
        elif abs(z - height) < 1e-9 * max(height, 1.0):
            groups["top"].append(tag)
        else:
            groups["wall"].append(tag)
    return _tag_and_mesh(model, vol, groups, CYLINDER_TAGS, mesh_size)


def box_model(model: Any, *, lower: Any, upper: Any, mesh_size: float) -> Any:
    """Box ``lower`` .. ``upper`` (m); surfaces xmin, xmax, ymin, ymax, bottom (z min), top (z max)."""
    lo, up = np.asarray(lower, float), np.asarray(upper, float)
    model.add("bed_box")
    vol = model.occ.addBox(*lo, *(up - lo))
    model.occ.synchronize()
    groups: dict[str, list[int]] = {name: [] for name in BOX_TAGS}
    names = [("xmin", "xmax"), ("ymin", "ymax"), ("bottom", "top")]
    tol = 1e-9 * float(np.max(up - lo))
    for dim, tag in model.getBoundary([(3, vol)], oriented=False):
        c = model.occ.getCenterOfMass(dim, tag)
        for axis in range(3):
            if abs(c[axis] - lo[axis]) < tol:
                groups[names[axis][0]].append(tag)
            elif abs(c[axis] - up[axis]) < tol:
                groups[names[axis][1]].append(tag)
    return _tag_and_mesh(model, vol, groups, BOX_TAGS, mesh_size)


def _tag_and_mesh(model: Any, vol: int, groups: dict[str, list[int]], tag_ids: dict[str, int],
                  mesh_size: float) -> Any:
    """Physical groups (volume "bed" = 1, the named surfaces) and a 3-D mesh of size ``mesh_size`` (m)."""
    import gmsh

    model.addPhysicalGroup(3, [vol], 1)
    model.setPhysicalName(3, 1, "bed")
    for name, tags in groups.items():
        model.addPhysicalGroup(2, tags, tag_ids[name])
        model.setPhysicalName(2, tag_ids[name], name)
    gmsh.option.setNumber("Mesh.CharacteristicLengthMax", mesh_size)
    gmsh.option.setNumber("Mesh.CharacteristicLengthMin", 0.5 * mesh_size)
    model.mesh.generate(3)
    return model


def _physical_names(model: Any, dim: int) -> dict[str, int]:
    out = {}
    for d, tag in model.getPhysicalGroups(dim):
        name = model.getPhysicalName(d, tag) or f"tag{tag}"
        out[name] = int(tag)
    return out


def _gmsh_to_mesh(comm: Any, build: Any) -> tuple[Any, Any, Any, dict[str, int]]:
    """Run ``build(gmsh) -> (model, gdim)`` on rank 0, convert and distribute."""
    gmsh = _gmsh_init() if comm.rank == 0 else __import__("gmsh")
    gdim, names, err = 3, {}, None
    if comm.rank == 0:
        try:
            model, gdim = build(gmsh)
            names = _physical_names(model, gdim - 1)
        except Exception as exc:  # reported on every rank below
            err = f"{type(exc).__name__}: {exc}"
    gdim, names, err = comm.bcast((gdim, names, err), root=0)
    if err:
        if comm.rank == 0:
            gmsh.finalize()
        raise ValueError(f"gmsh failed: {err}")
    msh, ct, ft = _compat.model_to_mesh(gmsh.model, comm, 0, gdim)
    if comm.rank == 0:
        gmsh.finalize()
    return msh, ct, ft, names


def _ensure_physical_groups(gmsh: Any) -> int:
    """Give an unlabelled mesh a volume group (and one "boundary" group); returns the mesh dim."""
    dim = max((d for d, _ in gmsh.model.getEntities()), default=0)
    if dim == 0:
        raise ValueError("the mesh file has no cells")
    if not gmsh.model.getPhysicalGroups(dim):
        tags = [t for _, t in gmsh.model.getEntities(dim)]
        gmsh.model.addPhysicalGroup(dim, tags, 1)
        gmsh.model.setPhysicalName(dim, 1, "bed")
        if not gmsh.model.getPhysicalGroups(dim - 1):
            faces = [t for _, t in gmsh.model.getEntities(dim - 1)]
            if faces:
                gmsh.model.addPhysicalGroup(dim - 1, faces, 1)
                gmsh.model.setPhysicalName(dim - 1, 1, "boundary")
    return dim


def _load_file(gmsh: Any, path: str, mesh_size: float | None) -> tuple[Any, int]:
    if not os.path.exists(path):
        raise FileNotFoundError(f"mesh file not found: {path}")
    ext = os.path.splitext(path)[1].lower()
    if ext in (".msh", ".geo", ".geo_unrolled"):
        gmsh.open(path)
    else:  # any meshio format -> gmsh 2.2 file
        import meshio

        m = meshio.read(path)
        with tempfile.TemporaryDirectory() as tmp:
            tmpfile = os.path.join(tmp, "converted.msh")
            meshio.write(tmpfile, m, file_format="gmsh22", binary=False)
            gmsh.open(tmpfile)
    if ext == ".geo" or not gmsh.model.mesh.getNodes()[0].size:
        if mesh_size:
            gmsh.option.setNumber("Mesh.CharacteristicLengthMax", mesh_size)
        dim = max((d for d, _ in gmsh.model.getEntities()), default=3)
        gmsh.model.mesh.generate(dim)
    dim = _ensure_physical_groups(gmsh)
    return gmsh.model, dim


def _tag_box_facets(msh: Any, lower: np.ndarray, upper: np.ndarray, names: dict[str, int], dim: int) -> Any:
    """Facet tags of a builtin box/interval: exterior facets classified by their midpoints (one pass)."""
    pairs = [("xmin", "xmax"), ("ymin", "ymax"), ("bottom", "top")][:dim]
    tol = 1e-8 * float(np.max(upper - lower))
    facets = _compat.exterior_facets(msh)
    mid = _compat.entity_midpoints(msh, dim - 1, facets)
    values = np.zeros(facets.size, np.int32)
    for axis, (lo_name, hi_name) in enumerate(pairs):  # an edge facet cannot lie on two planes
        values[(values == 0) & (np.abs(mid[:, axis] - lower[axis]) < tol)] = names[lo_name]
        values[(values == 0) & (np.abs(mid[:, axis] - upper[axis]) < tol)] = names[hi_name]
    keep = values > 0
    return _compat.meshtags(msh, dim - 1, facets[keep], values[keep])


def _bounds(msh: Any) -> tuple[np.ndarray, np.ndarray]:
    from mpi4py import MPI

    x = msh.geometry.x
    lo_loc = np.ascontiguousarray(x.min(axis=0) if x.size else np.full(3, np.inf), dtype=np.float64)
    up_loc = np.ascontiguousarray(x.max(axis=0) if x.size else np.full(3, -np.inf), dtype=np.float64)
    lo, up = np.empty(3), np.empty(3)
    msh.comm.Allreduce(lo_loc, lo, op=MPI.MIN)
    msh.comm.Allreduce(up_loc, up, op=MPI.MAX)
    return lo, up


def build_mesh(geometry: Geometry, comm: Any = None) -> MeshData:
    """Mesh ``geometry`` on ``comm`` (default COMM_WORLD) and return it with its boundary names."""
    from mpi4py import MPI

    comm = MPI.COMM_WORLD if comm is None else comm
    g = geometry
    if g.kind == "cylinder":
        h = g.mesh_size or g.radius / 4.0
        msh, ct, ft, names = _gmsh_to_mesh(comm, lambda gm: (cylinder_model(gm.model, radius=g.radius,
                                                                             height=g.height, mesh_size=h), 3))
    elif g.kind == "file":
        msh, ct, ft, names = _gmsh_to_mesh(comm, lambda gm: _load_file(gm, str(g.path), g.mesh_size))
        if not names:  # no facet groups (e.g. a volume-only meshio file): one "boundary" tag
            facets = _compat.exterior_facets(msh)
            ft = _compat.meshtags(msh, msh.topology.dim - 1, facets, np.ones(facets.size, np.int32))
            names = {"boundary": 1}
    else:
        dim = g.dim
        lo = np.zeros(3)
        up = np.zeros(3)
        lo[:dim] = g.lower[:dim]
        up[:dim] = g.upper[:dim]
        ext = up[:dim] - lo[:dim]
        if g.kind == "box" and g.mesher == "gmsh":
            h = g.mesh_size or float(ext.max()) / 8.0
            msh, ct, ft, names = _gmsh_to_mesh(comm, lambda gm: (box_model(gm.model, lower=lo, upper=up,
                                                                           mesh_size=h), 3))
        else:
            if g.cells is not None:
                n = [int(c) for c in (list(g.cells) * dim)[:dim]]
            else:
                h = g.mesh_size or float(ext.max()) / 8.0
                n = [max(1, int(math.ceil(e / h - 1e-9))) for e in ext]
            if dim == 1:
                msh = _compat.create_interval(comm, n[0], lo[0], up[0])
                names = dict(INTERVAL_TAGS)
            else:
                msh = _compat.create_box(comm, lo, up, n)
                names = dict(BOX_TAGS)
            ft = _tag_box_facets(msh, lo, up, names, dim)
            ct = None
    lower, upper = _bounds(msh)
    info = GeometryInfo.from_bounds(g, lower, upper)
    return MeshData(msh, ft, ct, names, info)
